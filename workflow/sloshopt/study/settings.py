"""Typed, immutable settings of the config's sections, each built once from the validated config.

Each section's fields are the section's fields in ``workflow/schemas/config.schema.yaml`` (names,
defaults and units there); ``from_dict`` builds it from the section as the schema's validation
leaves it (defaults filled in) and ``as_dict`` gives the section back as plain data
(``from_dict(s.as_dict()) == s``).

A rule passes the settings it reads as ``params``.  Snakemake compares a param between runs only
when it is a builtin value (by its ``repr``), so a section a rule passes is a ``typing.NamedTuple``
(a tuple, whose repr spells out every field): a changed setting reruns the steps that read it.  The
two sections no rule passes whole (``cfd``, ``envelope``) are frozen dataclasses.
"""

from __future__ import annotations

import difflib
from dataclasses import asdict, dataclass, fields, is_dataclass
from pathlib import Path
from typing import Any, NamedTuple

from ..evaluators.store import store_dir

__all__ = [
    "Section",
    "CFDSection",
    "ResourceSettings",
    "ScreeningSettings",
    "ConfirmSettings",
    "SurrogateSeedSettings",
    "SpeedupSettings",
    "EnvelopeSettings",
    "StoreSettings",
]


def _from_dict(cls, data: dict[str, Any]):
    """A section from plain data (lists become tuples); ValueError naming an unknown field."""
    names = [f.name for f in fields(cls)] if is_dataclass(cls) else list(cls._fields)
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise ValueError(f"unknown field(s) {', '.join(unknown)}; allowed: {', '.join(sorted(names))}")
    return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in data.items()})


def _as_dict(section) -> dict[str, Any]:
    """A section as plain data (tuples become lists)."""
    data = asdict(section) if is_dataclass(section) else section._asdict()
    return {k: list(v) if isinstance(v, tuple) else v for k, v in data.items()}


class Section:
    """Plain data in and out for a dataclass section: ``from_dict`` and ``as_dict``."""

    from_dict = classmethod(_from_dict)
    as_dict = _as_dict


STUDY_CFD_FIELDS = ("motion", "t_r", "threads")
"""``CFDSettings`` fields a study sets itself (its machine, t_r, ``resources.threads``), never its ``cfd`` section."""


def _unknown_field(name: str, allowed: list[str]) -> str:
    """``name``, with where a study sets it or the allowed field it is closest to."""
    if name in STUDY_CFD_FIELDS:
        return f"{name} (set by the study: its machine, t_r and resources.threads)"
    close = difflib.get_close_matches(name, [*allowed, *STUDY_CFD_FIELDS], n=1)
    hint = close and (f"resources.{close[0]}" if close[0] == "threads" else close[0])
    return f"{name} (did you mean {hint}?)" if close else name


@dataclass(frozen=True)
class CFDSection(Section):
    """The ``cfd`` section: the ``CFDSettings`` fields a study config may set (None: not given, the
    study's default). ``geometry`` is the bottle's config data (``foam.geometry.BottleGeometry.from_dict``);
    the section is checked as a whole when ``StudySettings.cfd_settings`` builds the runs' settings."""

    mesh: str | dict | None = None
    geometry: dict | None = None
    wall_limit_s: float | None = None
    keep_time_dirs: bool | None = None
    write_interval: float | None = None
    work_dir: str | Path | None = None
    sample_interval: float | None = None
    table_dt: float | None = None
    drive: str | None = None
    liquid: str | dict | None = None

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CFDSection:
        allowed = [f.name for f in fields(cls)]
        unknown = sorted(set(data) - set(allowed))
        if unknown:
            raise ValueError(
                f"unknown CFD setting(s): {'; '.join(_unknown_field(k, allowed) for k in unknown)}; "
                f"allowed: {', '.join(allowed)}"
            )
        return cls(**data)

    def as_dict(self) -> dict[str, Any]:
        """The fields given, as the config gives them."""
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}


class ResourceSettings(NamedTuple):
    """What each CFD job asks for (``resources``): MPI ranks, memory (MB), wall time (minutes), retries."""

    from_dict = classmethod(_from_dict)
    as_dict = _as_dict

    threads: int = 1
    mem_mb: int = 2000
    runtime: int = 60
    retries: int = 1

    @property
    def wall_limit_s(self) -> float:
        """The default wall limit of one CFD run: 90 % of the job's ``runtime``, s."""
        return 0.9 * 60 * self.runtime


