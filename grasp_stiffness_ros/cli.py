"""
The ``grasp-stiffness`` command: analyze, replay, simulate, reproduce, demo, params.

Each subcommand lives in its own module; this file only wires the argument parsers. Exit status
(DESIGN.md section 6): 0 success, 1 a bag broke part-way (what came before is written), 2 bad
arguments or parameters.
"""
from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

# subcommand -> (module, help). Modules expose add_<name>_arguments(parser), run_<name>(args).
SUBCOMMANDS = {
    'analyze': ('grasp_stiffness_ros.bag.analyze', 'run the node pipeline on a bag (no DDS)'),
    'replay': ('grasp_stiffness_ros.ros.replay', 'publish a bag on its topics with its timing'),
    'simulate': ('grasp_stiffness_ros.bag.simulate', 'write a simulated grasp bag'),
    'reproduce': ('grasp_stiffness_ros.reproduce.cli', "reproduce the paper's experiments"),
    'demo': ('grasp_stiffness_ros.ros.demo', 'replay a bag through the live node and show it'),
    'params': ('grasp_stiffness_ros.params_cli', 'validate a params file or print the table'),
    'monitor': ('grasp_stiffness_ros.ros.node', 'run the grasp_monitor node (= grasp_monitor)'),
}


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with one sub-parser per subcommand."""
    parser = argparse.ArgumentParser(
        prog='grasp-stiffness',
        description='Grasp stability from fingertip F/T sensors: offline tools and the node.')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    for name, (module, help_text) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module, _name=name)
        if name == 'monitor':
            p.add_argument('ros_args', nargs=argparse.REMAINDER,
                           help='--ros-args --params-file FILE ...')
            continue
        mod = importlib.import_module(module)
        getattr(mod, f'add_{name}_arguments')(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``grasp-stiffness`` and ``python -m grasp_stiffness_ros``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == 'monitor':
        from .ros.node import main as node_main
        return node_main(['grasp_monitor'] + argv[1:]) or 0
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, 'command', None):
        parser.print_help()
        return 2
    mod = importlib.import_module(args._module)
    try:
        return int(getattr(mod, f'run_{args._name}')(args) or 0)
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
