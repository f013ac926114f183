"""Body tables of one species: load a morphology folder into a typed, immutable `Morphology`.

A morphology folder holds five CSV tables and a metadata file (see `morphologies/README.md`):

- ``segments.csv``     one row per rigid segment (mass, centre of mass, inertia, length)
- ``joints.csv``       one hinge per non-root segment (position in the parent, range of motion)
- ``muscles.csv``      one muscle group per row (PCSA, resting length, joint it is driven by)
- ``muscle_paths.csv`` origin, via points and insertion of each muscle, in segment frames
- ``contacts.csv``     foot-ground contact points
- ``metadata.yaml``    species, specimen, body mass, muscle constants, sources
- optional, both or neither: ``muscle_tendon_units.csv`` (Geyer & Herr 2010 muscle-tendon units:
  F_max, l_opt, l_slack, pennation, vmax with their ranges) and ``muscle_tendon_spans.csv`` (the
  joints each crosses: moment arm r0, cosine or constant arm, reference angle, rho), loaded as
  `Morphology.muscle_tendon_units`; `mtu_length_m` and `mtu_moment_arms_m` give their geometry

Frames: each segment's origin is its proximal joint (the root's is the hip); in the standing
pose ``x_distal`` points down the limb and ``y_anterior`` forward. Tables carry units in their
column names; degrees are converted to radians here, once.

`load_morphology` checks everything (including that each muscle crosses its joint and pulls the
way its action says in the standing pose) and raises one `MorphologyError` listing **all**
problems, each as ``file:row:column: expected ..., found ...`` (rows count the header as 1).
"""
from __future__ import annotations

import csv
import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from pipeline.errors import ProblemsError

SIDES = ("right", "left")
JOINT_KINDS = ("hip", "knee", "ankle")
ACTIONS = ("extensor", "flexor")
FLEXION_SENSES = {"counterclockwise": 1.0, "clockwise": -1.0}


class MorphologyError(ProblemsError):
    """A morphology folder failed validation; ``problems`` lists every message."""

    heading = "invalid morphology"


@dataclass(frozen=True)
class Segment:
    """A rigid segment; points are (x_distal_m, y_anterior_m) in its own frame."""

    name: str
    parent: str | None
    side: str  # "right", "left" or "none"
    length_m: float
    mass_kg: float
    com_m: tuple[float, float]
    inertia_about_origin_kg_m2: float
    derived: tuple[str, ...] = ()
    source: str = ""

    @property
    def inertia_about_com_kg_m2(self) -> float:
        """Sagittal moment of inertia about the centre of mass (parallel-axis theorem)."""
        return self.inertia_about_origin_kg_m2 - self.mass_kg * (self.com_m[0] ** 2 + self.com_m[1] ** 2)


@dataclass(frozen=True)
class Joint:
    """A hinge: child segment's origin sits at ``position_m`` in the parent's frame.

    ``flexion_sign`` is +1 if flexion rotates the child counter-clockwise seen from the
    model's right side (walker facing +x), −1 otherwise. Limits in radians, both ≥ 0,
    measured from the standing pose.
    """

    name: str
    parent: str
    child: str
    side: str
    position_m: tuple[float, float]
    flexion_sign: float
    extension_limit_rad: float
    flexion_limit_rad: float
    derived: tuple[str, ...] = ()
    source: str = ""

    @property
    def kind(self) -> str:
        """'hip', 'knee' or 'ankle'."""
        return self.name.split("_", 1)[1]

    @property
    def angle_range_rad(self) -> tuple[float, float]:
        """(lower, upper) limit of the counter-clockwise joint angle, radians."""
        a = self.flexion_sign * self.flexion_limit_rad
        b = -self.flexion_sign * self.extension_limit_rad
        return (min(a, b), max(a, b))


@dataclass(frozen=True)
class PathPoint:
    """One point of a muscle path, fixed in ``segment``'s frame."""

    segment: str
    position_m: tuple[float, float]
    derived: tuple[str, ...] = ()
    source: str = ""


@dataclass(frozen=True)
class Muscle:
    """An aggregated muscle group driven by one controller channel (its joint)."""

    name: str
    side: str
    joint: str
    action: str  # "extensor" or "flexor"
    pcsa_m2: float
    resting_length_m: float  # whole-muscle (fibre + tendon) length: the 2003 human's convention
    path: tuple[PathPoint, ...]
    derived: tuple[str, ...] = ()
    source: str = ""
    fibre_length_m: float | None = None   # for the "fibre" convention (optional columns)
    tendon_length_m: float | None = None

    def length_m(self, convention: str = "whole") -> float:
        """Resting length under a muscle length convention: "whole" (fibre + tendon) or "fibre", m."""
        if convention == "whole":
            return self.resting_length_m
        if convention == "fibre":
            if self.fibre_length_m is None:
                raise ValueError(f"{self.name}: no fibre_length_m in muscles.csv, so the 'fibre' muscle length "
                                 f"convention cannot be used")
            return self.fibre_length_m
        raise ValueError(f"expected muscle length convention 'whole' or 'fibre', found {convention!r}")


@dataclass(frozen=True)
class ContactPoint:
    """A foot-ground contact point, (x_distal_m, y_anterior_m) in ``segment``'s frame."""

    name: str
    segment: str
    side: str
    position_m: tuple[float, float]
    source: str = ""
    derived: tuple[str, ...] = ()

    @property
    def kind(self) -> str:
        """'heel', 'toe', ... (name without the side)."""
        return self.name.split("_", 1)[1]


@dataclass(frozen=True)
class MuscleJointSpan:
    """One joint a muscle-tendon unit crosses (Geyer & Herr 2010 geometry); angles are flexion, rad.

    ``action`` is the unit's action at this joint: a flexor shortens as the joint flexes (ankle
    flexion = plantarflexion). ``arm_model`` "cosine": moment arm r0 cos(θ − θ_max), θ_max =
    ``max_arm_flexion_rad``; "constant": r0 (``max_arm_flexion_rad`` None). At
    ``reference_flexion_rad`` the span adds nothing to the unit's length; ``length_factor`` is GH's ρ.
    """

    joint: str
    action: str  # "extensor" or "flexor"
    moment_arm_m: float  # r0
    arm_model: str  # "constant" or "cosine"
    max_arm_flexion_rad: float | None
    reference_flexion_rad: float
    length_factor: float  # rho
    source: str = ""

    @property
    def sign(self) -> float:
        """+1 for an extensor (lengthens as the joint flexes), −1 for a flexor."""
        return 1.0 if self.action == "extensor" else -1.0


@dataclass(frozen=True)
class MuscleTendonUnit:
    """A Hill-type muscle with a series-elastic tendon (Geyer & Herr 2010), crossing one or two joints.

    Its length is ``mtu_length_m``: l_opt cos(pennation) + l_slack at every span's reference
    flexion, plus each span's length change. ``ranges`` maps a field name (``max_isometric_force_N``,
    ``optimal_fibre_length_m``, ``tendon_slack_length_m``, ``pennation_rad``, ``vmax_lengths_per_s``)
    to its (low, high) in SI units."""

    name: str
    side: str
    group: str  # one of MTU_GROUPS
    max_isometric_force_N: float
    optimal_fibre_length_m: float
    tendon_slack_length_m: float
    pennation_rad: float
    vmax_lengths_per_s: float  # optimal fibre lengths per second
    fast_twitch_fraction: float
    spans: tuple[MuscleJointSpan, ...]
    ranges: dict = field(default_factory=dict, compare=False, hash=False)
    source: str = ""

    @property
    def cos_pennation(self) -> float:
        return math.cos(self.pennation_rad)

    @property
    def reference_length_m(self) -> float:
        """MTU length with every span at its reference flexion: l_opt cos(pennation) + l_slack, m."""
        return self.optimal_fibre_length_m * self.cos_pennation + self.tendon_slack_length_m


def _span_flexion_rad(joint: str, flexion_rad: dict) -> float:
    """The flexion of ``joint`` from a dict keyed by joint name ('right_knee') or, failing that, kind ('knee')."""
    if joint in flexion_rad:
        return float(flexion_rad[joint])
    kind = joint.split("_", 1)[-1]
    if kind in flexion_rad:
        return float(flexion_rad[kind])
    raise KeyError(f"no flexion angle for '{joint}': give it by joint name ('{joint}') or kind ('{kind}')")


def _span_length_change_m(span: MuscleJointSpan, theta: float) -> float:
    """s ρ r0 [sin(θ − θ_max) − sin(θ_ref − θ_max)] (cosine arm) or s ρ r0 (θ − θ_ref) (constant arm), m."""
    k = span.sign * span.length_factor * span.moment_arm_m
    if span.arm_model == "cosine":
        top = span.max_arm_flexion_rad
        return k * (math.sin(theta - top) - math.sin(span.reference_flexion_rad - top))
    return k * (theta - span.reference_flexion_rad)


