"""Simulation results: a plain record with named fields, saved atomically to ``.npz``."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..base.files import json_default, write_atomic, write_json_atomic

__all__ = ["Result", "write_atomic", "write_json_atomic"]


@dataclass
class Result:
    """The outcome of :func:`mbs.simulate`, in the manner of ``scipy.integrate.solve_ivp``.

    Fields: ``t`` (nt,) [s]; ``q`` (nt, nq) positions; ``qd`` (nt, nv) velocities; ``qdd``
    (nt, nv) accelerations; ``coord_names`` (nq) and ``velocity_names`` (nv); ``reactions``
    (nt, nP) the generalized forces imposing the prescribed coordinates ``reaction_names``
    (Eq. 13); ``sensors`` (name → (nt, ...) array); ``meta`` (model, parameters, counters);
    ``status`` (0 finished, 1 interrupted, −1 failed), ``message``, ``success``; counters
    ``nfev``, ``nsteps``, ``nrejected``; ``wall_time`` [s].
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    coord_names: list
    velocity_names: list
    reactions: np.ndarray
    reaction_names: list
    sensors: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    status: int = 0
    message: str = "The solver successfully reached the end of the integration interval."
    nfev: int = 0
    nsteps: int = 0
    nrejected: int = 0
    wall_time: float = 0.0

    @property
    def success(self) -> bool:
        return self.status == 0

    def coord(self, name: str, derivative: int = 0) -> np.ndarray:
        """Time history of coordinate ``name``: derivative 0 (position), 1 (rate), 2 (acc.)."""
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        names = self.coord_names if derivative == 0 else self.velocity_names
        if name not in names:
            kind = "coordinate" if derivative == 0 else "velocity coordinate"
            raise KeyError(f"Invalid {kind} name {name!r}. Valid names: {list(names)}")
        k = list(names).index(name)
        return (self.q, self.qd, self.qdd)[derivative][:, k]

    def reaction(self, name: str) -> np.ndarray:
        """Generalized force [N or N·m] that imposes prescribed coordinate ``name`` (Eq. 13)."""
        if name not in self.reaction_names:
            raise KeyError(f"Invalid prescribed coordinate {name!r}. "
                           f"Valid names: {list(self.reaction_names)}")
        return self.reactions[:, list(self.reaction_names).index(name)]

    def save(self, path: str | os.PathLike) -> Path:
        """Write ``.npz`` with arrays t, q, qd, qdd, coord_names, velocity_names, reactions,
        reaction_names, ``sensor.<name>`` arrays and a JSON ``meta`` record (atomically)."""
        arrays = {
            "t": self.t, "q": self.q, "qd": self.qd, "qdd": self.qdd,
            "coord_names": np.array(self.coord_names, dtype=str),
            "velocity_names": np.array(self.velocity_names, dtype=str),
            "reactions": self.reactions,
            "reaction_names": np.array(self.reaction_names, dtype=str),
        }
        for k, v in self.sensors.items():
            arrays[f"sensor.{k}"] = np.asarray(v)
        info = {
            "meta": self.meta, "status": self.status, "message": self.message,
            "nfev": self.nfev, "nsteps": self.nsteps, "nrejected": self.nrejected,
            "wall_time": self.wall_time,
        }
        arrays["meta"] = np.array(json.dumps(info, default=json_default))
        return write_atomic(path, lambda f: np.savez_compressed(f, **arrays))

    @classmethod
    def load(cls, path: str | os.PathLike) -> Result:
        """Read a result written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as z:
            info = json.loads(str(z["meta"]))
            sensors = {k[len("sensor."):]: z[k] for k in z.files if k.startswith("sensor.")}
            return cls(
                t=z["t"], q=z["q"], qd=z["qd"], qdd=z["qdd"],
                coord_names=[str(s) for s in z["coord_names"]],
                velocity_names=[str(s) for s in z["velocity_names"]],
                reactions=z["reactions"],
                reaction_names=[str(s) for s in z["reaction_names"]],
                sensors=sensors, meta=info["meta"], status=info["status"],
                message=info["message"], nfev=info["nfev"], nsteps=info["nsteps"],
                nrejected=info["nrejected"], wall_time=info["wall_time"],
            )

    def __repr__(self) -> str:
        return (f"Result(status={self.status}, message={self.message!r}, nt={self.t.size}, "
                f"t_end={self.t[-1] if self.t.size else None}, nfev={self.nfev})")
