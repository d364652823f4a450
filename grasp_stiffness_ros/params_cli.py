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
"""``grasp-stiffness params``: validate a params file, or print the parameter table."""
from __future__ import annotations

import argparse
import sys

from .core.errors import GraspConfigError
from .core.param_docs import parameter_table_markdown
from .core.param_file import load_config


def add_params_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``grasp-stiffness params``."""
    parser.add_argument('file', nargs='?', help='params YAML to validate')
    parser.add_argument('--table', action='store_true',
                        help='print the Markdown parameter table (generated from the spec)')


def run_params(args: argparse.Namespace) -> int:
    """Validate ``args.file`` (exit 2 with the parameter named) or print the table."""
    if args.table or not args.file:
        print(parameter_table_markdown())
        return 0
    try:
        config = load_config(args.file)
    except GraspConfigError as err:
        print(f'error: {err}', file=sys.stderr)
        return 2
    print(f'{args.file}: valid ({len(config.fingers)} fingers: {", ".join(config.fingers)})')
    return 0
