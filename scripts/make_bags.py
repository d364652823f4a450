#!/usr/bin/env python3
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
Regenerate every bundled bag in ``bags/`` (fixed seeds) and ``bags/README.md``.

Usage: ``.venv/bin/python scripts/make_bags.py [--out DIR] [NAME ...]``. Each bag directory is
deleted first, then written by :func:`grasp_stiffness_ros.sim.simulate` with the seed
in :data:`SEEDS`; the README's tables are generated from the scenario data and the expected
events, so they cannot drift from the bags.
"""
from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import sys
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from grasp_stiffness_ros import sim  # noqa: E402
from grasp_stiffness_ros.sim.scenarios import get_scenario, SCENARIO_NAMES  # noqa: E402

#: The seed of each bundled bag.
SEEDS: dict[str, int] = {name: i + 1 for i, name in enumerate(SCENARIO_NAMES)}

_HEAD_TEMPLATE = """\
# Bundled bags

Simulated grasps with ground truth, written by `grasp_stiffness_ros/sim/` (an
independent forward model: it does not use the package's contact-sensing solver). **Generated
file**: regenerate the bags and this page with

```
.venv/bin/python scripts/make_bags.py     # every bag, fixed seeds (deletes each dir first)
grasp-stiffness simulate NAME --out bags/NAME --seed N [--no-noise] [--force]     # one bag
```

Same seed, same messages (stamps and values) and, with the same rosbags and mcap versions, the
same bytes (running the script twice gives identical files).

## Format

Each bag is a rosbag2 directory as `ros2 bag record` writes it: `metadata.yaml` (version 9) and
`<name>.mcap` (profile `ros2`, CDR, full Jazzy message definitions, Statistics and chunk indexes),
made with rosbags `Writer(version=9, storage_plugin=StoragePlugin.MCAP)` whose `.mcap` is
written by the `mcap` library's writer (`sim/bag_writer.py`, `CrcMcapStorage`) in rosbags'
layout. MCAP **chunks are zstd-compressed** (1 MiB; `metadata.yaml` declares no rosbag2
file/message compression) and **carry CRCs**: every chunk's CRC of its uncompressed records,
the data-section CRC (DataEnd) and the summary CRC (Footer), so a damaged chunk is detected
rather than read as other values. Every connection has `offered_qos_profiles` reliable /
volatile / keep_last 10. Beside them, `grasp_monitor.yaml` is the scenario's parameter file in
the docs/design.md §4 layout (`/**: ros__parameters:`), the first `*.yaml` in sorted order:

```
grasp-stiffness analyze bags/three_finger_hold \\
    --params bags/three_finger_hold/grasp_monitor.yaml --out out/three_finger_hold
```

Times below are seconds from the bag start (= the stamp of tick 0, 1 700 000 000 s since the
epoch, which is also the bag's first log time).

{topics}
Pairing: for each regular wrench sample (not an injected duplicate) there is exactly one
`contact`, one `normal_force` and one `torsion` message, logged at the wrench's log time, in the
same order; `contact` carries the wrench's stamp. A finger that drops out has no ground-truth
messages either. The tick of a sample is `(stamp - start) // 1 ms`.

Event JSON: `{"kind": alert kind, "finger": name or "" (grasp-wide), "start_ns": int,
"end_ns": int or null (lasts to the end), "note": str, "reason": rejection reason for
bad_input ("bad_input", "wrong_frame", "out_of_order"), else ""}`. Windows come from the true
state at each 1 kHz tick with docs/design.md's formulas and the bag's `grasp_monitor.yaml`:
friction use, the radial measure of `(|f_t|/(mu P), |tau|/((3 pi/16) mu P a))` to the Hertzian
limit surface (the simulator's own 2-D quadrature of it), above `slip_warning_ratio` (slip_risk), P
below `min_contact_force` after contact (contact_lost), `a / min(R1, |R2|)` above
`hertz_validity_ratio` with `a = (3 P Rc / 4 E*)^(1/3)` (hertz_validity, only with
`hertz_validity_alert: true`: by default it is a caveat, not an alert), the true scaled index
(soft finger, tangent kn, partial slip, fingers below `min_contact_force` contribute nothing)
below `stability_threshold` (unstable) and K not positive definite (not_positive_definite);
stale starts `stale_timeout` after the finger's last stamp and ends at its next stamp. A
monitor sees crossings a few ms off (noise, filtering, hysteresis on clearing): compare with a
tolerance.

Sign conventions: the torsion `tau_s` is that of the object-on-fingertip wrench about the
outward fingertip normal n (z of the contact frame, pointing into the object): with the true
contact point c in the sensor frame and the object-on-fingertip wrench [f; m],
`m - c x f = tau_s n` and `f . n = -P < 0`. The finger's moment on the object about n is
`-tau_s`.

## Sensor and timing model

ATI Nano17 SI-25-0.25 (ATI Industrial Automation data sheet: +-25 N Fx/Fy, +-35 N Fz, +-250 N mm;
resolution 1/160 N, 1/32 N mm). Per finger and axis: a constant bias drawn once from
N(0, 30 mN) (force) / N(0, 0.1 N mm) (torque), which a tare over the first 0.2 s (no contact in
every bag) removes; white Gaussian noise sigma 4 mN / 0.02 N mm per sample; then quantisation
to the resolution. Saturation is not modelled. `--no-noise` gives exact wrenches.

1 kHz per finger. Stamp of sample k = start + k ms + a per-finger phase (0, 70, 140 us; left 0,
right 110 us) + jitter uniform in [0, 0.1 ms); log time = stamp + a per-finger transport delay
(0.30 / 0.35 / 0.40 ms; left 0.25, right 0.32 ms) + uniform [0, 50 us). The state of a sample
is the state at its tick (all fingers of a tick see the same instant).

Physics: quasi-static equilibrium of the sphere under the external wrench, nominal squeeze plus
the weighted minimum-norm correction of the loads (docstring of `sim/ground_truth.py`).
In every bag, with `--no-noise`, the contact wrenches balance the external load to 1e-9, every
true contact point lies on its fingertip ellipsoid, f . n < 0 and the moment about the contact
point is a pure torsion about n (checked by `test/test_simulate.py`).
"""


#: The topics table of the README: (topic, type, content).
_TOPICS: tuple[tuple[str, str, str], ...] = (
    ('/<finger>/wrench', 'geometry_msgs/msg/WrenchStamped',
     'the sensor reading: frame_id `<finger>_ft_link`, the wrench the object applies on the '
     'fingertip (times `wrench_sign`), sensor frame, moment about the sensor origin'),
    ('/ground_truth/<finger>/contact', 'geometry_msgs/msg/PointStamped',
     "the true contact point in that finger's sensor frame (frame_id as the wrench), same "
     'stamp as the regular wrench sample; **NaN x, y, z while the finger does not touch '
     '(P = 0)**'),
    ('/ground_truth/<finger>/normal_force', 'std_msgs/msg/Float64',
     'the true normal force P >= 0 [N]'),
    ('/ground_truth/<finger>/torsion', 'std_msgs/msg/Float64',
     'the true torsion [N m], signed about the outward fingertip normal, of the '
     'object-on-fingertip wrench (what docs/design.md §6 `torsion` reports)'),
    ('/ground_truth/external_wrench', 'geometry_msgs/msg/WrenchStamped',
     'external wrench on the object (weight share + disturbance), frame_id `object` (grasp '
     'frame), about its origin; one per 1 kHz tick, stamped and logged at the tick'),
    ('/ground_truth/events', 'std_msgs/msg/String',
     'one JSON object per expected alert, all logged at the bag start'),
)
_HEAD = _HEAD_TEMPLATE.replace('{topics}', '\n'.join(
    ['## Topics', '', '| topic | type | content |', '|---|---|---|']
    + [f'| `{t}` | {m} | {c} |' for t, m, c in _TOPICS]) + '\n')


def _cell(text: str) -> str:
    return text.replace('|', '\\|')


def _fmt_s(ns: int | None, start: int) -> str:
    return 'end' if ns is None else f'{(ns - start) / 1e9:.3f}'


def _bag_section(name: str, seed: int, out: Path, rec: Any) -> str:
    sc = rec.truth.scenario
    start = int(rec.truth.tick_ns[0])
    size = sum(f.stat().st_size for f in (out / name).iterdir())
    lines = [f'## {name}', '', f'Scenario: {sc.summary}.', '']
    lines += ['| item | value |', '|---|---|',
              f'| duration | {sc.duration_s:.1f} s, {sc.n_ticks} ticks per finger at 1 kHz |',
              f'| seed | {seed} |',
              f'| size | {size / 1e6:.2f} MB |',
              f'| fingers | {", ".join(sc.finger_names)} |',
              f'| object | sphere R2 = {sc.object_radius * 1e3:.0f} mm, {sc.object_material}, '
              f'{sc.object_mass:.3f} kg, mu = {sc.friction_coefficient} |',
              '| fingertips | ' + '; '.join(
                  f'{f.name}: {f.fingertip_material}, semi-axes '
                  f'{"/".join(f"{r * 1e3:g}" for r in f.fingertip_radii)} mm, '
                  f'wrench_sign {f.wrench_sign:+.0f}' for f in sc.fingers) + ' |',
              f'| stability_threshold | {sc.stability_threshold:g} N/m (L = '
              f'{sc.characteristic_length} m) |', '']
    lines += ['| from [s] | to [s] | what happens |', '|---|---|---|']
    lines += [f'| {t0:.3f} | {t1:.3f} | {_cell(text)} |' for t0, t1, text in sc.timeline]
    lines += ['', 'Expected alerts:', '',
              '| kind | finger | from [s] | to [s] | note |', '|---|---|---|---|---|']
    for ev in rec.events:
        note = ev['note'] + (f' (reason `{ev["reason"]}`)' if ev['reason'] else '')
        lines.append(f'| {ev["kind"]} | {ev["finger"] or "(grasp)"} | '
                     f'{_fmt_s(ev["start_ns"], start)} | {_fmt_s(ev["end_ns"], start)} | '
                     f'{_cell(note)} |')
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Regenerate the bags named on the command line (default: all) and the README."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('names', nargs='*', metavar='NAME',
                        help='scenarios to regenerate (default: all)')
    parser.add_argument('--out', type=Path, default=ROOT / 'bags', help='bag folder')
    args = parser.parse_args(argv)
    names = args.names or list(SCENARIO_NAMES)
    unknown = sorted(set(names) - set(SCENARIO_NAMES))
    if unknown:
        parser.error(f'unknown scenario(s): {", ".join(unknown)}')
    args.out.mkdir(parents=True, exist_ok=True)
    for name in names:
        target = args.out / name
        if target.exists():
            shutil.rmtree(target)
        sim.simulate(name, target, seed=SEEDS[name])
        print(f'wrote {target}')
    if all((args.out / n).exists() for n in SCENARIO_NAMES):
        sections = [_bag_section(n, SEEDS[n], args.out, sim.record(get_scenario(n),
                                                                   seed=SEEDS[n]))
                    for n in SCENARIO_NAMES]
        (args.out / 'README.md').write_text(_HEAD + '\n' + '\n'.join(sections),
                                            encoding='utf-8')
        print(f'wrote {args.out / "README.md"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
