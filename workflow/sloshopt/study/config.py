"""Study configuration: JSON-schema validation with defaults, and the settings it yields."""

from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import NamedTuple

import jsonschema
import numpy as np
import yaml

from ..curves.standard import STANDARD_CURVES
from ..evaluators.cfd import CFDSettings
from ..foam.geometry import DEFAULT_BOTTLE, BottleGeometry
from ..foam.mesh import preset
from ..optimize.drive import LIMITS, DriveLimits
from ..optimize.features import FeatureSettings
from ..optimize.genetics import Operators
from ..optimize.optimum import OptimumError, OptimumRule, check_optimum_config
from ..physics.liquid import WATER, LiquidError, damping_ratio, liquid_from_config
from ..physics.motion import MotionParams
from ..physics.pendulum import PendulumParams
from .confirm import REFERENCE as CONFIRM_REFERENCE
from .envelope import drive_at_fastest, operating_points, point_feature_settings
from .evaluation import Evaluation
from .records import load_seeds, seed_index
from .settings import (
    CFDSection,
    ConfirmSettings,
    EnvelopeSettings,
    ResourceSettings,
    ScreeningSettings,
    SpeedupSettings,
    StoreSettings,
    SurrogateSeedSettings,
)
from .surrogate_seeds import SurrogateSeeding, tuned_pendulum

__all__ = ["ConfigError", "SCHEMA_PATH", "validate_config", "Breeding", "StudySettings", "step_rng"]

SPEEDUP_TYPICAL_PROBES = 7
"""Probes of a speed-up search that finds ~10-20 % at a 1 % tolerance (the design point, two steps
down, four bisections); the report runs the modified sine at each probe's t_f too."""