def _span_length_rate_m(span: MuscleJointSpan, theta: float) -> float:
    """dl/dθ of one span: s ρ r0 cos(θ − θ_max) (cosine arm) or s ρ r0 (constant arm), m per rad."""
    k = span.sign * span.length_factor * span.moment_arm_m
    return k * math.cos(theta - span.max_arm_flexion_rad) if span.arm_model == "cosine" else k


def mtu_length_m(unit: MuscleTendonUnit, flexion_rad: dict[str, float]) -> float:
    """Muscle-tendon length (m) at the joints' flexion angles (rad; 0 standing, flexion positive),
    ``flexion_rad`` keyed by joint name or kind: l_opt cos(pennation) + l_slack + Σ spans."""
    return unit.reference_length_m + sum(_span_length_change_m(s, _span_flexion_rad(s.joint, flexion_rad))
                                         for s in unit.spans)


def mtu_moment_arms_m(unit: MuscleTendonUnit, flexion_rad: dict[str, float]) -> dict[str, float]:
    """{joint name: dl_MTU/dθ (m per rad)} at the given flexion; a flexor's is negative. The joint
    torque in the flexion sense is −F × dl/dθ (so it carries ρ; see morphologies/README.md)."""
    return {s.joint: _span_length_rate_m(s, _span_flexion_rad(s.joint, flexion_rad)) for s in unit.spans}


@dataclass(frozen=True)
class Morphology:
    """A validated species body: segments, joints, muscles and contacts in SI units."""

    name: str
    species: str
    specimen: str
    body_mass_kg: float
    specific_tension_N_per_m2: float
    vmax_lengths_per_s: float
    force_velocity_k: float
    segments: tuple[Segment, ...]
    joints: tuple[Joint, ...]
    muscles: tuple[Muscle, ...]
    contacts: tuple[ContactPoint, ...]
    sources: tuple[str, ...] = ()
    metadata: dict = field(default_factory=dict, compare=False, hash=False)
    folder: str = ""

    def segment(self, name: str) -> Segment:
        return next(s for s in self.segments if s.name == name)

    def joint(self, name: str) -> Joint:
        return next(j for j in self.joints if j.name == name)

    @property
    def root(self) -> Segment:
        return next(s for s in self.segments if s.parent is None)

    @property
    def total_mass_kg(self) -> float:
        return sum(s.mass_kg for s in self.segments)

    # standing posture (metadata standing_posture): flexion of hip, knee, ankle, rad; zeros if absent
    standing_flexion_rad: dict = field(default_factory=lambda: {"hip": 0.0, "knee": 0.0, "ankle": 0.0},
                                       compare=False, hash=False)
    # uncertain values: {(file, row name, column): (low, high, source)}; metadata keys under ("metadata.yaml", "", key)
    ranges: dict = field(default_factory=dict, compare=False, hash=False)
    # muscle-tendon units (Geyer & Herr 2010) of the optional muscle_tendon_units.csv / _spans.csv; () without them
    muscle_tendon_units: tuple[MuscleTendonUnit, ...] = ()
    # range-of-motion limits of the muscle-tendon model (optional muscle_tendon_joint_limits.csv):
    # {joint: (extension limit, flexion limit) rad}; joints.csv's limits where a joint is absent
    muscle_tendon_joint_limits: dict = field(default_factory=dict, compare=False, hash=False)

    def muscle_constants(self, convention: str = "whole") -> tuple[float, float]:
        """(specific tension N/m², vmax in resting lengths/s) under a muscle length convention.

        "whole": the metadata's top-level constants (the 2003 human's: whole-muscle lengths at
        6 lengths/s); "fibre": the metadata's `fibre_convention` mapping (fibre lengths at the
        source model's vmax factor)."""
        if convention == "whole":
            return self.specific_tension_N_per_m2, self.vmax_lengths_per_s
        if convention == "fibre":
            fibre = self.metadata.get("fibre_convention")
            if not isinstance(fibre, dict):
                raise ValueError(f"{self.folder or self.name}: metadata.yaml has no fibre_convention, so the 'fibre' "
                                 f"muscle length convention cannot be used")
            return float(fibre["specific_tension_N_per_m2"]), float(fibre["vmax_lengths_per_s"])
        raise ValueError(f"expected muscle length convention 'whole' or 'fibre', found {convention!r}")

    def max_tension_N(self, muscle: Muscle, convention: str = "whole") -> float:
        """Isometric force at full activation, T0 = PCSA × specific tension (N)."""
        return muscle.pcsa_m2 * self.muscle_constants(convention)[0]

    def vmax_m_per_s(self, muscle: Muscle, convention: str = "whole") -> float:
        """Maximum shortening velocity (m/s) = vmax (lengths/s) × resting length of the convention."""
        return self.muscle_constants(convention)[1] * muscle.length_m(convention)


# ---------------------------------------------------------------------------------------
# Loading and validation


class _Table:
    """Rows of one CSV file with typed, error-collecting accessors.

    Row numbers are the file's line numbers (the header is row 1), as a text editor or a
    spreadsheet shows them.
    """

    def __init__(self, folder: Path, filename: str, required: list[str], problems: list[str]):
        self.filename = filename
        self.path = folder / filename
        self.problems = problems
        self.rows: list[tuple[int, dict]] = []
        self.known_derived = NUMERIC_COLUMNS.get(filename, [])
        if not self.path.is_file():
            problems.append(f"{self.path}: file missing; expected a CSV table with columns {', '.join(required)}")
            return
        with open(self.path, newline="", encoding="utf-8-sig") as handle:
            reader = csv.reader(handle)
            header = [h.strip() for h in next(reader, [])]
            missing = [c for c in required if c not in header]
            unknown = [h for h in header if h not in required and h != "derived" and not _is_range_column(h)]
            for c in missing:
                close = difflib.get_close_matches(c, unknown, n=1, cutoff=0.5)
                hint = f"'{close[0]}' in its place" if close else f"header {', '.join(header) or '(empty)'}"
                problems.append(f"{self.path}:1:{c}: expected column '{c}', found {hint}")
            for c in {h for h in header if header.count(h) > 1}:
                problems.append(f"{self.path}:1:{c}: expected each column once, found '{c}' {header.count(c)} times")
            if missing:
                return
            for values in reader:
                number = reader.line_num
                if not any(v.strip() for v in values):
                    continue
                if len(values) > len(header):
                    problems.append(f"{self.path}:{number}: expected {len(header)} fields, found {len(values)}")
                cells = [v.strip() for v in values] + [""] * (len(header) - len(values))
                self.rows.append((number, dict(zip(header, cells))))

    def err(self, row: int, column: str, message: str) -> None:
        self.problems.append(f"{self.path}:{row}:{column}: {message}")

    def text(self, row: int, values: dict, column: str, allowed=None, optional=False) -> str | None:
        value = values.get(column, "")
        if not value:
            if not optional:
                self.err(row, column, "expected a value, found an empty cell")
            return None
        if allowed is not None and value not in allowed:
            self.err(row, column, f"expected one of {', '.join(allowed)}, found '{value}'")
            return None
        return value

    def number(self, row: int, values: dict, column: str, minimum=None, positive=False, maximum=None) -> float | None:
        raw = values.get(column, "")
        if not raw:
            self.err(row, column, "expected a number, found an empty cell")
            return None
        try:
            value = float(raw)
        except ValueError:
            self.err(row, column, f"expected a number, found '{raw}'")
            return None
        if not math.isfinite(value):
            self.err(row, column, f"expected a finite number, found '{raw}'")
            return None
        if positive and value <= 0:
            self.err(row, column, f"expected a positive number, found {raw}")
            return None
        if minimum is not None and value < minimum:
            self.err(row, column, f"expected a number >= {minimum}, found {raw}")
            return None
        if maximum is not None and value > maximum:
            self.err(row, column, f"expected a number <= {maximum}, found {raw}")
            return None
        return value

    def derived(self, row: int, values: dict) -> tuple[str, ...]:
        """The row's `derived` cell: names of its numeric columns that were derived, not measured."""
        raw = values.get("derived", "")
        names = tuple(n.strip() for n in raw.split("|") if n.strip())
        for n in names:
            if n not in self.known_derived:
                self.err(row, "derived", f"expected column names from {', '.join(self.known_derived)} separated "
                         f"by '|', found '{n}'")
        return names

    def unique(self, row: int, values: dict, column: str, seen: dict) -> None:
        name = values.get(column, "")
        if name in seen:
            self.err(row, column, f"expected a unique name, found '{name}' again (first on row {seen[name]})")
        else:
            seen[name] = row


