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
The recorded wrench streams of a simulated grasp: sensor model, timing and injected faults.

Sensor model (``noise=True``)
-----------------------------
An ATI Nano17 SI-25-0.25 (ATI Industrial Automation, Nano17 data sheet: ranges +-25 N
(Fx, Fy), +-35 N (Fz), +-250 N*mm; resolution 1/160 N and 1/32 N*mm). Per finger and axis a
constant bias ~ N(0, 30 mN) / N(0, 0.1 N*mm) (drawn once; a tare removes it), white Gaussian noise
sigma 4 mN / 0.02 N*mm per sample, then quantisation to the resolution. ``noise=False`` gives
the exact wrenches (no bias, noise or quantisation). Saturation is not modelled. A finger whose
``wrench_sign`` is -1.0 publishes ``-[f_s; m_s]`` (a driver reporting the reaction).

Timing
------
Tick ``k`` of the scenario is at ``start_time_ns + k * 1 ms``. Finger i's sample k is stamped
``tick_k + phase_offset_i + jitter`` (phase < 0.2 ms, jitter uniform in [0, 0.1 ms), seeded) and
logged at ``stamp + transport_delay_i + uniform [0, 50 us)``. The grasp state of a sample is the
state at its tick (the stamp offset, < 0.3 ms, is ignored: all fingers of a tick see the same
instant, so equilibrium holds exactly per tick). The stamps depend on the seed only, not on
``noise``.

Faults
------
The scenario's :class:`~grasp_stiffness_ros.sim.specs.Fault` list is applied to the recorded
messages (NaN/Inf/spike values, swapped or duplicated messages, a wrong frame id, a dropout);
each but a dropout also yields its expected ``bad_input`` event.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from .expected import expected_events
from .ground_truth import ground_truth, GroundTruth
from .scenarios import get_scenario
from .specs import Scenario

#: Sensor model (ATI Nano17 SI-25-0.25), SI units.
FORCE_RESOLUTION: Final[float] = 1.0 / 160.0          # N
TORQUE_RESOLUTION: Final[float] = 1.0 / 32.0 * 1e-3   # N*m (1/32 N*mm)
FORCE_NOISE_SIGMA: Final[float] = 0.004               # N
TORQUE_NOISE_SIGMA: Final[float] = 0.02e-3            # N*m (0.02 N*mm)
FORCE_BIAS_SIGMA: Final[float] = 0.03                 # N
TORQUE_BIAS_SIGMA: Final[float] = 0.1e-3              # N*m (0.1 N*mm)
STAMP_JITTER_NS: Final[int] = 100_000                 # jitter in [0, 0.1 ms)
DELAY_JITTER_NS: Final[int] = 50_000                  # transport delay jitter in [0, 50 us)
DUPLICATE_DELAY_NS: Final[int] = 200_000              # a duplicate arrives 0.2 ms later


@dataclass(frozen=True)
class WrenchRecord:
    """
    One recorded wrench message.

    Attributes
    ----------
    finger : str
        Finger name.
    tick : int
        Tick index of the state it carries.
    stamp_ns, log_ns : int
        Header stamp and bag log time [ns].
    frame_id : str
        header.frame_id.
    wrench : tuple of 6 float
        As published (after wrench_sign, bias, noise, faults).
    regular : bool
        False for an injected duplicate.

    """

    finger: str
    tick: int
    stamp_ns: int
    log_ns: int
    frame_id: str
    wrench: tuple[float, ...]
    regular: bool = True


@dataclass(frozen=True)
class Recording:
    """
    Everything a bag holds for a scenario, before serialisation.

    Attributes
    ----------
    truth : GroundTruth
        The exact state.
    wrenches : tuple of WrenchRecord
        Per finger in tick order (duplicates right after their original).
    bias : ndarray, shape (F, 6)
        The constant sensor bias of each finger (zeros when ``noise=False``).
    events : tuple of dict
        Expected alerts (the ``/ground_truth/events`` payloads).
    seed : int
        The seed.
    noise : bool
        Whether noise was on.

    """

    truth: GroundTruth
    wrenches: tuple[WrenchRecord, ...]
    bias: NDArray[np.float64]
    events: tuple[dict[str, Any], ...]
    seed: int
    noise: bool


def _quantize(values: NDArray[np.float64], step: float) -> NDArray[np.float64]:
    """Round ``values`` to the nearest multiple of ``step`` (the sensor resolution)."""
    return np.round(values / step) * step


