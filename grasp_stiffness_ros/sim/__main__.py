"""``python -m grasp_stiffness_ros.sim``: the same as ``grasp-stiffness simulate``."""
import sys

from .cli import main

sys.exit(main())
