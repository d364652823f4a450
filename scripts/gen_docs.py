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
Regenerate the tables of README.md, docs/node.md and docs/design.md that the code is the source of.

Each table sits between ``<!-- NAME:begin -->`` and ``<!-- NAME:end -->`` markers:

* ``params``: the parameter table, from the spec in ``core/config.py``;
* ``alerts``: alert kinds in ``core.conventions.ALERT_KINDS`` order with the level of
  ``ALERT_LEVELS`` and the raise / clear conditions below (a kind missing here is an error);
* ``reasons``: the rejection reasons of ``core.conventions.REJECT_REASONS`` with their meaning.

A file holds any subset of the blocks. ``test/test_docs.py`` fails when one is out of date.
Run: ``.venv/bin/python scripts/gen_docs.py``.
"""
from __future__ import annotations

from pathlib import Path
import sys
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasp_stiffness_ros.core import conventions  # noqa: E402
from grasp_stiffness_ros.core.param_docs import parameter_table_markdown  # noqa: E402

BEGIN, END = '<!-- params:begin -->', '<!-- params:end -->'
FILES = (ROOT / 'README.md', ROOT / 'docs' / 'node.md', ROOT / 'docs' / 'design.md')

#: Per alert kind: (scope, raised when, cleared when). h = alert_hysteresis; every clearing also
#: needs the release condition on alert_clear_samples consecutive samples.
ALERT_CONDITIONS: dict[str, tuple[str, str, str]] = {
    'unstable': (
        'grasp', 'index < `stability_threshold`', 'index > `stability_threshold` (1 + h)'),
    'not_positive_definite': (
        'grasp', 'K not positive definite (also: no finger in contact, K = 0)',
        'K positive definite'),
    'slip_risk': (
        'finger', 'friction use > `slip_warning_ratio`: the radial measure of '
                  '`(|f_t|/(μP), |τ|/M_max)` to the Hertzian limit surface of combined force '
                  'and spin (1 = gross slip; `M_max = (3π/16)μPa` for a circle)',
        'friction use < `slip_warning_ratio` (1 - h), or no contact'),
    'contact_lost': (
        'finger', 'an established contact falls below `min_contact_force` while another '
                  'finger holds', 'back in contact, or no finger in contact'),
    'stale': (
        'finger', "the finger's last stamp is > `stale_timeout` behind the newest (node "
                  'watchdog: every finger silent on the node clock)', 'publishing again'),
    'pose_stale': (
        'finger', 'with `contacts.<f>.pose_topic` set: no pose at or before the sample stamp, '
                  'or the latest one is > `pose_timeout` older (the sample uses that last pose, '
                  'or the parameter pose when there is none)',
        'a pose within `pose_timeout` at or before the sample stamp'),
    'bad_input': (
        'finger', 'a message rejected (NaN/Inf/absurd, wrong frame, out of order, stamp ahead; '
                  'also a rejected pose; raised at the rejection, also while no sample is '
                  'computed) or an inconsistent reading since the last sample',
        'none since the last sample'),
    'sign_inverted': (
        'finger', 'the wrench fits the fingertip only with the opposite sign (check '
                  '`wrench_sign`)', 'a consistent reading'),
    'hertz_validity': (
        'finger', 'only with `hertz_validity_alert: true` (else a caveat, see below): largest '
                  'contact semi-axis over the smallest principal radius, `a / min(R1, |R2|)`, '
                  '> `hertz_validity_ratio` (Hertz outside its range)',
        'below it (1 - h), or no contact'),
    'not_monitored': (
        'grasp', 'messages arrive but none has been accepted for > `stale_timeout` (every '
                 "finger's input rejected; live also: no sample computed for that long, plus "
                 '`sync_wait_timeout`, although messages arrive); raised by the monitor between '
                 'samples, on the reference clock',
        '`alert_clear_samples` samples computed'),
    'clock_jump': (
        'grasp', 'every finger stamped > `stale_timeout` back together (an NTP step, a switch '
                 'to sim time: the ordering state is reset, output resumes at once); live also '
                 'forward by that much more than the clock moved',
        '`alert_clear_samples` samples computed after it'),
}

#: Meaning of each rejection reason.
REASON_MEANINGS: dict[str, str] = {
    'bad_input': 'NaN or Inf in the wrench, or |f| > `max_force`, or |m| > `max_torque`; also '
                 'a payload that cannot be decoded, and a pose with NaN/Inf or a quaternion '
                 'whose norm is not 1 within 1e-3',
    'wrong_frame': '`header.frame_id` differs from a non-empty `contacts.<f>.frame_id` (a pose: '
                   'from `grasp_frame`)',
    'out_of_order': "a stamp not newer than the finger's previous one, or older than the last "
                    'emitted sample',
    'no_contact': 'normal force below `min_contact_force` (normal operation: counted, not '
                  'warned about)',
    'inconsistent': 'no point of the fingertip fits the wrench (force nearly tangent, line of '
                    'action missing the tip, residual too large, or normal outside '
                    '`fingertip_half_angle`)',
    'sign_inverted': 'the wrench fits the fingertip only with the opposite sign',
    'unmatched': 'a wrench that found no partner within `sync_slop` (its sample was '
                 'incomplete)',
    'stamp_ahead': 'a stamp more than `max_stamp_lead` ahead of the reference clock (the '
                   "node's clock at reception; offline the message's log time; without a "
                   'clock the newest accepted stamp): dropped before the ordering state',
}


def _cell(text: str) -> str:
    return text.replace('|', '\\|')


def alert_table_markdown() -> str:
    """Return the alert-kind table: kind, scope, level (from the code), conditions."""
    missing = [kind for kind in conventions.ALERT_KINDS if kind not in ALERT_CONDITIONS]
    if missing:
        raise KeyError(f'scripts/gen_docs.py: no conditions written for alert kinds {missing}')
    lines = ['| kind | scope | level | raised when | cleared when |', '|---|---|---|---|---|']
    for kind in conventions.ALERT_KINDS:
        scope, raised, cleared = ALERT_CONDITIONS[kind]
        level = conventions.ALERT_LEVELS[kind]
        lines.append(f'| `{kind}` | {scope} | {level.name} ({int(level)}) | {_cell(raised)} | '
                     f'{_cell(cleared)} |')
    return '\n'.join(lines) + '\n'


def reason_table_markdown() -> str:
    """Return the rejection-reason table in ``REJECT_REASONS`` order."""
    missing = [reason for reason in conventions.REJECT_REASONS if reason not in REASON_MEANINGS]
    if missing:
        raise KeyError(f'scripts/gen_docs.py: no meaning written for rejection reasons {missing}')
    lines = ['| reason | meaning |', '|---|---|']
    lines += [f'| `{r}` | {_cell(REASON_MEANINGS[r])} |' for r in conventions.REJECT_REASONS]
    return '\n'.join(lines) + '\n'


#: Block name -> renderer.
BLOCKS: dict[str, Callable[[], str]] = {
    'params': parameter_table_markdown,
    'alerts': alert_table_markdown,
    'reasons': reason_table_markdown,
}


def markers(name: str) -> tuple[str, str]:
    """Return the begin and end markers of block ``name``."""
    return f'<!-- {name}:begin -->', f'<!-- {name}:end -->'


def render(text: str) -> str:
    """Return ``text`` with every generated block it holds replaced by its current table."""
    for name, table in BLOCKS.items():
        begin, end = markers(name)
        if begin not in text:
            continue
        head, rest = text.split(begin, 1)
        _, tail = rest.split(end, 1)
        text = f'{head}{begin}\n{table().strip()}\n{end}{tail}'
    return text


def main() -> int:
    """Rewrite every file of ``FILES`` whose generated blocks are stale."""
    for path in FILES:
        text = path.read_text()
        new = render(text)
        if new != text:
            path.write_text(new)
            print(f'updated {path.relative_to(ROOT)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
