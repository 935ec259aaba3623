"""Measurements during a run: one :class:`Observer` per module (protocol in :mod:`.base`)."""
from .base import Observer, RunContext
from .collision_profiles import CollisionProfileObserver
from .diffusion import DiffusionObserver
from .labelling import LabellingObserver
from .pair_collisions import PairCollisionObserver
from .thermo import ThermoObserver
from .walls import WallObserver

#: the observers every run offers, in the order they are called; each decides from the case
#: whether it applies
DEFAULT_OBSERVERS: tuple[type[Observer], ...] = (
    ThermoObserver, CollisionProfileObserver, PairCollisionObserver, WallObserver,
    LabellingObserver, DiffusionObserver)

__all__ = ["CollisionProfileObserver", "DEFAULT_OBSERVERS", "DiffusionObserver",
           "LabellingObserver", "Observer", "PairCollisionObserver", "RunContext",
           "ThermoObserver", "WallObserver"]
