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
Physically consistent fingertip wrenches from a known grasp, written as rosbag2 MCAP bags.

``grasp-stiffness simulate SCENARIO --out BAG [--seed N] [--no-noise] [--force]``: simulate a
scenario of :mod:`.scenarios` (:func:`~.sensor.record`) and write it
(:func:`~.bag_writer.write_bag`). Stand-alone: ``python -m grasp_stiffness_ros.sim``.
"""
from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import sys

from .bag_writer import write_bag
from .scenarios import get_scenario, SCENARIO_NAMES
from .sensor import record


def simulate(scenario_name: str, out_dir: str | Path, *, seed: int = 0, noise: bool = True,
             overwrite: bool = False) -> Path:
    """
    Simulate a scenario and write it as a bag.

    Parameters
    ----------
    scenario_name : str
        One of :data:`~grasp_stiffness_ros.sim.scenarios.SCENARIO_NAMES`.
    out_dir : str or Path
        Bag directory to create (``<out_dir>/<name>.mcap``, ``metadata.yaml``,
        ``grasp_monitor.yaml``).
    seed : int
        Seed of stamps jitter, delays and noise. Same seed, same messages.
    noise : bool
        False: exact wrenches (no bias, noise or quantisation).
    overwrite : bool
        Replace an existing ``out_dir`` (otherwise it is an error).

    Returns
    -------
    Path
        ``out_dir``.

    Raises
    ------
    KeyError
        Unknown scenario.
    FileExistsError
        ``out_dir`` exists and ``overwrite`` is False.

    """
    sc = get_scenario(scenario_name)
    out = Path(out_dir)
    if out.exists():
        if not overwrite:
            raise FileExistsError(f'{out} exists (use overwrite / --force)')
        shutil.rmtree(out)
    return write_bag(record(sc, seed=seed, noise=noise), out)


def add_simulate_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """
    Add the ``simulate`` arguments to a (sub)parser.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        For ``grasp-stiffness simulate SCENARIO --out BAG [--seed N] [--no-noise] [--force]``.

    Returns
    -------
    argparse.ArgumentParser
        The same parser.

    """
    parser.add_argument('scenario', choices=SCENARIO_NAMES, help='scenario to simulate')
    parser.add_argument('--out', required=True, type=Path, help='bag directory to create')
    parser.add_argument('--seed', type=int, default=0, help='random seed (default 0)')
    parser.add_argument('--no-noise', action='store_true',
                        help='exact wrenches: no sensor bias, noise or quantisation')
    parser.add_argument('--force', action='store_true', help='replace an existing --out')
    return parser


def run_simulate(args: argparse.Namespace) -> int:
    """
    Run ``grasp-stiffness simulate`` from parsed arguments.

    Parameters
    ----------
    args : argparse.Namespace
        From a parser set up by :func:`add_simulate_arguments`.

    Returns
    -------
    int
        0 on success, 2 when ``--out`` exists (without ``--force``) or the seed is negative.

    """
    if args.seed < 0:
        print('error: --seed must be >= 0', file=sys.stderr)
        return 2
    try:
        path = simulate(args.scenario, args.out, seed=args.seed, noise=not args.no_noise,
                        overwrite=args.force)
    except FileExistsError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    print(path)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the stand-alone entry point (``python -m grasp_stiffness_ros.sim``)."""
    parser = add_simulate_arguments(argparse.ArgumentParser(
        prog='grasp-stiffness simulate', description=__doc__.split('\n')[1]))
    return run_simulate(parser.parse_args(argv))
