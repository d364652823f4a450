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
ament_copyright over the package, as ``ros2 pkg create --build-type ament_python`` generates it.

The generated test is skipped unconditionally until headers exist; this one runs wherever
ament_copyright is installed (a ROS install: ``apt install ros-jazzy-ament-copyright``, or
rosdep from package.xml's test_depend) and is skipped only where it is not: it is not on PyPI,
so the pip-only set-up of requirements.txt cannot install it.
"""
from pathlib import Path

import pytest

ament_copyright_main = pytest.importorskip(
    'ament_copyright.main',
    reason='ament_copyright is not installed (not on PyPI; it comes with a ROS install)')
ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    rc = ament_copyright_main.main(argv=[str(ROOT), str(ROOT / 'test')])
    assert rc == 0, 'Found errors'