SCHEMA_PATH = Path(__file__).resolve().parents[2] / "schemas" / "config.schema.yaml"


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the field and the allowed range."""


def _load_schema(path: Path = SCHEMA_PATH) -> dict:
    return yaml.safe_load(path.read_text())


def _allowed(spec: dict) -> str:
    """Human-readable allowed range of a schema property."""
    if "enum" in spec:
        return "one of " + ", ".join(map(str, spec["enum"]))
    kind = spec.get("type", "value")
    lo = (
        ">= {}".format(spec["minimum"])
        if "minimum" in spec
        else "> {}".format(spec["exclusiveMinimum"])
        if "exclusiveMinimum" in spec
        else None
    )
    hi = (
        "<= {}".format(spec["maximum"])
        if "maximum" in spec
        else "< {}".format(spec["exclusiveMaximum"])
        if "exclusiveMaximum" in spec
        else None
    )
    bounds = " and ".join(b for b in (lo, hi) if b)
    if "pattern" in spec:
        bounds = f"matching {spec['pattern']}"
    if "propertyNames" in spec:
        bounds = (
            f"of {spec.get('minProperties', 0)} to {spec.get('maxProperties', 'any number of')} entries, "
            f"names matching {spec['propertyNames']['pattern']}"
        )
    return f"{kind} {bounds}".strip()


def _coerce(value, spec: dict):
    """Numbers and true/false that arrive as strings (Snakemake's --config passes them so) become numbers
    and booleans."""
    kind = spec.get("type")
    if isinstance(value, str) and kind in ("integer", "number"):
        try:
            number = float(value)
        except ValueError:
            return value
        return int(number) if kind == "integer" and number.is_integer() else number
    if isinstance(value, str) and kind == "boolean" and value.lower() in ("true", "false"):
        return value.lower() == "true"
    if isinstance(value, list) and "items" in spec:
        return [_coerce(v, spec["items"]) for v in value]
    if isinstance(value, dict) and "properties" in spec:
        return {k: _coerce(v, spec["properties"].get(k, {})) for k, v in value.items()}
    return value


def _fill_defaults(config: dict, schema: dict) -> dict:
    out = copy.deepcopy(config)
    for key, spec in schema.get("properties", {}).items():
        if key not in out and "default" in spec:
            out[key] = copy.deepcopy(spec["default"])
        if spec.get("type") == "object" and isinstance(out.get(key), dict) and "properties" in spec:
            out[key] = _fill_defaults(out[key], spec)
    return out


def _check_finite(value, path: str = "") -> None:
    """Reject NaN and infinite numbers anywhere in the config, naming the field."""
    if isinstance(value, dict):
        for key, item in value.items():
            _check_finite(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list):
        for k, item in enumerate(value):
            _check_finite(item, f"{path}[{k}]")
    elif isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"config field '{path}': got {value!r}, allowed: a finite number")


def _check_drive(config: dict) -> None:
    """A drive limit given both dimensionless and in the wheel's units: ConfigError naming both fields."""
    try:
        DriveLimits.from_config(config["drive"], config["theta_f"], config["t_f"])
    except ValueError as exc:
        raise ConfigError(f"config: {exc}") from None


def _check_finite_and_drive(config: dict) -> None:
    """What the schema cannot check: every number finite (``_check_finite``), each drive limit given one way."""
    _check_finite(config)
    _check_drive(config)


def validate_config(config: dict, schema_path: Path = SCHEMA_PATH) -> dict:
    """Return ``config`` with defaults filled in and ``mode: auto`` resolved (screened for the CFD
    evaluator, plain for the surrogate), or raise ConfigError on the first bad field."""
    schema = _load_schema(schema_path)
    if not isinstance(config, dict):
        raise ConfigError("the configuration must be a mapping of fields to values")
    full = _coerce(_fill_defaults(config, schema), schema)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(full), key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        err = errors[0]
        path = ".".join(map(str, err.absolute_path))
        if err.validator == "additionalProperties":
            known = sorted((schema if not path else schema["properties"][path]).get("properties", {}))
            raise ConfigError(f"config: {err.message}; known fields: {', '.join(known)}")
        spec = schema
        for part in err.absolute_path:
            extra = spec.get("additionalProperties")
            spec = spec.get("properties", {}).get(part, spec.get("items", extra if isinstance(extra, dict) else {}))
        raise ConfigError(f"config field '{path}': got {err.instance!r}, allowed: {_allowed(spec)}")
    _check_finite_and_drive(full)
    if full["mode"] == "auto":
        full["mode"] = "screened" if full["evaluator"] == "cfd" else "plain"
    if full["screening"]["pool"] < full["screening"]["evaluations"]:
        raise ConfigError(
            f"config field 'screening.pool': got {full['screening']['pool']!r}, "
            f"allowed: integer >= screening.evaluations = {full['screening']['evaluations']}"
        )
    if (
        full["evaluator"] == "cfd"
        and full["confirm"]["mesh"] != "none"
        and full["confirm"]["count"] > full["population"]
    ):
        raise ConfigError(
            f"config field 'confirm.count': got {full['confirm']['count']!r}, "
            f"allowed: integer <= population = {full['population']}"
        )
    surrogate_count = full["surrogate_seeds"]["count"] if full["evaluator"] == "cfd" else 0  # CFD studies only
    n_seeds = 16 + len(full["extra_seeds"]) + surrogate_count
    if n_seeds > 16 and full["population"] < n_seeds:
        raise ConfigError(
            f"config field 'population': got {full['population']!r}, allowed: integer >= {n_seeds} "
            f"(16 standard curves + {len(full['extra_seeds'])} extra_seeds + surrogate_seeds.count "
            f"{surrogate_count}: generation 0 holds every seed)"
        )
    _check_envelope(full)
    if full["t_c"] < full["t_f"]:
        raise ConfigError(f"config field 't_c': got {full['t_c']!r}, allowed: number >= t_f = {full['t_f']}")
    if full["t_r"] > full["t_c"]:
        raise ConfigError(f"config field 't_r': got {full['t_r']!r}, allowed: number in [0, t_c = {full['t_c']}]")
    return full


def _check_envelope(full: dict) -> None:
    """Fills and bottles only in CFD studies; the aggregate's reference (``_check_reference``)."""
    if full["envelope"].get("rest_level") and full["evaluator"] != "cfd":
        raise ConfigError(
            f"config field 'envelope.rest_level': got {full['envelope']['rest_level']!r}, allowed: "
            "only with evaluator cfd (the surrogate pendulum has no liquid level)"
        )
    if full["envelope"].get("bottles") and full["evaluator"] != "cfd":
        raise ConfigError(
            f"config field 'envelope.bottles': got {sorted(full['envelope']['bottles'])!r}, allowed: "
            "only with evaluator cfd (the surrogate pendulum has no bottle)"
        )
    _check_reference(full)


def _check_reference(full: dict) -> None:
    """``envelope.reference`` a standard curve; ``worst_ratio`` only over operating points and, with a
    confirmation, to the confirmation's own reference curve (the ratios there are to its run on that mesh)."""
    env = full["envelope"]
    reference = env.get("reference", CONFIRM_REFERENCE)
    if reference not in STANDARD_CURVES:
        raise ConfigError(
            f"config field 'envelope.reference': got {reference!r}, allowed: one of {', '.join(STANDARD_CURVES)}"
        )
    if env["aggregate"] != "worst_ratio":
        return
    if not (env.get("t_f_scale") or env.get("rest_level") or env.get("bottles")):
        raise ConfigError(
            "config field 'envelope.aggregate': got 'worst_ratio', allowed: worst_ratio only over operating "
            "points (envelope.t_f_scale, rest_level or bottles)"
        )
    if full["evaluator"] == "cfd" and full["confirm"]["mesh"] != "none" and reference != CONFIRM_REFERENCE:
        raise ConfigError(
            f"config field 'envelope.reference': got {reference!r}, allowed: {CONFIRM_REFERENCE} with a "
            "confirmation (confirm.mesh), whose ratios are to its own run of the reference on that mesh"
        )


def step_rng(seed: int, generation: int, step: int):
    """Independent generator for one step of one generation (order of execution is irrelevant)."""
    return np.random.default_rng([seed, generation, step])


class Breeding(NamedTuple):
    """What seeding, breeding, screening and survival read of a study: its seed, sizes and operators
    (a ``NamedTuple``: a rule's ``params`` that Snakemake compares between runs by its repr)."""

    seed: int
    population: int  # survivors per generation (and the plain study's generation size)
    pool: int | None  # candidates bred per screened generation; None: plain (the population is bred)
    sigma_c: float
    sigma_m: float
    redraws: int
    max_end_A: float
    drive: DriveLimits = DriveLimits()

    def as_dict(self) -> dict:
        """Plain data (a rule's ``params``); ``from_dict`` gives the settings back."""
        return {**self._asdict(), "drive": self.drive.as_dict()}

    @classmethod
    def from_dict(cls, data: dict) -> Breeding:
        return cls(**{**data, "drive": DriveLimits.from_dict(data["drive"])})

    @property
    def operators(self) -> Operators:
        """The crossover, mutation and redraw settings of breeding."""
        return Operators(self.sigma_c, self.sigma_m, self.redraws, self.max_end_A, self.drive)

    def rng(self, generation: int, step: int):
        return step_rng(self.seed, generation, step)


def liquid_damping_scale(cfd: CFDSection) -> float:
    """The damping of ``cfd.liquid`` over water's in the study's bottle at its rest level
    (``physics.liquid.damping_ratio``: the boundary-layer estimate), 1.0 for water.  The surrogate's
    c/m and the features' zeta are water's values; another liquid multiplies both by it.
    Raises ConfigError naming the liquid's bad field."""
    try:
        liquid = liquid_from_config(cfd.liquid)
    except LiquidError as exc:
        raise ConfigError(f"config field 'cfd.{exc.field}': {exc.detail}") from None
    if liquid == WATER:
        return 1.0
    try:
        bottle = BottleGeometry.from_dict(cfd.geometry) if isinstance(cfd.geometry, dict) else DEFAULT_BOTTLE
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"config field 'cfd.geometry': {exc}") from None
    return damping_ratio(float(bottle.radius(bottle.rest_level)), bottle.rest_level, liquid)


