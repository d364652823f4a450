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
The ``grasp-stiffness reproduce {fig9,case-a,case-b,all} --out DIR [--seed N]`` subcommand.

Runs the paper's section IV (Fig. 9) and section V (Case A, Fig. 11-12; Case B, Fig. 13-14)
experiments on the package's own core, writes the PNG plots into DIR and DIR/summary.json (keys
``fig9``, ``case_a``, ``case_b``; docs/design.md §6), and prints a short table. An existing
DIR/summary.json is updated: the sections run now replace their old versions, the others stay.
Exit status 0 on success, 2 for bad arguments (docs/design.md §6).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
import re
import sys
import time
from typing import Callable, Sequence

from grasp_stiffness_ros.reproduce.common import json_safe

#: Experiment choice -> summary key.
EXPERIMENTS = {'fig9': 'fig9', 'case-a': 'case_a', 'case-b': 'case_b'}
SUMMARY = 'summary.json'
#: A JSON list (one level) holding only numbers, booleans or null, as json.dumps indents it.
_NUMBER_LIST = re.compile(r'\[\s*((?:(?:-?[0-9.eE+-]+|null|true|false),?\s*)+)\]')


def add_reproduce_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``reproduce`` arguments (docs/design.md §6) to ``parser``."""
    parser.add_argument('experiment', choices=tuple(EXPERIMENTS) + ('all',),
                        help='fig9 (section IV), case-a (Fig. 11-12), case-b (Fig. 13-14) '
                             'or all')
    parser.add_argument('--out', required=True, type=Path, metavar='DIR',
                        help='output directory (created); PNG plots and summary.json')
    parser.add_argument('--seed', type=int, default=0, metavar='N',
                        help='seed of the random Case B configurations (default 0)')


def _runner(name: str) -> Callable[[Path, int], dict]:
    """Import the ``run`` function of one experiment on demand and return it."""
    if name == 'fig9':
        from grasp_stiffness_ros.reproduce import fig9
        return lambda out, seed: fig9.run(out)
    if name == 'case-a':
        from grasp_stiffness_ros.reproduce import case_a
        return lambda out, seed: case_a.run(out)
    from grasp_stiffness_ros.reproduce import case_b
    return lambda out, seed: case_b.run(out, seed=seed)


def dumps(summary: dict) -> str:
    """Indented JSON of a summary, NaN/inf as null, lists of numbers kept on one line."""
    text = json.dumps(json_safe(summary), indent=1, allow_nan=False)
    return _NUMBER_LIST.sub(lambda m: '[' + re.sub(r'\s+', ' ', m.group(1).strip()) + ']', text)


def _load(path: Path) -> dict:
    """Load the existing summary (to be updated), or return an empty one."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _fmt(value, spec: str = '.3f') -> str:
    return 'null' if value is None else format(value, spec)


def _flag(value) -> str:
    return {True: 'yes', False: 'NO', None: 'n/a'}[value]


def format_table(summary: dict) -> str:
    """Format the headline numbers of a summary as a short plain-text table."""
    lines = []
    fig9 = summary.get('fig9')
    if fig9:
        checks = fig9['check_values']
        ok = sum(1 for row in checks if row['ok'])
        spread = fig9['ktau_independent_of_object_modulus']['max_relative_spread_across_materials']
        lines.append(f'fig9: docs/contact_mechanics.md §1.7 check values {ok}/{len(checks)} ok; '
                     f'ktau spread across object materials {spread:.1e} (relative)')
    case_a = summary.get('case_a')
    if case_a:
        lines.append('case-a at 10 N (soft finger, tangent kn):  curvature  raw lambda_min '
                     '[N m/rad]  scaled [N/m]')
        for name, entry in case_a['curvatures'].items():
            r = entry['soft_finger']['tangent']
            lines.append(f'  {name:>8} ({entry["R2_mm"]:>3} mm)  {r["raw_at_max_force"]:10.3f}  '
                         f'{r["scaled_at_max_force"]:10.1f}')
        order = case_a['ordering_concave_flat_convex']['soft_finger']['tangent']
        err = case_a['closed_form_max_relative_error']
        lines.append(f'  concave > flat > convex: raw {_flag(order["raw"])}, scaled '
                     f'{_flag(order["scaled"])}; paper eq. 20 max |lambda_min| '
                     f'{case_a["paper_model_lambda_min_max_abs"]:.1e}; closed-form error '
                     f'{max(max(v.values()) for v in err.values()):.1e}')
    case_b = summary.get('case_b')
    if case_b:
        lines.append(f'case-b (seed {case_b["seed"]}): per group Spearman / Kendall, '
                     'symmetric max area & index')
        variants = [('equal_forces', case_b)] + [
            (name, case_b[name]) for name in ('equilibrium', 'no_overlap',
                                              'equilibrium_no_overlap', 'paper_model')
            if isinstance(case_b.get(name), dict)]
        for name, entry in variants:
            cells = ' '.join(f'{_fmt(g["spearman"])}/{_fmt(g["kendall"])}'
                             for g in entry['groups'])
            lines.append(f'  {name:<23} {cells}  max: {_flag(entry["all_symmetric_max_area"])}'
                         f' & {_flag(entry["all_symmetric_max_index"])}  excluded '
                         f'{entry["excluded"]}')
    return '\n'.join(lines)


def run_reproduce(args: argparse.Namespace) -> int:
    """Run the chosen experiments, write DIR/summary.json and the plots, print the table."""
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f'grasp-stiffness reproduce: cannot create --out {out}: {exc}', file=sys.stderr)
        return 2
    names = tuple(EXPERIMENTS) if args.experiment == 'all' else (args.experiment,)
    path = out / SUMMARY
    summary = _load(path)
    ran = {}
    for name in names:
        start = time.perf_counter()
        section = _runner(name)(out, int(args.seed))
        section['command'] = (f'grasp-stiffness reproduce {name} --out DIR'
                              + (f' --seed {int(args.seed)}' if name == 'case-b' else ''))
        summary[EXPERIMENTS[name]] = section
        ran[EXPERIMENTS[name]] = section
        print(f'{name}: {time.perf_counter() - start:.1f} s', file=sys.stderr)
    path.write_text(dumps(summary) + '\n')
    print(format_table(ran))
    print(f'wrote {path}')
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Stand-alone entry: ``python -m grasp_stiffness_ros.reproduce.cli all --out DIR``."""
    parser = argparse.ArgumentParser(prog='grasp-stiffness reproduce',
                                     description="reproduce the paper's experiments")
    add_reproduce_arguments(parser)
    return run_reproduce(parser.parse_args(argv))


if __name__ == '__main__':
    sys.exit(main())
