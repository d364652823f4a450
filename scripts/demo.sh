#!/usr/bin/env bash
# Replays a bundled bag through the live grasp_monitor node and shows the index and alerts.
source "$(dirname "$0")/env.sh"
exec grasp-stiffness demo "${@:-bags/three_finger_hold}"
