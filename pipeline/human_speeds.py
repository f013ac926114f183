"""The human at prescribed speeds, judged against issue 22's "done when" (its sections 5 and 6).

**Input.** A mapping target speed (m s⁻¹) → gait file; `find_gaits` makes it from a folder's
``speed_<v>.json`` files and ``walk_1.3.json`` (at 1.3 m/s when no ``speed_1.3.json`` is there).
Each gait is replayed exactly as ``python -m pipeline simulate MORPH FILE --out R`` does (the
caller passes that replay in: `pipeline.commands.human_speeds`) into ``OUT/runs/<name>``.

**Per gait** (`judge_run`, one `SpeedRow`), from the replay's trajectory:

- the objective's window (`pipeline.speed_window.window_from_trajectory`: 3 s to the end of the
  run): the mean speed held (m s⁻¹), its error against the target, and the muscle-only gross cost
  (J kg⁻¹ m⁻¹) of the driving energetics by `speed_window.cost_at_speed` (the objective's own
  arithmetic; its score on the replay is ``replayed_score``), the other energetics' and Umberger's
  parts by `pipeline.gait_figures.cost_split` (``muscle_energy_other_model_J``: the model not
  driving the run, Minetti & Alexander 1997 when Umberger 2003 drives). The judged cost is
  Umberger's (`COST_BASIS`); a run without one (the rigid 2003 model under Minetti & Alexander)
  has none, and says so;
- the measured net cost at the speed held: `pipeline.report.judge_gate`'s like-for-like check on
  `pipeline.metabolism`'s relation (linear between rows, None outside them), and model ÷ measured;
- stride frequency (Hz) and duty factor: `pipeline.gait.gait_metrics` with its start-up ending at
  the window's start (whole strides from 3 s, the first dropped as transient);
- the right leg's stance landmarks (`gait_figures.stance_landmarks`) and joint-angle RMS against
  Winter's pattern (`gait_figures.joint_pattern`), over its strides from 3 s;
- the walking test as the search recorded it, not re-run (`search_record`): a ``cost_at_speed``
  search with ``walking_test`` scores a gait that passed it 2 + 1/(1 + C) > 2. Its verdict also
  asks that the search ran on this body (`same_body`: the file's ``morphology_sha256``) and that
  the replay reach the energy limit and score as the search did (`replay_matches`, the costs
  within 1 %): otherwise the search's record is not of the gait that replays.

A run that ends before the window starts has no window: its speed, costs and ratio are None and
its note says why (it is judged, not an error).

**Verdicts** (`verdicts`, each a `Check` with its measured number, threshold and pass/fail): the
U-shape (the cheapest of `GRID_SPEEDS_M_PER_S` lies in `U_SHAPE_RANGE_M_PER_S`; a missing speed
fails it), every gait from 0.8 to 1.5 m/s within a factor `RATIO_LIMIT` of the measured net either
way (a grid speed missing there fails it; the 15 % goal, `GOAL_TOLERANCE`, is a check of its own),
and the 1.3 m/s gait: speed within 5 %, walking test, ≥ 10° late-stance plantarflexion, 8–25°
early-stance knee flexion, ≤ 10° RMS at each joint; beside them, whether every gait is the new
model (muscle–tendon units, Umberger driving).

**Output** (`write_outputs`, atomically): ``human_speeds.csv`` (one row per gait, units in the
column names), ``human_speeds.md`` (table and verdicts), ``human_speeds.json``, ``cost_speed.png``
(+ ``.svg``) and, for the 1.3 m/s gait, `gait_figures.write_gait_figures`' four figures.
"""
from __future__ import annotations

import csv
import io
import json
import math
import re
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from pipeline import gait_figures as gf
from pipeline import metabolism
from pipeline.speed_window import (DEFAULT_SPEED_TOLERANCE, DEFAULT_WINDOW_START_S, cost_at_speed,
                                   window_from_trajectory)
from pipeline.errors import ProblemsError, UserError
from pipeline.files import atomic_write_json, atomic_write_text, hash_folder
from pipeline.gait import gait_metrics
from pipeline.report import NET, GateSettings, judge_gate
from pipeline.settings import ModelSettings, SimulationSettings

GRID_SPEEDS_M_PER_S = (0.6, 0.8, 1.0, 1.2, 1.4, 1.6)
WALK_SPEED_M_PER_S = 1.3
WALK_FILE = "walk_1.3.json"
SPEED_FILE = re.compile(r"^speed_(\d+(?:\.\d+)?)\.json$")
U_SHAPE_RANGE_M_PER_S = (1.0, 1.4)
RATIO_SPEEDS_M_PER_S = (0.8, 1.5)
RATIO_LIMIT = 1.5  # within a factor 1.5 of the measured net, either way
GOAL_TOLERANCE = GateSettings().cost_tolerance  # the gate's 15 %
SPEED_TOLERANCE = DEFAULT_SPEED_TOLERANCE  # 5 %
WINDOW_START_S = DEFAULT_WINDOW_START_S  # 3 s
RMS_LIMIT_DEG = 10.0
SIDE = "right"  # the leg whose landmarks and joint angles are judged (the figures' leg)
COST_BASIS = "muscle-only gross, Umberger 2003 on the fibres, 3 s to end"
MIN_ACTIVATION = ModelSettings().minimum_activation  # GH's 0.01, the default floor
MASS_BASIS = ModelSettings().muscle_mass_basis  # the default: the table's fibre force
NEW_MODEL = ("muscle_tendon", "umberger2003")
COST_AT_SPEED = "pipeline.cost_at_speed:make_cost_at_speed_fitness"
PASSED_IN_SEARCH = "passed in search"
SPEED_MATCH_M_PER_S = 1e-9  # two target speeds closer than this are the same
REPLAY_COST_TOLERANCE = 0.01  # the replay's window cost (100 Hz samples) against the search's (step-exact)


