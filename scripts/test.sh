#!/usr/bin/env bash
# Copyright 2026 grasp_stiffness_ros developers
# SPDX-License-Identifier: Apache-2.0
# Runs the whole test suite (sets up .venv on first use).
source "$(dirname "$0")/env.sh"
exec python -m pytest -q "$@"
