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
The catalogue of simulated grasp scenarios, by name.

Six scenarios, each built by a factory from the types of :mod:`.specs`: the paper's section V
three-finger grasp with its variations (slip onset, contact loss, a sensor dropout, corrupt
input) and a two-finger parallel-gripper pinch. ``bags/`` holds one bag per scenario
(``scripts/make_bags.py``). Nothing here depends on the package's contact-sensing solver: the
scenarios and the simulator are the independent ground truth that the solver is tested against.
"""
from __future__ import annotations

from collections.abc import Callable
import math
from typing import Final

from .geometry import Vec3
from .specs import (
    Fault, mount_finger, Profile, scalar_profile, Scenario, wrench_profile, ZERO_WRENCH,
)

#: Standard gravity [m/s^2].
STANDARD_GRAVITY: Final[float] = 9.80665

#: The paper's section V grasp: contacts at d (sin t, 0, -cos t), t = pi/2, 7 pi/6, 11 pi/6.
PAPER_ANGLES: Final[tuple[float, ...]] = (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6)
PAPER_OBJECT_RADIUS: Final[float] = 0.04
#: Per-finger sensor mounting of the three-finger hand: (tip centre, tilt, roll, phase offset).
_PAPER_MOUNTS: Final[tuple[tuple[Vec3, float, float, int], ...]] = (
    ((0.0, 0.0, 0.012), 12.0, 0.0, 0),
    ((0.001, -0.0005, 0.012), -8.0, 30.0, 70_000),
    ((0.0, 0.0005, 0.013), 5.0, -60.0, 140_000),
)
#: A hollow aluminium sphere shell (r = 40 mm, ~1 mm wall) [kg].
_PAPER_MASS: Final[float] = 0.05


def _paper_grasp(name: str, summary: str, duration_s: float, squeezes: tuple[Profile, ...], *,
                 load_share: Profile, disturbance: Profile = ZERO_WRENCH,
                 shares: tuple[float, ...] = (1.0, 1.0, 1.0), faults: tuple[Fault, ...] = (),
                 timeline: tuple[tuple[float, float, str], ...] = ()) -> Scenario:
    """Build a variation of the paper's section V three-finger grasp (rubber tips, Al sphere)."""
    fingers = []
    for i, (angle, (center, tilt, roll, phase)) in enumerate(zip(PAPER_ANGLES, _PAPER_MOUNTS)):
        direction = (math.sin(angle), 0.0, -math.cos(angle))
        fingers.append(mount_finger(
            f'f{i + 1}', direction, PAPER_OBJECT_RADIUS, up=(0.0, 1.0, 0.0),
            tip_center=center, tip_radii=(0.01, 0.01, 0.01), material='rubber',
            squeeze=squeezes[i], tilt_deg=tilt, roll_deg=roll, tangential_share=shares[i],
            phase_offset_ns=phase, transport_delay_ns=300_000 + 50_000 * i))
    return Scenario(
        name=name, summary=summary, duration_s=duration_s, fingers=tuple(fingers),
        object_radius=PAPER_OBJECT_RADIUS, object_material='aluminium',
        object_mass=_PAPER_MASS, gravity=(0.0, 0.0, -STANDARD_GRAVITY), load_share=load_share,
        disturbance=disturbance, stability_threshold=9000.0, characteristic_length=0.04,
        faults=faults, timeline=timeline)


def _ramp(t0: float, t1: float, force: float, *later: tuple[float, float]) -> Profile:
    """Return a squeeze of 0 until ``t0``, ramping to ``force`` [N] at ``t1``, then ``later``."""
    return scalar_profile((0.0, 0.0), (t0, 0.0), (t1, force), *later)


def three_finger_hold() -> Scenario:
    """
    Build the paper's section V grasp: squeeze to 10 N, lift, a force/moment pulse, hold.

    Returns
    -------
    Scenario
        4 s.

    """
    squeeze = _ramp(0.2, 1.7, 10.0)
    pulse = (0.0, 1.0, 0.5, 0.02, 0.03, -0.02)
    return _paper_grasp(
        'three_finger_hold', 'three rubber tips squeeze a 40 mm aluminium sphere (paper sec. V)',
        4.0, (squeeze,) * 3,
        load_share=scalar_profile((0.0, 0.0), (1.9, 0.0), (2.2, 1.0)),
        disturbance=wrench_profile((0.0, (0.0,) * 6), (2.4, (0.0,) * 6), (2.5, pulse),
                                   (2.8, pulse), (2.9, (0.0,) * 6)),
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0): tare window'),
            (0.2, 1.7, 'squeeze ramp 0 -> 10 N on every finger'),
            (1.7, 1.9, 'hold at 10 N, object on its support'),
            (1.9, 2.2, 'lift: the 0.05 kg object weight (gravity -z) moves onto the fingers'),
            (2.2, 2.4, 'hold'),
            (2.4, 2.9, 'disturbance pulse on the object: F = (0, 1, 0.5) N, '
                       'M = (0.02, 0.03, -0.02) N m (0.1 s rise, 0.3 s flat, 0.1 s fall)'),
            (2.9, 4.0, 'hold'),
        ))


