"""grasp_stiffness_ros: online grasp stability from fingertip F/T sensors and contact mechanics."""

__version__ = '0.1.0'
__all__ = ['__version__']
