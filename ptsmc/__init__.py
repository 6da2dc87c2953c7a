"""ptsmc: reproduce, audit and extend Mary & Kara (2016), P + sliding-mode control of a 2-link arm."""

from ptsmc.dataset import Dataset, load_dataset
from ptsmc.model.plant import InertiaBounds, Plant
from ptsmc.model.reference import Reference

__all__ = ["Dataset", "load_dataset", "Plant", "InertiaBounds", "Reference"]
__version__ = "0.1.0"