def speed_text(v: float) -> str:
    """A speed (m s⁻¹) as the file names write it: one decimal at least (1.0, 1.25)."""
    return f"{v:.1f}" if round(v, 1) == v else f"{v:g}"


class GaitFilesError(ProblemsError):
    heading = "cannot judge the human's gaits"


# ---------------------------------------------------------------------------------------
# The gait files and what their searches recorded


def find_gaits(folder: str | Path) -> dict[float, Path]:
    """{target speed m s⁻¹: gait file} of ``folder``'s ``speed_<v>.json`` files, with
    ``walk_1.3.json`` at 1.3 m/s unless a ``speed_1.3.json`` is there; a `UserError` naming the
    folder and the expected names when it holds no ``speed_<v>.json``."""
    folder = Path(folder)
    names = ", ".join(f"speed_{speed_text(v)}.json" for v in GRID_SPEEDS_M_PER_S)
    expected = f"expected gait files named speed_<v>.json ({names}) and {WALK_FILE}"
    if not folder.is_dir():
        raise UserError(f"{folder}: {expected} in a folder, found no folder")
    found: dict[float, Path] = {}
    problems = []
    for path in sorted(folder.iterdir()):
        match = SPEED_FILE.match(path.name)
        if match:
            speed = float(match[1])
            if speed in found:
                problems.append(f"{path}: expected one gait file per speed, found {found[speed].name} too")
            found[speed] = path
    if problems:
        raise GaitFilesError(problems)
    if not found:
        raise UserError(f"{folder}: {expected}, found no speed_<v>.json")
    if (folder / WALK_FILE).is_file() and WALK_SPEED_M_PER_S not in found:
        found[WALK_SPEED_M_PER_S] = folder / WALK_FILE
    return dict(sorted(found.items()))


def missing_speeds(gaits: Mapping[float, object], grid: Sequence[float] = GRID_SPEEDS_M_PER_S) -> list[float]:
    """The grid's speeds (m s⁻¹) with no gait."""
    return [v for v in grid if not any(abs(v - s) <= SPEED_MATCH_M_PER_S for s in gaits)]


@dataclass(frozen=True)
class SearchRecord:
    """What a gait file says of its search: the score (``fitness_m``), the cost-at-speed
    objective's target (m s⁻¹), whether its walking test ran inside and the body's digest (None:
    not recorded)."""

    fitness: float | None
    target_speed_m_per_s: float | None
    walking_test_inside: bool | None
    morphology_sha256: str | None = None  # the body the search ran on (`pipeline.files.hash_folder`)

    @property
    def walking_test(self) -> str:
        if not self.walking_test_inside or self.fitness is None:
            return "not recorded"
        return PASSED_IN_SEARCH if self.fitness > 2.0 else f"not passed in search (score {self.fitness:.4f} <= 2)"

    @property
    def search_cost_J_per_kg_m(self) -> float | None:
        """C of the feasible score 2 + 1/(1 + C) (J kg⁻¹ m⁻¹), None if not a feasible cost-at-speed score."""
        if self.target_speed_m_per_s is None or self.fitness is None or not self.fitness > 2.0:
            return None
        return 1.0 / (self.fitness - 2.0) - 1.0


def _objective_kwargs(data: dict) -> dict | None:
    """The cost-at-speed objective's kwargs an evolve ``best.json`` records, direct or under an encoding."""
    evaluator = ((data.get("settings") or {}).get("evaluator") or {}) if isinstance(data, dict) else {}
    kwargs = evaluator.get("kwargs") or {}
    if evaluator.get("factory") == COST_AT_SPEED:
        return kwargs
    if kwargs.get("objective") == COST_AT_SPEED:
        return kwargs.get("objective_kwargs") or {}
    return None


