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
Conventions of the whole package, stated once.

- SI units everywhere: m, N, N*m, Pa, N/m, N*m/rad; stamps are integer nanoseconds.
- Wrench order ``[f; m]`` (force first), twist order ``[translation; rotation]``; a stiffness
  matrix ``K`` maps a twist to a wrench.
- Quaternions are ROS order ``(x, y, z, w)``.
- A measured wrench is expressed in the sensor frame with the moment about the sensor origin.
  ``wrench_sign`` (+1.0 default) turns it into the wrench the *object applies on the fingertip*.
- Contact frame: z is the outward fingertip normal at the contact (pointing into the object), x
  along the tangential force when it is well defined; R is always a proper rotation built from
  vectors, never from the paper's eq. (18) Euler angles.
- The grasp stiffness is assembled about the origin of ``grasp_frame`` (the nominal object
  centre of mass): ``K = sum_i Ad_i K_c,i Ad_i^T`` with ``Ad = [[R, 0], [[p]x R, R]]`` (paper
  eq. 10, 19, A-31).
- Scalar/batch twins are named by one rule: a function on one item is singular, its batch twin
  plural (``sense_contact``/``sense_contacts``, ``contact_frame``/``contact_frames``, as
  pytransform3d names them); a method on one item ``name`` has the batch twin ``name_many``
  (``GraspPipeline.update``/``update_many``, ``FingerGate.admit``/``admit_many``,
  ``AlertTracker.step``/``step_many``, ``StampSynchronizer.push``/``push_many``). A twin gives
  the numbers of repeated calls of the one-item form.
"""
from __future__ import annotations

from enum import IntEnum
from typing import Final


class Level(IntEnum):
    """Diagnostic levels, numerically equal to diagnostic_msgs/DiagnosticStatus."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


#: Alert kinds (docs/design.md §5) and the level each one raises.
ALERT_LEVELS: Final[dict[str, Level]] = {
    'unstable': Level.WARN,
    'not_positive_definite': Level.ERROR,
    'slip_risk': Level.WARN,
    'contact_lost': Level.ERROR,
    'stale': Level.STALE,
    'pose_stale': Level.WARN,
    'bad_input': Level.WARN,
    'sign_inverted': Level.ERROR,
    'hertz_validity': Level.WARN,
    # Raised by the monitor itself, between samples (core/input_watch.py):
    'not_monitored': Level.ERROR,
    'clock_jump': Level.WARN,
}
ALERT_KINDS: Final[tuple[str, ...]] = tuple(ALERT_LEVELS)
#: The kinds the monitor raises between samples (core/input_watch.py), never a sample's.
MONITOR_ALERT_KINDS: Final[tuple[str, ...]] = ('not_monitored', 'clock_jump')
#: The kinds a sample's alert conditions decide (core/pipeline.py, core/batch.py).
SAMPLE_ALERT_KINDS: Final[tuple[str, ...]] = tuple(
    k for k in ALERT_KINDS if k not in MONITOR_ALERT_KINDS)

#: Reasons a message or a finger's reading is rejected (docs/design.md §5; `unmatched` and
#: `incomplete` extend it: a message that found no partner within sync_slop; `stamp_ahead`: a
#: stamp further ahead of the reference clock than max_stamp_lead).
REJECT_REASONS: Final[tuple[str, ...]] = (
    'bad_input', 'wrong_frame', 'out_of_order', 'no_contact', 'inconsistent', 'sign_inverted',
    'unmatched', 'stamp_ahead',
)

#: Contact-sensing status codes, shared by the scalar and the batch path.
STATUS_CODES: Final[dict[str, int]] = {
    'ok': 0, 'no_contact': 1, 'inconsistent': 2, 'sign_inverted': 3, 'bad_input': 4,
}
STATUS_NAMES: Final[tuple[str, ...]] = tuple(STATUS_CODES)
#: Finger statuses besides the sensing ones: silent for ``stale_timeout``, or no wrench of the
#: finger in the sample's window.
STALE: Final[str] = 'stale'
MISSING: Final[str] = 'missing'
#: Their codes in the batch path's per-finger ``status`` arrays, after the sensing ones.
STATUS_STALE: Final[int] = 5
STATUS_MISSING: Final[int] = 6
#: The name of every finger status code (index = code).
FINGER_STATUS_NAMES: Final[tuple[str, ...]] = STATUS_NAMES + (STALE, MISSING)

NS_PER_S: Final[int] = 1_000_000_000
