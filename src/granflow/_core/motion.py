"""Motion between events: free flight of the delayed states.

Particle i's stored ``r[i], v[i]`` are its state at ``t_last[i]``. Between events it moves on a
straight line, r(t) = r + v (t - t_last), with constant v and ω (SPEC §3.1).
"""
from .options import njit


@njit
def position_at(p, i, t):
    """Position of particle ``i`` at time ``t`` as a tuple (x, y, z), without changing state."""
    dt = t - p.t_last[i]
    return (p.r[i, 0] + p.v[i, 0] * dt, p.r[i, 1] + p.v[i, 1] * dt, p.r[i, 2] + p.v[i, 2] * dt)


@njit
def state_at(hot, j, t):
    """(x, y, z, vx, vy, vz) of particle j at time t from its packed record (free flight).

    Used by the contact searches, which read it for every neighbour."""
    dt = t - hot[j, 6]
    vx = hot[j, 3]
    vy = hot[j, 4]
    vz = hot[j, 5]
    return hot[j, 0] + vx * dt, hot[j, 1] + vy * dt, hot[j, 2] + vz * dt, vx, vy, vz


@njit
def stream(p, i, t):
    """Bring particle ``i``'s stored state up to time ``t`` (t ≥ t_last[i])."""
    dt = t - p.t_last[i]
    if dt != 0.0:
        p.r[i, 0] += p.v[i, 0] * dt
        p.r[i, 1] += p.v[i, 1] * dt
        p.r[i, 2] += p.v[i, 2] * dt
        p.t_last[i] = t


@njit
def stream_all(p, t):
    """Bring every particle to time ``t`` (used for sampling and checkpoints)."""
    for i in range(p.r.shape[0]):
        stream(p, i, t)