SEGMENT_COLUMNS = ["segment", "parent", "side", "length_m", "mass_kg", "com_x_distal_m", "com_y_anterior_m",
                   "inertia_about_origin_kg_m2", "source"]
JOINT_COLUMNS = ["joint", "parent", "child", "side", "x_distal_m", "y_anterior_m", "flexion_sense",
                 "extension_limit_deg", "flexion_limit_deg", "source"]
MUSCLE_COLUMNS = ["muscle", "side", "joint", "action", "pcsa_m2", "resting_length_m", "source"]
PATH_COLUMNS = ["muscle", "point", "segment", "x_distal_m", "y_anterior_m", "source"]
CONTACT_COLUMNS = ["contact", "segment", "side", "x_distal_m", "y_anterior_m", "source"]
# numeric columns of each table: the names a row's optional `derived` cell may list
NUMERIC_COLUMNS = {
    "segments.csv": ["length_m", "mass_kg", "com_x_distal_m", "com_y_anterior_m", "inertia_about_origin_kg_m2"],
    "joints.csv": ["x_distal_m", "y_anterior_m", "extension_limit_deg", "flexion_limit_deg"],
    "muscles.csv": ["pcsa_m2", "resting_length_m", "fibre_length_m", "tendon_length_m"],
    "muscle_paths.csv": ["x_distal_m", "y_anterior_m"],
    "contacts.csv": ["x_distal_m", "y_anterior_m"],
}
MUSCLE_LENGTH_CONVENTIONS = ("whole", "fibre")
METADATA_KEYS = {
    "species": str, "specimen": str, "body_mass_kg": float, "specific_tension_N_per_m2": float,
    "vmax_lengths_per_s": float, "force_velocity_k": float, "sources": list,
}
BODY_MASS_TOLERANCE = 0.01  # declared body mass must match the segments' sum within 1 %
LENGTH_TOLERANCE = 0.01  # a limb segment's length_m must match the distance to its distal joint within 1 %
MIN_MOMENT_ARM_M = 0.001  # a muscle must act on its joint in the standing pose with at least 1 mm moment arm
# flexion turns the child this way, seen from the model's right side with the walker facing +x
EXPECTED_FLEXION_SENSE = {
    "hip": ("counterclockwise", "hip flexion swings the thigh forward"),
    "knee": ("clockwise", "knee flexion brings the heel toward the buttock"),
    "ankle": ("clockwise", "ankle flexion is plantarflexion, toes down"),
}


def _side_of(name: str) -> str:
    head = name.split("_", 1)[0]
    return head if head in SIDES and "_" in name else "none"


def _kind_of(name: str) -> str:
    """Name without its side prefix: 'right_thigh' -> 'thigh', 'hat' -> 'hat'."""
    return name.split("_", 1)[1] if _side_of(name) != "none" else name


def did_you_mean(value: str, choices) -> str:
    """' (did you mean 'x'?)' for the closest of ``choices`` to a misspelt ``value``, else ''."""
    close = difflib.get_close_matches(value, list(choices), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _check_side(table: "_Table", row: int, label: str, name: str | None, side: str | None) -> None:
    """A sided item's name starts with its side: right_knee has side right."""
    if not name or not side:
        return
    if side in SIDES and _side_of(name) == "none":
        table.err(row, label, f"expected a {side} {label} named '{side}_...' (names start with their side), found '{name}'")
    elif side != _side_of(name):
        table.err(row, "side", f"expected '{_side_of(name)}' for a {label} named '{name}', found '{side}'")


RANGE_SUFFIXES = ("_low", "_high")


def _is_range_column(header: str) -> bool:
    """``<numeric column>_low`` / ``_high`` (any table) or ``range_source``: uncertainty columns."""
    return header == "range_source" or any(header.endswith(s) and len(header) > len(s) for s in RANGE_SUFFIXES)


def _check_ranges(table: "_Table", key_column: str, ranges: dict) -> None:
    """Check every row's ``C_low`` <= C <= ``C_high``; record {(file, key, C): (low, high, source)}.

    Both bounds of a pair are needed where either is given, each a number, with a
    ``range_source`` cell saying where the range comes from."""
    pairs = sorted({h[:-len(s)] for _, v in table.rows[:1] for h in v for s in RANGE_SUFFIXES
                    if h.endswith(s) and len(h) > len(s)})
    for row, v in table.rows:
        for column in pairs:
            lo_raw, hi_raw = v.get(column + "_low", ""), v.get(column + "_high", "")
            if not lo_raw and not hi_raw:
                continue
            if column not in v:
                table.err(row, column + "_low", f"expected a range for a column of this table, found no column '{column}'")
                continue
            lo = table.number(row, v, column + "_low")
            hi = table.number(row, v, column + "_high")
            value = table.number(row, v, column)
            if None in (lo, hi, value):
                continue
            if lo > hi:
                table.err(row, column + "_low", f"expected {column}_low <= {column}_high, found {lo:g} > {hi:g}")
                continue
            if not lo <= value <= hi:
                table.err(row, column, f"expected a value inside its range [{lo:g}, {hi:g}] "
                          f"({column}_low, {column}_high), found {value:g}")
                continue
            if not v.get("range_source"):
                table.err(row, "range_source", f"expected the source of the range given for {column}, found an "
                          f"empty cell")
            ranges[(table.filename, v.get(key_column, ""), column)] = (lo, hi, v.get("range_source", ""))


def _check_metadata_ranges(path: Path, meta: dict, problems: list[str], ranges: dict) -> None:
    """metadata.yaml ``ranges: {key: {low, high, source}}`` for its numeric keys (e.g. body_mass_kg)."""
    spec = meta.get("ranges")
    if spec is None:
        return
    if not isinstance(spec, dict):
        problems.append(f"{path}:ranges: expected a mapping of key to {{low, high, source}}, found {spec!r}")
        return
    for key, r in spec.items():
        value = meta.get(key)
        where = f"{path}:ranges.{key}"
        if not isinstance(r, dict) or not all(isinstance(r.get(b), (int, float)) and not isinstance(r.get(b), bool)
                                              for b in ("low", "high")) or not r.get("source"):
            problems.append(f"{where}: expected {{low: number, high: number, source: text}}, found {r!r}")
        elif not isinstance(value, (int, float)) or isinstance(value, bool):
            problems.append(f"{where}: expected a numeric metadata key '{key}' to give a range for, found {value!r}")
        elif r["low"] > r["high"]:
            problems.append(f"{where}.low: expected low <= high, found {r['low']:g} > {r['high']:g}")
        elif not r["low"] <= value <= r["high"]:
            problems.append(f"{path}:{key}: expected a value inside its range [{r['low']:g}, {r['high']:g}], "
                            f"found {value:g}")
        else:
            ranges[("metadata.yaml", "", key)] = (float(r["low"]), float(r["high"]), str(r["source"]))


def _check_fibre_convention(path: Path, meta: dict, muscle_table: "_Table", problems: list[str]) -> None:
    """Optional metadata ``fibre_convention: {specific_tension_N_per_m2, vmax_lengths_per_s, source}``;
    it needs fibre_length_m on every muscle row."""
    spec = meta.get("fibre_convention")
    if spec is None:
        return
    keys = ("specific_tension_N_per_m2", "vmax_lengths_per_s")
    if not isinstance(spec, dict) or not spec.get("source") or not all(
            isinstance(spec.get(k), (int, float)) and not isinstance(spec.get(k), bool) and spec.get(k) > 0 for k in keys):
        problems.append(f"{path}:fibre_convention: expected {{specific_tension_N_per_m2: > 0, vmax_lengths_per_s: > 0, "
                        f"source: text}}, found {spec!r}")
        return
    for row, v in muscle_table.rows:
        if not v.get("fibre_length_m"):
            muscle_table.err(row, "fibre_length_m", "expected a fibre length (metadata.yaml gives a fibre_convention), "
                             "found an empty cell or no column")


POSTURE_KEYS = {"hip": "hip_flexion_deg", "knee": "knee_flexion_deg", "ankle": "ankle_flexion_deg"}


def _standing_posture(path: Path, meta: dict, joints: dict, problems: list[str]) -> dict:
    """metadata ``standing_posture`` (flexion in degrees, with a source) as {joint kind: rad}; zeros if absent.

    Each angle must lie within its right-side joint's range (extension limit as a negative
    flexion)."""
    out = {k: 0.0 for k in POSTURE_KEYS}
    spec = meta.get("standing_posture")
    if spec is None:
        return out
    if not isinstance(spec, dict) or not spec.get("source"):
        problems.append(f"{path}:standing_posture: expected a mapping of {', '.join(POSTURE_KEYS.values())} (deg) "
                        f"and source (text), found {spec!r}")
        return out
    unknown = set(spec) - set(POSTURE_KEYS.values()) - {"source", "note"}
    for key in sorted(unknown):
        problems.append(f"{path}:standing_posture.{key}: expected one of {', '.join(POSTURE_KEYS.values())}, "
                        f"source, note; found '{key}'{did_you_mean(key, POSTURE_KEYS.values())}")
    for kind, key in POSTURE_KEYS.items():
        value = spec.get(key, 0.0)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            problems.append(f"{path}:standing_posture.{key}: expected a number of degrees, found {value!r}")
            continue
        joint = joints.get(f"right_{kind}")
        lo, hi = (0.0 - math.degrees(joint.extension_limit_rad), math.degrees(joint.flexion_limit_rad)) if joint \
            else (-math.inf, math.inf)
        if not lo <= value <= hi:
            problems.append(f"{path}:standing_posture.{key}: expected a flexion within the joint's range "
                            f"[{lo:g}, {hi:g}] deg, found {value:g}")
            continue
        out[kind] = math.radians(value)
    return out


def _load_metadata(folder: Path, problems: list[str]) -> dict:
    path = folder / "metadata.yaml"
    if not path.is_file():
        problems.append(f"{path}: file missing; expected keys {', '.join(METADATA_KEYS)}")
        return {}
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as exc:
        problems.append(f"{path}: expected valid YAML, found a syntax error: {exc}")
        return {}
    if not isinstance(meta, dict):
        problems.append(f"{path}: expected a mapping of keys to values, found {type(meta).__name__}")
        return {}
    for key, kind in METADATA_KEYS.items():
        if key not in meta:
            problems.append(f"{path}:{key}: expected key '{key}' ({kind.__name__}), found nothing")
            continue
        value = meta[key]
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                problems.append(f"{path}:{key}: expected a positive number, found {value!r}")
        elif not isinstance(value, kind):
            problems.append(f"{path}:{key}: expected {kind.__name__}, found {value!r}")
    derivation = meta.get("derivation")
    if derivation is not None:
        if not isinstance(derivation, dict) or not isinstance(derivation.get("command"), str):
            problems.append(f"{path}:derivation: expected a mapping with at least 'command' (text), found {derivation!r}")
    return meta


def _model_xy(point: tuple[float, float]) -> tuple[float, float]:
    """Segment-frame (x_distal, y_anterior) to the planar model frame (x forward, y up) in the standing pose."""
    return (point[1], -point[0])


def standing_origins_m(segments: dict[str, Segment], joints: dict[str, Joint]) -> dict[str, tuple[float, float]]:
    """Each segment's origin in the model frame (x forward, y up; hip at 0, 0) in the standing pose, m.

    Every segment frame is upright in the standing pose, so a point p of a segment sits at
    origin + (p.y_anterior, -p.x_distal). Segments not reachable from the root are left out.
    """
    by_child = {j.child: j for j in joints.values()}
    origins: dict[str, tuple[float, float]] = {}

    def origin(name: str, depth: int = 0):
        if name in origins or depth > len(segments):
            return origins.get(name)
        seg = segments.get(name)
        if seg is None:
            return None
        if seg.parent is None:
            origins[name] = (0.0, 0.0)
        else:
            joint = by_child.get(name)
            base = origin(seg.parent, depth + 1)
            if joint is None or base is None:
                return None
            dx, dy = _model_xy(joint.position_m)
            origins[name] = (base[0] + dx, base[1] + dy)
        return origins[name]

    for name in segments:
        origin(name)
    return origins


def _flexion_moment_arm_m(points: list[PathPoint], joint: Joint, moving: set[str],
                          origins: dict[str, tuple[float, float]]) -> float:
    """-dL/dθ of a path as ``joint`` flexes from the standing pose (m per rad; > 0: shortening flexes)."""
    px, py = origins[joint.child]
    world = []
    for p in points:
        ox, oy = origins[p.segment]
        dx, dy = _model_xy(p.position_m)
        world.append((ox + dx, oy + dy, p.segment in moving))

    def length(angle: float) -> float:
        c, s = math.cos(angle), math.sin(angle)
        pts = [((px + c * (x - px) - s * (y - py), py + s * (x - px) + c * (y - py)) if move else (x, y))
               for x, y, move in world]
        return sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))

    h = 1e-5
    sign = joint.flexion_sign
    return -(length(sign * h) - length(-sign * h)) / (2 * h)