def search_record(gait_file: str | Path) -> SearchRecord:
    """The `SearchRecord` of a gait file (a `UserError` naming it if it is not JSON)."""
    try:
        data = json.loads(Path(gait_file).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise UserError(f"{gait_file}: expected a gait file (JSON), could not read it: {exc}") from exc
    fitness = data.get("fitness_m") if isinstance(data, dict) else None
    fitness = float(fitness) if isinstance(fitness, (int, float)) and math.isfinite(fitness) else None
    evaluator = ((data.get("settings") or {}).get("evaluator") or {}) if isinstance(data, dict) else {}
    body = evaluator.get("morphology_sha256")
    body = body if isinstance(body, str) else None
    kwargs = _objective_kwargs(data)
    if kwargs is None:
        return SearchRecord(fitness, None, None, body)
    target = kwargs.get("target_speed_m_per_s")
    return SearchRecord(fitness, float(target) if isinstance(target, (int, float)) else None,
                        bool(kwargs.get("walking_test", False)), body)


def check_gaits(gaits: Mapping[float, str | Path]) -> dict[float, SearchRecord]:
    """Each gait's `SearchRecord`; every file that is missing, unreadable or searched for another
    target than the speed it is given for, as one `GaitFilesError`."""
    problems, records = [], {}
    for target, path in gaits.items():
        if not Path(path).is_file():
            problems.append(f"{path}: expected a gait file for {speed_text(target)} m/s, found none")
            continue
        try:
            records[target] = record = search_record(path)
        except UserError as exc:
            problems.append(str(exc))
            continue
        if record.target_speed_m_per_s is not None and abs(record.target_speed_m_per_s - target) > 1e-6:
            searched = speed_text(record.target_speed_m_per_s)
            problems.append(f"{path}: settings.evaluator: its search targeted {searched} m/s, "
                            f"not the {speed_text(target)} m/s it is given for")
    if problems:
        raise GaitFilesError(problems)
    return records


# ---------------------------------------------------------------------------------------
# One gait


@dataclass(frozen=True)
class SpeedRow:
    """One replayed gait: the CSV's row (SI units, named in the fields; None: not available)."""

    target_speed_m_per_s: float
    gait_file: str
    run_dir: str
    muscle_model: str
    energetics: str
    stop_reason: str
    run_end_s: float
    window_start_s: float | None
    window_end_s: float | None
    speed_m_per_s: float | None
    speed_error_percent: float | None
    cost_umberger_J_per_kg_m: float | None
    cost_minetti_alexander_J_per_kg_m: float | None
    cost_activation_maintenance_J_per_kg_m: float | None
    cost_shortening_J_per_kg_m: float | None
    cost_work_J_per_kg_m: float | None
    measured_net_J_per_kg_m: float | None
    ratio_model_to_measured: float | None
    stride_frequency_Hz: float | None
    duty_factor: float | None
    n_strides: int
    plantarflexion_late_stance_deg: float | None
    knee_flexion_early_stance_deg: float | None
    rms_hip_deg: float | None
    rms_knee_deg: float | None
    rms_ankle_deg: float | None
    walking_test: str
    search_fitness: float | None
    search_cost_J_per_kg_m: float | None
    replayed_score: float | None
    replay_matches_search: bool | None
    searched_on_this_body: bool | None
    cost_basis: str
    note: str = ""

    @property
    def is_new_model(self) -> bool:
        return (self.muscle_model, self.energetics) == NEW_MODEL


def _finite(value) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def cost_basis(muscle_model: str, energetics: str, minimum_activation: float = MIN_ACTIVATION,
               muscle_mass_basis: str = MASS_BASIS) -> str:
    """What the row's Umberger cost is: `COST_BASIS` for the new model (with its activation floor
    and muscle-mass basis where they are not the defaults), else what stands in its place."""
    if muscle_model == "muscle_tendon":
        settings = ([f"activation floor {minimum_activation:g}"] if minimum_activation != MIN_ACTIVATION else []) + \
                   ([f"GH's muscle masses, muscle_mass_basis {muscle_mass_basis}"] if muscle_mass_basis != MASS_BASIS else [])
        return COST_BASIS + (f" ({'; '.join(settings)})" if settings else "")
    if energetics == "umberger2003":
        return "muscle-only gross, Umberger 2003 on the whole muscle (rigid 2003 muscles), 3 s to end"
    return f"no Umberger cost: the rigid 2003 muscles under {energetics} (its cost is the Minetti & Alexander column)"


def measured_net(speed_m_per_s: float | None, cost_J_per_kg_m: float | None,
                 relation: metabolism.NetCostRelation) -> tuple[float | None, float | None]:
    """(measured net cost J kg⁻¹ m⁻¹ at the speed, model ÷ measured): the gate's like-for-like
    check (`pipeline.report.judge_gate`), linear between the relation's rows; None outside them."""
    metrics = {"speed_m_per_s": speed_m_per_s, "cost_of_transport_J_per_kg_m": cost_J_per_kg_m}
    gate = judge_gate({"species": "human", "metrics": metrics, "robust_gait": None}, net_relation=relation)
    check = next(c for c in gate.checks if c.reference == NET)
    target = _finite(check.target)
    if target is None or check.predicted is None:
        return target, None
    return target, check.predicted / target


def window_costs(traj, body_mass_kg: float, target_speed_m_per_s: float, reached_energy_limit: bool,
                 energetics: str, start_s: float = WINDOW_START_S) -> dict | None:
    """The objective's window of a run (``start_s`` to its end): ``start_s``, ``end_s`` (s),
    ``speed_m_per_s``, ``speed_error`` (v/v* − 1), ``score`` (the objective's, without the walking
    test), ``umberger``, ``minetti_alexander`` and Umberger's parts (J kg⁻¹ m⁻¹; None without them);
    None when the run ended before ``start_s``."""
    window = window_from_trajectory(traj, start_s)
    if window is None:
        return None
    verdict = cost_at_speed(window, target_speed_m_per_s, body_mass_kg, reached_energy_limit)
    split = gf.cost_split(traj, body_mass_kg, start_s)
    driving, other = _finite(verdict.cost_J_per_kg_m), _finite(split["other_model_total"])
    umberger, ma = (driving, other) if energetics == "umberger2003" else (other, driving)
    return {"start_s": window.start_s, "end_s": window.end_s, "speed_m_per_s": _finite(verdict.speed_m_per_s),
            "speed_error": _finite(verdict.speed_error), "score": verdict.distance_m, "umberger": umberger,
            "minetti_alexander": ma, **{name: _finite(split[name]) for name in gf.ENERGY_PARTS}}


GAIT_NUMBER_FIELDS = ("stride_frequency_Hz", "duty_factor", "n_strides", "plantarflexion_late_stance_deg",
                      "knee_flexion_early_stance_deg", "rms_hip_deg", "rms_knee_deg", "rms_ankle_deg")


def gait_numbers(traj, body_mass_kg: float, leg_length_m: float, start_s: float = WINDOW_START_S) -> dict:
    """Stride frequency (Hz), duty factor and strides (`gait.gait_metrics`, start-up ending at
    ``start_s``), and `SIDE`'s landmarks and joint-angle RMS against Winter (degrees) from ``start_s``."""
    metrics = gait_metrics(traj, body_mass_kg, leg_length_m, startup_end_s=start_s)
    marks = gf.stance_landmarks(traj, body_mass_kg, SIDE, start_s)
    _, comparison, _ = gf.joint_pattern(traj, body_mass_kg, SIDE, start_s)
    rms = comparison.rms_deg if comparison is not None else {}
    return {"stride_frequency_Hz": _finite(metrics.stride_frequency_per_s), "duty_factor": _finite(metrics.duty_factor),
            "n_strides": int(metrics.n_strides), "plantarflexion_late_stance_deg": _finite(marks.plantarflexion_deg),
            "knee_flexion_early_stance_deg": _finite(marks.early_knee_flexion_deg),
            **{f"rms_{joint}_deg": _finite(rms.get(joint)) for joint in ("hip", "knee", "ankle")}}


def _run_summary(run_dir: Path) -> tuple[dict, SimulationSettings]:
    path = run_dir / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise UserError(f"{path}: expected the replay's summary, could not read it: {exc}") from exc
    return summary, SimulationSettings.from_dict(summary.get("settings") or {})


def replay_matches(record: SearchRecord, replayed_score: float | None) -> bool | None:
    """Whether the replay scores as the search did: both feasible, the costs within
    `REPLAY_COST_TOLERANCE`; None when the search recorded no feasible cost-at-speed score."""
    searched = record.search_cost_J_per_kg_m
    if searched is None:
        return None
    if replayed_score is None or not replayed_score > 2.0:
        return False
    return abs((1.0 / (replayed_score - 2.0) - 1.0) / searched - 1.0) <= REPLAY_COST_TOLERANCE


def same_body(record: SearchRecord, morphology_dir: str | Path | None) -> bool | None:
    """Whether the search ran on ``morphology_dir``'s body as it is now (the gait file's
    ``morphology_sha256`` against `pipeline.files.hash_folder`); None if either is unknown."""
    if record.morphology_sha256 is None or morphology_dir is None or not Path(morphology_dir).is_dir():
        return None
    return hash_folder(morphology_dir) == record.morphology_sha256


def body_note(record: SearchRecord, morphology_dir: str | Path | None) -> str:
    """A note when the search ran on another body than ``morphology_dir``'s now, else ""."""
    if same_body(record, morphology_dir) is not False:
        return ""
    return (f"searched on another body: the gait file's morphology_sha256 {record.morphology_sha256[:12]}… is not "
            f"{morphology_dir}'s {hash_folder(morphology_dir)[:12]}… now")


def _note(costs: dict, net: float | None, relation: metabolism.NetCostRelation, end_s: float, stop_reason: str,
          start_s: float) -> str:
    """Why a row lacks a number: no window, no Umberger cost, or a speed outside the measured rows."""
    if not costs:
        return f"no window: the run ended at {end_s:.2f} s ({stop_reason}), before the window's start at {start_s:g} s"
    notes = []
    if costs.get("umberger") is None:
        notes.append("no Umberger cost in the trajectory: no ratio")
    if net is None and costs.get("speed_m_per_s") is not None:
        notes.append(f"{costs['speed_m_per_s']:.3f} m/s is outside the measured net relation's "
                     f"{relation.speeds_m_per_s[0]:g}–{relation.speeds_m_per_s[-1]:g} m/s: no ratio")
    return "; ".join(notes)


def judge_run(target_speed_m_per_s: float, gait_file: str | Path, run_dir: str | Path,
              relation: metabolism.NetCostRelation, record: SearchRecord | None = None,
              start_s: float = WINDOW_START_S) -> SpeedRow:
    """The `SpeedRow` of a replayed gait (``run_dir``: its ``trajectory.csv`` and ``summary.json``)."""
    run_dir = Path(run_dir)
    summary, settings = _run_summary(run_dir)
    record = record if record is not None else search_record(gait_file)
    traj = gf.load_run(run_dir)
    mass, leg = float(summary["body_mass_kg"]), float(summary["leg_length_m"])
    model = settings.model
    costs = window_costs(traj, mass, target_speed_m_per_s, bool(summary.get("reached_energy_limit")),
                         model.energetics, start_s)
    end = float(traj["time_s"].iloc[-1])
    costs = costs or {}
    speed = costs.get("speed_m_per_s")
    net, ratio = measured_net(speed, costs.get("umberger"), relation)
    note = "; ".join(n for n in (_note(costs, net, relation, end, str(summary.get("stop_reason")), start_s),
                                 body_note(record, summary.get("morphology"))) if n)
    numbers = gait_numbers(traj, mass, leg, start_s) if costs else {"n_strides": 0}
    error = costs.get("speed_error")
    return SpeedRow(
        target_speed_m_per_s=float(target_speed_m_per_s), gait_file=str(gait_file), run_dir=str(run_dir),
        muscle_model=model.muscle_model, energetics=model.energetics, stop_reason=str(summary.get("stop_reason")),
        run_end_s=end, window_start_s=costs.get("start_s"), window_end_s=costs.get("end_s"), speed_m_per_s=speed,
        speed_error_percent=None if error is None else 100.0 * error,
        cost_umberger_J_per_kg_m=costs.get("umberger"), cost_minetti_alexander_J_per_kg_m=costs.get("minetti_alexander"),
        cost_activation_maintenance_J_per_kg_m=costs.get("activation_maintenance"),
        cost_shortening_J_per_kg_m=costs.get("shortening"), cost_work_J_per_kg_m=costs.get("work"),
        measured_net_J_per_kg_m=net, ratio_model_to_measured=ratio,
        **{name: numbers.get(name) for name in GAIT_NUMBER_FIELDS},
        walking_test=record.walking_test, search_fitness=record.fitness,
        search_cost_J_per_kg_m=record.search_cost_J_per_kg_m, replayed_score=costs.get("score"),
        replay_matches_search=replay_matches(record, costs.get("score")),
        searched_on_this_body=same_body(record, summary.get("morphology")),
        cost_basis=cost_basis(model.muscle_model, model.energetics, model.minimum_activation,
                              model.muscle_mass_basis), note=note)



# ---------------------------------------------------------------------------------------
# The verdicts


@dataclass(frozen=True)
class Check:
    """One of the issue's "done when" items: what was measured (text, with its number), the
    threshold, and whether it passes."""

    name: str
    measured: str
    threshold: str
    passes: bool
    value: float | None = None


def _at(rows: Sequence[SpeedRow], speed: float) -> SpeedRow | None:
    return next((r for r in rows if abs(r.target_speed_m_per_s - speed) <= SPEED_MATCH_M_PER_S), None)


def _why_no_cost(row: SpeedRow) -> str:
    return row.note or f"no Umberger cost ({row.cost_basis})"


def u_shape_check(rows: Sequence[SpeedRow], grid: Sequence[float] = GRID_SPEEDS_M_PER_S) -> Check:
    """The cheapest (Umberger) of the grid's speeds lies in `U_SHAPE_RANGE_M_PER_S`; a missing
    speed, or one without a cost, fails it."""
    lo, hi = U_SHAPE_RANGE_M_PER_S
    name = f"U-shape: the cheapest of the {len(grid)} searched speeds lies between {speed_text(lo)} and {speed_text(hi)} m/s"
    threshold = (f"{speed_text(lo)} ≤ cheapest target speed ≤ {speed_text(hi)} m/s, every one of "
                 f"{', '.join(speed_text(v) for v in grid)} m/s")
    present = [r for r in (_at(rows, v) for v in grid) if r is not None]
    costed = [r for r in present if r.cost_umberger_J_per_kg_m is not None]
    cheapest = min(costed, key=lambda r: r.cost_umberger_J_per_kg_m) if costed else None
    at = ("none costed" if cheapest is None else
          f"cheapest {cheapest.cost_umberger_J_per_kg_m:.2f} J/kg/m at {speed_text(cheapest.target_speed_m_per_s)} m/s")
    missing = missing_speeds({r.target_speed_m_per_s: r for r in rows}, grid)
    uncosted = [r.target_speed_m_per_s for r in present if r.cost_umberger_J_per_kg_m is None]
    if missing or uncosted:
        gaps = ([f"missing {', '.join(f'{speed_text(v)}' for v in missing)} m/s"] if missing else []) + \
               ([f"no cost at {', '.join(f'{speed_text(v)}' for v in uncosted)} m/s"] if uncosted else [])
        return Check(name, f"{'; '.join(gaps)} (of those costed: {at})", threshold, False)
    v = cheapest.target_speed_m_per_s
    return Check(name, at, threshold, lo <= v <= hi, v)


def _ratio_rows(rows: Sequence[SpeedRow], grid: Sequence[float]) -> tuple[list[SpeedRow], list[float]]:
    """The rows whose target is in `RATIO_SPEEDS_M_PER_S`, and the grid's speeds there with no row."""
    lo, hi = RATIO_SPEEDS_M_PER_S
    inside = [r for r in rows if lo <= r.target_speed_m_per_s <= hi]
    return inside, [v for v in missing_speeds({r.target_speed_m_per_s: r for r in rows}, grid) if lo <= v <= hi]


def ratio_checks(rows: Sequence[SpeedRow], grid: Sequence[float] = GRID_SPEEDS_M_PER_S) -> list[Check]:
    """Every gait from 0.8 to 1.5 m/s: within a factor `RATIO_LIMIT` of the measured net (judged),
    and the 15 % goal (`GOAL_TOLERANCE`); each lists every point, a missing grid speed fails both."""
    lo, hi = RATIO_SPEEDS_M_PER_S
    inside, missing = _ratio_rows(rows, grid)
    gap = [(v, f"{speed_text(v)} m/s missing") for v in missing]
    ratios = [r.ratio_model_to_measured for r in inside]
    limit = [(r.target_speed_m_per_s, f"{speed_text(r.target_speed_m_per_s)} m/s "
              + (f"{q:.2f}×" if q is not None else f"none ({_why_no_cost(r)})")) for r, q in zip(inside, ratios)]
    goal = [(r.target_speed_m_per_s, f"{speed_text(r.target_speed_m_per_s)} m/s "
             + (f"{100 * (q - 1):+.0f} %" if q is not None else "none")) for r, q in zip(inside, ratios)]
    known = [q for q in ratios if q is not None]
    complete = bool(inside) and not missing and len(known) == len(inside)
    worst = max(known, key=lambda q: abs(math.log(q)), default=None)
    span = f"at every speed {speed_text(lo)}–{speed_text(hi)} m/s"
    return [Check(f"cost within {RATIO_LIMIT:g}× the measured net {span}",
                  "; ".join(t for _, t in sorted(limit + gap)) or "no gait in range",
                  f"1/{RATIO_LIMIT:g} ≤ model ÷ measured ≤ {RATIO_LIMIT:g}",
                  complete and all(1 / RATIO_LIMIT <= q <= RATIO_LIMIT for q in known), worst),
            Check(f"goal: cost within {100 * GOAL_TOLERANCE:g} % of the measured net {span}",
                  "; ".join(t for _, t in sorted(goal + gap)) or "no gait in range",
                  f"|model ÷ measured − 1| ≤ {GOAL_TOLERANCE:g}",
                  complete and all(abs(q - 1) <= GOAL_TOLERANCE for q in known), worst)]


def _walk_check(name: str, threshold: str, value: float | None, passes, unit: str = "",
                why: str = "none") -> Check:
    """A 1.3 m/s gait check on one number (``passes(value)``); a missing number fails with ``why``."""
    if value is None:
        return Check(name, why, threshold, False)
    return Check(name, f"{value:.1f}{unit}", threshold, bool(passes(value)), value)


def walking_test_check(row: SpeedRow | None, speed: float = WALK_SPEED_M_PER_S) -> Check:
    """The walking test as the search recorded it (not re-run), the search on this body, and the
    replay reaching the energy limit and scoring as in the search (else the record is not this replay's)."""
    name = f"{speed_text(speed)} m/s gait passes the walking test"
    threshold = (f"'{PASSED_IN_SEARCH}' (cost-at-speed score > 2 with the walking test inside) on this body, "
                 f"the replay reaching the energy limit and its cost within {100 * REPLAY_COST_TOLERANCE:g} % of the "
                 f"search's")
    if row is None:
        return Check(name, "missing: no gait at this speed", threshold, False)
    problems = []
    if row.stop_reason != "energy_limit":
        problems.append(f"the replay stops at {row.run_end_s:.2f} s ({row.stop_reason})")
    if row.searched_on_this_body is False:
        problems.append("the search ran on another body (the gait file's morphology_sha256 is not the body's now)")
    if row.replay_matches_search is False:
        score = "none" if row.replayed_score is None else f"{row.replayed_score:.4f}"
        problems.append(f"the replay scores {score}, the search {row.search_fitness:.4f}")
    measured = row.walking_test + (f", but {' and '.join(problems)}" if problems else "")
    return Check(name, measured, threshold, row.walking_test == PASSED_IN_SEARCH and not problems)


def walk_checks(rows: Sequence[SpeedRow], speed: float = WALK_SPEED_M_PER_S) -> list[Check]:
    """The 1.3 m/s gait: speed within 5 %, walking test, late-stance plantarflexion, early-stance
    knee flexion and the RMS against Winter at each joint; all fail 'missing' without the gait."""
    row = _at(rows, speed)
    why = "missing: no gait at this speed" if row is None else (row.note or "none (no whole stride from 3 s)")
    get = (lambda name: None) if row is None else (lambda name: getattr(row, name))
    knee_lo, knee_hi = gf.EARLY_STANCE_KNEE_DEG
    tol = 100 * SPEED_TOLERANCE
    v = speed_text(speed)
    checks = [_walk_check(f"{v} m/s gait holds its speed within {tol:g} %", f"|v/v* − 1| ≤ {tol:g} %",
                          get("speed_error_percent"), lambda e: abs(e) <= tol, " %", why)]
    checks.append(walking_test_check(row, speed))
    plantar = gf.PLANTARFLEXION_MIN_DEG
    checks.append(_walk_check(f"{v} m/s gait: ≥ {plantar:g}° plantarflexion in late stance",
                              f"≥ {plantar:g}° ({SIDE} leg, median peak over "
                              f"{gf.LATE_STANCE_PERCENT[0]:g}–{gf.LATE_STANCE_PERCENT[1]:g} % of the strides)",
                              get("plantarflexion_late_stance_deg"), lambda d: d >= plantar, "°", why))
    checks.append(_walk_check(f"{v} m/s gait: knee flexes {knee_lo:g}–{knee_hi:g}° in early stance",
                              f"{knee_lo:g}° ≤ peak ≤ {knee_hi:g}° ({SIDE} leg, median over "
                              f"{gf.EARLY_STANCE_PERCENT[0]:g}–{gf.EARLY_STANCE_PERCENT[1]:g} % of the strides)",
                              get("knee_flexion_early_stance_deg"), lambda d: knee_lo <= d <= knee_hi, "°", why))
    for joint in ("hip", "knee", "ankle"):
        checks.append(_walk_check(f"{v} m/s gait: {joint} within {RMS_LIMIT_DEG:g}° RMS of Winter's",
                                  f"≤ {RMS_LIMIT_DEG:g}° RMS over the cycle ({SIDE} leg)", get(f"rms_{joint}_deg"),
                                  lambda d: d <= RMS_LIMIT_DEG, "°", why))
    return checks


def new_model_check(rows: Sequence[SpeedRow]) -> Check:
    """Every gait is the new model (muscle–tendon units under Umberger 2003), all on one cost basis
    (the same activation floor and muscle masses): a curve across speeds compares like with like."""
    others = [f"{speed_text(r.target_speed_m_per_s)} m/s ({Path(r.gait_file).name}: {r.muscle_model}, {r.energetics})"
              for r in rows if not r.is_new_model]
    bases = sorted({r.cost_basis for r in rows if r.is_new_model})
    mixed = [f"{len(bases)} cost bases: " + " | ".join(bases)] if len(bases) > 1 else []
    return Check("every gait is the new model (muscle-tendon units, Umberger 2003 driving), all on one cost basis",
                 "; ".join(others + mixed) if others or mixed else f"all {len(rows)}: {bases[0] if bases else ''}",
                 f"muscle_model {NEW_MODEL[0]}, energetics {NEW_MODEL[1]}, one activation floor and muscle-mass basis",
                 bool(rows) and not others and not mixed)


def verdicts(rows: Sequence[SpeedRow], grid: Sequence[float] = GRID_SPEEDS_M_PER_S) -> list[Check]:
    """Every check of the module docstring, in the issue's order."""
    return [u_shape_check(rows, grid), *ratio_checks(rows, grid), *walk_checks(rows), new_model_check(rows)]


# ---------------------------------------------------------------------------------------
# Output


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}" if math.isfinite(value) else ""
    return str(value)


