"""Initial configurations: random insertion, lattices, melted lattices, Maxwellian velocities."""
from .initial import build_initial, fcc_positions, maxwellian_velocities, random_positions

__all__ = ["build_initial", "fcc_positions", "maxwellian_velocities", "random_positions"]