def _check_limits(table: "_Table", row: int, name: str | None, ext: float | None, flex: float | None) -> bool:
    """Range of motion in degrees, both limits positive magnitudes from the standing pose; False if bad."""
    ok = True
    for column, value, word in (("extension_limit_deg", ext, "extension"), ("flexion_limit_deg", flex, "flexion")):
        if value is None:
            ok = False
        elif value < 0:
            table.err(row, column, f"expected the {word} limit as a magnitude >= 0 deg from the standing pose "
                      f"(both limits are positive; flexion_sense gives their direction, and the standing pose "
                      f"must lie inside the range), found {value:g}; write {abs(value):g} for {abs(value):g} deg "
                      f"of {word}")
            ok = False
        elif value > 180:
            table.err(row, column, f"expected the {word} limit in degrees, at most 180, found {value:g}")
            ok = False
    if not ok:
        return False
    total = ext + flex
    if total == 0:
        table.err(row, "flexion_limit_deg", f"expected a range of motion (extension + flexion limits > 0 deg), "
                  f"found extension 0 and flexion 0: the joint could not move")
        return False
    if total < 2 * math.pi:
        table.err(row, "flexion_limit_deg", f"expected limits in degrees, found extension {ext:g} and flexion "
                  f"{flex:g} (a total range of {total:g} deg); if these are radians write "
                  f"{math.degrees(ext):.4g} and {math.degrees(flex):.4g}")
        return False
    if total >= 360:
        table.err(row, "flexion_limit_deg", f"expected extension + flexion limits < 360 deg (the limits would "
                  f"overlap), found {ext:g} + {flex:g} = {total:g}")
        return False
    if name and _kind_of(name) == "knee" and flex < ext:
        table.err(row, "flexion_limit_deg", f"expected a knee to flex further than it extends, found flexion "
                  f"limit {flex:g} deg < extension limit {ext:g} deg: are extension_limit_deg and "
                  f"flexion_limit_deg swapped?")
        return False
    return True


class _Loading:
    """What `load_morphology`'s steps share: the folder, the problems found so far, the tables read and
    what was parsed from them (set by each step in turn)."""

    def __init__(self, folder: Path, problems: list[str], meta: dict):
        self.folder, self.problems, self.meta = folder, problems, meta


def _load_segments(st: _Loading) -> None:
    """segments.csv: typed rows, one root, parents that exist, no cycles."""
    folder, problems = st.folder, st.problems
    seg_table = _Table(folder, "segments.csv", SEGMENT_COLUMNS, problems)
    segments: dict[str, Segment] = {}
    seg_rows: dict[str, int] = {}
    for row, v in seg_table.rows:
        seg_table.unique(row, v, "segment", seg_rows)
        name = seg_table.text(row, v, "segment")
        side = seg_table.text(row, v, "side", allowed=("right", "left", "none"))
        length = seg_table.number(row, v, "length_m", positive=True)
        mass = seg_table.number(row, v, "mass_kg", positive=True)
        cx = seg_table.number(row, v, "com_x_distal_m")
        cy = seg_table.number(row, v, "com_y_anterior_m")
        inertia = seg_table.number(row, v, "inertia_about_origin_kg_m2", positive=True)
        derived = seg_table.derived(row, v)
        _check_side(seg_table, row, "segment", name, side)
        if None in (name, side, length, mass, cx, cy, inertia):
            continue
        if inertia - mass * (cx * cx + cy * cy) <= 0:
            seg_table.err(row, "inertia_about_origin_kg_m2",
                          f"expected more than mass x (CM distance)^2 = {mass * (cx * cx + cy * cy):.4g} kg m^2 "
                          f"(inertia about the CM must be positive), found {inertia}")
            continue
        segments[name] = Segment(name, v.get("parent") or None, side, length, mass, (cx, cy), inertia,
                                 derived, v.get("source", ""))
    seg_parents = {v.get("segment", ""): (row, v.get("parent", "")) for row, v in seg_table.rows}
    roots = [n for n, (_, parent) in seg_parents.items() if not parent]
    if seg_table.rows and len(roots) != 1:
        problems.append(f"{seg_table.path}: expected exactly one root segment (empty parent), found "
                        f"{roots or 'none'}")
    for name, (row, parent) in seg_parents.items():
        if parent and parent not in seg_rows:
            seg_table.err(row, "parent", f"expected a segment named in segments.csv, found '{parent}'"
                          f"{did_you_mean(parent, seg_rows)}")
    # the tree must be acyclic: walking parents from any segment reaches the root
    for name, (row, _) in seg_parents.items():
        seen, cur = set(), name
        while cur in seg_parents and seg_parents[cur][1]:
            if cur in seen:
                seg_table.err(row, "parent", f"expected a tree, found a cycle through '{name}'")
                break
            seen.add(cur)
            cur = seg_parents[cur][1]
    st.seg_table, st.segments, st.seg_rows = seg_table, segments, seg_rows
    st.seg_parents, st.roots = seg_parents, roots


