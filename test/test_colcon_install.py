# Copyright 2026 grasp_stiffness_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
``colcon build`` of the package in a temporary workspace, then the install used as a user would.

The package is linked into ``<tmp>/ws/src`` and built with this interpreter's colcon
(colcon-core + colcon-ros: an ament_python package is built by running its setup.py; no ROS
install is needed), without ``--symlink-install``, all bases under the temporary directory.
The checks, each through ``bash -c 'source install/setup.bash && ...'``:

* the install layout: both console scripts in ``lib/grasp_stiffness_ros/``, ``package.xml``,
  ``config/``, ``launch/`` and every bundled bag in ``share/grasp_stiffness_ros/``, the ament
  index marker;
* the installed package is the one imported, its version is package.xml's, and
  ``grasp_monitor --version`` does not import rclpy;
* the installed ``grasp-stiffness analyze`` on an installed bag with its installed params file;
* the installed demo's default bag is the installed one, from any working directory;
* the installed ``grasp_monitor`` with an installed config comes up, publishes
  ``/diagnostics``, and turns wrenches published here into ``~/stability_index``.

Marked ``colcon`` (deselect with ``-m 'not colcon'``); it takes about a minute.
"""
from __future__ import annotations

import importlib.util
import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import time

from domains import module_domain  # noqa: E402

DOMAIN = module_domain(17)  # this run's domain + 17, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import pytest  # noqa: E402

pytestmark = pytest.mark.colcon

PACKAGE = 'grasp_stiffness_ros'
ROOT = Path(__file__).resolve().parents[1]
BAG = 'slip_onset'  # the shortest bundled bag to analyze
BUILD_TIMEOUT = 900.0


def colcon_executable() -> str | None:
    """Return the colcon next to this interpreter (the venv's), else the one on PATH."""
    beside = Path(sys.executable).parent / 'colcon'
    if beside.is_file():
        return str(beside)
    return shutil.which('colcon')


def package_xml_version() -> str:
    import xml.etree.ElementTree as ET
    return ET.parse(ROOT / 'package.xml').getroot().findtext('version').strip()


def user_env() -> dict[str, str]:
    """Give an environment without this source tree on it (setup.bash adds the install)."""
    env = dict(os.environ)
    for name in ('PYTHONPATH', 'AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH'):
        env.pop(name, None)
    env['ROS_DOMAIN_ID'] = str(DOMAIN)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
    # The interpreter the scripts' shebang names, first, as an activated venv would be.
    env['PATH'] = str(Path(sys.executable).parent) + os.pathsep + env.get('PATH', '')
    return env


class Workspace:
    """The built workspace: paths into its install and a way to run commands in it."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.install = root / 'install'
        self.prefix = self.install / PACKAGE
        self.share = self.prefix / 'share' / PACKAGE
        self.lib = self.prefix / 'lib' / PACKAGE

    def command(self, cmd: str) -> list[str]:
        return ['bash', '-c', f'source "{self.install}/setup.bash" && {cmd}']

    def run(self, cmd: str, cwd: Path | None = None, timeout: float = 300.0
            ) -> subprocess.CompletedProcess:
        return subprocess.run(self.command(cmd), cwd=cwd or self.root, env=user_env(),
                              capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope='module')
def ws(tmp_path_factory) -> Workspace:
    colcon = colcon_executable()
    if colcon is None or importlib.util.find_spec('colcon_ros') is None:
        pytest.skip('colcon-core / colcon-ros not installed (pip install -r requirements.txt)')
    root = tmp_path_factory.mktemp('colcon') / 'ws'
    (root / 'src').mkdir(parents=True)
    (root / 'src' / PACKAGE).symlink_to(ROOT, target_is_directory=True)
    env = user_env()
    env['COLCON_HOME'] = str(root / 'colcon_home')  # no user defaults.yaml
    proc = subprocess.run(
        [colcon, '--log-base', str(root / 'log'), 'build', '--base-paths', str(root / 'src'),
         '--build-base', str(root / 'build'), '--install-base', str(root / 'install'),
         '--event-handlers', 'console_direct-'],
        cwd=root, env=env, capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert (root / 'install' / 'setup.bash').is_file(), 'colcon-bash did not write setup.bash'
    return Workspace(root)


def test_install_layout(ws):
    for script in ('grasp_monitor', 'grasp-stiffness'):
        assert os.access(ws.lib / script, os.X_OK), script
    assert (ws.share / 'package.xml').read_text() == (ROOT / 'package.xml').read_text()
    for sub, pattern in (('config', '*.yaml'), ('launch', '*.launch.py')):
        expected = sorted(p.name for p in (ROOT / sub).glob(pattern))
        assert expected and sorted(p.name for p in (ws.share / sub).glob(pattern)) == expected
    bags = sorted(p.name for p in (ROOT / 'bags').iterdir() if p.is_dir())
    assert bags and sorted(p.name for p in (ws.share / 'bags').iterdir() if p.is_dir()) == bags
    for bag in bags:
        expected = sorted(p.name for p in (ROOT / 'bags' / bag).iterdir())
        assert sorted(p.name for p in (ws.share / 'bags' / bag).iterdir()) == expected, bag
    marker = ws.install / PACKAGE / 'share' / 'ament_index' / 'resource_index' / 'packages'
    assert (marker / PACKAGE).is_file()


def test_installed_package_is_imported_and_versioned(ws, tmp_path):
    proc = ws.run('python -c "import grasp_stiffness_ros as g; print(g.__file__);'
                  ' print(g.__version__)"', cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    module, version = proc.stdout.split()
    assert Path(module).is_relative_to(ws.prefix), module
    assert version == package_xml_version()
    for script in ('grasp_monitor', 'grasp-stiffness'):
        proc = ws.run(f'python -X importtime "{ws.lib / script}" --version', cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.strip() == f'{script} {package_xml_version()}'
        assert not re.search(r'\|\s*rclpy\b', proc.stderr), f'{script} --version imported rclpy'
    proc = ws.run(f'"{ws.lib / "grasp_monitor"}" --help', cwd=tmp_path)
    assert proc.returncode == 0 and proc.stdout.startswith('usage: grasp_monitor'), proc.stderr


def test_installed_analyze_on_an_installed_bag(ws, tmp_path):
    bag = ws.share / 'bags' / BAG
    out = tmp_path / 'out'
    proc = ws.run(f'"{ws.lib / "grasp-stiffness"}" analyze "{bag}"'
                  f' --params "{bag / "grasp_monitor.yaml"}" --out "{out}"', cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    for name in ('summary.json', 'samples.csv'):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name


def test_installed_demo_finds_the_installed_bag(ws, tmp_path):
    proc = ws.run('python -c "from grasp_stiffness_ros.ros.demo import DEFAULT_BAG;'
                  ' from grasp_stiffness_ros.share import share_directory;'
                  ' print(DEFAULT_BAG); print(share_directory())"', cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    default, share = proc.stdout.split()
    assert Path(default) == ws.share / 'bags' / 'three_finger_hold'
    assert Path(share) == ws.share
    proc = ws.run(f'"{ws.lib / "grasp-stiffness"}" demo --help', cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert 'the bundled three_finger_hold' in ' '.join(proc.stdout.split())


def test_installed_monitor_comes_up_and_publishes(ws, tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import WrenchStamped
    from grasp_stiffness_ros.core.param_file import load_config
    from node_support import forward_wrench, T0_NS, wrench_msg
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Float64

    config_file = ws.share / 'config' / 'three_finger_paper.yaml'
    config = load_config(config_file)
    proc = subprocess.Popen(
        ws.command(f'exec "{ws.lib / "grasp_monitor"}" --ros-args --params-file'
                   f' "{config_file}"'), cwd=tmp_path, env=user_env(),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    context = Context()
    rclpy.init(args=[], context=context, domain_id=DOMAIN)
    try:
        node = rclpy.create_node('colcon_install_probe', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        diagnostics: list[DiagnosticArray] = []
        index: list[float] = []
        node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
        node.create_subscription(Float64, '/grasp_monitor/stability_index',
                                 lambda m: index.append(m.data), 100)
        pubs = [node.create_publisher(WrenchStamped, f.wrench_topic, 10)
                for f in config.contacts]
        wrenches = [forward_wrench(f, 3.0) for f in config.contacts]
        end = time.monotonic() + 60.0
        i = 0
        while time.monotonic() < end and proc.poll() is None and not (diagnostics and index):
            if all(p.get_subscription_count() for p in pubs):
                stamp = T0_NS + i * 1_000_000
                for pub, w in zip(pubs, wrenches):
                    pub.publish(wrench_msg(stamp, w))
                i += 1
            executor.spin_once(timeout_sec=0.01)
        alive = proc.poll() is None
    finally:
        rclpy.try_shutdown(context=context)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
        try:
            output, _ = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            output, _ = proc.communicate()
    assert alive, output
    assert diagnostics, f'no /diagnostics from the installed node\n{output}'
    assert index, f'no ~/stability_index after {i} samples\n{output}'
    assert all(v == v for v in index)  # published values, not NaN placeholders
    assert proc.returncode == 0, output
