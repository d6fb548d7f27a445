"""Pure-Python arm simulations behind one small :class:`Plant` interface (no ROS here)."""

from .base import Plant, PlantError
from .pybullet_arm import PybulletArm, shipped_urdf
from .two_link import (NO_DISTURBANCE, TABLE1_ACTUAL, TABLE1_NOMINAL, ModelError, PaperDisturbance, TwoLinkModel,
                       TwoLinkParameters, TwoLinkPlant, paper_two_link_plant)

__all__ = ['Plant', 'PlantError', 'PybulletArm', 'shipped_urdf', 'ModelError', 'NO_DISTURBANCE', 'TABLE1_ACTUAL', 'TABLE1_NOMINAL',
           'PaperDisturbance', 'TwoLinkModel', 'TwoLinkParameters', 'TwoLinkPlant', 'paper_two_link_plant']