def slip_onset() -> Scenario:
    """
    Build a grasp where an in-plane moment loads f1 tangentially past the friction limit.

    f1 is the tangentially stiff finger (``tangential_share`` 1 against 0.05), so it takes
    almost all the tangential load; f2 and f3 balance the resulting force with normal force.

    Returns
    -------
    Scenario
        3.8 s.

    """
    squeeze = _ramp(0.2, 1.2, 2.0)
    zero = (0.0,) * 6
    peak = (0.0, 0.0, 0.0, 0.0, SLIP_PEAK_MOMENT, 0.0)
    return _paper_grasp(
        'slip_onset', 'f1 is loaded tangentially past mu P (friction use 0.8, then 1.0)',
        3.8, (squeeze,) * 3, shares=(1.0, 0.05, 0.05),
        load_share=scalar_profile((0.0, 0.0)),
        disturbance=wrench_profile((0.0, zero), (1.5, zero), (3.0, peak), (3.3, zero)),
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 2 N; the object stays on its support (no weight)'),
            (1.2, 1.5, 'hold'),
            (1.5, 3.0, f'moment about the grasp-plane normal y ramps 0 -> {SLIP_PEAK_MOMENT} N m;'
                       ' f1 friction use |f_t| / (mu P) rises linearly to ~1.1'),
            (3.0, 3.3, 'moment ramps back to 0'),
            (3.3, 3.8, 'hold'),
        ))


#: Peak moment of ``slip_onset`` [N*m] (gives f1 a peak friction use of ~1.1).
SLIP_PEAK_MOMENT: Final[float] = 0.085


def contact_loss() -> Scenario:
    """
    Build a grasp where f3 releases (normal force to 0) while f1 and f2 keep holding.

    Returns
    -------
    Scenario
        3 s.

    """
    hold = _ramp(0.2, 1.2, 3.0)
    release = _ramp(0.2, 1.2, 3.0, (1.6, 3.0), (1.9, 0.0))
    return _paper_grasp(
        'contact_loss', 'f3 releases its contact; f1 and f2 hold alone', 3.0,
        (hold, hold, release), load_share=scalar_profile((0.0, 0.0)),
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 3 N; the object stays on its support (no weight)'),
            (1.2, 1.6, 'hold'),
            (1.6, 1.9, 'f3 releases: its nominal normal force ramps 3 -> 0 N; f1 and f2 '
                       'redistribute to hold the object alone (forces along their chord)'),
            (1.9, 3.0, 'f1 and f2 hold; f3 out of contact (its wrench is 0 plus noise)'),
        ))


def sensor_dropout() -> Scenario:
    """
    Build a steady hold during which f2's topic is silent for 300 ms.

    Returns
    -------
    Scenario
        3 s.

    """
    squeeze = _ramp(0.2, 1.2, 3.0)
    return _paper_grasp(
        'sensor_dropout', "f2's wrench topic is silent for 300 ms", 3.0, (squeeze,) * 3,
        load_share=scalar_profile((0.0, 0.0), (1.2, 0.0), (1.4, 1.0)),
        faults=(Fault('dropout', 'f2', 1.5, duration_s=0.3),),
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 3 N'),
            (1.2, 1.4, 'lift: the object weight moves onto the fingers'),
            (1.5, 1.8, 'f2 publishes nothing (no wrench, no ground truth); the grasp itself '
                       'continues unchanged'),
            (1.8, 3.0, 'f2 resumes; hold'),
        ))


def corrupt_input() -> Scenario:
    """
    Build a steady hold with NaN, Inf, spikes, reordered/duplicated stamps, a wrong frame_id.

    Returns
    -------
    Scenario
        3 s.

    """
    squeeze = _ramp(0.2, 1.2, 3.0)
    faults = (
        Fault('nan', 'f1', 1.0, axis=0, value=math.nan),
        Fault('inf', 'f2', 1.2, axis=5, value=math.inf),
        Fault('spike', 'f3', 1.4, axis=2, value=1.0e7),
        Fault('reorder', 'f1', 1.6),
        Fault('duplicate', 'f2', 1.8),
        Fault('wrong_frame', 'f3', 2.0, frame_id='base_link'),
        Fault('spike', 'f1', 2.2, axis=4, value=-1.0e5),
        Fault('nan', 'f2', 2.4, axis=3, value=math.nan),
    )
    return _paper_grasp(
        'corrupt_input', 'bad messages at known times on top of a steady 3 N hold', 3.0,
        (squeeze,) * 3, load_share=scalar_profile((0.0, 0.0), (1.2, 0.0), (1.4, 1.0)),
        faults=faults,
        timeline=(
            (0.0, 0.2, 'fingers not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 3 N'),
            (1.2, 1.4, 'lift: the object weight moves onto the fingers'),
            (1.0, 2.4, 'one bad message at each of 1.0 (f1 fx NaN), 1.2 (f2 mz +Inf), '
                       '1.4 (f3 fz 1e7 N), 1.6 (f1 two messages swapped), 1.8 (f2 duplicate), '
                       '2.0 (f3 frame_id base_link), 2.2 (f1 my -1e5 N m), 2.4 (f2 mx NaN)'),
            (2.4, 3.0, 'hold'),
        ))


