"""Settings: every settings dataclass of the project, where a run's settings come from, and
how layers of them combine. Pure (dataclasses, json): the workflow imports it while Snakemake
builds its job graph, without numba or Exudyn.

**The dataclasses**, frozen, SI units, each checked on construction (every problem of one
object raised together as a `SettingsError`, a `pipeline.errors.ProblemsError`) and built
from plain data by ``from_dict`` (unknown keys, wrong types and bad values all listed, each
named by its dotted key):

- `ModelSettings`       physical constants of the model that are not body measurements
- `ControllerSettings`  how genes map to durations and activations (options beyond the paper)
- `SimulationSettings`  how one genome is evaluated: step, energy limit, time cap, solver,
  with ``model`` and ``controller`` sections
- `GASettings`, `CMASettings`  the two optimisers

**Layers.** A run's simulation settings are built from layers, later ones overriding earlier
ones key by key (nested sections such as ``controller`` and ``model`` are merged, not
replaced):

1. the code's defaults (`SimulationSettings`);
2. the settings a genome file records (`genome_settings`), so a shipped gait replays itself;
3. a ``--settings`` YAML file;
4. command-line flags (``--energy-limit``, ``--step``, ...).

`layer_settings` merges the layers and says, for every setting given, which layer it came
from; the commands record both in their outputs.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Mapping

from pipeline.constants import GRAVITY_M_PER_S2
from pipeline.errors import ProblemsError

DEFAULT_SOURCE = "default"
FORMULATIONS = ("kinematic_tree", "generic_ode2")
ENERGETICS_MODELS = ("minetti_alexander", "umberger2003")  # pipeline.muscle
MUSCLE_MODELS = ("rigid_2003", "muscle_tendon")
MUSCLE_MASS_BASES = ("fibre_force", "muscle_force")  # pipeline.muscle_tendon_model.unit_muscle_mass_kg
CONTROLLER_KINDS = ("pattern", "reflex")


class SettingsError(ProblemsError):
    """Settings failed validation; ``problems`` lists every message."""

    heading = "invalid settings"


# ---------------------------------------------------------------------------------------
# checking


def _check(problems: list[str], ok: bool, name: str, expected: str, value) -> None:
    if not ok:
        problems.append(f"{name}: expected {expected}, found {value!r}")


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


# a field's declared type -> (test, what is expected); other types are checked by the class
_TYPE_CHECKS = {
    "float": (_is_number, "a number"),
    "int": (_is_int, "an integer"),
    "bool": (lambda v: isinstance(v, bool), "true or false"),
    "str": (lambda v: isinstance(v, str), "a string"),
    "dict": (lambda v: isinstance(v, dict), "a mapping"),
    "int | None": (lambda v: v is None or _is_int(v), "null or an integer"),
    "float | None": (lambda v: v is None or _is_number(v), "null or a number"),
    "float | None": (lambda v: v is None or _is_number(v), "null or a number"),
}


def check_settings(cls, data: Mapping | None, where: str):
    """``(settings or None, problems)``: the settings dataclass ``cls`` built from ``data``, and
    every problem found — unknown keys (with the known ones), values of the wrong type, then the
    class's own checks on the rest — each prefixed with ``where.``."""
    if data is not None and not isinstance(data, Mapping):
        return None, [f"{where}: expected a mapping of settings, found {data!r}"]
    declared = {f.name: f.type for f in fields(cls)}
    problems = [f"{where}.{key}: unknown setting (known: {', '.join(sorted(declared))})"
                for key in sorted(set(data or {}) - set(declared), key=str)]
    known = {}
    for key, value in (data or {}).items():
        if key not in declared:
            continue
        test, expected = _TYPE_CHECKS.get(str(declared[key]), (lambda v: True, ""))
        if test(value):
            known[key] = value
        else:  # left out below, so the class checks the rest
            problems.append(f"{where}.{key}: expected {expected}, found {value!r}")
    try:
        settings = cls(**known)
    except SettingsError as exc:
        return None, problems + [m if m.startswith(f"{where}.") else f"{where}.{m}" for m in exc.problems]
    return (None if problems else settings), problems


def settings_from_dict(cls, data: Mapping | None, where: str):
    """Build the settings dataclass ``cls`` from a mapping, or raise one `SettingsError`
    listing every problem (`check_settings`)."""
    settings, problems = check_settings(cls, data, where)
    if problems:
        raise SettingsError(problems)
    return settings


def settings_dict(settings) -> dict:
    """Plain-data form of a settings dataclass (for JSON and fingerprints)."""
    return asdict(settings)


