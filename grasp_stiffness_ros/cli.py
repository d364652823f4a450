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
The ``grasp-stiffness`` command: analyze, replay, simulate, reproduce, demo, params.

Each subcommand lives in its own module; this file only wires the argument parsers. Exit status
(docs/design.md §6): 0 success, 1 a bag broke part-way (what came before is written), 2 bad
arguments or parameters.
"""
from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

from . import __version__
from .ros.usage import answer_info_flags

# subcommand -> (module, help). Modules expose add_<name>_arguments(parser), run_<name>(args).
SUBCOMMANDS = {
    'analyze': ('grasp_stiffness_ros.bag.analyze', 'run the node pipeline on a bag (no DDS)'),
    'analyze-many': ('grasp_stiffness_ros.bag.fleet', 'analyze a set of bags (local or Dask)'),
    'replay': ('grasp_stiffness_ros.ros.replay', 'publish a bag on its topics with its timing'),
    'simulate': ('grasp_stiffness_ros.sim.cli', 'write a simulated grasp bag'),
    'reproduce': ('grasp_stiffness_ros.reproduce.cli', "reproduce the paper's experiments"),
    'demo': ('grasp_stiffness_ros.ros.demo', 'replay a bag through the live node and show it'),
    'params': ('grasp_stiffness_ros.params_cli', 'validate a params file or print the table'),
    'monitor': ('grasp_stiffness_ros.ros.node', 'run the grasp_monitor node (= grasp_monitor)'),
}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """
    Build the top-level parser with one sub-parser per subcommand.

    ``only``: fill in that subcommand's arguments alone (the others keep their help line). The
    command line names one subcommand, and importing the other modules costs some 0.4 s.
    """
    parser = argparse.ArgumentParser(
        prog='grasp-stiffness',
        description='Grasp stability from fingertip F/T sensors: offline tools and the node.')
    parser.add_argument('--version', action='version', version=f'grasp-stiffness {__version__}')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    for name, (module, help_text) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module, _name=name)
        if only is not None and name != only:
            continue
        if name == 'monitor':
            p.add_argument('ros_args', nargs=argparse.REMAINDER,
                           help='--ros-args --params-file FILE ...')
            continue
        mod = importlib.import_module(module)
        getattr(mod, f"add_{name.replace('-', '_')}_arguments")(p)
    return parser


def monitor_main(argv: Sequence[str] | None = None) -> int:
    """
    Entry point of the ``grasp_monitor`` console script (and ``grasp-stiffness monitor``).

    ``--help`` and ``--version`` are answered here, before rclpy is imported; everything else
    goes to :func:`grasp_stiffness_ros.ros.node.main`, which handles SIGINT/SIGTERM itself
    (exit 0). A Ctrl-C before that, while rclpy is still being imported, is a clean exit too.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    early = answer_info_flags(argv)
    if early is not None:
        return early
    try:
        from .ros.node import main as node_main
        return node_main(['grasp_monitor'] + argv) or 0
    except KeyboardInterrupt:
        return 0


def main(argv: Sequence[str] | None = None) -> int:
    """
    Entry point of ``grasp-stiffness`` and ``python -m grasp_stiffness_ros``.

    A Ctrl-C that reaches Python's default handler (while the subcommand's module is still
    being imported, or one the command does not handle itself) is status 130, no stack trace.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == 'monitor':
        return monitor_main(argv[1:])
    if argv[:1] == ['--version']:  # before the parser: no subcommand module is imported
        print(f'grasp-stiffness {__version__}')
        return 0
    try:
        parser = build_parser(argv[0] if argv and argv[0] in SUBCOMMANDS else None)
        args = parser.parse_args(argv)
        if not getattr(args, 'command', None):
            parser.print_help()
            return 2
        mod = importlib.import_module(args._module)
        return int(getattr(mod, f"run_{args._name.replace('-', '_')}")(args) or 0)
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
