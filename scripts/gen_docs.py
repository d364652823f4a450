#!/usr/bin/env python3
"""
Regenerate the parameter tables of README.md and docs/node.md from the code's spec.

The tables sit between ``<!-- params:begin -->`` and ``<!-- params:end -->`` markers;
``test/test_docs.py`` fails when they are out of date. Run: ``.venv/bin/python scripts/gen_docs.py``.
"""
from __future__ import annotations

from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasp_stiffness_ros.core.param_docs import parameter_table_markdown  # noqa: E402

BEGIN, END = '<!-- params:begin -->', '<!-- params:end -->'
FILES = (ROOT / 'README.md', ROOT / 'docs' / 'node.md')


def render(text: str) -> str:
    """Text with the block between the markers replaced by the generated table."""
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f'{head}{BEGIN}\n{parameter_table_markdown().strip()}\n{END}{tail}'


def main() -> int:
    for path in FILES:
        text = path.read_text()
        new = render(text)
        if new != text:
            path.write_text(new)
            print(f'updated {path.relative_to(ROOT)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