# ---------------------------------------------------------------------------------------
# the dataclasses


_ENERGETICS_FIELDS = ("energetics", "fibre_length_fraction", "fast_twitch_fraction", "muscle_model",
                      "minimum_activation", "muscle_mass_basis")


@dataclass(frozen=True)
class ModelSettings:
    """Physical constants of the model that are not body measurements (SI units)."""

    contact_stiffness_N_per_m: float = 2.0e5      # per contact point
    contact_damping_N_s_per_m: float = 2.0e3      # per contact point
    friction_coefficient: float = 1.0
    friction_velocity_m_per_s: float = 0.05       # regularisation: friction reaches 0.7 mu N at this slip
    limit_stiffness_N_m_per_rad: float = 5.0e4    # range-of-motion limit spring
    limit_damping_N_m_s_per_rad: float = 3.0e2    # range-of-motion limit damper (inside the limit only)
    joint_damping_N_m_s_per_rad: float = 0.0      # passive viscous damping at every joint (off in the paper)
    # passive joint springs (beyond the paper, off by default): torque −k (θ − θ_standing) at
    # every hip, knee or ankle, slack in the standing pose; a passive element the paper lacks
    hip_stiffness_N_m_per_rad: float = 0.0
    knee_stiffness_N_m_per_rad: float = 0.0
    ankle_stiffness_N_m_per_rad: float = 0.0
    mass_scale: float = 1.0                       # multiplies every segment mass and inertia
    gravity_m_per_s2: float = GRAVITY_M_PER_S2
    energy_mass: float = 1000.0                   # the energy coordinate's mass: velocity = E / energy_mass
    # "kinematic_tree": Exudyn's ObjectKinematicTree (its CRB dynamics, numerical Jacobian);
    # "generic_ode2": one ObjectGenericODE2 whose mass matrix, forces and Jacobian are compiled here
    formulation: str = "generic_ode2"
    # muscle energetics (pipeline.muscle): "minetti_alexander" (the paper) or "umberger2003"
    # (Umberger, Gerritsen & Martin 2003), whose heat scales with the muscle mass PCSA × fibre
    # length × 1059.7 kg/m³, the fibre length taken as fibre_length_fraction × the table's resting
    # length (0.33: the PCSA-weighted ratio of GaitSym's human.xml fibre lengths to the 2003 whole-
    # muscle lengths, shared/REFERENCE.md), every muscle fast_twitch_fraction fast fibres
    energetics: str = "minetti_alexander"
    fibre_length_fraction: float = 0.33
    fast_twitch_fraction: float = 0.5
    # muscle length convention (pipeline.morphology.Muscle.length_m): "whole" = whole-muscle
    # (fibre + tendon) resting lengths with the metadata's top-level constants (the 2003 human's:
    # 6 lengths/s, 200 kPa); "fibre" = fibre_length_m with the metadata's fibre_convention constants
    muscle_length_convention: str = "whole"
    # "rigid_2003": the paper's twelve muscle groups, no tendons (pipeline.muscle); "muscle_tendon":
    # the morphology's muscle-tendon units (Hill fibres in series with elastic tendons, two-joint
    # muscles; pipeline.muscle_tendon_model), driven by reflexes (ControllerSettings.kind "reflex"),
    # their energetics on the contractile element
    muscle_model: str = "rigid_2003"
    # "muscle_tendon" only: the lowest excitation and activation of every unit. GH's 0.01 is the
    # default; Umberger's activation–maintenance heat grows as A^0.6, so a floor costs heat even
    # where a muscle is silent (docs/muscle_tendon.md, "The activation floor")
    minimum_activation: float = 0.01
    # "muscle_tendon" only: the force each unit's muscle mass (Umberger's heat is per kg) comes
    # from: "fibre_force", the table's F_max (GH's ÷ ρ); "muscle_force", F_max × ρ, GH's own
    # F_max, the mass SCONE gives GH's muscles (pipeline.muscle_tendon_model.unit_muscle_mass_kg;
    # docs/muscle_tendon.md, "Muscle mass")
    muscle_mass_basis: str = "fibre_force"

    def __post_init__(self):
        p: list[str] = []
        _check(p, self.muscle_model in MUSCLE_MODELS, "muscle_model", f"one of {MUSCLE_MODELS}", self.muscle_model)
        _check(p, self.formulation in FORMULATIONS, "formulation", f"one of {FORMULATIONS}", self.formulation)
        _check(p, self.muscle_length_convention in ("whole", "fibre"), "muscle_length_convention",
               "one of ('whole', 'fibre')", self.muscle_length_convention)
        for name in ("mass_scale", "energy_mass", "contact_stiffness_N_per_m", "friction_velocity_m_per_s"):
            value = getattr(self, name)
            _check(p, _is_number(value) and value > 0, name, "a number > 0", value)
        _check(p, self.energetics in ENERGETICS_MODELS, "energetics", f"one of {ENERGETICS_MODELS}", self.energetics)
        _check(p, _is_number(self.fibre_length_fraction) and 0 < self.fibre_length_fraction <= 1,
               "fibre_length_fraction", "a number in (0, 1]", self.fibre_length_fraction)
        _check(p, _is_number(self.fast_twitch_fraction) and 0 <= self.fast_twitch_fraction <= 1,
               "fast_twitch_fraction", "a number in [0, 1]", self.fast_twitch_fraction)
        _check(p, _is_number(self.minimum_activation) and 0 < self.minimum_activation < 1,
               "minimum_activation", "a number in (0, 1)", self.minimum_activation)
        _check(p, self.muscle_mass_basis in MUSCLE_MASS_BASES, "muscle_mass_basis",
               f"one of {MUSCLE_MASS_BASES}", self.muscle_mass_basis)
        if p:
            raise SettingsError(p)

    def as_dict(self) -> dict:
        """Every field, except the energetics ones while at their defaults (so results and
        checkpoints made before the option existed keep their identity)."""
        out = asdict(self)
        for name in _ENERGETICS_FIELDS:
            if out[name] == ModelSettings.__dataclass_fields__[name].default:
                del out[name]
        return out

    @classmethod
    def from_dict(cls, data: Mapping | None, where: str = "model") -> "ModelSettings":
        """Build from a (partial) mapping; every problem listed in one `SettingsError`."""
        return settings_from_dict(cls, data, where)


