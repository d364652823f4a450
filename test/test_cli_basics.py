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
The command-line basics: ``--help`` / ``--version`` without ROS, the installed-data lookup.

``grasp_monitor --help`` and ``--version`` and ``grasp-stiffness --help`` and ``--version``
run as subprocesses (the functions setup.py's console scripts name), exit 0, print package.xml's
version, and never import rclpy (checked with ``python -X importtime``). The share-directory
lookup finds the bundled bag and configs from any working directory, in this source tree and
in the layout a non-editable pip install leaves (data files under ``<prefix>/share``).
"""
import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import sysconfig

from grasp_stiffness_ros.cli import SUBCOMMANDS
import pytest

ROOT = Path(__file__).resolve().parents[1]
# setup.py's console_scripts, called as the generated scripts call them.
MONITOR = 'import sys; from grasp_stiffness_ros.cli import monitor_main; sys.exit(monitor_main())'
CLI = 'import sys; from grasp_stiffness_ros.cli import main; sys.exit(main())'


def package_xml_version() -> str:
    """Read <version> from package.xml with a parser of its own (not the package's)."""
    import xml.etree.ElementTree as ET
    return ET.parse(ROOT / 'package.xml').getroot().findtext('version').strip()


def env_for(pythonpath: Path | str = ROOT) -> dict[str, str]:
    env = dict(os.environ)
    env['PYTHONPATH'] = str(pythonpath)
    env.pop('AMENT_PREFIX_PATH', None)
    return env


def run_python(code: str, *args: str, cwd: Path, pythonpath: Path | str = ROOT,
               importtime: bool = True) -> subprocess.CompletedProcess:
    cmd = [sys.executable] + (['-X', 'importtime'] if importtime else []) + ['-c', code, *args]
    return subprocess.run(cmd, cwd=cwd, env=env_for(pythonpath), capture_output=True,
                          text=True, timeout=120)


def imported_modules(importtime_stderr: str) -> set[str]:
    """Return the top-level module names in ``-X importtime`` output."""
    names = set()
    for line in importtime_stderr.splitlines():
        match = re.match(r'import time:\s+\d+ \|\s+\d+ \|\s*(\S+)', line)
        if match:
            names.add(match.group(1).split('.')[0])
    return names


def test_package_version_is_package_xml_version():
    import grasp_stiffness_ros
    assert grasp_stiffness_ros.__version__ == package_xml_version()
    text = (ROOT / 'setup.py').read_text()
    assert 'version=package_xml_version()' in text  # no second copy of the number


@pytest.mark.parametrize('flag', ['--help', '-h', '--version'])
def test_grasp_monitor_info_flags_exit_0_without_ros(tmp_path, flag):
    proc = run_python(MONITOR, flag, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    modules = imported_modules(proc.stderr)
    assert 'grasp_stiffness_ros' in modules  # the check sees the imports at all
    assert 'rclpy' not in modules and 'rcl_interfaces' not in modules
    assert 'FATAL' not in proc.stdout + proc.stderr
    if flag == '--version':
        assert proc.stdout.strip() == f'grasp_monitor {package_xml_version()}'
    else:
        assert proc.stdout.startswith('usage: grasp_monitor')
        assert '--ros-args --params-file FILE' in proc.stdout
        assert 'docs/design.md' in proc.stdout


def test_grasp_stiffness_monitor_help_is_the_node_help(tmp_path):
    proc = run_python(CLI, 'monitor', '--help', cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith('usage: grasp_monitor')
    assert 'rclpy' not in imported_modules(proc.stderr)


@pytest.mark.parametrize('flag', ['--version', '--help'])
def test_grasp_stiffness_info_flags_exit_0_without_ros(tmp_path, flag):
    proc = run_python(CLI, flag, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert 'rclpy' not in imported_modules(proc.stderr)
    if flag == '--version':
        assert proc.stdout.strip() == f'grasp-stiffness {package_xml_version()}'
    else:
        assert proc.stdout.startswith('usage: grasp-stiffness')
        assert '--version' in proc.stdout


def test_a_subcommand_imports_its_own_module_and_not_the_others(tmp_path):
    # Start-up is part of what analyze's user waits for: no other subcommand's module, and
    # neither matplotlib (index.png is drawn at the end) nor scipy.spatial (epsilon, area).
    code = ('import sys\nfrom grasp_stiffness_ros.cli import main\ntry:\n    main()\n'
            'except SystemExit:\n    pass\nprint("MODULES", *sorted(sys.modules))')
    proc = run_python(code, 'analyze', '--help', cwd=tmp_path, importtime=False)
    assert proc.returncode == 0, proc.stderr
    usage, _, modules = proc.stdout.partition('MODULES ')
    assert usage.startswith('usage: grasp-stiffness analyze')
    names = set(modules.split())
    assert 'grasp_stiffness_ros.bag.analyze' in names
    others = {module for command, (module, _) in SUBCOMMANDS.items() if command != 'analyze'}
    assert not names & others, names & others
    assert not {'matplotlib', 'scipy.spatial', 'rclpy'} & names


def test_ctrl_c_while_the_subcommand_is_imported_is_status_130_without_a_trace(tmp_path):
    # The signal is sent once -X importtime shows numpy imported: analyze's own modules are
    # still loading (scipy, pyarrow, rosbags follow). Before the fix: a KeyboardInterrupt
    # stack trace and death by SIGINT. Later, analyze's own handling is 130 as well.
    bag = ROOT / 'bags' / 'three_finger_hold'
    proc = subprocess.Popen(
        [sys.executable, '-X', 'importtime', '-c', CLI, 'analyze', str(bag), '--params',
         str(bag / 'grasp_monitor.yaml'), '--out', str(tmp_path / 'out'), '--quiet'],
        cwd=tmp_path, env=env_for(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = []
    for line in proc.stderr:
        seen.append(line)
        if re.search(r'\|\s*numpy$', line.rstrip()):
            proc.send_signal(signal.SIGINT)
            break
    rest, more = proc.communicate(timeout=120)
    text = ''.join(seen) + more
    assert proc.returncode == 130, text[-3000:]
    assert 'Traceback' not in text and 'KeyboardInterrupt' not in text, text[-3000:]


def test_ros_arguments_are_not_the_programs_own():
    from grasp_stiffness_ros.ros.usage import answer_info_flags, user_arguments
    assert user_arguments(['--ros-args', '-p', 'x:=--help', '-r', '__ns:=/a']) == []
    assert user_arguments(['--ros-args', '-p', 'x:=1', '--', '--version']) == ['--version']
    assert user_arguments(['--help', '--ros-args', '--version']) == ['--help']
    assert answer_info_flags(['--ros-args', '--params-file', 'f.yaml']) is None


def test_lookup_finds_the_bundled_data_from_any_directory(tmp_path):
    code = ('from grasp_stiffness_ros.share import bundled_bag, bundled_config, share_directory;'
            'from grasp_stiffness_ros.ros.demo import DEFAULT_BAG;'
            'print(share_directory()); print(bundled_bag("three_finger_hold"));'
            'print(bundled_config("two_finger_parallel")); print(DEFAULT_BAG)')
    proc = run_python(code, cwd=tmp_path, importtime=False)
    assert proc.returncode == 0, proc.stderr
    share, bag, config, default = (Path(line) for line in proc.stdout.split())
    assert share == ROOT
    assert bag == default == ROOT / 'bags' / 'three_finger_hold'
    assert (bag / 'metadata.yaml').is_file() and (bag / 'grasp_monitor.yaml').is_file()
    assert config == ROOT / 'config' / 'two_finger_parallel.yaml'


def test_lookup_in_a_pip_install_layout(tmp_path):
    # A non-editable pip install: the package in <prefix>/lib/pythonX.Y/site-packages, setup.py's
    # data_files in <prefix>/share/grasp_stiffness_ros (copied here by hand: no pip run).
    prefix = tmp_path / 'prefix'
    purelib = Path(sysconfig.get_path('purelib', vars={'base': str(prefix)}))
    shutil.copytree(ROOT / 'grasp_stiffness_ros', purelib / 'grasp_stiffness_ros',
                    ignore=shutil.ignore_patterns('__pycache__'))
    share = prefix / 'share' / 'grasp_stiffness_ros'
    (share / 'bags').mkdir(parents=True)
    shutil.copy(ROOT / 'package.xml', share)
    shutil.copytree(ROOT / 'config', share / 'config')
    shutil.copytree(ROOT / 'bags' / 'three_finger_hold', share / 'bags' / 'three_finger_hold')
    cwd = tmp_path / 'elsewhere'
    cwd.mkdir()
    code = ('import grasp_stiffness_ros, grasp_stiffness_ros.share as s;'
            'from grasp_stiffness_ros.ros.demo import DEFAULT_BAG;'
            'print(grasp_stiffness_ros.__file__); print(s.source_root());'
            'print(s.share_directory()); print(DEFAULT_BAG);'
            'print(s.bundled_config("three_finger_paper"));'
            'print(grasp_stiffness_ros.__version__)')
    proc = run_python(code, cwd=cwd, pythonpath=purelib, importtime=False)
    assert proc.returncode == 0, proc.stderr
    module, root, found, default, config, version = proc.stdout.split()
    assert Path(module).is_relative_to(purelib)  # the copy, not this source tree
    assert root == 'None'
    assert Path(found) == share
    assert Path(default) == share / 'bags' / 'three_finger_hold'
    assert Path(config) == share / 'config' / 'three_finger_paper.yaml'
    assert version == package_xml_version()


def test_lookup_reports_where_it_looked(tmp_path):
    purelib = tmp_path / 'site'
    shutil.copytree(ROOT / 'grasp_stiffness_ros', purelib / 'grasp_stiffness_ros',
                    ignore=shutil.ignore_patterns('__pycache__'))
    code = ('import grasp_stiffness_ros.share as s\n'
            'try:\n    s.share_directory()\nexcept FileNotFoundError as e:\n    print(e)\n'
            'from grasp_stiffness_ros.ros.demo import DEFAULT_BAG\nprint(DEFAULT_BAG)')
    env_prefix = Path(sys.prefix) / 'share' / 'grasp_stiffness_ros'
    if (env_prefix / 'package.xml').is_file():
        pytest.skip(f'{env_prefix} exists: this interpreter has the package installed')
    proc = run_python(code, cwd=tmp_path, pythonpath=purelib, importtime=False)
    assert proc.returncode == 0, proc.stderr
    message, default = proc.stdout.strip().splitlines()
    assert 'share directory of grasp_stiffness_ros not found' in message
    assert str(tmp_path / 'share' / 'grasp_stiffness_ros') in message
    assert default == os.path.join('bags', 'three_finger_hold')


# ------------------------------------------------------------------ launch file arguments
def load_launch_module():
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        'grasp_monitor_launch', ROOT / 'launch' / 'grasp_monitor.launch.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # launch / launch_ros are imported only on use
    return module


def test_launch_remappings_any_finger():
    parse = load_launch_module().parse_remappings
    assert parse('') == [] and parse(None) == []
    assert parse('/f1/wrench:=/left/f1/wrench; f2/wrench:=/left/f2/wrench;') == [
        ('/f1/wrench', '/left/f1/wrench'), ('f2/wrench', '/left/f2/wrench')]
    assert parse('/thumb/wrench:=/a,/index/wrench:=/b,/ring/wrench:=/c,/pinky/wrench:=/d') == [
        ('/thumb/wrench', '/a'), ('/index/wrench', '/b'), ('/ring/wrench', '/c'),
        ('/pinky/wrench', '/d')]
    for bad in ('/f1/wrench', '/f1/wrench:=', ':=/x', '/a:=/b:=/c'):
        with pytest.raises(ValueError, match='FROM:=TO'):
            parse(bad)


def test_launch_description_namespace_and_remappings():
    pytest.importorskip('launch_ros')
    from launch import LaunchContext
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    module = load_launch_module()
    description = module.generate_launch_description()
    declared = {e.name for e in description.entities if isinstance(e, DeclareLaunchArgument)}
    assert declared == {'params_file', 'namespace', 'node_name', 'remappings', 'use_sim_time'}
    context = LaunchContext()
    context.launch_configurations.update({
        'params_file': str(ROOT / 'config' / 'two_finger_parallel.yaml'), 'namespace': 'left',
        'node_name': 'grasp_monitor', 'use_sim_time': 'true',
        'remappings': '/left/wrench:=/ft_l/wrench;/right/wrench:=/ft_r/wrench'})
    opaque = [e for e in description.entities if isinstance(e, OpaqueFunction)]
    (node,) = opaque[0].execute(context)
    assert node.node_executable == 'grasp_monitor'
