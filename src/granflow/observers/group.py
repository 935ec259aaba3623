"""Several observers in the Simulation's one observer slot.

``ObserverGroup(primary, **extras)`` forwards ``start``, ``on_events`` and ``on_sample`` to the
primary observer (the ThermoObserver) and to every extra, in that order; any other attribute
(``summary``, ``temperature``, ``peculiar``, ...) comes from the primary. ``state_dict()`` is the
primary's dict with one added key ``"_extras"`` = {name: extra.state_dict()}; ``load_state_dict``
accepts such a dict, or a plain primary dict (an older checkpoint: extras keep their state).
"""
from __future__ import annotations


class ObserverGroup:
    def __init__(self, primary, **extras):
        self.primary = primary
        self.extras = dict(extras)

    def __getattr__(self, name):
        # only called when normal lookup fails
        if name in ("primary", "extras"):
            raise AttributeError(name)
        return getattr(self.primary, name)

    def _all(self):
        return [self.primary, *self.extras.values()]

    def start(self, t):
        for o in self._all():
            if hasattr(o, "start"):
                o.start(t)

    def on_events(self, buf, n):
        for o in self._all():
            o.on_events(buf, n)

    def on_sample(self, t, r, v, omega, energy):
        for o in self._all():
            o.on_sample(t, r, v, omega, energy)

    def state_dict(self) -> dict:
        d = dict(self.primary.state_dict())
        d["_extras"] = {k: o.state_dict() for k, o in self.extras.items()}
        return d

    def load_state_dict(self, d: dict) -> None:
        d = dict(d)
        extras = d.pop("_extras", {})
        self.primary.load_state_dict(d)
        for k, sd in extras.items():
            if k in self.extras:
                self.extras[k].load_state_dict(sd)