@dataclass(frozen=True)
class ControllerSettings:
    """How genes map to durations (s) and activations (0..1)."""

    duration_mode: str = "literal"  # "literal": |gene| s; "bounded": min + (max - min) |gene|
    duration_min_s: float = 0.05
    duration_max_s: float = 0.6
    activation_scale: float = 1.0
    trunk_reflex_gain_per_rad: float = 0.0       # hip level added per rad of trunk tilt (0 = the paper)
    trunk_reflex_gain_per_rad_s: float = 0.0     # hip level added per rad/s of trunk tilt rate
    swing_ends_at_heel_strike: bool = False      # foot-contact feedback: see HeelStrikeSchedule
    trunk_reflex_target_rad: float = 0.0         # the tilt the reflex holds (negative = leaning forward)
    trunk_reflex_hips: str = "both"              # "both" hips, or "stance": only a hip whose foot is on the floor
    servo_gain_per_rad: float = 0.0              # > 0: genes are target joint angles (servo mode), see below
    servo_gain_per_rad_s: float = 0.0
    servo_hips: str = "joint"                    # "joint", or "swing_world": SIMBICON-like hips (see below)
    servo_joints: str = "all"                    # "all", or "hips": knees and ankles keep open-loop activations
    foot_placement_gain_rad_per_m_s: float = 0.0  # swing_world: thigh target + this x forward hip speed
    # "none": every value in the unit its name gives; "body": durations, gains and the foot
    # placement gain are dimensionless (pipeline.components: units of sqrt(L/g), m g L per
    # rad per joint strength, sqrt(g L)), so one gait means the same in every body
    scaling: str = "none"
    # "pattern": the 2003 pattern generator (and the feedback options above); "reflex": Geyer &
    # Herr 2010's reflexes on muscle-tendon units (needs model.muscle_model "muscle_tendon"), their
    # parameters in ``reflex`` ({name: value}, pipeline.reflex.reflex_parameters; missing: defaults)
    kind: str = "pattern"
    reflex: dict = field(default_factory=dict)

    @property
    def servo(self) -> bool:
        """True in servo mode (the genes are target joint angles)."""
        return self.servo_gain_per_rad > 0 or self.servo_gain_per_rad_s > 0

    def __post_init__(self):
        p: list[str] = []  # every problem, raised together
        if self.kind not in CONTROLLER_KINDS:
            p.append(f"kind: expected one of {CONTROLLER_KINDS}, found {self.kind!r}")
        if self.scaling not in ("none", "body"):
            p.append(f"scaling: expected 'none' or 'body', found {self.scaling!r}")
        if self.duration_mode not in ("literal", "bounded"):
            p.append(f"duration_mode: expected 'literal' or 'bounded', found {self.duration_mode!r}")
        if self.trunk_reflex_hips not in ("both", "stance"):
            p.append(f"trunk_reflex_hips: expected 'both' or 'stance', found {self.trunk_reflex_hips!r}")
        if self.servo_gain_per_rad < 0 or self.servo_gain_per_rad_s < 0:
            p.append("servo_gain_per_rad, servo_gain_per_rad_s: expected numbers >= 0, found "
                     f"{self.servo_gain_per_rad}, {self.servo_gain_per_rad_s}")
        if self.servo_joints not in ("all", "hips"):
            p.append(f"servo_joints: expected 'all' or 'hips', found {self.servo_joints!r}")
        if self.servo_hips not in ("joint", "swing_world"):
            p.append(f"servo_hips: expected 'joint' or 'swing_world', found {self.servo_hips!r}")
        if self.servo_hips == "swing_world" and not (self.servo and self.trunk_reflex_hips == "stance"):
            p.append("servo_hips: 'swing_world' needs servo mode (servo_gain_per_rad > 0) and "
                     f"trunk_reflex_hips: stance, found {self.servo_gain_per_rad}, {self.trunk_reflex_hips!r}")
        if self.servo and self.activation_scale != 1:
            p.append("activation_scale: servo mode (servo_gain_per_rad > 0) maps genes onto joint ranges; "
                     f"expected 1, found {self.activation_scale!r}")
        if not 0 < self.activation_scale <= 1:
            p.append(f"activation_scale: expected a number in (0, 1], found {self.activation_scale!r}")
        if not 0 < self.duration_min_s < self.duration_max_s:
            p.append("duration_min_s, duration_max_s: expected 0 < min < max, found "
                     f"{self.duration_min_s}, {self.duration_max_s}")
        if p:
            raise SettingsError(p)

    def as_dict(self) -> dict:
        """Every field, except ``kind`` and ``reflex`` while at their defaults (identities of
        results made before the reflex controller existed are kept)."""
        out = asdict(self)
        if self.kind == "pattern" and not self.reflex:
            del out["kind"], out["reflex"]
        return out

    @classmethod
    def from_dict(cls, data: Mapping | None, where: str = "controller") -> "ControllerSettings":
        """Build from a (partial) mapping; every problem listed in one `SettingsError`."""
        return settings_from_dict(cls, data, where)