def record(scenario: Scenario | str, *, seed: int = 0, noise: bool = True) -> Recording:
    """
    Produce the recorded message streams of a scenario.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario or its name.
    seed : int
        Seeds the stamp jitter, the transport delays and the sensor noise.
    noise : bool
        False: exact wrenches (no bias, noise or quantisation); stamps are unchanged.

    Returns
    -------
    Recording
        Deterministic for a given (scenario, seed, noise).

    """
    sc = get_scenario(scenario) if isinstance(scenario, str) else scenario
    truth = ground_truth(sc)
    n_t = sc.n_ticks
    records: list[WrenchRecord] = []
    biases = np.zeros((len(sc.fingers), 6))
    bad: list[dict[str, Any]] = []
    stamps_by_finger: dict[str, NDArray[np.int64]] = {}
    kept_by_finger: dict[str, NDArray[np.bool_]] = {}
    for i, spec in enumerate(sc.fingers):
        timing = np.random.default_rng([seed, 1, i])
        stamps = (truth.tick_ns + spec.phase_offset_ns
                  + timing.integers(0, STAMP_JITTER_NS, n_t)).astype(np.int64)
        logs = stamps + spec.transport_delay_ns + timing.integers(0, DELAY_JITTER_NS, n_t)
        values = spec.wrench_sign * truth.sensor_wrench[i]
        if noise:
            rng = np.random.default_rng([seed, 2, i])
            sigma_b = np.array([FORCE_BIAS_SIGMA] * 3 + [TORQUE_BIAS_SIGMA] * 3)
            sigma_n = np.array([FORCE_NOISE_SIGMA] * 3 + [TORQUE_NOISE_SIGMA] * 3)
            biases[i] = rng.normal(0.0, sigma_b)
            values = values + biases[i] + rng.normal(0.0, 1.0, (n_t, 6)) * sigma_n
            values[:, :3] = _quantize(values[:, :3], FORCE_RESOLUTION)
            values[:, 3:] = _quantize(values[:, 3:], TORQUE_RESOLUTION)
        frames = [spec.frame_id] * n_t
        keep = np.ones(n_t, dtype=bool)
        duplicates: set[int] = set()
        for fault in sc.faults:
            if fault.finger != spec.name:
                continue
            k = int(round(fault.time_s * sc.rate_hz))
            note = ''
            reason = 'bad_input'
            if fault.kind == 'dropout':
                k1 = int(round((fault.time_s + fault.duration_s) * sc.rate_hz))
                keep[k:k1] = False
                continue
            if fault.kind in ('nan', 'inf', 'spike'):
                values[k, fault.axis] = fault.value
                axis = ('fx', 'fy', 'fz', 'mx', 'my', 'mz')[fault.axis]
                note = f'{fault.kind}: {axis} = {fault.value!r}'
            elif fault.kind == 'wrong_frame':
                frames[k] = fault.frame_id
                reason = 'wrong_frame'
                note = f'frame_id {fault.frame_id!r} instead of {spec.frame_id!r}'
            elif fault.kind == 'reorder':
                logs[k], logs[k + 1] = logs[k + 1], logs[k]
                reason = 'out_of_order'
                note = (f'messages of ticks {k} and {k + 1} arrive swapped: the one stamped '
                        f'{int(stamps[k])} arrives after {int(stamps[k + 1])}')
            elif fault.kind == 'duplicate':
                duplicates.add(k)
                reason = 'out_of_order'
                note = ('the message is recorded twice (same stamp and values): the copy '
                        'arrives 0.2 ms later with a stamp equal to the last one received')
            bad.append({'kind': 'bad_input', 'finger': spec.name, 'start_ns': int(stamps[k]),
                        'end_ns': int(stamps[k]), 'note': note, 'reason': reason})
        for k in range(n_t):
            if not keep[k]:
                continue
            wrench = tuple(float(v) for v in values[k])
            records.append(WrenchRecord(spec.name, k, int(stamps[k]), int(logs[k]), frames[k],
                                        wrench))
            if k in duplicates:
                records.append(WrenchRecord(spec.name, k, int(stamps[k]),
                                            int(logs[k]) + DUPLICATE_DELAY_NS, frames[k],
                                            wrench, regular=False))
        stamps_by_finger[spec.name] = stamps
        kept_by_finger[spec.name] = keep
    events = expected_events(truth, stamps_by_finger, kept_by_finger) + bad
    events.sort(key=lambda e: (e['start_ns'], e['kind'], e['finger']))
    return Recording(truth=truth, wrenches=tuple(records), bias=biases, events=tuple(events),
                     seed=seed, noise=noise)
