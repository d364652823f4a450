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
"""The documentation's generated tables are current, and the README's two commands exist."""
from pathlib import Path
import re
import subprocess
import sys

from grasp_stiffness_ros.core import conventions
from grasp_stiffness_ros.core.param_docs import parameter_table_markdown
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts'))

import gen_docs  # noqa: E402, I100

DESIGN = ROOT / 'docs' / 'design.md'
MECHANICS = ROOT / 'docs' / 'contact_mechanics.md'


def _block(text: str, name: str) -> str:
    begin, end = gen_docs.markers(name)
    assert begin in text and end in text, f'markers of block {name!r} missing'
    return text.split(begin, 1)[1].split(end, 1)[0].strip()


def test_parameter_tables_are_generated_from_the_spec():
    """Every generated block of every documented file matches the code."""
    for path in gen_docs.FILES:
        text = path.read_text()
        assert gen_docs.render(text) == text, f'{path.name} is stale: run scripts/gen_docs.py'


def test_design_and_readme_carry_the_generated_tables():
    """The contract and the README hold the parameter, alert and reason tables."""
    assert DESIGN in gen_docs.FILES
    table = parameter_table_markdown().strip()
    for path in (DESIGN, ROOT / 'README.md'):
        text = path.read_text()
        assert _block(text, 'params') == table
        alerts = _block(text, 'alerts')
        reasons = _block(text, 'reasons')
        for kind, level in conventions.ALERT_LEVELS.items():
            assert f'| `{kind}` |' in alerts and f'| {level.name} ({int(level)}) |' in alerts
        for reason in conventions.REJECT_REASONS:
            assert f'| `{reason}` |' in reasons


def test_alert_table_refuses_a_kind_without_conditions(monkeypatch):
    """A new alert kind cannot be documented silently without its conditions."""
    monkeypatch.setattr(conventions, 'ALERT_KINDS', conventions.ALERT_KINDS + ('new_kind',))
    with pytest.raises(KeyError, match='new_kind'):
        gen_docs.alert_table_markdown()


def test_contract_and_mechanics_keep_their_section_numbers():
    """Old references (design §1-§8, mechanics §0-§6) still find their sections."""
    design = DESIGN.read_text()
    for n in range(1, 9):
        assert re.search(rf'^## {n}\. ', design, re.M), f'docs/design.md lacks section {n}'
    mechanics = MECHANICS.read_text()
    sections = (['0', '1', '2', '3', '4', '5', '6'] + [f'1.{i}' for i in range(1, 9)]
                + [f'2.{i}' for i in range(1, 8)] + [f'4.{i}' for i in range(1, 7)])
    for number in sections:
        assert re.search(rf'^#+ {re.escape(number)}[. ]', mechanics, re.M), \
            f'docs/contact_mechanics.md lacks section {number}'


def test_checked_tables_of_the_mechanics_notes_are_kept():
    """The checked values of mechanics sections 1.6 and 1.7 are still there."""
    mechanics = MECHANICS.read_text()
    assert '| 0.5 | 0.794 | 0.814 | 0.539 |' in mechanics  # section 1.6
    assert '| Al | +40 | 8.000 | 1 | 1.216 | 0.122 | 0.185 | 5406 | 8109 | 5385 | 0.00797 |' \
        in mechanics  # section 1.7


def test_docs_point_inside_the_repository():
    """No page points at the notes outside the repository; README links resolve."""
    outside = re.compile(r'DESIGN\.md|CONTACT_MECHANICS\.md|\.\./shared')
    for path in (ROOT / 'README.md', DESIGN, MECHANICS, ROOT / 'docs' / 'benchmarks.md'):
        assert not outside.search(path.read_text()), f'{path.name} points outside the repository'
    for link in re.findall(r'\]\(([^)#]+)\)', (ROOT / 'README.md').read_text()):
        if '://' not in link:
            assert (ROOT / link).exists(), f'README links a missing file: {link}'


def test_design_lists_every_option_of_every_command():
    """Section 6 of the contract names every subcommand and each of its options."""
    import argparse

    from grasp_stiffness_ros.cli import build_parser

    design = DESIGN.read_text()
    section = design.split('## 6. ', 1)[1].split('## 7. ', 1)[0]
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, parser in sub.choices.items():
        assert f'grasp-stiffness {name}' in section, f'command {name} missing from section 6'
        for action in parser._actions:
            for option in action.option_strings:
                if option.startswith('--') and option != '--help':
                    assert f'{option}' in section, f'{name} {option} missing from section 6'


def test_readme_starts_with_the_two_set_up_commands_and_ci_runs_the_test_one():
    """The README opens with demo.sh and test.sh, and CI runs test.sh."""
    readme = (ROOT / 'README.md').read_text()
    block = readme.split('```', 2)[1]
    commands = [line.split('#')[0].strip() for line in block.splitlines()[1:] if line.strip()]
    assert commands == ['./scripts/demo.sh', './scripts/test.sh']
    for cmd in commands:
        assert (ROOT / cmd).exists()
    assert 'scripts/test.sh' in (ROOT / '.ci' / 'run').read_text()


def test_cli_help_lists_every_subcommand():
    """``grasp-stiffness --help`` names every subcommand."""
    out = subprocess.run([sys.executable, '-m', 'grasp_stiffness_ros', '--help'],
                         capture_output=True, text=True, cwd=ROOT).stdout
    for sub in ('analyze', 'replay', 'simulate', 'reproduce', 'demo', 'params', 'monitor'):
        assert sub in out