@dataclass(frozen=True)
class SimulationSettings:
    """How one genome is evaluated (SI units)."""

    step_s: float = 0.002
    energy_limit_J: float = 5000.0
    time_limit_s: float = 60.0
    run_past_limit_s: float = 0.0
    fall_hip_fraction: float = 0.5
    output_rate_Hz: float = 100.0
    newton_relative_tolerance: float = 1e-3  # chosen by the step-accuracy test, see bench/RESULTS.md (session 3)
    newton_jacobian_every_step: bool = True   # renew the Newton matrix each step (cheap with the compiled Jacobian)
    spectral_radius: float = 0.8
    # per-body limits (beyond the paper): when set they replace energy_limit_J and
    # time_limit_s with this × the body's mass (J/kg; the human's 3000 J is 44.1 J/kg) and
    # this × √(L/g) of its leg length L (the human's 60 s is 201 √(L/g))
    energy_limit_J_per_kg: float | None = None
    time_limit_sqrt_L_over_g: float | None = None
    model: ModelSettings = field(default_factory=ModelSettings)
    controller: ControllerSettings = field(default_factory=ControllerSettings)

    def __post_init__(self):
        p: list[str] = []
        for name in ("step_s", "energy_limit_J", "time_limit_s", "output_rate_Hz", "newton_relative_tolerance"):
            value = getattr(self, name)
            _check(p, _is_number(value) and value > 0, name, "a number > 0", value)
        _check(p, _is_number(self.run_past_limit_s) and self.run_past_limit_s >= 0, "run_past_limit_s",
               "a number >= 0", self.run_past_limit_s)
        _check(p, _is_number(self.fall_hip_fraction) and 0 < self.fall_hip_fraction < 1, "fall_hip_fraction",
               "a number in (0, 1)", self.fall_hip_fraction)
        _check(p, _is_number(self.spectral_radius) and 0 <= self.spectral_radius <= 1, "spectral_radius",
               "a number in [0, 1]", self.spectral_radius)
        for name in ("energy_limit_J_per_kg", "time_limit_sqrt_L_over_g"):
            value = getattr(self, name)
            _check(p, value is None or (_is_number(value) and value > 0), name, "null or a number > 0", value)
        reflex_model = isinstance(self.model, ModelSettings) and self.model.muscle_model == "muscle_tendon"
        reflex_control = isinstance(self.controller, ControllerSettings) and self.controller.kind == "reflex"
        if reflex_model != reflex_control:
            p.append("model.muscle_model, controller.kind: the muscle-tendon units are driven by reflexes; expected "
                     "'muscle_tendon' with 'reflex' or 'rigid_2003' with 'pattern', found "
                     f"{self.model.muscle_model!r} with {self.controller.kind!r}")
        if p:
            raise SettingsError(p)

    def as_dict(self) -> dict:
        out = asdict(self)
        out["model"] = self.model.as_dict()  # its energetics fields only when not at their defaults
        out["controller"] = self.controller.as_dict()
        return out

    @classmethod
    def from_dict(cls, data: Mapping | None, where: str = "simulation") -> "SimulationSettings":
        """Build from a (possibly partial, possibly nested) mapping: the ``model`` and
        ``controller`` sections by their own `from_dict`. Unknown keys, wrong types and bad
        values of all three are listed together in one `SettingsError`."""
        if data is not None and not isinstance(data, Mapping):
            raise SettingsError([f"{where}: expected a mapping of settings, found {data!r}"])
        data = dict(data or {})
        problems: list[str] = []
        sections = {}
        for name, section in (("model", ModelSettings), ("controller", ControllerSettings)):
            built, found = check_settings(section, data.pop(name, None), f"{where}.{name}")
            problems += found
            sections[name] = built
        top, found = check_settings(cls, data, where)  # its own fields, with default sections
        problems += found
        if problems:
            raise SettingsError(problems)
        return replace(top, **sections)


