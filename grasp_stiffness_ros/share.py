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
Find the package's installed data: the share directory, the bundled bags and configs.

The share directory holds ``package.xml``, ``config/``, ``launch/`` and ``bags/``. It is looked
up, first hit wins, in:

1. the source checkout this module runs from (an editable install, or ``PYTHONPATH`` pointing
   at a clone): the directory above the package, when it holds ``package.xml``;
2. ``<prefix>/share/grasp_stiffness_ros`` for each ancestor ``<prefix>`` of this file: a pip
   install (non-editable: setup.py's ``data_files`` land under ``sys.prefix``, or
   ``~/.local`` for ``--user``) and a colcon install (``install/grasp_stiffness_ros``, or the
   merged ``install/``) both put it there;
3. ``ament_index_python``'s ``get_package_share_directory`` when it is importable (a workspace
   on ``AMENT_PREFIX_PATH``, e.g. after ``source install/setup.bash``);
4. ``sys.prefix/share/grasp_stiffness_ros``.

Only the standard library is imported at module level (``ament_index_python`` on demand), so
that ``--help`` and ``--version`` stay fast and never start ROS.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path
import re
import sys

__all__ = ['PACKAGE', 'share_directory', 'bundled_bag', 'bundled_config', 'package_version',
           'read_package_xml_version', 'source_root']

PACKAGE = 'grasp_stiffness_ros'
#: How many ancestors of this file are tried as an install prefix (site-packages is 3 to 4
#: levels below it: lib/pythonX.Y/site-packages/grasp_stiffness_ros/share.py).
_PREFIX_DEPTH = 6


def _is_share(path: Path) -> bool:
    return (path / 'package.xml').is_file()


def source_root() -> Path | None:
    """Return the source checkout this module runs from, or None when it runs installed."""
    root = Path(__file__).resolve().parents[1]
    if _is_share(root) and (root / 'setup.py').is_file():
        return root
    return None


def _ament_share() -> Path | None:
    try:
        from ament_index_python.packages import get_package_share_directory
    except ImportError:
        return None
    try:
        return Path(get_package_share_directory(PACKAGE, print_warning=False))
    except Exception:  # PackageNotFoundError, or no AMENT_PREFIX_PATH at all
        return None


def _candidates():
    root = source_root()
    if root is not None:
        yield root
    for prefix in Path(__file__).resolve().parents[1:_PREFIX_DEPTH + 1]:
        yield prefix / 'share' / PACKAGE
    ament = _ament_share()
    if ament is not None:
        yield ament
    yield Path(sys.prefix) / 'share' / PACKAGE


@lru_cache(maxsize=1)
def share_directory() -> Path:
    """
    Return the directory holding ``package.xml``, ``config/``, ``launch/`` and ``bags/``.

    Raises
    ------
    FileNotFoundError
        When none of the places in the module docstring holds ``package.xml``.

    """
    tried = []
    for candidate in _candidates():
        if _is_share(candidate):
            return candidate
        tried.append(str(candidate))
    raise FileNotFoundError(
        f'share directory of {PACKAGE} not found (tried: {", ".join(tried)})')


def bundled_bag(name: str) -> Path:
    """
    Return the directory of the bundled bag ``name`` (e.g. ``'three_finger_hold'``).

    Raises
    ------
    FileNotFoundError
        When there is no share directory or no such bag in it.

    """
    path = share_directory() / 'bags' / name
    if not (path / 'metadata.yaml').is_file():
        raise FileNotFoundError(f'bundled bag {name!r} not found in {path.parent}')
    return path


def bundled_config(name: str) -> Path:
    """
    Return the bundled parameter file ``name`` (``'three_finger_paper'``, ``.yaml`` optional).

    Raises
    ------
    FileNotFoundError
        When there is no share directory or no such file in its ``config/``.

    """
    filename = name if name.endswith('.yaml') else name + '.yaml'
    path = share_directory() / 'config' / filename
    if not path.is_file():
        raise FileNotFoundError(f'bundled config {filename!r} not found in {path.parent}')
    return path


def read_package_xml_version(path: Path) -> str | None:
    """Return the ``<version>`` of a package.xml, or None when it is unreadable."""
    try:
        text = path.read_text(encoding='utf-8')
    except OSError:
        return None
    match = re.search(r'<version>\s*([^<\s]+)\s*</version>', text)
    return match.group(1) if match else None


def package_version() -> str:
    """
    Return the package's version; package.xml's ``<version>`` is the one source of truth.

    A source checkout reads its own package.xml (so a bumped version shows before any
    reinstall); an installed package reads its distribution metadata (setup.py copied the
    version from package.xml), then its installed package.xml; ``'0+unknown'`` otherwise.
    """
    root = source_root()
    if root is not None:
        version = read_package_xml_version(root / 'package.xml')
        if version:
            return version
    from importlib.metadata import PackageNotFoundError, version as dist_version
    try:
        return dist_version(PACKAGE)
    except PackageNotFoundError:
        pass
    try:
        return read_package_xml_version(share_directory() / 'package.xml') or '0+unknown'
    except FileNotFoundError:
        return '0+unknown'
