"""Wall stress signals from wall-collision impulses (docs/physics.md §9).

Input: an *impulse record*, one row per particle–wall collision::

    time     [s]       when the collision happened
    wall     int       which wall (e.g. 0 bottom, 1 top)
    impulse  (3,) [kg m/s]  the momentum the particle received, m Δv (flip the sign for the
                            force on the wall)
    x, y     [m]       the contact point on the wall (for a sensor area)

as a numpy structured array of :data:`IMPULSE_DTYPE` (see :func:`impulse_record`) or as
separate arrays. Over windows of length Δt = 1/sample_rate (experiments: 125 Hz – 2 kHz) and a
sensor of area A_s,

    S_j = (1/(A_s Δt)) Σ_{collisions in window and on sensor} m Δv_j       (3.36)
    S*_j = S_j / (ρ_s σ² γ²)                                               (3.37)
    μ_x = S_x/S_z,  μ_y = S_y/S_z                                          (3.38)

The comparison with the wall pressure from the collisional virial waits for wall-bounded runs.

:class:`WallStress` gives one signal per wall (the whole wall or one rectangle);
:class:`SensorStress` tiles each wall into independent square sensors, one signal per tile,
whose statistics are those of a small transducer. How large a sensor has to be is decided by
the mean number of impacts per sensor per window, λ = ν A_s Δt (ν impacts per unit area per
second): :func:`expected_impacts`, :func:`sensor_area_for` and :func:`compound_poisson_moments`
(docs/physics.md §9).

Both are signal analyses (their input is impulse records, not frames) that replace their
result at each ``compute`` (see :mod:`granflow.analysis.base`).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .base import Analysis, result

IMPULSE_DTYPE = np.dtype([("time", "f8"), ("wall", "i8"), ("impulse", "f8", (3,)),
                          ("x", "f8"), ("y", "f8")])


def impulse_record(time: ArrayLike, wall: ArrayLike, impulse: ArrayLike, x: ArrayLike,
                   y: ArrayLike) -> np.ndarray:
    """Pack the arrays of n wall collisions into a structured record of :data:`IMPULSE_DTYPE`.

    Parameters
    ----------
    time : (n,) array_like
        Collision times [s].
    wall : (n,) array_like of int
        Which wall (0 bottom, 1 top in a shear cell).
    impulse : (n, 3) array_like
        The momentum m Δv the particle received [kg m/s].
    x, y : (n,) array_like
        The contact point in the plate plane [m].

    Returns
    -------
    ndarray, (n,) of IMPULSE_DTYPE
    """
    time = np.asarray(time, float)
    rec = np.empty(len(time), IMPULSE_DTYPE)
    rec["time"] = time
    rec["wall"] = np.asarray(wall)
    rec["impulse"] = np.asarray(impulse, float).reshape(-1, 3)
    rec["x"] = np.asarray(x, float)
    rec["y"] = np.asarray(y, float)
    return rec


def _unpack(record: np.ndarray | None, time: ArrayLike | None, wall: ArrayLike | None,
            impulse: ArrayLike | None, x: ArrayLike | None, y: ArrayLike | None
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(time (n,), wall (n,) int, impulse (n, 3), x (n,), y (n,)) from a record or arrays
    (x, y default to 0).
    """
    if record is not None:
        time, wall, impulse, x, y = (record["time"], record["wall"], record["impulse"],
                                     record["x"], record["y"])
    if time is None or wall is None or impulse is None:
        raise ValueError("give an impulse record or the time, wall and impulse arrays")
    t = np.asarray(time, float)
    return (t, np.asarray(wall, np.int64), np.asarray(impulse, float).reshape(-1, 3),
            np.zeros_like(t) if x is None else np.asarray(x, float),
            np.zeros_like(t) if y is None else np.asarray(y, float))


