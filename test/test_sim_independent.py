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
"""The simulator (the ground truth) imports nothing from ``core/`` or ``bag/``."""
import subprocess
import sys
import textwrap


def test_simulator_imports_neither_core_nor_bag(tmp_path):
    code = textwrap.dedent(f"""
        import importlib, pkgutil, sys
        import grasp_stiffness_ros.sim as sim
        names = [m.name for m in pkgutil.iter_modules(sim.__path__) if m.name != '__main__']
        for name in names:
            importlib.import_module('grasp_stiffness_ros.sim.' + name)
        sim.simulate('two_finger_pinch', {str(tmp_path / 'pinch')!r}, seed=1, noise=False)
        bad = [m for m in sys.modules
               if m.startswith(('grasp_stiffness_ros.core', 'grasp_stiffness_ros.bag'))]
        assert not bad, bad
        print(len(names))
    """)
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.strip()) >= 12