def rows_csv(rows: Sequence[SpeedRow]) -> str:
    """The rows as CSV text: one per gait, the `SpeedRow` fields as columns (empty: none)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    names = [f.name for f in fields(SpeedRow)]
    writer.writerow(names)
    for row in rows:
        writer.writerow([_cell(getattr(row, name)) for name in names])
    return buffer.getvalue()


def _fmt(value, digits: int = 2, signed: bool = False) -> str:
    if value is None:
        return "—"
    return f"{value:+.{digits}f}" if signed else f"{value:.{digits}f}"


MD_COLUMNS = ("target (m/s)", "gait file", "speed held (m/s)", "speed error (%)", "Umberger (J/kg/m)",
              "M&A (J/kg/m)", "measured net (J/kg/m)", "model ÷ measured", "stride frequency (Hz)", "duty factor",
              "late-stance plantarflexion (°)", "early-stance knee (°)", "RMS hip / knee / ankle (°)",
              "walking test", "note")


def table_cells(r: SpeedRow) -> tuple[str, ...]:
    """One gait's cells under `MD_COLUMNS` (text; the gait file's name without markup), as
    ``human_speeds.md`` and the human's species report show them."""
    rms = " / ".join(_fmt(getattr(r, f"rms_{j}_deg"), 1) for j in ("hip", "knee", "ankle"))
    return (f"{speed_text(r.target_speed_m_per_s)}", Path(r.gait_file).name, _fmt(r.speed_m_per_s, 3),
            _fmt(r.speed_error_percent, 1, True), _fmt(r.cost_umberger_J_per_kg_m),
            _fmt(r.cost_minetti_alexander_J_per_kg_m), _fmt(r.measured_net_J_per_kg_m),
            _fmt(r.ratio_model_to_measured), _fmt(r.stride_frequency_Hz, 3), _fmt(r.duty_factor, 3),
            _fmt(r.plantarflexion_late_stance_deg, 1), _fmt(r.knee_flexion_early_stance_deg, 1), rms,
            r.walking_test, r.note or "")


