"""What one evaluation of a study depends on, typed: the evaluator, the machine, the surrogate's pendulum,
the CFD runs' settings, the drive limits a curve must keep and the operating envelope.

``StudySettings.evaluation()`` builds it once and a rule passes it as ``params``; ``new_evaluator()``
builds the evaluator it describes.  ``as_dict`` / ``from_dict``: the same as plain data.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

from ..evaluators import CFDEvaluator, CFDSettings, SurrogateEvaluator
from ..foam.geometry import BottleGeometry
from ..optimize.drive import DriveLimits
from ..physics.motion import MotionParams
from ..physics.pendulum import PendulumParams
from .envelope import OperatingPoint
from .speedup import shifted_motion

__all__ = ["Evaluation"]


class Evaluation(NamedTuple):
    """One study's evaluations.

    evaluator: ``surrogate`` or ``cfd``.
    t_r: start of the residual window of H2, s.
    motion, pendulum: the machine and the surrogate's pendulum.
    cfd: the CFD runs' settings (None for the surrogate).
    drive: the limits a curve must keep to be run (inactive: none).
    envelope: the operating points (empty: the design point alone); ``bottles``: the envelope's bottles
    by name, for the points that name one (None: none).

    A ``NamedTuple``: a rule's ``params`` that Snakemake compares between runs by its repr.
    """

    evaluator: str
    t_r: float
    motion: MotionParams
    pendulum: PendulumParams
    cfd: CFDSettings | None = None
    drive: DriveLimits = DriveLimits()
    envelope: tuple[OperatingPoint, ...] = ()
    bottles: dict[str, BottleGeometry] | None = None

    def as_dict(self) -> dict:
        """Plain data (a rule's ``params``, which Snakemake compares between runs); ``from_dict`` gives it back."""
        return {
            "evaluator": self.evaluator,
            "t_r": self.t_r,
            "motion": self.motion.as_dict(),
            "pendulum": self.pendulum.as_dict(),
            "cfd": None if self.cfd is None else self.cfd.as_dict(),
            "drive": self.drive.as_dict(),
            "envelope": [p.as_dict() for p in self.envelope],
            "bottles": {name: b.as_dict() for name, b in (self.bottles or {}).items()},
        }

    @classmethod
    def from_dict(cls, data: dict) -> Evaluation:
        """The evaluation of ``as_dict``'s plain data."""
        return cls(
            evaluator=data["evaluator"],
            t_r=data["t_r"],
            motion=MotionParams(**data["motion"]),
            pendulum=PendulumParams(**data["pendulum"]),
            cfd=None if data["cfd"] is None else CFDSettings.from_dict(data["cfd"]),
            drive=DriveLimits.from_dict(data["drive"]),
            envelope=tuple(OperatingPoint(**p) for p in data["envelope"]),
            bottles={name: BottleGeometry.from_dict(b) for name, b in data["bottles"].items()} or None,
        )

    @property
    def units(self) -> str:
        """The unit of H1 and H2: m (CFD) or rad (the surrogate's pendulum angle)."""
        return "m" if self.evaluator == "cfd" else "rad"

    def new_evaluator(self):
        """The evaluator this describes (``SurrogateEvaluator`` or ``CFDEvaluator``)."""
        if self.evaluator == "surrogate":
            return SurrogateEvaluator(self.motion, self.pendulum, self.t_r)
        return CFDEvaluator(self.cfd)

    def as_surrogate(self) -> Evaluation:
        """The same evaluation on the surrogate's pendulum."""
        return self._replace(evaluator="surrogate")

    def at_point(self, point: OperatingPoint) -> Evaluation:
        """This evaluation at one operating point: the motion and t_r shifted to its index time, the CFD
        bottle the point's (``bottles[point.bottle]``), filled to its rest level; no envelope."""
        motion, t_r = shifted_motion(self.motion, self.t_r, point.t_f_scale * self.motion.t_f)
        cfd = self.cfd
        if cfd is not None:
            geometry = cfd.geometry if point.bottle is None else self.bottles[point.bottle]
            if point.rest_level is not None:
                geometry = BottleGeometry.from_dict({**geometry.as_dict(), "rest_level": point.rest_level})
            cfd = replace(cfd, motion=motion, t_r=t_r, geometry=geometry)
        return self._replace(motion=motion, t_r=t_r, cfd=cfd, envelope=())