def _load_joints(st: _Loading) -> None:
    """joints.csv: typed rows, the segment tree, flexion senses, limits, the hip-knee-ankle chain and limb lengths."""
    folder, problems, seg_table, segments, seg_rows = st.folder, st.problems, st.seg_table, st.segments, st.seg_rows
    seg_parents, roots = st.seg_parents, st.roots
    joint_table = _Table(folder, "joints.csv", JOINT_COLUMNS, problems)
    joints: dict[str, Joint] = {}
    joint_rows: dict[str, int] = {}
    children_seen: dict[str, int] = {}
    for row, v in joint_table.rows:
        joint_table.unique(row, v, "joint", joint_rows)
        name = joint_table.text(row, v, "joint")
        if name and (_side_of(name) == "none" or _kind_of(name) not in JOINT_KINDS):
            joint_table.err(row, "joint", f"expected <side>_<{'|'.join(JOINT_KINDS)}> (e.g. right_knee), found '{name}'")
            name = None
        parent = joint_table.text(row, v, "parent")
        child = joint_table.text(row, v, "child")
        side = joint_table.text(row, v, "side", allowed=SIDES)
        x = joint_table.number(row, v, "x_distal_m")
        y = joint_table.number(row, v, "y_anterior_m")
        sense = joint_table.text(row, v, "flexion_sense", allowed=tuple(FLEXION_SENSES))
        ext = joint_table.number(row, v, "extension_limit_deg")
        flex = joint_table.number(row, v, "flexion_limit_deg")
        derived = joint_table.derived(row, v)
        for col, seg in (("parent", parent), ("child", child)):
            if seg and seg_rows and seg not in seg_rows:
                joint_table.err(row, col, f"expected a segment named in segments.csv, found '{seg}'"
                                f"{did_you_mean(seg, seg_rows)}")
        if child and child in seg_parents and parent in seg_rows and seg_parents[child][1] != parent:
            joint_table.err(row, "parent", f"expected '{seg_parents[child][1]}' (the parent of '{child}' in "
                            f"segments.csv), found '{parent}'")
        if child and side and child in segments and segments[child].side != side:
            joint_table.err(row, "child", f"expected a {side} segment, found '{child}' ({segments[child].side})")
        if child:
            if child in children_seen:
                joint_table.err(row, "child", f"expected one joint per segment, found '{child}' again "
                                f"(row {children_seen[child]})")
            children_seen[child] = row
        if name:
            _check_side(joint_table, row, "joint", name, side)
        if name and sense and sense != EXPECTED_FLEXION_SENSE[_kind_of(name)][0]:
            want, why = EXPECTED_FLEXION_SENSE[_kind_of(name)]
            joint_table.err(row, "flexion_sense", f"expected '{want}' for a {_kind_of(name)} ({why}: seen from the "
                            f"model's right side with the walker facing +x), found '{sense}'")
            sense = None
        limits_ok = _check_limits(joint_table, row, name, ext, flex)
        if not limits_ok or None in (name, parent, child, side, x, y, sense):
            continue
        joints[name] = Joint(name, parent, child, side, (x, y), FLEXION_SENSES[sense], math.radians(ext),
                             math.radians(flex), derived, v.get("source", ""))
    for name in segments:
        if segments[name].parent is not None and name not in children_seen and joint_table.rows:
            problems.append(f"{joint_table.path}: expected a joint whose child is '{name}', found none")
    # the controller's chain on each side: root -> hip -> knee -> ankle
    for j in joints.values():
        upstream = {"hip": None, "knee": f"{j.side}_hip", "ankle": f"{j.side}_knee"}[j.kind]
        if upstream is None:
            if roots and j.parent != roots[0]:
                joint_table.err(joint_rows[j.name], "parent", f"expected the root segment '{roots[0]}' as the "
                                f"parent of a hip, found '{j.parent}'")
        elif upstream in joints and joints[upstream].child != j.parent:
            joint_table.err(joint_rows[j.name], "parent", f"expected '{joints[upstream].child}' (the child of "
                            f"{upstream}) as the parent of {j.name}, found '{j.parent}'")
    # a limb segment's length is the distance from its origin to its distal joint
    for j in joints.values():
        seg = segments.get(j.parent)
        if seg is None or seg.parent is None:
            continue
        distance = math.hypot(*j.position_m)
        if abs(distance - seg.length_m) > LENGTH_TOLERANCE * seg.length_m:
            seg_table.err(seg_rows[seg.name], "length_m", f"expected the distance from the origin of '{seg.name}' to "
                          f"{j.name} ({distance:.4g} m, joints.csv row {joint_rows[j.name]}) within 1 %, "
                          f"found {seg.length_m:g}")
    st.joint_table, st.joints, st.joint_rows, st.children_seen = joint_table, joints, joint_rows, children_seen


def _load_muscles(st: _Loading) -> None:
    """muscles.csv and muscle_paths.csv: typed rows, sides, joints, one origin ... one insertion per path."""
    folder, problems, segments, seg_rows, joints = st.folder, st.problems, st.segments, st.seg_rows, st.joints
    joint_rows = st.joint_rows
    muscle_table = _Table(folder, "muscles.csv", MUSCLE_COLUMNS, problems)
    path_table = _Table(folder, "muscle_paths.csv", PATH_COLUMNS, problems)
    paths: dict[str, list[tuple[int, str, PathPoint]]] = {}
    broken_paths: set[str] = set()  # muscles with a path row already reported
    muscle_names = {v.get("muscle", ""): row for row, v in muscle_table.rows}
    for row, v in path_table.rows:
        muscle = path_table.text(row, v, "muscle")
        point = path_table.text(row, v, "point", allowed=("origin", "via", "insertion"))
        seg = path_table.text(row, v, "segment")
        x = path_table.number(row, v, "x_distal_m")
        y = path_table.number(row, v, "y_anterior_m")
        derived = path_table.derived(row, v)
        if seg and seg_rows and seg not in seg_rows:
            path_table.err(row, "segment", f"expected a segment named in segments.csv, found '{seg}'"
                           f"{did_you_mean(seg, seg_rows)}")
            seg = None
        msides = {v2.get("side") for r2, v2 in muscle_table.rows if v2.get("muscle") == muscle}
        if seg and seg in segments and segments[seg].side != "none" and msides and segments[seg].side not in msides:
            path_table.err(row, "segment", f"expected a segment on the muscle's side ({', '.join(sorted(msides))}) "
                           f"or the root, found '{seg}' ({segments[seg].side})")
            seg = None
        if None in (muscle, point, seg, x, y):
            if muscle:
                broken_paths.add(muscle)
            continue
        paths.setdefault(muscle, []).append((row, point, PathPoint(seg, (x, y), derived, v.get("source", ""))))
    muscles: dict[str, Muscle] = {}
    muscle_rows: dict[str, int] = {}
    unresolved_joints = False
    for row, v in muscle_table.rows:
        muscle_table.unique(row, v, "muscle", muscle_rows)
        name = muscle_table.text(row, v, "muscle")
        side = muscle_table.text(row, v, "side", allowed=SIDES)
        joint = muscle_table.text(row, v, "joint")
        action = muscle_table.text(row, v, "action", allowed=ACTIONS)
        pcsa = muscle_table.number(row, v, "pcsa_m2", positive=True)
        rest = muscle_table.number(row, v, "resting_length_m", positive=True)
        fibre = muscle_table.number(row, v, "fibre_length_m", positive=True) if v.get("fibre_length_m") else None
        tendon = muscle_table.number(row, v, "tendon_length_m", minimum=0.0) if v.get("tendon_length_m") else None
        derived = muscle_table.derived(row, v)
        if joint and joint_rows and joint not in joint_rows:
            muscle_table.err(row, "joint", f"expected a joint named in joints.csv, found '{joint}'"
                             f"{did_you_mean(joint, joint_rows)}")
            joint = None
            unresolved_joints = True
        _check_side(muscle_table, row, "muscle", name, side)
        if joint and side and joint in joints and joints[joint].side != side:
            muscle_table.err(row, "joint", f"expected a {side} joint, found '{joint}'")
            joint = None
        points = paths.get(name, []) if name else []
        kinds = [p[1] for p in points]
        if name and name not in broken_paths and (len(points) < 2 or kinds[0] != "origin" or kinds[-1] != "insertion"
                                                  or any(k != "via" for k in kinds[1:-1])):
            muscle_table.err(row, "muscle", f"expected a path in muscle_paths.csv: one origin, any via points, one "
                             f"insertion, in that order; found {kinds or 'no points'} for '{name}'")
            continue
        if None in (name, side, joint, action, pcsa, rest) or name in broken_paths:
            continue
        muscles[name] = Muscle(name, side, joint, action, pcsa, rest, tuple(p[2] for p in points), derived,
                               v.get("source", ""), fibre, tendon)
    for name, points in paths.items():
        if name not in muscle_rows:
            path_table.err(points[0][0], "muscle", f"expected a muscle named in muscles.csv, found '{name}'"
                           f"{did_you_mean(name, muscle_rows)}")
    st.muscle_table, st.path_table, st.paths = muscle_table, path_table, paths
    st.broken_paths, st.muscles, st.muscle_rows = broken_paths, muscles, muscle_rows
    st.unresolved_joints = unresolved_joints