def _md_row(r: SpeedRow) -> str:
    cells = list(table_cells(r))
    cells[1] = f"`{cells[1]}`"
    return "| " + " | ".join(c.replace("|", "/") for c in cells) + " |"


def _shown_path(path) -> str:
    """``path`` relative to the working directory when inside it (a report reads the same in any checkout)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def rows_cost_basis(rows: Sequence[SpeedRow]) -> str:
    """The cost basis the new-model rows share (`COST_BASIS` if none is), or theirs joined by " | "."""
    bases = sorted({r.cost_basis for r in rows if r.is_new_model})
    return " | ".join(bases) if bases else COST_BASIS


def by_muscle_lines(by_muscle: Mapping[str, Mapping[str, float]], basis: str = COST_BASIS) -> list[str]:
    """The 1.3 m/s gait's cost by muscle group (`gait_figures.cost_by_muscle`) as markdown."""
    if not by_muscle:
        return []
    total = sum(r["cost_J_per_kg_m"] for r in by_muscle.values())
    lines = ["", f"## Where the {speed_text(WALK_SPEED_M_PER_S)} m/s gait's energy goes", "",
             f"{basis}, both legs summed: {total:.2f} J/kg/m.", "",
             "| muscle group | cost (J/kg/m) | share | mean activation | peak activation |", "|---|---|---|---|---|"]
    lines += [f"| {group.replace('_', ' ')} | {r['cost_J_per_kg_m']:.2f} | {r['cost_J_per_kg_m'] / total:.0%} | "
              f"{r['mean_activation']:.3f} | {r['peak_activation']:.2f} |" for group, r in by_muscle.items()]
    return lines