#: A solid PLA sphere of radius 30 mm [kg].
_PINCH_MASS: Final[float] = 4.0 / 3.0 * math.pi * 0.03 ** 3 * 1240.0


def two_finger_pinch() -> Scenario:
    """
    Build a parallel-gripper pinch of a 30 mm PLA sphere (ellipsoidal rubber pads), and lift.

    The ``right`` finger's driver reports the reaction wrench (``wrench_sign: -1.0``).

    Returns
    -------
    Scenario
        3 s.

    """
    squeeze = _ramp(0.2, 1.2, 4.0)
    radius = 0.03
    left = mount_finger(
        'left', (0.0, 1.0, 0.0), radius, up=(0.0, 0.0, 1.0), tip_center=(0.0, 0.0, 0.014),
        tip_radii=(0.009, 0.012, 0.010), material='rubber', squeeze=squeeze, tilt_deg=10.0,
        roll_deg=20.0, phase_offset_ns=0, transport_delay_ns=250_000)
    right = mount_finger(
        'right', (0.0, -1.0, 0.0), radius, up=(0.0, 0.0, 1.0), tip_center=(0.0005, 0.0, 0.014),
        tip_radii=(0.009, 0.012, 0.010), material='rubber', squeeze=squeeze, tilt_deg=-6.0,
        roll_deg=-15.0, wrench_sign=-1.0, phase_offset_ns=110_000, transport_delay_ns=320_000)
    return Scenario(
        name='two_finger_pinch',
        summary='parallel gripper, two ellipsoidal rubber pads, 30 mm PLA sphere, lift',
        duration_s=3.0, fingers=(left, right), object_radius=radius, object_material='pla',
        object_mass=_PINCH_MASS, gravity=(0.0, 0.0, -STANDARD_GRAVITY),
        load_share=scalar_profile((0.0, 0.0), (1.5, 0.0), (1.8, 1.0)),
        stability_threshold=PINCH_STABILITY_THRESHOLD, characteristic_length=0.03,
        timeline=(
            (0.0, 3.0, "the right pad's driver reports the reaction: its messages are the negated "
                       'object-on-fingertip wrench (grasp_monitor.yaml: wrench_sign -1.0)'),
            (0.0, 0.2, 'pads not touching (P = 0)'),
            (0.2, 1.2, 'squeeze ramp 0 -> 4 N (contacts at +-30 mm along grasp y)'),
            (1.2, 1.5, 'hold, object on its support'),
            (1.5, 1.8, f'lift: the {_PINCH_MASS:.3f} kg weight (gravity -z) moves onto the pads '
                       '(tangential load ~0.69 N per pad)'),
            (1.8, 3.0, 'hold'),
        ))


#: Stability threshold of the pinch [N/m]: about a third of its scaled index in the hold
#: (L = 0.03 m); the weakest mode is the rotation about the line through both contacts,
#: resisted by torsion only.
PINCH_STABILITY_THRESHOLD: Final[float] = 25.0

#: Every scenario, by name, as a factory.
SCENARIOS: Final[dict[str, Callable[[], Scenario]]] = {
    'three_finger_hold': three_finger_hold,
    'slip_onset': slip_onset,
    'contact_loss': contact_loss,
    'sensor_dropout': sensor_dropout,
    'corrupt_input': corrupt_input,
    'two_finger_pinch': two_finger_pinch,
}
SCENARIO_NAMES: Final[tuple[str, ...]] = tuple(SCENARIOS)


def get_scenario(name: str) -> Scenario:
    """
    Build a scenario by name.

    Parameters
    ----------
    name : str
        One of :data:`SCENARIO_NAMES`.

    Returns
    -------
    Scenario
        A new instance (scenarios are immutable; building one is cheap).

    Raises
    ------
    KeyError
        With the list of known names.

    """
    try:
        factory = SCENARIOS[name]
    except KeyError:
        raise KeyError(f'unknown scenario {name!r}; known: {", ".join(SCENARIO_NAMES)}') from None
    return factory()