def _check_muscle_actions(st: _Loading) -> None:
    """Each muscle crosses its joint and pulls the way its action says in the standing pose."""
    segments, joints, muscle_table, paths, muscles = st.segments, st.joints, st.muscle_table, st.paths, st.muscles
    muscle_rows = st.muscle_rows
    # each muscle must cross its joint and pull the way its action says, in the standing pose
    origins = standing_origins_m(segments, joints)
    for m in muscles.values():
        joint = joints.get(m.joint)
        if joint is None or any(p.segment not in origins for p in m.path) or joint.child not in origins:
            continue
        moving = {s for s in segments if _descends_from(s, joint.child, segments)}
        rows = f"muscle_paths.csv rows {paths[m.name][0][0]}-{paths[m.name][-1][0]}"
        if all(p.segment in moving for p in m.path) or not any(p.segment in moving for p in m.path):
            muscle_table.err(muscle_rows[m.name], "joint", f"expected a path crossing {joint.name} (points on both "
                             f"'{joint.parent}' and '{joint.child}' sides), found all points on "
                             f"{sorted({p.segment for p in m.path})} ({rows})")
            continue
        arm = _flexion_moment_arm_m(list(m.path), joint, moving, origins)
        pull = arm if m.action == "flexor" else -arm
        if pull < MIN_MOMENT_ARM_M:
            effect = "extends" if arm < 0 else "flexes"
            muscle_table.err(muscle_rows[m.name], "action",
                             f"expected this {m.action} to {'flex' if m.action == 'flexor' else 'extend'} "
                             f"{joint.name} in the standing pose (moment arm >= {MIN_MOMENT_ARM_M * 1000:g} mm), "
                             f"found its path {effect} it (flexion moment arm {arm * 1000:+.1f} mm); check the "
                             f"action or the points in {rows}")


def _load_contacts(st: _Loading) -> None:
    """contacts.csv: typed rows on existing feet of the right side."""
    folder, problems, segments, seg_rows = st.folder, st.problems, st.segments, st.seg_rows
    contact_table = _Table(folder, "contacts.csv", CONTACT_COLUMNS, problems)
    contacts: dict[str, ContactPoint] = {}
    contact_rows: dict[str, int] = {}
    for row, v in contact_table.rows:
        contact_table.unique(row, v, "contact", contact_rows)
        name = contact_table.text(row, v, "contact")
        seg = contact_table.text(row, v, "segment")
        side = contact_table.text(row, v, "side", allowed=SIDES)
        x = contact_table.number(row, v, "x_distal_m")
        y = contact_table.number(row, v, "y_anterior_m")
        derived = contact_table.derived(row, v)
        if seg and seg_rows and seg not in seg_rows:
            contact_table.err(row, "segment", f"expected a segment named in segments.csv, found '{seg}'"
                              f"{did_you_mean(seg, seg_rows)}")
            continue
        _check_side(contact_table, row, "contact", name, side)
        if seg and side and seg in segments and segments[seg].side != side:
            contact_table.err(row, "segment", f"expected a {side} segment, found '{seg}' ({segments[seg].side})")
            continue
        if None in (name, seg, side, x, y):
            continue
        contacts[name] = ContactPoint(name, seg, side, (x, y), v.get("source", ""), derived)
    st.contact_table, st.contacts, st.contact_rows = contact_table, contacts, contact_rows


def _check_completeness(st: _Loading) -> None:
    """Left/right twins, the controller's joints and groups, contacts on both feet."""
    problems, seg_table, seg_rows, joint_table = st.problems, st.seg_table, st.seg_rows, st.joint_table
    joint_rows, muscle_table, muscle_rows = st.joint_rows, st.muscle_table, st.muscle_rows
    unresolved_joints, contact_table, contact_rows = st.unresolved_joints, st.contact_table, st.contact_rows
    for label, table, names in (("segment", seg_table, seg_rows), ("joint", joint_table, joint_rows),
                                ("muscle", muscle_table, muscle_rows), ("contact", contact_table, contact_rows)):
        for name, row in names.items():
            side = _side_of(name)
            if side == "none":
                continue
            twin = ("left" if side == "right" else "right") + name[len(side):]
            if twin not in names:
                table.err(row, label, f"expected the {label} '{twin}' on the other side too, found only '{name}'")
    # the 2003 controller needs, per side: hip, knee and ankle joints, each with a flexor and an extensor
    if joint_table.rows and muscle_table.rows and not unresolved_joints:
        for side in SIDES:
            for kind in JOINT_KINDS:
                jname = f"{side}_{kind}"
                if jname not in joint_rows:
                    problems.append(f"{joint_table.path}: expected a joint '{jname}' (the controller drives "
                                    f"hip, knee and ankle on each side), found none")
                    continue
                for action in ACTIONS:
                    if not any(v.get("joint") == jname and v.get("action") == action for _, v in muscle_table.rows):
                        problems.append(f"{muscle_table.path}: expected at least one {action} of '{jname}' "
                                        f"(the controller drives both groups of each joint), found none")
    if contact_table.rows:
        for side in SIDES:
            if not any(v.get("side") == side for _, v in contact_table.rows):
                problems.append(f"{contact_table.path}: expected contact points on the {side} foot, found none")


def _check_extras(st: _Loading) -> None:
    """Ranges (value_low <= value <= value_high), the fibre convention, the standing posture and the body mass
    against the segments' sum."""
    folder, problems, meta, seg_table, segments = st.folder, st.problems, st.meta, st.seg_table, st.segments
    joint_table, joints, muscle_table, path_table = st.joint_table, st.joints, st.muscle_table, st.path_table
    contact_table = st.contact_table
    ranges: dict = {}
    for table, key in ((seg_table, "segment"), (joint_table, "joint"), (muscle_table, "muscle"),
                       (path_table, "muscle"), (contact_table, "contact")):
        _check_ranges(table, key, ranges)
    _check_metadata_ranges(folder / "metadata.yaml", meta, problems, ranges)
    _check_fibre_convention(folder / "metadata.yaml", meta, muscle_table, problems)
    standing = _standing_posture(folder / "metadata.yaml", meta, joints, problems)

    mass = meta.get("body_mass_kg")
    if isinstance(mass, (int, float)) and not isinstance(mass, bool) and segments and not problems:
        total = sum(s.mass_kg for s in segments.values())
        if abs(total - mass) > BODY_MASS_TOLERANCE * mass:
            problems.append(f"{folder / 'metadata.yaml'}:body_mass_kg: expected the sum of segments.csv mass_kg "
                            f"({total:.3f} kg) within 1 %, found {mass}")
    st.ranges, st.standing = ranges, standing


# ---------------------------------------------------------------------------------------
# Muscle-tendon units (Geyer & Herr 2010): the optional muscle_tendon_units.csv and muscle_tendon_spans.csv

