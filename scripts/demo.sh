#!/usr/bin/env bash
# Copyright 2026 grasp_stiffness_ros developers
# SPDX-License-Identifier: Apache-2.0
# Replays a bundled bag through the live grasp_monitor node and shows the index and alerts.
source "$(dirname "$0")/env.sh"
exec grasp-stiffness demo "${@:-bags/three_finger_hold}"
