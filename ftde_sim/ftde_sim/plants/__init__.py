"""Pure-Python arm simulations behind one small :class:`Plant` interface (no ROS here)."""

from .base import Plant, PlantError
from .two_link import PaperDisturbance, TwoLinkPlant, paper_two_link_plant

__all__ = ['Plant', 'PlantError', 'PaperDisturbance', 'TwoLinkPlant', 'paper_two_link_plant']
