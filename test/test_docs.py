"""The documentation's generated tables are current, and the README's two commands exist."""
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts'))

import gen_docs  # noqa: E402


def test_parameter_tables_are_generated_from_the_spec():
    for path in gen_docs.FILES:
        text = path.read_text()
        assert gen_docs.render(text) == text, f'{path.name} is stale: run scripts/gen_docs.py'


def test_readme_starts_with_the_two_set_up_commands_and_ci_runs_the_test_one():
    readme = (ROOT / 'README.md').read_text()
    block = readme.split('```', 2)[1]
    commands = [line.split('#')[0].strip() for line in block.splitlines()[1:] if line.strip()]
    assert commands == ['./scripts/demo.sh', './scripts/test.sh']
    for cmd in commands:
        assert (ROOT / cmd).exists()
    assert 'scripts/test.sh' in (ROOT / '.ci' / 'run').read_text()


def test_cli_help_lists_every_subcommand():
    out = subprocess.run([sys.executable, '-m', 'grasp_stiffness_ros', '--help'],
                         capture_output=True, text=True, cwd=ROOT).stdout
    for sub in ('analyze', 'replay', 'simulate', 'reproduce', 'demo', 'params', 'monitor'):
        assert sub in out
