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
"""Exceptions of the numerical core."""
from __future__ import annotations


class GraspConfigError(ValueError):
    """
    A configuration value is invalid.

    The message always starts with the parameter's full name, e.g.
    ``contacts.f1.fingertip_radii: every radius must be > 0 (got [0.01, -0.01, 0.01])``.
    """

    def __init__(self, parameter: str, problem: str) -> None:
        self.parameter = parameter
        self.problem = problem
        super().__init__(f'{parameter}: {problem}')