@dataclass(frozen=True)
class GASettings:
    """The steady-state GA of Sellers, Dennis & Crompton (2003), SPEC §5.

    Each generation breeds ``offspring`` children (default: as many as the population) from
    the whole population by roulette-wheel selection, evaluates them, and forms the next
    population from the best ``parents_kept`` unique parents (default: half) and the best
    unique offspring ("the best unique parents and the best offspring"; the 2003 code,
    GaitSym_dynamechs ga/GA.cc, does the same). Probabilities are per child (crossover) and
    per allele (mutation); ``mutation_sd`` and gene bounds are in gene units.
    """

    population: int = 100
    parents_kept: int | None = None  # None: population // 2
    offspring: int | None = None  # None: population
    crossover_probability: float = 0.01
    mutation_probability: float = 0.05
    mutation_sd: float = 0.1
    gene_min: float = -1.0
    gene_max: float = 1.0
    fitness_floor_m: float = 0.0  # roulette weight = max(fitness, floor); all 0 -> uniform
    shaped_mutation: str = "incremental"  # shaped start: "incremental" chain or "independent" mutants

    @classmethod
    def from_dict(cls, data: Mapping | None, where: str = "ga") -> "GASettings":
        return settings_from_dict(cls, data, where)

    def __post_init__(self):
        p: list[str] = []
        _check(p, _is_int(self.population) and self.population >= 2, "population", "an integer >= 2", self.population)
        population_ok = _is_int(self.population) and self.population >= 2
        _check(p, self.parents_kept is None or (_is_int(self.parents_kept) and self.parents_kept >= 1 and
                                                (not population_ok or self.parents_kept < self.population)),
               "parents_kept", "null or an integer in [1, population - 1]", self.parents_kept)
        _check(p, self.offspring is None or (_is_int(self.offspring) and self.offspring >= 1),
               "offspring", "null or an integer >= 1", self.offspring)
        for name in ("crossover_probability", "mutation_probability"):
            v = getattr(self, name)
            _check(p, _is_number(v) and 0 <= v <= 1, name, "a probability in [0, 1]", v)
        _check(p, _is_number(self.mutation_sd) and self.mutation_sd >= 0, "mutation_sd", "a number >= 0", self.mutation_sd)
        _check(p, _is_number(self.gene_min) and _is_number(self.gene_max) and -1 <= self.gene_min < self.gene_max <= 1,
               "gene_min, gene_max", "-1 <= gene_min < gene_max <= 1", (self.gene_min, self.gene_max))
        _check(p, _is_number(self.fitness_floor_m) and self.fitness_floor_m >= 0, "fitness_floor_m", "a number >= 0",
               self.fitness_floor_m)
        _check(p, self.shaped_mutation in ("incremental", "independent"), "shaped_mutation",
               "'incremental' or 'independent'", self.shaped_mutation)
        if not p and self.n_offspring < self.population - self.n_kept:
            p.append(f"offspring: expected at least population - parents_kept = {self.population - self.n_kept}, "
                     f"found {self.offspring!r}")
        if p:
            raise SettingsError(p)

    @property
    def n_kept(self) -> int:
        """Parents carried over each generation."""
        return self.population // 2 if self.parents_kept is None else self.parents_kept

    @property
    def n_offspring(self) -> int:
        """Children bred (and at most evaluated) each generation."""
        return self.population if self.offspring is None else self.offspring


