"""ptsmc: reproduce, audit and extend Mary & Kara (2016), P + sliding-mode control of a 2-link arm."""

from ptsmc.model.plant import InertiaBounds, Plant, load_plant
from ptsmc.model.reference import Reference

__all__ = ["Plant", "InertiaBounds", "load_plant", "Reference"]
__version__ = "0.1.0"