class ScreeningSettings(NamedTuple):
    """The screened mode's pre-screening (``screening``): evaluations per generation, the pool they are
    picked from, the share explored at random, the optimism ``kappa`` (log units), the results the model
    needs, the features' damping ratio, the focus share, whether the features' mode is fitted, and the
    size of the model's in-silico search that adds to the pool (``optimize.proposal``; 0 generations: none)."""

    from_dict = classmethod(_from_dict)
    as_dict = _as_dict

    evaluations: int = 16
    pool: int = 128
    explore: float = 0.125
    kappa: float = 1.0
    min_results: int = 8
    zeta: float = 0.02
    focus: float = 0.5
    fit_frequency: bool = True
    propose_generations: int = 0
    propose_population: int = 32

    @property
    def explore_count(self) -> int:
        """Evaluations per generation picked at random from the pool."""
        return int(round(self.explore * self.evaluations))


class ConfirmSettings(NamedTuple):
    """The confirmation (``confirm``): its mesh (``none``: no confirmation), the Pareto curves confirmed,
    the time-step ratio of the second run and the scheme's order assumed for the extrapolation."""

    from_dict = classmethod(_from_dict)
    as_dict = _as_dict

    mesh: str = "none"
    count: int = 6
    step_ratio: float = 2
    step_order: float = 1


class SurrogateSeedSettings(NamedTuple):
    """The surrogate seed study (``surrogate_seeds``): seeds taken from its front (0: none), its size."""

    from_dict = classmethod(_from_dict)
    as_dict = _as_dict

    count: int = 0
    generations: int = 50
    population: int = 36


class SpeedupSettings(NamedTuple):
    """The report's speed-up search (``speedup``): its mesh (``loop``, a preset, or ``none``: no search)
    and the bracket's width at which it stops, as a fraction of t_f."""

    from_dict = classmethod(_from_dict)
    as_dict = _as_dict

    mesh: str = "loop"
    tolerance: float = 0.01

    @property
    def active(self) -> bool:
        return self.mesh != "none"


@dataclass(frozen=True)
class EnvelopeSettings(Section):
    """The operating envelope (``envelope``): index-time factors, rest levels (m), bottles by name (each a
    ``cfd.geometry`` section), how the points make one objective (``worst`` or ``worst_ratio``) and the
    standard curve the ratios are to (``reference``, read under ``worst_ratio`` only)."""

    t_f_scale: tuple[float, ...] = ()
    rest_level: tuple[float, ...] = ()
    bottles: dict[str, dict] | None = None
    aggregate: str = "worst"
    reference: str = "modified-sine"

    def __hash__(self) -> int:  # bottles is a dict: hash what identifies the section
        return hash(
            (self.t_f_scale, self.rest_level, tuple(sorted(self.bottles or {})), self.aggregate, self.reference)
        )

    @property
    def ratio(self) -> bool:
        """Whether the objectives are ratios to the reference curve at each point (``worst_ratio``)."""
        return self.aggregate == "worst_ratio"

    @property
    def active(self) -> bool:
        """Whether the section lists any operating point (else the design point alone)."""
        return bool(self.t_f_scale or self.rest_level or self.bottles)

    def as_dict(self) -> dict[str, Any]:
        """The section as the config gives it (an empty field left out; ``reference`` under ``worst_ratio``)."""
        out = {"t_f_scale": list(self.t_f_scale), "rest_level": list(self.rest_level), "bottles": self.bottles}
        return {
            **{k: v for k, v in out.items() if v},
            "aggregate": self.aggregate,
            **({"reference": self.reference} if self.ratio else {}),
        }


class StoreSettings(NamedTuple):
    """The store of CFD results (``store``, ``evaluators.store``): whether runs are taken from and kept in
    it, and its directory (None: ``$SLOSHOPT_STORE``, else the checkout's ``.sloshopt-store``)."""

    from_dict = classmethod(_from_dict)
    as_dict = _as_dict

    enabled: bool = True
    path: str | None = None

    @property
    def directory(self) -> Path | None:
        """The store's directory (None: no store)."""
        return store_dir(self.enabled, self.path)