def _windows(time: np.ndarray, t_start: float | None, t_end: float | None,
             sample_rate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The whole windows of Δt = 1/sample_rate in [t_start, t_end): (edges (K+1,), window
    index (n,) of each time (clipped to 0..K-1), mask (n,) of the times inside the windows).
    """
    if t_start is None:
        t_start = float(time.min()) if len(time) else 0.0
    if t_end is None:
        t_end = float(time.max()) if len(time) else t_start
    dt = 1.0 / sample_rate
    K = int(np.floor((t_end - t_start) / dt * (1 + 1e-12)))
    if K < 1:
        raise ValueError(f"the interval [{t_start}, {t_end}) holds no whole window of "
                         f"{dt:g} s")
    edges = t_start + dt * np.arange(K + 1)
    inside = (time >= edges[0]) & (time < edges[-1])
    k = np.clip(np.floor((time - t_start) / dt).astype(np.int64), 0, K - 1)
    return edges, k, inside


class _WallWindows(Analysis):
    """The results that wall-stress analyses share: the walls, the sampling windows and the
    stress scale ρ_s σ² γ² of thesis eq. 3.37 (``density``, ``sigma``, ``shear_rate`` set by
    the subclass).
    """

    density: float
    sigma: float
    shear_rate: float

    @result
    def walls(self) -> np.ndarray:
        """The walls, (W,) int."""
        return self._out["walls"]

    @result
    def window_edges(self) -> np.ndarray:
        """Window edges, (K + 1,) [s]."""
        return self._out["edges"]

    @result
    def times(self) -> np.ndarray:
        """Window centres, (K,) [s]."""
        e = self.window_edges
        return 0.5 * (e[1:] + e[:-1])

    @property
    def _scale(self) -> float:
        return self.density * self.sigma ** 2 * self.shear_rate ** 2


class WallStress(_WallWindows):
    """Binned wall stresses S_j(t) per wall (docs/physics.md §9, thesis eqs. 3.36–3.38).

    A signal analysis: ``compute`` takes an impulse record and replaces the result.

    Parameters
    ----------
    sample_rate : float
        1/Δt [Hz].
    area : float, optional
        Wall area L_x L_y [m²] (used when no ``sensor`` is given).
    sensor : (x0, x1, y0, y1), optional
        [m]: only contacts inside count, A_s = (x1-x0)(y1-y0).
    sigma, density, shear_rate : float
        σ [m], ρ_s [kg/m³], γ [1/s] for S* (γ = 0: S* is nan). For a wall-driven shear cell γ
        is the nominal 2U/H.

    Notes
    -----
    Results (W walls, K windows): ``walls`` (W,), ``window_edges`` (K+1,), ``times`` (K,)
    window centres, ``stress`` (W, K, 3) [Pa], ``counts`` (W, K), ``stress_mean`` (W, 3),
    ``stress_std`` (W, 3), ``stress_star`` (W, K, 3), ``stress_star_mean`` (W, 3), ``friction``
    (W, 2) = (S̄_x/S̄_z, S̄_y/S̄_z) of the means, ``friction_series`` (W, K, 2).
    """

    def __init__(self, sample_rate: float, area: float | None = None,
                 sensor: Sequence[float] | None = None,
                 sigma: float = 1.0, density: float = 1.0, shear_rate: float = 0.0):
        if sample_rate <= 0:
            raise ValueError("sample_rate must be > 0")
        self.sample_rate = float(sample_rate)
        self.sensor = None if sensor is None else tuple(map(float, sensor))
        if self.sensor is not None:
            x0, x1, y0, y1 = self.sensor
            self.sensor_area = (x1 - x0) * (y1 - y0)
        elif area is not None:
            self.sensor_area = float(area)
        else:
            raise ValueError("give the wall area or a sensor rectangle")
        if self.sensor_area <= 0:
            raise ValueError("sensor area must be > 0")
        self.sigma = float(sigma)
        self.density = float(density)
        self.shear_rate = float(shear_rate)

    def compute(self, record: np.ndarray | None = None, t_start: float | None = None,
                t_end: float | None = None, *, time: ArrayLike | None = None,
                wall: ArrayLike | None = None, impulse: ArrayLike | None = None,
                x: ArrayLike | None = None, y: ArrayLike | None = None,
                walls: Sequence[int] | None = None) -> WallStress:
        """Bin an impulse record into windows (replacing the previous result); returns self.

        Parameters
        ----------
        record : ndarray of IMPULSE_DTYPE, optional
            The collisions; or give ``time``, ``wall``, ``impulse`` (and ``x``, ``y``) arrays.
        t_start, t_end : float, optional
            The windows [t_start + kΔt, t_start + (k+1)Δt) that fit wholly in [t_start, t_end)
            [s] (default: the record's first and last times).
        time, wall, impulse, x, y : array_like, optional
            (n,) [s], (n,) int, (n, 3) [kg m/s], (n,) [m], (n,) [m].
        walls : sequence of int, optional
            The walls reported (default: those in the record).
        """
        time, wall, impulse, x, y = _unpack(record, time, wall, impulse, x, y)
        edges, k, sel = _windows(time, t_start, t_end, self.sample_rate)
        K = len(edges) - 1
        dt = 1.0 / self.sample_rate
        wall_ids = np.unique(wall) if walls is None else np.asarray(walls, np.int64)
        if self.sensor is not None:
            x0, x1, y0, y1 = self.sensor
            sel &= (x >= x0) & (x < x1) & (y >= y0) & (y < y1)
        S = np.zeros((len(wall_ids), K, 3))
        C = np.zeros((len(wall_ids), K))
        for a, w in enumerate(wall_ids):
            m = sel & (wall == w)
            for j in range(3):
                S[a, :, j] = np.bincount(k[m], weights=impulse[m, j], minlength=K)
            C[a] = np.bincount(k[m], minlength=K)
        S /= self.sensor_area * dt
        self._res = {"walls": wall_ids, "edges": edges, "S": S, "C": C}
        return self

    @result
    def stress(self) -> np.ndarray:
        """S_j per wall and window, (W, K, 3) [Pa] (thesis eq. 3.36)."""
        return self._out["S"]

    @result
    def counts(self) -> np.ndarray:
        """Collisions per wall and window, (W, K)."""
        return self._out["C"]

    @result
    def stress_mean(self) -> np.ndarray:
        """Mean over windows, (W, 3) [Pa]."""
        return self.stress.mean(axis=1)

    @result
    def stress_std(self) -> np.ndarray:
        """Standard deviation over windows, (W, 3) [Pa]."""
        return self.stress.std(axis=1)

    @result
    def stress_star(self) -> np.ndarray:
        """S*_j = S_j/(ρ_s σ² γ²), (W, K, 3) (thesis eq. 3.37)."""
        if not self.shear_rate:
            return np.full(self.stress.shape, np.nan)
        return self.stress / self._scale

    @result
    def stress_star_mean(self) -> np.ndarray:
        """Mean S*_j over windows, (W, 3)."""
        return self.stress_star.mean(axis=1)

    @result
    def friction(self) -> np.ndarray:
        """(μ_x, μ_y) = (S̄_x/S̄_z, S̄_y/S̄_z) per wall, (W, 2) (thesis eq. 3.38)."""
        m = self.stress_mean
        with np.errstate(invalid="ignore", divide="ignore"):
            return m[:, :2] / m[:, 2:3]

    @result
    def friction_series(self) -> np.ndarray:
        """Per-window (S_x/S_z, S_y/S_z), (W, K, 2) (nan where S_z = 0)."""
        S = self.stress
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(S[:, :, 2:3] != 0, S[:, :, :2] / S[:, :, 2:3], np.nan)


# ---------------------------------------------------------------------------------------------
# Small sensors: the statistics of a transducer
# ---------------------------------------------------------------------------------------------

def expected_impacts(rate: float, sample_rate: float, sensor_area: float) -> float:
    """Mean number of impacts on one sensor in one window, λ = ν A_s Δt (docs/physics.md §9).

    Parameters
    ----------
    rate : float
        ν, wall impacts per unit area and time [1/(m² s)] (e.g. :attr:`SensorStress.impact_rate`,
        or a wall's collision count over its area and the production time).
    sample_rate : float
        1/Δt [Hz].
    sensor_area : float
        A_s [m²].

    Returns
    -------
    float
        λ (dimensionless). The sensor signal is a compound Poisson sum of λ impulses on average:
        for λ ≲ 1 most windows hold zero or one impact and the PDF of S inherits the (roughly
        exponential) distribution of single impulses; for λ ≫ 1 it tends to a Gaussian, its
        skewness falling as λ^{-1/2} (:func:`compound_poisson_moments`).
    """
    if rate < 0 or sample_rate <= 0 or sensor_area <= 0:
        raise ValueError("need rate ≥ 0, sample_rate > 0 and sensor_area > 0")
    return float(rate) * float(sensor_area) / float(sample_rate)


def sensor_area_for(rate: float, sample_rate: float, impacts: float = 1.0) -> float:
    """The sensor area A_s [m²] that sees ``impacts`` = λ impacts per window on average.

    The rule (docs/physics.md §9): a sensor stands for a transducer when its samples are sums of
    a few impacts, λ = ν A_s Δt of order one, at the sampling rate of the experiments
    (125 Hz – 2 kHz; granflow's dense reproduction samples at 1 kHz). Hence

        A_s = λ / (ν Δt) = λ · sample_rate / ν,       side = √A_s,

    with λ between about 0.5 and 2. A whole wall of a dense cell collects tens to thousands of
    impacts per window, and its signal is Gaussian by the central limit theorem whatever the
    single impacts look like. In diameters, A_s/σ² = λ/(ν σ² Δt); sensors below about one σ² are
    smaller than a contact footprint and should be avoided (raise Δt instead).

    Parameters
    ----------
    rate : float
        ν [1/(m² s)] > 0, measured on the wall (see :func:`expected_impacts`).
    sample_rate : float
        1/Δt [Hz].
    impacts : float
        The target λ (default 1).

    Returns
    -------
    float
        A_s [m²].
    """
    if rate <= 0 or sample_rate <= 0 or impacts <= 0:
        raise ValueError("need rate, sample_rate and impacts > 0")
    return float(impacts) * float(sample_rate) / float(rate)


def compound_poisson_moments(rate: float, sample_rate: float, sensor_area: float,
                             impulse_mean: float, impulse_mean_square: float
                             ) -> tuple[float, float]:
    """Mean and variance of the sensor stress for independent (Poisson) impacts.

    With N ~ Poisson(λ), λ = ν A_s Δt, impacts per window and independent impulses J of moments
    ⟨J⟩, ⟨J²⟩, the stress S = (1/(A_s Δt)) Σ_{i≤N} J_i is compound Poisson (docs/physics.md §9):

        ⟨S⟩   = λ ⟨J⟩ / (A_s Δt) = ν ⟨J⟩                  (the same for every sensor size)
        Var S = λ ⟨J²⟩ / (A_s Δt)² = ν ⟨J²⟩ / (A_s Δt)

    (the n-th cumulant is λ⟨Jⁿ⟩/(A_s Δt)ⁿ; the skewness is ⟨J³⟩/(⟨J²⟩^{3/2} λ^{1/2})).
    Correlated impacts (a particle rattling against the wall, clusters) make the measured
    variance larger.

    Parameters
    ----------
    rate : float
        ν [1/(m² s)].
    sample_rate : float
        1/Δt [Hz].
    sensor_area : float
        A_s [m²].
    impulse_mean, impulse_mean_square : float
        ⟨J⟩ [kg m/s] and ⟨J²⟩ [kg² m²/s²] of one component of the single impulses.

    Returns
    -------
    mean : float
        ⟨S⟩ [Pa].
    variance : float
        Var S [Pa²].
    """
    lam = expected_impacts(rate, sample_rate, sensor_area)
    scale = float(sensor_area) / float(sample_rate)  # A_s Δt
    return lam * impulse_mean / scale, lam * impulse_mean_square / scale ** 2


class SensorStress(_WallWindows):
    """Wall stresses S_j(t) on a tiling of each wall into square sensors (docs/physics.md §9,
    thesis eq. 3.36 with A_s the area of one sensor).

    Each wall's L_x × L_y face is cut into n_x × n_y squares of side a, n_x = ⌊L_x/a⌋,
    n_y = ⌊L_y/a⌋, starting at x = y = 0; the contacts in the remainder strips x ≥ n_x a or
    y ≥ n_y a are dropped. Sensor s = i_x n_y + i_y covers [i_x a, (i_x+1) a) × [i_y a, (i_y+1) a)
    and records

        S_j(s, k) = (1/(a² Δt)) Σ_{collisions on s in window k} m Δv_j           [Pa]

    The sensors are independent samples of one small transducer, so their signals can be pooled
    (:attr:`stress_star_pooled`) into one PDF (:class:`~granflow.analysis.signals.StressPDF`).
    What decides the shape of that PDF is the mean number of impacts per sensor per window,
    :attr:`impacts_per_window` = λ (:func:`expected_impacts`, :func:`sensor_area_for`).

    A signal analysis: ``compute`` takes an impulse record and replaces the result. The result
    holds W × n_sensors × K × 3 floats (2 walls, 676 sensors and 10⁴ windows: 0.3 GB).

    Parameters
    ----------
    sample_rate : float
        1/Δt [Hz].
    sensor_side : float
        a [m], the side of one square sensor (A_s = a²).
    wall_size : (L_x, L_y)
        The wall's extent [m]; contact points lie in [0, L_x) × [0, L_y).
    wall_velocity : sequence of float, optional
        u_w [m/s] indexed by the wall id: the sensors of wall w move with it, the contact
        x is taken as (x − u_w t) mod L_x (a transducer built into a moving wall). Default: the
        sensors are fixed in the box frame.
    sigma, density, shear_rate : float
        σ [m], ρ_s [kg/m³], γ [1/s] for S* = S/(ρ_s σ² γ²) (γ = 0: S* is nan).

    Attributes
    ----------
    n_x, n_y, n_sensors : int
    sensor_area : float
        A_s = a² [m²].
    sensor_area_star : float
        A_s/σ², the sensor in particle diameters squared.
    tiled_area : float
        n_sensors A_s [m²].
    sensor_bounds : ndarray, (n_sensors, 4)
        (x0, x1, y0, y1) of each sensor [m].

    Notes
    -----
    Results (W walls, n_sensors = n_s, K windows): ``walls`` (W,), ``window_edges`` (K+1,),
    ``times`` (K,), ``stress`` (W, n_s, K, 3) [Pa], ``counts`` (W, n_s, K), ``stress_star``
    (W, n_s, K, 3), ``stress_pooled`` and ``stress_star_pooled`` (W, n_s K, 3),
    ``stress_mean`` and ``stress_star_mean`` (W, 3), ``stress_var`` (W, 3) [Pa²],
    ``tiled_stress`` (W, K, 3) [Pa] (the tiled region as one sensor), ``impacts_per_window``
    (W,) = λ, ``impact_rate`` (W,) = ν [1/(m² s)].
    """

    def __init__(self, sample_rate: float, sensor_side: float, wall_size: Sequence[float],
                 wall_velocity: Sequence[float] | None = None, sigma: float = 1.0,
                 density: float = 1.0, shear_rate: float = 0.0):
        if sample_rate <= 0 or sensor_side <= 0:
            raise ValueError("sample_rate and sensor_side must be > 0")
        self.sample_rate = float(sample_rate)
        self.sensor_side = float(sensor_side)
        Lx, Ly = map(float, wall_size)
        self.wall_size = (Lx, Ly)
        # the tolerance keeps e.g. 0.3/0.1 = 2.9999999999999996 at three tiles
        self.n_x = int(np.floor(Lx / self.sensor_side * (1 + 1e-12)))
        self.n_y = int(np.floor(Ly / self.sensor_side * (1 + 1e-12)))
        if self.n_x < 1 or self.n_y < 1:
            raise ValueError(f"a sensor of side {sensor_side:g} m does not fit on a "
                             f"{Lx:g} × {Ly:g} m wall")
        self.wall_velocity = None if wall_velocity is None else tuple(map(float, wall_velocity))
        self.sigma = float(sigma)
        self.density = float(density)
        self.shear_rate = float(shear_rate)

    @property
    def n_sensors(self) -> int:
        """n_x n_y."""
        return self.n_x * self.n_y

    @property
    def sensor_area(self) -> float:
        """A_s = a² [m²]."""
        return self.sensor_side ** 2

    @property
    def sensor_area_star(self) -> float:
        """A_s/σ²."""
        return self.sensor_area / self.sigma ** 2

    @property
    def tiled_area(self) -> float:
        """n_sensors A_s [m²]: the part of the wall that is measured."""
        return self.n_sensors * self.sensor_area

    @property
    def sensor_bounds(self) -> np.ndarray:
        """(x0, x1, y0, y1) of each sensor, (n_sensors, 4) [m]."""
        a = self.sensor_side
        ix, iy = np.divmod(np.arange(self.n_sensors), self.n_y)
        return np.column_stack([ix * a, (ix + 1) * a, iy * a, (iy + 1) * a])

    def compute(self, record: np.ndarray | None = None, t_start: float | None = None,
                t_end: float | None = None, *, time: ArrayLike | None = None,
                wall: ArrayLike | None = None, impulse: ArrayLike | None = None,
                x: ArrayLike | None = None, y: ArrayLike | None = None,
                walls: Sequence[int] | None = None) -> SensorStress:
        """Bin an impulse record by sensor and window (replacing the previous result);
        returns self.

        Parameters
        ----------
        record : ndarray of IMPULSE_DTYPE, optional
            The collisions; or give ``time``, ``wall``, ``impulse``, ``x``, ``y`` arrays.
        t_start, t_end : float, optional
            As for :meth:`WallStress.compute`: the whole windows in [t_start, t_end) [s].
        time, wall, impulse, x, y : array_like, optional
            (n,) [s], (n,) int, (n, 3) [kg m/s], (n,) [m], (n,) [m].
        walls : sequence of int, optional
            The walls reported (default: those in the record).
        """
        if record is None and (x is None or y is None):
            raise ValueError("SensorStress needs the contact points x and y")
        tt, ww, JJ, xx, yy = _unpack(record, time, wall, impulse, x, y)
        edges, k, sel = _windows(tt, t_start, t_end, self.sample_rate)
        K = len(edges) - 1
        wall_ids = np.unique(ww) if walls is None else np.asarray(walls, np.int64)
        if self.wall_velocity is not None:
            u = np.asarray(self.wall_velocity)[ww]
            xx = np.mod(xx - u * tt, self.wall_size[0])
        ix = np.floor(xx / self.sensor_side).astype(np.int64)
        iy = np.floor(yy / self.sensor_side).astype(np.int64)
        sel &= (ix >= 0) & (ix < self.n_x) & (iy >= 0) & (iy < self.n_y)
        flat = (ix * self.n_y + iy) * K + k
        ns = self.n_sensors
        S = np.zeros((len(wall_ids), ns, K, 3))
        C = np.zeros((len(wall_ids), ns, K))
        for a, w in enumerate(wall_ids):
            m = sel & (ww == w)
            for j in range(3):
                S[a, :, :, j] = np.bincount(flat[m], weights=JJ[m, j],
                                            minlength=ns * K).reshape(ns, K)
            C[a] = np.bincount(flat[m], minlength=ns * K).reshape(ns, K)
        S /= self.sensor_area / self.sample_rate
        self._res = {"walls": wall_ids, "edges": edges, "S": S, "C": C}
        return self

    @result
    def stress(self) -> np.ndarray:
        """S_j per wall, sensor and window, (W, n_sensors, K, 3) [Pa] (thesis eq. 3.36)."""
        return self._out["S"]

    @result
    def counts(self) -> np.ndarray:
        """Impacts per wall, sensor and window, (W, n_sensors, K)."""
        return self._out["C"]

    @result
    def stress_star(self) -> np.ndarray:
        """S*_j = S_j/(ρ_s σ² γ²), (W, n_sensors, K, 3) (thesis eq. 3.37)."""
        if not self.shear_rate:
            return np.full(self.stress.shape, np.nan)
        return self.stress / self._scale

    @result
    def stress_pooled(self) -> np.ndarray:
        """All sensors' samples of each wall in one series, (W, n_sensors K, 3) [Pa]."""
        S = self.stress
        return S.reshape(S.shape[0], -1, 3)

    @result
    def stress_star_pooled(self) -> np.ndarray:
        """Pooled S*_j, (W, n_sensors K, 3): e.g. ``StressPDF().compute(p[w, :, 2])``."""
        S = self.stress_star
        return S.reshape(S.shape[0], -1, 3)

    @result
    def stress_mean(self) -> np.ndarray:
        """Mean over sensors and windows, (W, 3) [Pa]."""
        return self.stress.mean(axis=(1, 2))

    @result
    def stress_star_mean(self) -> np.ndarray:
        """Mean S*_j over sensors and windows, (W, 3)."""
        return self.stress_star.mean(axis=(1, 2))

    @result
    def stress_var(self) -> np.ndarray:
        """Variance of the pooled samples (ddof = 0), (W, 3) [Pa²]; compare
        :func:`compound_poisson_moments`.
        """
        return self.stress_pooled.var(axis=1)

    @result
    def tiled_stress(self) -> np.ndarray:
        """The tiled region read as one sensor, (W, K, 3) [Pa]: the mean over sensors (they
        have equal areas), Σ m Δv_j / (n_sensors A_s Δt).
        """
        return self.stress.mean(axis=1)

    @result
    def impacts_per_window(self) -> np.ndarray:
        """λ: mean impacts per sensor per window, (W,)."""
        return self.counts.mean(axis=(1, 2))

    @result
    def impact_rate(self) -> np.ndarray:
        """ν: impacts per unit area and time on the tiled region, (W,) [1/(m² s)]."""
        return self.impacts_per_window * self.sample_rate / self.sensor_area
