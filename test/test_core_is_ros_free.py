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
"""The numerical core imports without rclpy or any ROS message package."""
import subprocess
import sys
import textwrap


def test_core_imports_without_ros():
    code = textwrap.dedent("""
        import builtins, importlib, pkgutil, sys
        blocked = ('rclpy', 'geometry_msgs', 'std_msgs', 'diagnostic_msgs',
                   'visualization_msgs', 'std_srvs', 'rosidl_runtime_py', 'rosbags', 'mcap')
        real_import = builtins.__import__
        def guard(name, *args, **kwargs):
            if name.split('.')[0] in blocked:
                raise ImportError(f'core must not import {name}')
            return real_import(name, *args, **kwargs)
        builtins.__import__ = guard
        import grasp_stiffness_ros.core as core
        names = [m.name for m in pkgutil.iter_modules(core.__path__)]
        for name in names:
            importlib.import_module('grasp_stiffness_ros.core.' + name)
        assert not [m for m in sys.modules if m.split('.')[0] in blocked]
        print(len(names))
    """)
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.strip()) >= 12