@dataclass(frozen=True)
class CMASettings:
    """CMA-ES (pycma) with box bounds [gene_min, gene_max]; ``popsize`` None = pycma's default
    (4 + 3 ln 35 = 14). ``sigma0`` is the initial step size in gene units; ``options`` are
    passed to `cma.CMAEvolutionStrategy` as is (e.g. {"CMA_active": False})."""

    sigma0: float = 0.15
    popsize: int | None = None
    gene_min: float = -1.0
    gene_max: float = 1.0
    options: dict = field(default_factory=dict)

    @classmethod
    def from_dict(cls, data: Mapping | None, where: str = "cmaes") -> "CMASettings":
        return settings_from_dict(cls, data, where)

    def __post_init__(self):
        p: list[str] = []
        _check(p, _is_number(self.sigma0) and self.sigma0 > 0, "sigma0", "a number > 0", self.sigma0)
        _check(p, self.popsize is None or (_is_int(self.popsize) and self.popsize >= 2), "popsize",
               "null or an integer >= 2", self.popsize)
        _check(p, _is_number(self.gene_min) and _is_number(self.gene_max) and -1 <= self.gene_min < self.gene_max <= 1,
               "gene_min, gene_max", "-1 <= gene_min < gene_max <= 1", (self.gene_min, self.gene_max))
        _check(p, isinstance(self.options, dict), "options", "a mapping of pycma options", self.options)
        reserved = {"seed", "bounds", "popsize", "verbose"} & set(self.options if isinstance(self.options, dict) else ())
        _check(p, not reserved, "options", "no 'seed', 'bounds', 'popsize' or 'verbose' (set elsewhere)", sorted(reserved))
        if p:
            raise SettingsError(p)


def resolved_settings(settings: Mapping | None) -> dict:
    """Every simulation setting, defaults included, as a plain dict (for checkpoint identities)."""
    return SimulationSettings.from_dict(settings).as_dict()


# ---------------------------------------------------------------------------------------
# layers


def genome_settings(path) -> dict:
    """Simulation settings recorded in a genome file (``settings.simulation``, or an evolve
    ``best.json``'s ``settings.evaluator.kwargs.settings``), or {} if it records none."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return {}
    recorded = (data.get("settings") or {}) if isinstance(data, dict) else {}
    found = recorded.get("simulation")
    if found is None:
        found = ((recorded.get("evaluator") or {}).get("kwargs") or {}).get("settings")
    return dict(found or {})


def merge_settings(base: dict, over: dict) -> dict:
    """``base`` with ``over``'s keys on top; nested mappings merge key by key."""
    out = dict(base)
    for key, value in (over or {}).items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge_settings(out[key], value)
        else:
            out[key] = value
    return out


def flatten_settings(data: dict, prefix: str = "") -> dict:
    """Dotted keys of a nested settings mapping: ``{"controller.servo_gain_per_rad": 5.0, ...}``."""
    out = {}
    for key, value in data.items():
        if isinstance(value, dict) and value:
            out.update(flatten_settings(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def layer_settings(layers) -> tuple[dict, dict]:
    """Merge ``(source, settings)`` layers in order, later over earlier.

    Returns the merged settings and ``{dotted key: source}`` for every key a layer gave
    (keys no layer gave take the code's defaults; see `settings_sources`)."""
    merged: dict = {}
    sources: dict = {}
    for source, settings in layers:
        merged = merge_settings(merged, settings or {})
        for key in flatten_settings(settings or {}):
            sources[key] = source
    return merged, sources


def settings_sources(resolved: dict, given_sources: dict) -> dict:
    """Where each of the ``resolved`` settings came from: the layer that gave it, else
    `DEFAULT_SOURCE`."""
    return {key: given_sources.get(key, DEFAULT_SOURCE) for key in flatten_settings(resolved)}