def markdown(rows: Sequence[SpeedRow], checks: Sequence[Check], missing: Sequence[float],
             relation: metabolism.NetCostRelation, figures: Sequence[str] = (),
             by_muscle: Mapping[str, Mapping[str, float]] | None = None) -> str:
    """``human_speeds.md``: what was judged, the table, the verdict list and, given
    ``by_muscle``, the 1.3 m/s gait's cost by muscle group."""
    passed = sum(c.passes for c in checks)
    lines = ["# The human at prescribed speeds (issue 22)", "",
             f"Each gait replayed as `python -m pipeline simulate morphologies/human <file> --out R` does. Cost: "
             f"{rows_cost_basis(rows)} (the cost-at-speed objective's window: {WINDOW_START_S:g} s to the end of the run), "
             f"J/kg/m; Minetti & Alexander 1997 on the same fibres beside it. Measured net: {relation.name} "
             f"({relation.status}, `{_shown_path(relation.path)}`, {relation.speeds_m_per_s[0]:.2f}–{relation.speeds_m_per_s[-1]:.2f} "
             f"m/s), read linearly at the speed held, no value outside its rows. Stride frequency and duty factor: "
             f"whole strides from {WINDOW_START_S:g} s (the first dropped as transient); landmarks and RMS "
             f"against Winter: the {SIDE} leg's strides from {WINDOW_START_S:g} s. Walking test: as the search "
             f"recorded it, not re-run.", "",
             f"Missing speeds: {', '.join(f'{speed_text(v)}' for v in missing) + ' m/s' if missing else 'none'}.", "",
             "| " + " | ".join(MD_COLUMNS) + " |", "|" + "---|" * len(MD_COLUMNS)]
    lines += [_md_row(r) for r in rows]
    lines += ["", f"## Verdicts: {passed} of {len(checks)} pass", ""]
    lines += [f"- **{'PASS' if c.passes else 'FAIL'}** {c.name}: {c.measured} (threshold: {c.threshold})"
              for c in checks]
    lines += by_muscle_lines(by_muscle or {}, rows_cost_basis(rows))
    if figures:
        lines += ["", "## Figures", ""] + [f"- `{f}`" for f in figures]
    return "\n".join(lines) + "\n"


