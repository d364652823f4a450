# Copyright 2026 grasp_stiffness_ros developers
# SPDX-License-Identifier: Apache-2.0
# Sourced by scripts/demo.sh and scripts/test.sh: creates the project-local virtual environment
# on first use (everything from PyPI, pinned in requirements.txt) and isolates ROS discovery.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PY="${PYTHON:-python3}"
stamp_src="$(cat "$ROOT/requirements.txt" "$ROOT/setup.py" "$ROOT/package.xml" | sha1sum | cut -d' ' -f1)"
if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$VENV/.setup-stamp" 2>/dev/null)" != "$stamp_src" ]; then
  echo "setting up $VENV (first run or requirements changed)..." >&2
  [ -x "$VENV/bin/python" ] || "$PY" -m venv "$VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$ROOT/requirements.txt"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps -e "$ROOT"
  echo "$stamp_src" > "$VENV/.setup-stamp"
fi
export PATH="$VENV/bin:$PATH"
# One DDS domain per run, discovery on this machine only, so runs and tests never cross.
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 100) + 100 ))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
cd "$ROOT"