MTU_FILES = ("muscle_tendon_units.csv", "muscle_tendon_spans.csv")
MTU_GROUPS = ("hip_flexor", "gluteus", "hamstrings", "vasti", "gastrocnemius", "soleus", "tibialis_anterior")
ARM_MODELS = ("constant", "cosine")
# columns with a required value, _low and _high; the dataclass field each becomes (degrees -> radians)
MTU_RANGED = {"max_isometric_force_N": "max_isometric_force_N", "optimal_fibre_length_m": "optimal_fibre_length_m",
              "tendon_slack_length_m": "tendon_slack_length_m", "pennation_deg": "pennation_rad",
              "vmax_lengths_per_s": "vmax_lengths_per_s"}
MTU_COLUMNS = (["muscle", "side", "group"] + [c + s for c in MTU_RANGED for s in ("", "_low", "_high")]
               + ["fast_twitch_fraction", "range_source", "source"])
MTU_SPAN_COLUMNS = ["muscle", "joint", "action", "moment_arm_m", "arm_model", "max_arm_flexion_deg",
                    "reference_flexion_deg", "length_factor", "source"]
NUMERIC_COLUMNS[MTU_FILES[0]] = [c + s for c in MTU_RANGED for s in ("", "_low", "_high")] + ["fast_twitch_fraction"]
NUMERIC_COLUMNS[MTU_FILES[1]] = ["moment_arm_m", "max_arm_flexion_deg", "reference_flexion_deg", "length_factor"]
MAX_PENNATION_DEG = 60.0  # pennation in [0, 60) deg
STANDING_FIBRE_RANGE = (0.4, 1.6)  # standing fibre length with the tendon at slack, in l_opt


def _mtu_numbers(table: "_Table", row: int, v: dict) -> dict | None:
    """A unit row's ranged values {column: (value, low, high)} in table units, each checked (positive, or a
    pennation in [0, 60) deg) and inside its own [low, high]; None if any is bad (each reported)."""
    out, ok = {}, True
    for c in MTU_RANGED:
        pennation = c == "pennation_deg"
        triple = []
        for col in (c, c + "_low", c + "_high"):
            x = table.number(row, v, col, positive=not pennation, minimum=0.0 if pennation else None)
            if x is not None and pennation and x >= MAX_PENNATION_DEG:
                table.err(row, col, f"expected a pennation angle in degrees, 0 <= angle < {MAX_PENNATION_DEG:g}, "
                          f"found {x:g}")
                x = None
            triple.append(x)
        value, lo, hi = triple
        if None in triple:
            ok = False
        elif lo > hi:
            table.err(row, c + "_low", f"expected {c}_low <= {c}_high, found {lo:g} > {hi:g}")
            ok = False
        elif not lo <= value <= hi:
            table.err(row, c, f"expected a value inside its range [{lo:g}, {hi:g}] ({c}_low, {c}_high), "
                      f"found {value:g}")
            ok = False
        else:
            out[c] = (value, lo, hi)
    return out if ok else None


def _check_mtu_columns(table: "_Table", required: list[str]) -> None:
    """No column beyond ``required`` and ``derived`` (reported once every required column is there; a missing
    one is reported by `_Table` with the header)."""
    if not table.path.is_file():
        return
    with open(table.path, newline="", encoding="utf-8-sig") as handle:
        header = [h.strip() for h in next(csv.reader(handle), [])]
    allowed = required + ["derived"]
    if any(c not in header for c in required):
        return
    for c in header:
        if c not in allowed:
            table.err(1, c, f"expected only the columns {', '.join(allowed)}, found an unknown column '{c}'"
                      f"{did_you_mean(c, allowed)}")


def _load_mtu_units(st: _Loading) -> None:
    """muscle_tendon_units.csv (with muscle_tendon_spans.csv, or neither): typed rows, sides, groups and ranges."""
    st.mtu_table, st.mtu_rows, st.mtu_parsed, st.mtu_units = None, {}, {}, {}
    present = [(st.folder / f).is_file() for f in MTU_FILES]
    if not any(present):
        return
    if not all(present):
        have, lack = MTU_FILES if present[0] else MTU_FILES[::-1]
        st.problems.append(f"{st.folder / lack}: file missing; expected it beside {have} (the two muscle-tendon "
                           f"tables come together, or neither)")
        return
    table = st.mtu_table = _Table(st.folder, MTU_FILES[0], MTU_COLUMNS, st.problems)
    _check_mtu_columns(table, MTU_COLUMNS)
    for row, v in table.rows:
        table.unique(row, v, "muscle", st.mtu_rows)
        name = table.text(row, v, "muscle")
        side = table.text(row, v, "side", allowed=SIDES)
        group = table.text(row, v, "group", allowed=MTU_GROUPS)
        numbers = _mtu_numbers(table, row, v)
        fast = table.number(row, v, "fast_twitch_fraction", minimum=0.0, maximum=1.0)
        table.derived(row, v)
        if not v.get("range_source"):
            table.err(row, "range_source", "expected the source of the row's _low/_high ranges, found an empty cell")
        _check_side(table, row, "muscle", name, side)
        if name and side and _side_of(name) != side:
            continue
        if None in (name, side, group, numbers, fast):
            continue
        for c, (_, lo, hi) in numbers.items():
            st.ranges[(MTU_FILES[0], name, c)] = (lo, hi, v.get("range_source", ""))
        st.mtu_parsed[name] = (row, side, group, numbers, fast, v.get("source", ""))
    for name, row in st.mtu_rows.items():
        side = _side_of(name)
        twin = ("left" if side == "right" else "right") + name[len(side):]
        if side != "none" and twin not in st.mtu_rows:
            table.err(row, "muscle", f"expected the muscle '{twin}' on the other side too, found only '{name}'")


def _mtu_span_angles(table: "_Table", row: int, v: dict, model: str | None) -> tuple | None:
    """(max_arm_flexion_deg or None, reference_flexion_deg) of a span row: the first needed for a cosine arm
    and empty for a constant one, both flexion angles within ±180 deg; None if bad (reported)."""
    ref = table.number(row, v, "reference_flexion_deg", minimum=-180.0, maximum=180.0)
    raw = v.get("max_arm_flexion_deg", "")
    top = None
    if model == "cosine":
        if not raw:
            table.err(row, "max_arm_flexion_deg", "expected the flexion angle (deg) where the cosine moment arm is r0 "
                      "(needed for a cosine arm), found an empty cell")
            return None
        top = table.number(row, v, "max_arm_flexion_deg", minimum=-180.0, maximum=180.0)
        if top is None:
            return None
    elif model == "constant" and raw:
        table.err(row, "max_arm_flexion_deg", f"expected an empty cell for a constant arm (max_arm_flexion_deg is "
                  f"for cosine arms), found '{raw}'")
        return None
    return None if ref is None or model is None else (top, ref)


def _load_mtu_spans(st: _Loading) -> None:
    """muscle_tendon_spans.csv: typed rows, each naming a unit of muscle_tendon_units.csv and a joint of
    joints.csv on the unit's side."""
    st.mtu_spans, st.mtu_broken = {}, set()
    st.span_table = None
    if st.mtu_table is None:
        return
    before = len(st.problems)
    table = st.span_table = _Table(st.folder, MTU_FILES[1], MTU_SPAN_COLUMNS, st.problems)
    _check_mtu_columns(table, MTU_SPAN_COLUMNS)
    if any(p.startswith(f"{table.path}:1:") for p in st.problems[before:]):  # a broken header: no rows to check
        st.mtu_broken.update(st.mtu_parsed)
    unit_sides = {v.get("muscle", ""): v.get("side", "") for _, v in st.mtu_table.rows}
    for row, v in table.rows:
        muscle = table.text(row, v, "muscle")
        joint = table.text(row, v, "joint")
        action = table.text(row, v, "action", allowed=ACTIONS)
        model = table.text(row, v, "arm_model", allowed=ARM_MODELS)
        r0 = table.number(row, v, "moment_arm_m", positive=True)
        rho = table.number(row, v, "length_factor", positive=True)
        angles = _mtu_span_angles(table, row, v, model)
        table.derived(row, v)
        if muscle and st.mtu_table.rows and muscle not in unit_sides:
            table.err(row, "muscle", f"expected a muscle named in muscle_tendon_units.csv, found '{muscle}'"
                      f"{did_you_mean(muscle, unit_sides)}")
            muscle = None
        if joint and st.joint_rows and joint not in st.joint_rows:
            table.err(row, "joint", f"expected a joint named in joints.csv, found '{joint}'"
                      f"{did_you_mean(joint, st.joint_rows)}")
            joint = None
        side = unit_sides.get(muscle) if muscle else None
        if joint in st.joints and side in SIDES and st.joints[joint].side != side:
            table.err(row, "joint", f"expected a {side} joint (the side of '{muscle}'), found '{joint}' "
                      f"({st.joints[joint].side})")
            joint = None
        if None in (muscle, joint, action, model, r0, rho, angles) or joint not in st.joints:
            if muscle:
                st.mtu_broken.add(muscle)
            continue
        top, ref = angles
        span = MuscleJointSpan(joint, action, r0, model, None if top is None else math.radians(top),
                               math.radians(ref), rho, v.get("source", ""))
        st.mtu_spans.setdefault(muscle, []).append((row, span))