def plot_cost_speed(rows: Sequence[SpeedRow], relation: metabolism.NetCostRelation, path_stem: str | Path) -> list[Path]:
    """The model's Umberger (filled) and Minetti & Alexander (open) costs (J kg⁻¹ m⁻¹) at the
    speeds held, beside the measured net relation, its 1/1.5–1.5× band and the 15 % band
    shaded; writes ``<path_stem>.png`` and ``.svg`` and returns both paths."""
    fig = Figure(figsize=(7.5, 6.5), layout="constrained")
    ax = fig.add_subplot()
    v = np.asarray(relation.speeds_m_per_s)
    net = np.asarray(relation.net_costs_J_per_kg_m)
    ax.fill_between(v, net / RATIO_LIMIT, net * RATIO_LIMIT, color="#cccccc", alpha=0.5, lw=0,
                    label=f"within {RATIO_LIMIT:g}× the measured net")
    ax.fill_between(v, net * (1 - GOAL_TOLERANCE), net * (1 + GOAL_TOLERANCE), color="#888888", alpha=0.5, lw=0,
                    label=f"within {100 * GOAL_TOLERANCE:g} % (the goal)")
    ax.plot(v, net, "o-", color="black", lw=1.5, ms=4, label=relation.name)
    costed = [r for r in rows if r.speed_m_per_s is not None]
    for key, style, label in (("cost_umberger_J_per_kg_m", dict(color="#d62728"), "model, Umberger 2003 (judged)"),
                              ("cost_minetti_alexander_J_per_kg_m", dict(mfc="white", color="#1f77b4"),
                               "model, Minetti & Alexander 1997")):
        points = [(r.speed_m_per_s, getattr(r, key), r.target_speed_m_per_s) for r in costed
                  if getattr(r, key) is not None]
        if points:
            x, y, _ = zip(*points)
            ax.plot(x, y, "o", ms=7, ls="none", label=label, **style)
    for r in costed:
        if r.cost_umberger_J_per_kg_m is not None:
            ax.annotate(f"{speed_text(r.target_speed_m_per_s)}", (r.speed_m_per_s, r.cost_umberger_J_per_kg_m),
                        textcoords="offset points", xytext=(6, 4), fontsize=8)
    uncosted = [f"{speed_text(r.target_speed_m_per_s)}" for r in rows if r.cost_umberger_J_per_kg_m is None]
    ax.set_xlabel("speed held, 3 s to the end of the run (m/s); labels: target speed")
    ax.set_ylabel("cost of transport (J kg⁻¹ m⁻¹): model muscle-only gross, measured net")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    ax.set_title("The human's cost at each speed beside the measured net cost"
                 + (f"\n(no cost at {', '.join(uncosted)} m/s)" if uncosted else ""), fontsize=10)
    return gf.save_figure(fig, path_stem)