@dataclass(frozen=True)
class StudySettings:
    """Everything a study step needs, built from a validated config."""

    study: str
    evaluator: str
    generations: int
    population: int
    seed: int
    sigma_c: float
    sigma_m: float
    redraws: int
    max_end_A: float
    n_points: int
    t_r: float
    motion: MotionParams
    pendulum: PendulumParams
    extra_seeds: tuple[str, ...] = ()
    cfd: CFDSection = CFDSection()
    resources: ResourceSettings = ResourceSettings()
    optimum: OptimumRule = OptimumRule()
    mode: str = "plain"
    render: bool = True
    screening: ScreeningSettings = ScreeningSettings()
    confirm: ConfirmSettings = ConfirmSettings()
    surrogate_seeds: SurrogateSeedSettings = SurrogateSeedSettings()
    drive: DriveLimits = DriveLimits()  # at the fastest point of the envelope (``envelope.drive_at_fastest``)
    early_stop: bool = True
    envelope: tuple = ()  # the operating points (``envelope.OperatingPoint``); empty: the design point alone
    envelope_settings: EnvelopeSettings = EnvelopeSettings()  # the config's ``envelope`` section
    drive_config: DriveLimits = DriveLimits()  # the config's limits, at the design t_f
    speedup: SpeedupSettings = SpeedupSettings(mesh="none")
    damping_scale: float = 1.0  # the liquid's damping over water's (``liquid_damping_scale``): c/m and zeta carry it
    store: StoreSettings = StoreSettings()

    @property
    def stops_early(self) -> bool:
        """Whether the loop's CFD runs stop once earlier generations' results dominate them."""
        return self.evaluator == "cfd" and self.early_stop

    @property
    def reference_curve(self) -> str | None:
        """The standard curve the objectives are ratios to (``envelope.aggregate: worst_ratio``), else None."""
        return self.envelope_settings.reference if self.envelope_settings.ratio and self.envelope else None

    @property
    def envelope_bottles(self) -> dict:
        """The envelope's bottles by name, as geometry config data (``envelope.bottles``; empty without)."""
        return dict(self.envelope_settings.bottles or {})

    @classmethod
    def from_config(cls, config: dict) -> StudySettings:
        """The settings of a config (validated here: ConfigError naming the first bad field)."""
        c = validate_config(config)
        drive, points = DriveLimits.from_config(c["drive"], c["theta_f"], c["t_f"]), operating_points(c["envelope"])
        envelope = EnvelopeSettings.from_dict(c["envelope"])
        try:
            cfd, optimum = CFDSection.from_dict(c["cfd"]), check_optimum_config(c["optimum"])
        except OptimumError as exc:
            raise ConfigError(str(exc)) from None
        except ValueError as exc:
            raise ConfigError(f"config field 'cfd': {exc}") from None
        damping = liquid_damping_scale(cfd)
        return cls(
            study=c["study"],
            evaluator=c["evaluator"],
            generations=c["generations"],
            population=c["population"],
            seed=c["seed"],
            sigma_c=c["sigma_c"],
            sigma_m=c["sigma_m"],
            redraws=c["redraws"],
            max_end_A=c["max_end_acceleration"],
            n_points=c["n_points"],
            t_r=c["t_r"],
            motion=MotionParams(R_w=c["R_w"], theta_f=c["theta_f"], t_f=c["t_f"], t_c=c["t_c"], tau=c["tau"]),
            pendulum=PendulumParams(
                l=c["pendulum_l"], g=c["gravity"], c_m=c["c_m"] * damping, reading=c["reading"], step=c["step"]
            ),
            extra_seeds=tuple(c["extra_seeds"]),
            cfd=cfd,
            resources=ResourceSettings.from_dict(c["resources"]),
            optimum=optimum,
            mode=c["mode"],
            render=c["render"],
            screening=ScreeningSettings.from_dict(c["screening"]),
            confirm=ConfirmSettings.from_dict(c["confirm"]),
            surrogate_seeds=SurrogateSeedSettings.from_dict(c["surrogate_seeds"]),
            drive=drive_at_fastest(drive, points),
            early_stop=c["early_stop"],
            speedup=SpeedupSettings.from_dict(c["speedup"]),
            envelope=tuple(points) if envelope.active else (),
            envelope_settings=envelope,
            drive_config=drive,
            damping_scale=damping,
            store=StoreSettings.from_dict(c["store"]),
        )

    def cfd_settings(self, mesh: str | None = None):
        """The typed settings of this study's CFD runs (``evaluators.cfd.CFDSettings``), on ``mesh`` if given.

        From the ``cfd`` section (default mesh ``study``); the motion, t_r, the
        ranks per run (``resources.threads``) and, unless ``cfd.wall_limit_s`` is
        set, a wall limit of 90 % of ``resources.runtime`` come from the study, and the store from its
        ``store`` section.
        """
        data = {
            "mesh": "study",
            "wall_limit_s": self.resources.wall_limit_s,
            **self.cfd.as_dict(),
            **({"mesh": mesh} if mesh else {}),
            "motion": self.motion,
            "t_r": self.t_r,
            "threads": self.resources.threads,
            "store": self.store.directory,
        }
        return CFDSettings.from_dict(data)

    def evaluation(self, mesh: str | dict | None = None, drive: bool = True) -> Evaluation:
        """Everything an evaluation depends on (a rule's ``params``; ``Evaluation.new_evaluator`` builds the
        evaluator): the evaluator, t_r, motion, pendulum, the CFD settings (on ``mesh`` if given) and the
        drive limits a curve must keep to be evaluated (none with ``drive=False``: the confirmation runs
        the modified sine whatever the limits), the envelope's points and bottles."""
        return Evaluation(
            evaluator=self.evaluator,
            t_r=self.t_r,
            motion=self.motion,
            pendulum=self.pendulum,
            cfd=self.cfd_settings(mesh) if self.evaluator == "cfd" else None,
            drive=self.drive if drive else DriveLimits(),
            envelope=tuple(self.envelope),
            bottles=self.bottles() or None,
        )

    def bottles(self) -> dict:
        """The envelope's bottles by name (``foam.geometry.BottleGeometry``; empty without ``envelope.bottles``).
        Raises GeometryError (a ValueError) for a bottle that cannot be read."""
        return {name: BottleGeometry.from_dict(data) for name, data in self.envelope_bottles.items()}

    @property
    def renders(self) -> bool:
        """Whether the report renders the liquid (``render`` on a CFD study): it needs off-screen OpenGL."""
        return self.evaluator == "cfd" and self.render

    def check_inputs(self) -> None:
        """Build everything a job would build from the config, so a bad value stops the study before its
        first job: the CFD settings (loop and confirmation mesh) and the extra seed curves (off-screen
        rendering, which ``render`` needs: ``figures.offscreen.check_render_setting``).
        Raises ConfigError naming the field or file."""
        if self.evaluator == "cfd":
            for mesh, field_name in (
                (None, "cfd"),
                (self.confirm.mesh if self.confirming else None, "confirm.mesh"),
            ):
                try:
                    self.cfd_settings(mesh)
                except ValueError as exc:
                    raise ConfigError(f"config field '{field_name}': {exc}") from None
        self._check_envelope_bottles()
        try:
            load_seeds(self.extra_seeds, self.n_points)
        except (OSError, ValueError) as exc:
            raise ConfigError(f"config field 'extra_seeds': {exc}") from None

    def _check_envelope_bottles(self) -> None:
        """Each of the envelope's bottles read, and each point's bottle at its fill built on the loop and the
        confirmation mesh (a rest level off the cell faces, a neck too narrow): ConfigError naming the field."""
        if self.evaluator != "cfd" or not self.envelope:
            return
        for name, data in self.envelope_bottles.items():
            try:
                BottleGeometry.from_dict(data)
            except ValueError as exc:
                raise ConfigError(f"config field 'envelope.bottles.{name}': {exc}") from None
        levels = [h for h in dict.fromkeys(p.rest_level for p in self.envelope) if h is not None]
        for mesh in dict.fromkeys([None, self.confirm.mesh if self.confirming else None]):
            evaluation = self.evaluation(mesh, drive=False)
            for p in self.envelope:
                try:
                    evaluation.at_point(p)
                except ValueError as exc:
                    where = (
                        f"envelope.rest_level.{levels.index(p.rest_level)}': got {p.rest_level!r}"
                        if p.rest_level is not None
                        else f"envelope.bottles.{p.bottle}'"
                    )
                    raise ConfigError(
                        f"config field '{where} (at {p.label}, mesh {mesh or self.cfd.mesh or 'study'}): {exc}"
                    ) from None

    def summary_line(self) -> str:
        """One line saying what the study runs: evaluator, mode (and why), generations and its budget."""
        why = (
            "a model picks which children get a CFD run"
            if self.mode == "screened"
            else "every child is evaluated, as in the paper"
        )
        line = (
            f"sloshopt: study '{self.study}': {self.evaluator} evaluator, mode {self.mode} ({why}); "
            f"{self.generations} generations of {self.population}: {self.loop_budget} evaluations in the loop"
        )
        if self.confirming:
            runs = self.confirm_budget * max(len(self.envelope), 1)
            line += f" + {runs} confirmation runs on mesh {self.confirm.mesh}"
            if self.refines_step:
                line += f" (each curve at its step and at 1/{self.confirm.step_ratio:g} of it)"
        if self.envelope:
            labels = ", ".join(p.label for p in self.envelope)
            line += f"; worst case over {len(self.envelope)} operating points ({labels})"
            if self.reference_curve:
                line += (
                    f" of the ratios to {self.reference_curve} at each point (it runs once at each point before "
                    f"the loop: {len(self.envelope)} runs on the loop mesh; results/{self.study}/reference.csv)"
                )
            if self.evaluator == "cfd":
                line += f": {self.loop_budget * len(self.envelope)} CFD runs in the loop at most"
        if self.drive.active:
            line += "; drive limits " + ", ".join(f"{LIMITS[k]} <= {v:g}" for k, v in self.drive.as_dict().items())
            if self.drive != self.drive_config:
                line += f" (the config's, at the fastest point t_f x {min(p.t_f_scale for p in self.envelope):g})"
        if self.stops_early:
            line += "; early stopping on (a loop run stops once an earlier result dominates it)"
        if self.reports_speedup and self.evaluator == "cfd":
            mesh = self.speedup_evaluation().cfd.mesh_preset.name
            line += (
                f"; the report's speed-up: a search to {self.speedup.tolerance:g} x t_f, about "
                f"{2 * SPEEDUP_TYPICAL_PROBES} runs on mesh {mesh}"
            )
        return line

    @property
    def reports_speedup(self) -> bool:
        """Whether the report searches the optimum's speed-up against the modified sine (``speedup.mesh``)."""
        return self.speedup.active

    def speedup_evaluation(self) -> dict:
        """The evaluation of the speed-up search's runs (``evaluation()`` on ``speedup.mesh``, no drive limits:
        the modified sine runs whatever they are)."""
        mesh = self.speedup.mesh
        return self.evaluation(None if mesh == "loop" or self.evaluator != "cfd" else mesh, drive=False)

    def generation_size(self, generation: int) -> int:
        """Evaluations of one generation: the population at first, then ``screening.evaluations`` when screened."""
        return self.population if generation == 0 or self.mode == "plain" else self.screening.evaluations

    @property
    def confirming(self) -> bool:
        """Whether the final Pareto set is re-evaluated on the ``confirm.mesh`` (CFD studies only)."""
        return self.evaluator == "cfd" and self.confirm.mesh != "none"

    @property
    def loop_budget(self) -> int:
        """Evaluations of all generations, known before the study starts."""
        return sum(self.generation_size(g) for g in range(self.generations))

    @property
    def confirm_budget(self) -> int:
        """Confirmation runs: ``confirm.count`` Pareto curves plus the modified sine (and a standard curve under
        ``optimum.rule = min_H2_vs_best_standard``), twice when the step is refined (0 without confirmation)."""
        curves = self.confirm.count + 1 + self.confirms_best_standard
        return curves * (2 if self.refines_step else 1) if self.confirming else 0

    @property
    def confirms_best_standard(self) -> bool:
        """Whether the confirmation also runs the best standard curve (slot ``standard``): under
        ``optimum.rule = min_H2_vs_best_standard`` when generation 0 holds the modified sine, which that
        curve is measured against."""
        return self.confirming and self.optimum.needs_best_standard and self.population > seed_index("modified-sine")

    @property
    def refines_step(self) -> bool:
        """Whether each confirmed curve runs again at a smaller time step (``confirm.step_ratio`` > 1)."""
        return self.confirming and self.confirm.step_ratio > 1

    def refined_mesh(self) -> dict:
        """The confirmation mesh with its time-step cap (``MeshPreset.time_step_cap``, on each bottle) divided
        by ``confirm.step_ratio``, as a ``MeshPreset``'s fields."""
        return asdict(preset(self.confirm.mesh).with_step_divided(self.confirm.step_ratio))

    def bottle(self):
        """The bottle of the ``cfd`` section (``foam.geometry.BottleGeometry``; the default bottle if none is given)."""
        data = self.cfd.geometry
        return BottleGeometry.from_dict(data) if isinstance(data, dict) else DEFAULT_BOTTLE

    def feature_settings(self):
        """Inputs of the learning model's features: machine, liquid of the bottle, t_r, zeta."""
        bottle = self.bottle()
        return FeatureSettings(
            self.motion,
            float(bottle.radius(bottle.rest_level)),
            bottle.rest_level,
            self.t_r,
            self.screening.zeta * self.damping_scale,
            self.pendulum.g,
        )

    def point_feature_settings(self) -> list:
        """The features' settings at each operating point of the envelope (empty without one)."""
        fs, design, bottles = self.feature_settings(), self.bottle(), self.bottles()
        return [point_feature_settings(fs, p, design if p.bottle is None else bottles[p.bottle]) for p in self.envelope]

    def surrogate_seeding(self):
        """What the surrogate seed study reads (``surrogate_seeds.SurrogateSeeding``; a rule's ``params``),
        its pendulum retuned to the bottle's liquid (and under an envelope to each point's bottle and fill);
        None when ``surrogate_seeds.count`` is 0 or the study's evaluator is the surrogate itself."""
        s = self.surrogate_seeds
        if not s.count or self.evaluator != "cfd":
            return None
        bottle, bottles = self.bottle(), self.bottles()
        pendulum = tuned_pendulum(bottle.mode_wavenumber(bottle.rest_level), bottle.rest_level, self.pendulum)
        points = []
        for p, f in zip(self.envelope, self.point_feature_settings()):
            b = bottle if p.bottle is None else bottles[p.bottle]
            points.append((p, tuned_pendulum(b.mode_wavenumber(f.depth), f.depth, self.pendulum)))
        return SurrogateSeeding(
            s.count,
            s.generations,
            s.population,
            self.seed,
            self.sigma_c,
            self.sigma_m,
            self.motion,
            pendulum,
            self.t_r,
            self.drive,
            tuple(points),
            self.reference_curve,
        )

    def breeding(self) -> Breeding:
        """The settings seeding, breeding, screening and survival read (a rule's ``params``)."""
        return Breeding(
            self.seed,
            self.population,
            self.screening.pool if self.mode == "screened" else None,
            self.sigma_c,
            self.sigma_m,
            self.redraws,
            self.max_end_A,
            self.drive,
        )
