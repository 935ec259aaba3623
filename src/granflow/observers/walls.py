"""Wall observables of a bounded shear cell: stresses, slip, the loaded wall's gap.

Every collision of a particle with a wall (a hemisphere, or the plate) arrives in the event
buffer with the impulse J received by the wall slot. Over the production time Δt and the wall
area A the mean stress on wall w is (docs/physics.md §9, thesis eq. 3.36)

    S_w = (1/(A Δt)) Σ_{collisions with w} J          [Pa],  S* = S/(ρ_s σ² γ²)   (3.37)

reported as a compressive normal stress (top: +S_z, bottom: -S_z) and as the shear stress
S_x. For the momentum balance the normal stress is also measured inside the flow, by the method
of planes on a plane z0 a few diameters from each wall (Todd, Evans & Daivis, Phys. Rev. E 52,
1627 (1995)): the collisional part is the z impulse carried across the plane by the collisions
whose two centres lie on either side of it, the kinetic part n m ⟨C_z²⟩ of the centres within
σ/4 of it,

    P_zz(z0) = (1/(A Δt)) Σ_{collisions across z0} J_z sign(k_z) + ⟨Σ_{|z_i - z0| < σ/4} m v_z²⟩/(A σ/2)

and without gravity it equals the walls' normal stress in a steady state. In a mixture the two
centres of a collision lie a_i and a_j from the contact point along k and the kinetic part weighs
each sphere by its own mass m_i (σ stays the number-mean diameter of the planes' offset and width).
The slip velocity of a wall is the mean x velocity of the particles whose centres lie within one
diameter of its plate, minus the wall's velocity.

The granular temperature about the local flow, ``T_local``: the gap is cut into slabs about one
diameter thick; in each slab v_x is measured from its least-squares line in z and v_y, v_z from
their slab means (so neither the flow profile nor its gradient across a slab, (γΔz)²/12, counts
as temperature), and the squares are summed over the slabs with n - 2 and n - 1 degrees of
freedom. The plain ``T`` of the summary is about the global mean velocity and holds the flow
profile. The per-collision records
(time, wall, impulse on the particle, contact x, y) are handed to the writer for
``/wall_impulses`` in run.h5, the input of :class:`granflow.analysis.WallStress`.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from ..analysis.profiles import local_temperature
from ..analysis.wall_stress import impulse_record
from .base import Observer


class WallObserver(Observer):
    """Parameters: N particles (slots below N; wall slots from N on, top wall from
    ``top_first``), plate area ``area`` [m²], σ [m], ρ_s [kg/m³], apparent γ [1/s], wall
    velocities (u_bottom, u_top) [m/s], and ``plates()`` → current plate heights (2,).
    """

    name = "walls"

    FIELDS = ("active", "t_start", "t_end", "n_samples", "sum_gap")
    ARRAYS = ("sum_J", "count", "sum_slip", "n_slip", "plane_coll", "plane_kin", "sum_T_local")
    #: distance of the stress planes from the plates, in diameters
    PLANE_OFFSET = 4.0

    def __init__(self, N, top_first, area, sigma, density, shear_rate, wall_velocities, plates,
                 mass=1.0, masses=None, radius=None):
        self.N = N
        self.top_first = top_first
        self.area = area
        self.sigma = sigma
        self.density = density
        self.shear_rate = shear_rate
        self.u = np.asarray(wall_velocities, float)
        self.plates = plates
        self.mass = mass
        #: a mixture's (N,) masses [kg] by particle and radii [m] by engine slot (a live view),
        #: or None (one species: ``mass`` and σ/2)
        self.masses = None if masses is None else np.asarray(masses, float)
        self.radius = radius
        self.pending = []
        self.reset()

    @classmethod
    def from_case(cls, case, run) -> WallObserver | None:
        """Walled runs; the plate heights and the top wall's first slot come from the engine."""
        if not case.walled:
            return None
        from ..box import plate_heights

        engine = run.engine
        return cls(case.N, int(engine.box.wall_first[1]), case.L[0] * case.L[1], case.sigma,
                   case.particles.density, case.apparent_shear_rate, case.wall_velocities,
                   plates=lambda: plate_heights(engine.box, engine.time), mass=case.mass,
                   **(dict(masses=case.masses(), radius=engine.p.radius) if case.sized
                      else {}))

    def reset(self):
        """Zero every accumulator (impulse sums, counts, slip, plane stresses, gap, T_local)."""
        self.active = 0.0
        self.t_start = 0.0
        self.t_end = 0.0
        self.n_samples = 0.0
        self.sum_gap = 0.0
        self.sum_J = np.zeros((2, 3))
        self.count = np.zeros(2)
        self.sum_slip = np.zeros(2)
        self.n_slip = np.zeros(2)
        self.plane_coll = np.zeros(2)
        self.plane_kin = np.zeros(2)
        self.sum_T_local = np.zeros(3)

    def start(self, t):
        """Begin accumulating at time ``t`` [s] (the start of production)."""
        self.reset()
        self.active = 1.0
        self.t_start = t
        self.t_end = t

    def on_events(self, buf, n):
        """Add the first ``n`` buffer records: the impulse J [N s] each wall receives and its
        collision count, the particle–wall records for ``/wall_impulses``, and the z impulse
        carried across each stress plane by pair collisions (method of planes).
        """
        if not self.active or n == 0:
            return
        j = buf.j[:n]
        hit = j >= self.N
        self._planes(buf, n, (j >= 0) & ~hit)
        if not hit.any():
            return
        wall = (j[hit] >= self.top_first).astype(np.int64)
        J = buf.impulse[:n][hit]
        for w in range(2):
            sel = wall == w
            self.sum_J[w] += J[sel].sum(axis=0)
            self.count[w] += int(sel.sum())
        pos = buf.position[:n][hit]
        self.pending.append(impulse_record(buf.time[:n][hit], wall, -J, pos[:, 0], pos[:, 1]))

    def plane_heights(self):
        """Heights of the two stress planes now [m]: ``PLANE_OFFSET`` diameters above the bottom
        plate and below the top plate.
        """
        zb, zt = self.plates()
        return zb + self.PLANE_OFFSET * self.sigma, zt - self.PLANE_OFFSET * self.sigma

    def _planes(self, buf, n, pair):
        k_z = buf.normal[:n, 2][pair]
        zc = buf.position[:n, 2][pair]
        J_z = buf.impulse[:n, 2][pair]
        if self.radius is None:
            below = above = 0.5 * self.sigma * k_z
        else:  # the contact point is a_i from centre i and a_j from centre j along k
            below = self.radius[buf.i[:n][pair]] * k_z
            above = self.radius[buf.j[:n][pair]] * k_z
        lo = np.minimum(zc - below, zc + above)
        hi = np.maximum(zc - below, zc + above)
        for w, z0 in enumerate(self.plane_heights()):
            across = (lo < z0) & (hi > z0)
            self.plane_coll[w] += float(np.sum(J_z[across] * np.sign(k_z[across])))

    def drain(self) -> np.ndarray | None:
        """The collision records gathered since the last call (IMPULSE_DTYPE), or None."""
        if not self.pending:
            return None
        out = np.concatenate(self.pending)
        self.pending = []
        return out

    def records(self) -> dict[str, np.ndarray]:
        """``wall_impulses``: the particle–wall collisions since the last call."""
        rec = self.drain()
        return {} if rec is None else {"wall_impulses": rec}

    def on_sample(self, frame):
        """Add one sample: the gap [m], the kinetic part m v_z² near each stress plane, the slip
        velocity of the particles within σ of each plate [m/s], and the local temperature
        (:func:`granflow.analysis.profiles.local_temperature`, (3,) [m²/s²]).
        """
        if not self.active:
            return
        t, r, v = frame.time, frame.positions, frame.velocities
        self.t_end = t
        zb, zt = self.plates()
        self.n_samples += 1
        self.sum_gap += zt - zb
        for w, z0 in enumerate(self.plane_heights()):
            near = np.abs(r[:, 2] - z0) < 0.25 * self.sigma
            if self.masses is None:
                self.plane_kin[w] += self.mass * float(np.sum(v[near, 2] ** 2))
            else:
                self.plane_kin[w] += float(np.sum(self.masses[near] * v[near, 2] ** 2))
        for w, near in enumerate((r[:, 2] < zb + self.sigma, r[:, 2] > zt - self.sigma)):
            if near.any():
                self.sum_slip[w] += float(np.mean(v[near, 0]) - self.u[w])
                self.n_slip[w] += 1
        self.sum_T_local += local_temperature(r[:, 2], v, zb, zt, self.sigma)

    def summary(self, so_far: dict | None = None) -> dict:
        """Wall stresses (docs/physics.md §9), slip, gap, local temperature, plane stresses."""
        dt = self.t_end - self.t_start
        out: dict[str, Any] = {"wall_collisions_bottom": int(self.count[0]),
               "wall_collisions_top": int(self.count[1])}
        if dt <= 0 or self.n_samples == 0:
            return out
        S = self.sum_J / (self.area * dt)
        out["wall_stress_top"] = S[1].tolist()
        out["wall_stress_bottom"] = S[0].tolist()
        scale = self.density * self.sigma ** 2 * self.shear_rate ** 2
        if scale > 0:
            out["wall_stress_top_star"] = float(S[1, 2] / scale)
            out["wall_stress_bottom_star"] = float(-S[0, 2] / scale)
            out["wall_shear_top_star"] = float(S[1, 0] / scale)
            out["wall_shear_bottom_star"] = float(S[0, 0] / scale)
        out["slip_velocity_bottom"] = (float(self.sum_slip[0] / self.n_slip[0])
                                       if self.n_slip[0] else None)
        out["slip_velocity_top"] = (float(self.sum_slip[1] / self.n_slip[1])
                                    if self.n_slip[1] else None)
        out["mean_gap"] = float(self.sum_gap / self.n_samples)
        T_local = self.sum_T_local / self.n_samples
        out["T_local"] = float(T_local.mean())
        out["T_local_x"], out["T_local_y"], out["T_local_z"] = (float(x) for x in T_local)
        if self.shear_rate:
            out["T_local_star"] = float(T_local.mean() / (self.sigma * self.shear_rate) ** 2)
        kinetic = self.plane_kin / self.n_samples / (self.area * 0.5 * self.sigma)
        plane = self.plane_coll / (self.area * dt) + kinetic
        out["plane_stress_bottom"] = float(plane[0])
        out["plane_stress_top"] = float(plane[1])
        out["plane_stress_kinetic_share"] = (kinetic / plane).tolist()
        return out

    def state_dict(self) -> dict:
        """The accumulators of :attr:`FIELDS` and :attr:`ARRAYS`, JSON-serialisable."""
        d = {name: float(getattr(self, name)) for name in self.FIELDS}
        for name in self.ARRAYS:
            d[name] = getattr(self, name).tolist()
        return d

    def load_state(self, d: dict) -> None:
        """Restore the state written by :meth:`state_dict`."""
        for name in self.FIELDS:
            setattr(self, name, d[name])
        for name in self.ARRAYS:
            if name in d:  # sum_T_local: absent from checkpoints written before it existed
                setattr(self, name, np.asarray(d[name], float))