@dataclass(frozen=True)
class SpeedsResult:
    """What `judge_speeds` found and wrote."""

    rows: tuple[SpeedRow, ...]
    checks: tuple[Check, ...]
    missing_m_per_s: tuple[float, ...]
    written: tuple[str, ...]


def write_outputs(rows: Sequence[SpeedRow], checks: Sequence[Check], missing: Sequence[float],
                  relation: metabolism.NetCostRelation, out: str | Path) -> list[Path]:
    """``human_speeds.csv``, ``.md``, ``.json``, ``cost_speed.png``/``.svg`` and, for the 1.3 m/s
    gait with a window, the gait figures (`gait_figures.write_gait_figures`), into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = plot_cost_speed(rows, relation, out / "cost_speed")
    walk = _at(rows, WALK_SPEED_M_PER_S)
    by_muscle = {}
    if walk is not None and walk.window_start_s is not None:
        data = gf.write_gait_figures(walk.run_dir, out, WINDOW_START_S)
        by_muscle = data["cost_by_muscle"]
        written += [Path(p) for paths in data["figures"].values() for p in paths] + [out / "gait_figures.json"]
    atomic_write_text(out / "human_speeds.csv", rows_csv(rows))
    names = [p.name for p in written if p.suffix == ".png"]
    atomic_write_text(out / "human_speeds.md", markdown(rows, checks, missing, relation, names, by_muscle))
    atomic_write_json(out / "human_speeds.json", {
        "cost_basis": rows_cost_basis(rows), "net_relation": relation.describe(), "missing_m_per_s": list(missing),
        "rows": [asdict(r) for r in rows], "checks": [asdict(c) for c in checks]})
    return written + [out / "human_speeds.csv", out / "human_speeds.md", out / "human_speeds.json"]


def describe(row: SpeedRow) -> str:
    """One line of progress for a judged gait."""
    if row.speed_m_per_s is None:
        return f"{speed_text(row.target_speed_m_per_s)} m/s ({Path(row.gait_file).name}): {row.note}"
    ratio = "no measured net there" if row.ratio_model_to_measured is None else \
        f"{row.ratio_model_to_measured:.2f}× the measured net {row.measured_net_J_per_kg_m:.2f}"
    return (f"{speed_text(row.target_speed_m_per_s)} m/s ({Path(row.gait_file).name}): held {row.speed_m_per_s:.3f} m/s "
            f"({row.speed_error_percent:+.1f} %), Umberger {_fmt(row.cost_umberger_J_per_kg_m)} J/kg/m ({ratio}), "
            f"M&A {_fmt(row.cost_minetti_alexander_J_per_kg_m)}, {_fmt(row.stride_frequency_Hz, 3)} Hz, "
            f"duty {_fmt(row.duty_factor, 3)}; walking test {row.walking_test}")


def judge_speeds(gaits: Mapping[float, str | Path], out: str | Path, replay: Callable[[Path, Path], object],
                 relation: metabolism.NetCostRelation | None = None, grid: Sequence[float] = GRID_SPEEDS_M_PER_S,
                 progress: Callable[[str], None] | None = None) -> SpeedsResult:
    """Replay each gait (``replay(gait_file, run_dir)``, as ``simulate`` does) into
    ``out/runs/<file stem>``, judge it (`judge_run`) and the whole (`verdicts`), write the outputs
    (`write_outputs`). ``relation``: the measured net (default ``net_cost.csv``)."""
    records = check_gaits(gaits)
    relation = relation if relation is not None else metabolism.load_net_cost_relation()
    out = Path(out)
    say = progress or (lambda message: None)
    rows = []
    stems = [Path(f).stem for f in gaits.values()]
    for target, gait_file in sorted(gaits.items()):
        stem = Path(gait_file).stem
        run_dir = out / "runs" / (stem if stems.count(stem) == 1 else f"{target:g}_m_per_s_{stem}")
        say(f"{speed_text(target)} m/s: replaying {gait_file} -> {run_dir}")
        replay(Path(gait_file), run_dir)
        rows.append(judge_run(target, gait_file, run_dir, relation, records[target]))
        say("  " + describe(rows[-1]))
    missing = missing_speeds(gaits, grid)
    checks = verdicts(rows, grid)
    written = write_outputs(rows, checks, missing, relation, out)
    return SpeedsResult(tuple(rows), tuple(checks), tuple(missing), tuple(str(p) for p in written))