def _check_mtu_chain(st: _Loading, name: str, row: int, spans: list) -> bool:
    """A unit crosses at least one joint, each once, and its joints are next to each other in one leg."""
    if not spans:
        st.mtu_table.err(row, "muscle", f"expected at least one row in {MTU_FILES[1]} for '{name}' (the joints "
                         f"it crosses), found none")
        return False
    seen: dict[str, int] = {}
    for srow, s in spans:
        if s.joint in seen:
            st.span_table.err(srow, "joint", f"expected each joint once per muscle, found '{s.joint}' again for "
                              f"'{name}' (row {seen[s.joint]})")
            return False
        seen[s.joint] = srow
    kinds = sorted(JOINT_KINDS.index(_kind_of(s.joint)) for _, s in spans)
    if kinds != list(range(kinds[0], kinds[0] + len(kinds))):
        st.span_table.err(spans[-1][0], "joint", f"expected joints next to each other in one leg (hip-knee, "
                          f"knee-ankle) for '{name}', found {', '.join(s.joint for _, s in spans)}")
        return False
    return True


def _check_mtu_standing(st: _Loading, row: int, unit: MuscleTendonUnit, spans: list) -> bool:
    """Standing (all flexion 0): a positive MTU length whose fibre, with the tendon at slack, is within
    STANDING_FIBRE_RANGE x l_opt; each span pulls the way its action says (flexor: dl/dθ <= -1 mm)."""
    straight = {s.joint: 0.0 for s in unit.spans}
    length = mtu_length_m(unit, straight)
    fibre = (length - unit.tendon_slack_length_m) / unit.cos_pennation
    lo, hi = (f * unit.optimal_fibre_length_m for f in STANDING_FIBRE_RANGE)
    rows = f"{MTU_FILES[1]} rows {', '.join(str(r) for r, _ in spans)}"
    ok = True
    if length <= 0 or not lo <= fibre <= hi:
        st.mtu_table.err(row, "optimal_fibre_length_m", f"expected a standing MTU length whose fibre with the tendon "
                         f"at slack, (l_MTU - l_slack) / cos(pennation), is {STANDING_FIBRE_RANGE[0]:g}-"
                         f"{STANDING_FIBRE_RANGE[1]:g} l_opt ({lo:.4g}-{hi:.4g} m), found l_MTU {length:.4g} m, fibre "
                         f"{fibre:.4g} m ({fibre / unit.optimal_fibre_length_m:.2f} l_opt); check tendon_slack_length_m, "
                         f"optimal_fibre_length_m and the reference_flexion_deg of {rows}")
        ok = False
    arms = mtu_moment_arms_m(unit, straight)
    for srow, s in spans:
        pull = -arms[s.joint] if s.action == "flexor" else arms[s.joint]
        if pull < MIN_MOMENT_ARM_M:
            st.span_table.err(srow, "action", f"expected this {s.action} to {'shorten' if s.action == 'flexor' else 'lengthen'} "
                              f"as {s.joint} flexes in the standing pose (|dl/dtheta| >= {MIN_MOMENT_ARM_M * 1000:g} mm), "
                              f"found dl/dtheta {arms[s.joint] * 1000:+.1f} mm/rad; check the action and "
                              f"max_arm_flexion_deg (a flexion angle: GH's 165 deg knee is 15 deg of flexion)")
            ok = False
    return ok


def _check_mtu_units(st: _Loading) -> None:
    """Build each unit from its row and spans: span chain and the standing-pose check."""
    for name, (row, side, group, numbers, fast, source) in st.mtu_parsed.items():
        spans = st.mtu_spans.get(name, [])
        if name in st.mtu_broken or not _check_mtu_chain(st, name, row, spans):
            continue
        values = {MTU_RANGED[c]: tuple(math.radians(x) if c == "pennation_deg" else x for x in triple)
                  for c, triple in numbers.items()}
        unit = MuscleTendonUnit(name, side, group, values["max_isometric_force_N"][0],
                                values["optimal_fibre_length_m"][0], values["tendon_slack_length_m"][0],
                                values["pennation_rad"][0], values["vmax_lengths_per_s"][0], fast,
                                tuple(s for _, s in spans), {f: (t[1], t[2]) for f, t in values.items()}, source)
        if _check_mtu_standing(st, row, unit, spans):
            st.mtu_units[name] = unit


MTU_LIMITS_FILE = "muscle_tendon_joint_limits.csv"
MTU_LIMIT_COLUMNS = ["joint", "extension_limit_deg", "flexion_limit_deg", "source"]
NUMERIC_COLUMNS[MTU_LIMITS_FILE] = ["extension_limit_deg", "flexion_limit_deg"]


def _load_mtu_joint_limits(st: _Loading) -> None:
    """The optional muscle_tendon_joint_limits.csv: the muscle-tendon model's range of motion, per joint
    of joints.csv (degrees in the table, checked as joints.csv's are)."""
    st.mtu_limits = {}
    if not (st.folder / MTU_LIMITS_FILE).is_file():
        return
    table = _Table(st.folder, MTU_LIMITS_FILE, MTU_LIMIT_COLUMNS, st.problems)
    seen: dict[str, int] = {}
    for row, v in table.rows:
        table.unique(row, v, "joint", seen)
        joint = table.text(row, v, "joint")
        ext = table.number(row, v, "extension_limit_deg")
        flex = table.number(row, v, "flexion_limit_deg")
        table.derived(row, v)
        if joint and st.joint_rows and joint not in st.joint_rows:
            table.err(row, "joint", f"expected a joint named in joints.csv, found '{joint}'"
                      f"{did_you_mean(joint, st.joint_rows)}")
            continue
        if _check_limits(table, row, joint, ext, flex) and joint:
            st.mtu_limits[joint] = (math.radians(ext), math.radians(flex))


def load_morphology(folder: str | Path) -> Morphology:
    """Load and validate a morphology folder; raise `MorphologyError` with every problem."""
    folder = Path(folder)
    problems: list[str] = []
    if not folder.is_dir():
        raise MorphologyError([f"{folder}: expected a morphology folder, found no such directory"])
    st = _Loading(folder, problems, _load_metadata(folder, problems))
    for step in (_load_segments, _load_joints, _load_muscles, _check_muscle_actions, _load_contacts,
                 _check_completeness, _check_extras, _load_mtu_units, _load_mtu_spans, _check_mtu_units,
                 _load_mtu_joint_limits):
        step(st)
    if problems:
        raise MorphologyError(problems)
    meta, segments = st.meta, st.segments
    order = _tree_order(segments)
    return Morphology(
        name=folder.name,
        species=str(meta["species"]),
        specimen=str(meta["specimen"]),
        body_mass_kg=float(meta["body_mass_kg"]),
        specific_tension_N_per_m2=float(meta["specific_tension_N_per_m2"]),
        vmax_lengths_per_s=float(meta["vmax_lengths_per_s"]),
        force_velocity_k=float(meta["force_velocity_k"]),
        segments=tuple(segments[n] for n in order),
        joints=tuple(sorted(st.joints.values(), key=lambda j: order.index(j.child))),
        muscles=tuple(st.muscles.values()),
        contacts=tuple(st.contacts.values()),
        sources=tuple(str(s) for s in meta.get("sources", [])),
        metadata=dict(meta),
        folder=str(folder),
        standing_flexion_rad=st.standing,
        ranges=st.ranges,
        muscle_tendon_units=tuple(st.mtu_units.values()),
        muscle_tendon_joint_limits=st.mtu_limits,
    )


def _descends_from(name: str, ancestor: str, segments: dict[str, Segment]) -> bool:
    """True if ``name`` is ``ancestor`` or lies below it in the segment tree."""
    seen = set()
    while name is not None and name not in seen:
        if name == ancestor:
            return True
        seen.add(name)
        name = segments[name].parent if name in segments else None
    return False


def _tree_order(segments: dict[str, Segment]) -> list[str]:
    """Segment names root first, each parent before its children (table order otherwise)."""
    order: list[str] = []
    pending = list(segments)
    while pending:
        placed = False
        for name in list(pending):
            parent = segments[name].parent
            if parent is None or parent in order:
                order.append(name)
                pending.remove(name)
                placed = True
        if not placed:  # cannot happen after validation; avoid an endless loop regardless
            order.extend(pending)
            break
    return order
