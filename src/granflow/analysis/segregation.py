"""Vertical size segregation of a binary mixture: how far the large spheres sit above the small
ones (docs/physics.md §4.7).

With z̄_L and z̄_S the mean centre heights of the large and the small species above the floor
(the bottom plate between walls), and h the height of the layer,

    I = (z̄_L − z̄_S)/(h/2)                 the normalised centre-of-mass separation
    R = z̄_L/z̄_S                            the centre-of-mass height ratio

R is the measure of Hong, Quinn & Luding (Phys. Rev. Lett. 86, 3423 (2001)) and Both & Hong
(Phys. Rev. Lett. 89, 124301 (2002)) for the Brazil-nut (R > 1) and reverse Brazil-nut (R < 1)
effects; I is the same separation as a fraction of half the layer, so that two layers of equal
thickness, the large spheres on top, give I = 1 (z̄_L = 3h/4, z̄_S = h/4) and the small ones on
top I = −1, and a mixed layer (z̄_L = z̄_S) I = 0. |I| can exceed 1 only for layers of unequal
thickness (a minority species sitting in a thin layer at the very top). For N_L and N_S
spheres placed independently with heights of standard deviation s_z (s_z = h/√12 for a uniform
layer), a mixed layer gives I with standard deviation (2 s_z/h) √(1/N_L + 1/N_S).

The layer height h is the gap between the plates (``height="gap"``), or, for a bed that fills
only part of the gap under gravity, twice the mean height of all centres (``height="bed"``:
h = 2 z̄, exact for a uniformly filled layer), or a given number of metres.
"""
from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..frame import Frame
from .base import Analysis, result

if TYPE_CHECKING:
    from ..io.run_folder import RunFolder


class SegregationIndex(Analysis):
    """The segregation index I and the height ratio R of a mixture in one frame
    (docs/physics.md §4.7; module docstring for the formulas and their range).

    A frame analysis that replaces its result at each ``compute(frame)``; :meth:`from_run`
    gives its time series over the frames of a run.

    Parameters
    ----------
    large, small : int
        Species indices (``Frame.species``) of the large and the small spheres.
    height : "gap" | "bed" | float
        The layer height h: the gap between the frame box's plates (``frame.box.walls``, or
        [0, Lz] without walls), twice the mean height of all centres above the floor, or a
        height [m].
    floor : float, optional
        Height of the floor [m] that heights are measured from (default: the bottom plate, or
        0 without walls).
    """

    def __init__(self, large: int = 0, small: int = 1, height: str | float = "gap",
                 floor: float | None = None):
        if large == small:
            raise ValueError(f"large = small = {large}: give two different species")
        if isinstance(height, str) and height not in ("gap", "bed"):
            raise ValueError(f"height = {height!r}: expected 'gap', 'bed' or a height > 0 [m]")
        if not isinstance(height, str) and not float(height) > 0:
            raise ValueError(f"height = {height!r}: expected 'gap', 'bed' or a height > 0 [m]")
        self.large = int(large)
        self.small = int(small)
        self.height = height if isinstance(height, str) else float(height)
        self.floor = None if floor is None else float(floor)

    def compute(self, frame: Frame) -> SegregationIndex:
        """The index of one frame; returns self.

        Parameters
        ----------
        frame : Frame
            Positions (N, 3) [m] and ``species`` (N,); the plates from ``frame.box.walls``.
        """
        if frame.species is None:
            raise ValueError("SegregationIndex needs frames that carry species (Frame.species)")
        sp = np.asarray(frame.species)
        box = frame.box
        zb, zt = box.walls if box.walls is not None else (0.0, float(box.L[2]))
        floor = zb if self.floor is None else self.floor
        z = frame.positions[:, 2] - floor
        big, small = sp == self.large, sp == self.small
        if not big.any() or not small.any():
            raise ValueError(f"species {self.large} (large) and {self.small} (small) must both "
                             f"be in the frame ({int(big.sum())} and {int(small.sum())} are)")
        zl, zs = float(z[big].mean()), float(z[small].mean())
        if self.height == "gap":
            h = float(zt - floor)
        elif self.height == "bed":
            h = 2.0 * float(z[big | small].mean())
        else:
            h = float(self.height)
        self._res = {"index": (zl - zs) / (0.5 * h), "height_ratio": zl / zs,
                     "mean_heights": np.array([zl, zs]), "layer_height": h,
                     "time": frame.time}
        return self

    index = result(doc="I = (z̄_L − z̄_S)/(h/2), float: 0 mixed, 1 large on top in two equal "
                       "layers, −1 small on top")
    height_ratio = result(doc="R = z̄_L/z̄_S, float (Hong, Quinn & Luding 2001): > 1 large "
                              "spheres higher (Brazil nut)")
    mean_heights = result(doc="(z̄_L, z̄_S), (2,) [m] above the floor")
    layer_height = result(doc="h [m], the layer height used")
    time = result(doc="time of the frame [s]")

    @classmethod
    def from_run(cls, run_dir: str | os.PathLike[str] | RunFolder,
                 frames: str | Sequence[int] = "all", large: int | None = None,
                 small: int | None = None, **kwargs: Any) -> dict[str, np.ndarray]:
        """Time series of the index over the frames of a run folder of a mixture.

        Parameters
        ----------
        run_dir : path or RunFolder
        frames : "all" | "production" | sequence of int
            As for :meth:`granflow.io.run_folder.RunFolder.frames`.
        large, small : int, optional
            Species indices; by default the species of the largest and of the smallest
            diameter in the case's ``[particles] species``.
        **kwargs
            ``height``, ``floor`` as for :class:`SegregationIndex`.

        Returns
        -------
        dict
            ``time`` (F,) [s], ``strain`` (F,) γt (the apparent shear rate of the case times
            the time; zeros without shear), ``index`` (F,), ``height_ratio`` (F,),
            ``mean_heights`` (F, 2) [m].
        """
        from ..io.run_folder import RunFolder
        from .base import series

        with RunFolder.open(run_dir) as run:
            case = run.case
            if not case.mixture:
                raise ValueError(f"run {run.dir}: case {case.name!r} is not a mixture "
                                 "([particles] species)")
            d = [s["diameter"] for s in case.particles.species]
            big = int(np.argmax(d)) if large is None else large
            sm = int(np.argmin(d)) if small is None else small
            out = series(run.frames(frames, ("position",)), cls(big, sm, **kwargs),
                         index=lambda a: a.index, height_ratio=lambda a: a.height_ratio,
                         mean_heights=lambda a: a.mean_heights)
            out["strain"] = case.apparent_shear_rate * out["time"]
        return out
