"""
The alerts a correct monitor raises on a simulated grasp, from its true state.

Windows come from the true state at each 1 kHz tick with the docs/design.md §3/§5 alert
formulas and the scenario's parameters (those of its ``grasp_monitor.yaml``): ``unstable``,
``not_positive_definite``, ``slip_risk``, ``contact_lost``, ``stale`` and, only when the scenario
makes the Hertz caveat an alert (``hertz_validity_alert``, off by default: docs/design.md §5),
``hertz_validity``.
(The ``bad_input`` events of injected faults come with the faults, from :mod:`.sensor`.) Each
event is the JSON payload of one ``/ground_truth/events`` message:
``{"kind", "finger", "start_ns", "end_ns", "note", "reason"}``.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .ground_truth import GroundTruth


def _windows(mask: NDArray[np.bool_], tick_ns: NDArray[np.int64]) -> list[tuple[int, int | None]]:
    """Return the contiguous True runs of ``mask`` as ``(start_ns, end_ns or None)``."""
    out: list[tuple[int, int | None]] = []
    padded = np.concatenate([[False], mask, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    for start, end in zip(edges[::2], edges[1::2]):
        out.append((int(tick_ns[start]), int(tick_ns[end]) if end < len(tick_ns) else None))
    return out


def _time_of(truth: GroundTruth, mask: NDArray[np.bool_]) -> str:
    """Return the scenario time of the first True tick of ``mask``, or ``'never'``."""
    k = np.flatnonzero(mask)
    return f'{truth.time_s[k[0]]:.3f} s' if k.size else 'never'


def expected_events(truth: GroundTruth, stamps: dict[str, NDArray[np.int64]],
                    kept: dict[str, NDArray[np.bool_]]) -> list[dict[str, Any]]:
    """
    Return the alerts implied by the true state (all kinds but ``bad_input``).

    Parameters
    ----------
    truth : GroundTruth
        The true state; its scenario gives the thresholds.
    stamps : dict of str to ndarray, shape (T,), int64
        Per finger, the header stamp of its sample at each tick [ns].
    kept : dict of str to ndarray, shape (T,), bool
        Per finger, whether its sample at each tick was recorded (False during a dropout).

    Returns
    -------
    list of dict
        Event payloads, unsorted; ``end_ns`` None means to the end of the bag.

    """
    sc = truth.scenario
    ticks = truth.tick_ns
    events: list[dict[str, Any]] = []

    def add(kind: str, finger: str, mask: NDArray[np.bool_], note: str) -> None:
        for start, end in _windows(mask, ticks):
            events.append({'kind': kind, 'finger': finger, 'start_ns': start, 'end_ns': end,
                           'note': note, 'reason': ''})

    add('unstable', '', truth.index < sc.stability_threshold,
        f'true scaled index (soft finger, tangent kn, partial slip, L = '
        f'{sc.characteristic_length} m; fingers with P < {sc.min_contact_force} N contribute '
        f'nothing) below stability_threshold {sc.stability_threshold} N/m; computed by the '
        f'simulator, crossings uncertain by the sensor noise')
    add('not_positive_definite', '', ~truth.positive_definite,
        'true K not positive definite (no finger in contact, or too few contacts)')
    for i, spec in enumerate(sc.fingers):
        use = truth.friction_use[i]
        over = use > sc.slip_warning_ratio
        add('slip_risk', spec.name, over,
            'true friction use (limit surface of |f_t|/(mu P) and |tau|/((3 pi/16) mu P a)) '
            f'above {sc.slip_warning_ratio}; peak {use.max():.3f}; crosses 1.0 at '
            f'{_time_of(truth, use > 1.0)}')
        p = truth.normal_force[i]
        contact = truth.in_contact[i]
        was = np.maximum.accumulate(contact)
        add('contact_lost', spec.name, was & ~contact,
            f'true normal force below min_contact_force {sc.min_contact_force} N after contact '
            f'(P min {p[was].min() if was.any() else 0.0:.3f} N)')
        invalid = contact & (truth.hertz_ratio[i] > sc.hertz_validity_ratio)
        add('hertz_validity', spec.name, invalid & sc.hertz_validity_alert,
            f'true a / min(R1, |R2|) above {sc.hertz_validity_ratio} (R1 = '
            f'{truth.geometry[i].fingertip_radius * 1e3:.2f} mm, peak ratio '
            f'{truth.hertz_ratio[i].max():.3f})')
        keep = kept[spec.name]
        gone = np.flatnonzero(~keep)
        if gone.size:
            runs = _windows(~keep, ticks)
            for start_tick_ns, _ in runs:
                k0 = int(np.searchsorted(ticks, start_tick_ns))
                if k0 == 0:
                    continue        # silent from the start: nothing to be stale against
                k1 = k0 + int(np.argmax(keep[k0:])) if keep[k0:].any() else None
                last = int(stamps[spec.name][k0 - 1])
                start = last + int(round(sc.stale_timeout * 1e9))
                end = int(stamps[spec.name][k1]) if k1 is not None else None
                events.append({
                    'kind': 'stale', 'finger': spec.name, 'start_ns': start, 'end_ns': end,
                    'note': f'no message from {spec.name} between stamps {last} and {end}; '
                            f'stale once the newest stamp of another finger is more than '
                            f'stale_timeout {sc.stale_timeout} s past {last}',
                    'reason': ''})
    return events
