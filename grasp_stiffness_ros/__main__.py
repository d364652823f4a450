"""``python -m grasp_stiffness_ros``: the ``grasp-stiffness`` command (``monitor`` runs the node)."""
import sys

from .cli import main

sys.exit(main())
