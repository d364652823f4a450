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
The paper's experiments (sections IV and V) reproduced on the package's own numerical core.

``grasp-stiffness reproduce {fig9,case-a,case-b,all} --out DIR [--seed N]``: :mod:`.fig9` (Fig. 9,
contact stiffness coefficients), :mod:`.case_a` (Case A, Fig. 11-12, minimum eigenvalue against
the contact force for three local curvatures), :mod:`.case_b` (Case B, Fig. 13-14, grasp area [28]
against the minimum eigenvalue over random great-circle grasps). Each ``run(out_dir)`` returns a
JSON-able summary and writes PNG plots; :mod:`.cli` wires them to the command line.
"""
from __future__ import annotations

__all__ = ['case_a', 'case_b', 'cli', 'common', 'fig9']
