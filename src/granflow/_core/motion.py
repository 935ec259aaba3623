"""Motion between events: free flight, or flight under a constant vertical acceleration.

Particle i's stored ``r[i], v[i]`` are its state at ``t_last[i]``. Between events it moves on

    r(t) = r + v Δ + a Δ²/2,   v(t) = v + a Δ,   Δ = t - t_last,   ω constant   (docs/physics.md §3.1–3.2)

with a = a_z ẑ. Mobile particles (inv_mass > 0) feel gravity ``box.gravity``; a wall hemisphere
moves with its plate, whose a_z is 0 unless the top wall is loaded (``box.wall``). With
a_z = 0 the formulas add exact zeros, so free flight is reproduced bit for bit.
"""
from . import codes
from .options import njit


@njit
def acceleration_z(box, j, inv_mass):
    """Vertical acceleration of slot ``j`` (inverse mass ``inv_mass``) [m/s²]."""
    if inv_mass != 0.0:
        return box.gravity
    if box.walls == 0:
        return 0.0
    w = 0 if j < box.wall_first[1] else 1
    return box.wall[w, codes.W_AZ]


@njit(hot=True)
def free_flight_at(hot, j, t):
    """(x, y, z, vx, vy, vz) of slot j at time t in free flight (a_z = 0), from its packed record.

    :func:`state_at` with ``az = 0`` gives the same numbers (its a_z terms add exact zeros for
    finite times), but without fast-math LLVM cannot drop those terms: the contact walks of free
    flight read every member through this one.
    """
    dt = t - hot[j, 6]
    vx = hot[j, 3]
    vy = hot[j, 4]
    vz = hot[j, 5]
    return hot[j, 0] + vx * dt, hot[j, 1] + vy * dt, hot[j, 2] + vz * dt, vx, vy, vz


@njit
def state_at(hot, j, t, az):
    """(x, y, z, vx, vy, vz) of particle j at time t from its packed record, given its a_z.

    Used by the contact searches, which read it for every neighbour.
    """
    dt = t - hot[j, 6]
    vx = hot[j, 3]
    vy = hot[j, 4]
    vz = hot[j, 5]
    return (hot[j, 0] + vx * dt, hot[j, 1] + vy * dt, hot[j, 2] + (vz + 0.5 * az * dt) * dt,
            vx, vy, vz + az * dt)


@njit
def stream(p, box, i, t):
    """Bring particle ``i``'s stored state up to time ``t`` (t ≥ t_last[i])."""
    dt = t - p.t_last[i]
    if dt != 0.0:
        az = acceleration_z(box, i, p.inv_mass[i])
        p.r[i, 0] += p.v[i, 0] * dt
        p.r[i, 1] += p.v[i, 1] * dt
        p.r[i, 2] += (p.v[i, 2] + 0.5 * az * dt) * dt
        p.v[i, 2] += az * dt
        p.t_last[i] = t


@njit
def stream_all(p, box, t):
    """Bring every particle to time ``t`` (used for sampling and checkpoints)."""
    for i in range(p.r.shape[0]):
        stream(p, box, i, t)


@njit
def plate_z(box, w, t):
    """(z, v_z) of plate ``w`` (0 bottom, 1 top) at time t."""
    dt = t - box.wall[w, codes.W_T]
    vz = box.wall[w, codes.W_VZ]
    az = box.wall[w, codes.W_AZ]
    return box.wall[w, codes.W_Z] + (vz + 0.5 * az * dt) * dt, vz + az * dt
