"""Gait metrics of one simulated trajectory, over its steady cyclic part (SPEC §6).

Input: the ``trajectory.csv`` table that `pipeline.simulate` writes (one row per output
sample, SI units, columns of `pipeline.trajectory`), the body mass and the leg length.
Output: a frozen `GaitMetrics`.

**Contact.** A foot is on the ground when its heel + toe normal force exceeds
``contact_threshold_body_weight`` (1 %) of body weight. On/off runs shorter than
``min_phase_s`` are treated as chatter: short gaps are filled first, then short blips removed.

**Steady window.** The start-up ends at ``startup_end_s`` (states 1 + 2 of the controller; if
not given, the first sample whose ``state`` is 3 or more). From then on, the reference foot's
touchdowns (the right foot, or the left if it has more) cut the run into whole strides; the
first ``settle_strides`` strides are dropped as transient when at least ``min_strides`` remain,
and the unfinished stride at the end (which holds any fall) is never used. Every steady
metric is taken over the whole strides left. With no whole stride the window is the rest of
the run after start-up and the gait is labelled "no robust gait".

**Cost.** Energies are the muscles' gross metabolic cost (the sum over the 12 muscles, no
basal rate, SPEC §2): cost of transport = metabolic energy / forward distance of the hip over
the window, in J m⁻¹, J kg⁻¹ m⁻¹ and dimensionless (÷ g).

**Gait label** (`classify_gait`), first rule that applies:

1. "no robust gait": no whole steady stride, forward speed below ``min_speed_m_per_s``, or a
   walking test (`RobustnessResult`) that was run and failed;
2. "run": at least ``run_min_flights_per_stride`` flight phases (no foot on the ground) per
   stride;
3. a walk, named by its stance knee and foot posture. Stiff knee: peak stance knee flexion
   below ``stiff_knee_max_rad`` (10°); compliant: mean stance knee flexion at least
   ``compliant_knee_min_rad`` (25°, long-lasting flexion, after the paper's definition);
   digitigrade: the heels carry less than ``digitigrade_max_heel_share`` (20 %) of the feet's
   normal impulse, else plantigrade.

   ============  ============================  ==============================
   knee          plantigrade                   digitigrade
   ============  ============================  ==============================
   stiff         compass (stiff-legged) walk   digitigrade stiff-knee walk
   moderate      walk                          digitigrade walk
   compliant     compliant walk                digitigrade compliant walk
   ============  ============================  ==============================

When no walking test was run the label stands but ``robust`` is None and the reason says
"walking test not run".
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from pipeline.constants import GRAVITY_M_PER_S2
from pipeline.errors import ProblemsError
from pipeline.trajectory import (CONTACTS, JOINTS, MUSCLE_QUANTITIES, MUSCLES, SIDES, STICK_POINTS,  # noqa: F401
                                 TRAJECTORY_COLUMNS, flexion_column)

STANDARD_GRAVITY_M_PER_S2 = GRAVITY_M_PER_S2  # the old name
# what the metrics need; the rest is for figures
METRIC_COLUMNS = (["time_s", "hat_x_m"] + [f"{j}_flexion_rad" for j in JOINTS]
                  + [f"{c}_normal_force_N" for c in CONTACTS])
COST_BASIS = "gross muscle metabolic cost: sum over the 12 muscles, no basal rate"


class TrajectoryError(ProblemsError):
    """A trajectory table or its summary is unusable; ``problems`` lists every reason."""

    heading = "cannot analyse"


# ---------------------------------------------------------------------------------------
# Settings and result types


@dataclass(frozen=True)
class MetricSettings:
    """Thresholds of the contact detector, the steady window and the gait label."""

    contact_threshold_body_weight: float = 0.01  # per foot, fraction of m g
    min_phase_s: float = 0.02  # contact on/off runs shorter than this are chatter
    settle_strides: int = 1  # strides after start-up dropped as transient
    min_strides: int = 2  # keep at least this many strides when dropping the transient
    min_speed_m_per_s: float = 0.05
    run_min_flights_per_stride: float = 1.0
    stiff_knee_max_rad: float = math.radians(10.0)  # peak stance knee flexion
    compliant_knee_min_rad: float = math.radians(25.0)  # mean stance knee flexion
    digitigrade_max_heel_share: float = 0.2  # heel share of the feet's normal impulse
    gravity_m_per_s2: float = GRAVITY_M_PER_S2


@dataclass(frozen=True)
class RobustnessCondition:
    """One run of the walking test (SPEC §4): integrator step, mass scale and outcome.

    ``stop_reason`` says how the run ended (`pipeline.simulate.STOP_REASONS`): ``energy_limit``
    (spent the budget and stayed upright through the watch past it), ``fall`` (before the
    limit, or during the watch after it), ``time_limit`` (the time cap came first: not a fall,
    but the budget was never spent) or ``diverged``. None in files written before it was
    recorded."""

    label: str
    step_s: float
    mass_scale: float
    distance_m: float  # hip's forward distance when the energy limit was reached (or at the fall / the cap)
    upright_after_limit_s: float  # time the model stayed upright after the energy limit (0 if never reached)
    reached_energy_limit: bool
    survived_s: float | None = None  # simulated time until the fall or the end, if recorded
    stop_reason: str | None = None
    time_limit_s: float | None = None  # the run's time cap (s), if recorded

    def failure(self, required_upright_s: float) -> str | None:
        """Why this condition fails the walking test, in words, or None if it holds."""
        where = f"at {self.distance_m:.2f} m"
        if self.stop_reason == "diverged":
            return f"{self.label}: the simulation diverged {where}"
        if not self.reached_energy_limit:
            if self.stop_reason == "time_limit":
                cap = f"{self.time_limit_s:g} s " if self.time_limit_s else ""
                return (f"{self.label}: reached the {cap}time cap before the energy limit, {where}, still upright "
                        "(not a fall; the gait must spend its energy budget)")
            return f"{self.label}: fell before the energy limit {where}"
        if self.upright_after_limit_s < required_upright_s:
            how = {"fall": "fell", "time_limit": "the run reached its time cap"}.get(self.stop_reason, "upright only")
            return (f"{self.label}: {how} {self.upright_after_limit_s:.2f} s after the energy limit "
                    f"(needs {required_upright_s:g} s upright)")
        return None


@dataclass(frozen=True)
class RobustnessResult:
    """The walking test: a gait walks only if every condition reaches the energy limit, stays
    upright ``required_upright_s`` beyond it, and its distance agrees with the first
    (search-step) condition's within ``distance_tolerance``.

    A condition that walks until the time cap without spending the energy limit fails, though
    it did not fall (its stop reason says ``time_limit``): SPEC §4 asks a gait to reach the
    energy limit, the cost of transport and the distance are defined on that budget, and a
    gait that cannot spend it within the cap (e.g. one that slows down at half the step) has
    changed with the step, which is what the test exists to catch. The watch past the limit is
    never cut by the cap (`pipeline.simulate`), so "upright only x s" means a fall."""

    conditions: tuple[RobustnessCondition, ...]
    passes: bool
    failures: tuple[str, ...] = ()
    required_upright_s: float = 2.0
    distance_tolerance: float = 0.10

    @classmethod
    def judge(cls, conditions: Sequence[RobustnessCondition | Mapping], required_upright_s: float = 2.0,
              distance_tolerance: float = 0.10) -> "RobustnessResult":
        """Apply the walking-test rule. The first condition is the reference (search step,
        mass ×1); the set must also hold half that step (mass ×1) and mass ×0.95 and ×1.05
        (reference step), else the missing ones are failures."""
        conds = tuple(c if isinstance(c, RobustnessCondition) else RobustnessCondition(**c) for c in conditions)
        if not conds:
            return cls((), False, ("no conditions were run",), required_upright_s, distance_tolerance)
        ref = conds[0]
        failures = []

        def present(step_s, mass_scale):
            return any(math.isclose(c.step_s, step_s, rel_tol=0.01) and math.isclose(c.mass_scale, mass_scale,
                                                                                        rel_tol=0.001) for c in conds)

        wanted = {"half the search step": (ref.step_s / 2, ref.mass_scale),
                  "body mass -5 %": (ref.step_s, ref.mass_scale * 0.95),
                  "body mass +5 %": (ref.step_s, ref.mass_scale * 1.05)}
        missing = [name for name, (step, mass) in wanted.items() if not present(step, mass)]
        if missing:
            failures.append(f"conditions not run: {', '.join(missing)}")
        if not ref.distance_m > 0:
            failures.append(f"{ref.label}: reference distance {ref.distance_m:.2f} m is not positive")
        for c in conds:
            failure = c.failure(required_upright_s)
            if failure:
                failures.append(failure)
            if ref.distance_m > 0 and abs(c.distance_m - ref.distance_m) > distance_tolerance * ref.distance_m:
                failures.append(f"{c.label}: distance {c.distance_m:.2f} m is not within "
                                f"{100 * distance_tolerance:g} % of {ref.distance_m:.2f} m")
        return cls(conds, not failures, tuple(failures), required_upright_s, distance_tolerance)

    @classmethod
    def from_dict(cls, data: Mapping) -> "RobustnessResult":
        """Read ``robustness.json``; re-judges the conditions and keeps a stated ``passes``
        only if it agrees (a stated pass the rule rejects is reported as a failure)."""
        problems = []
        raw = data.get("conditions")
        if not isinstance(raw, list):
            raise TrajectoryError([f"robustness: expected a list 'conditions', found {raw!r}"])
        names = {f.name for f in fields(RobustnessCondition)}
        required = names - {"survived_s", "stop_reason", "time_limit_s"}  # optional: older files lack them
        conds = []
        for i, c in enumerate(raw):
            if not isinstance(c, Mapping):
                problems.append(f"robustness: condition {i}: expected an object, found {c!r}")
                continue
            missing = sorted(required - set(c))
            if missing:
                problems.append(f"robustness: condition {i}: missing {', '.join(missing)}")
                continue
            conds.append(RobustnessCondition(**{k: v for k, v in c.items() if k in names}))
        if problems:
            raise TrajectoryError(problems)
        result = cls.judge(conds, float(data.get("required_upright_s", 2.0)),
                           float(data.get("distance_tolerance", 0.10)))
        stated = data.get("passes")
        if stated is not None and bool(stated) != result.passes:
            note = f"stated passes={bool(stated)} disagrees with the rule"
            return cls(result.conditions, False, result.failures + (note,), result.required_upright_s,
                       result.distance_tolerance)
        return result

    def summary(self) -> str:
        """One line for reports: passed or failed, and why."""
        n = len(self.conditions)
        if self.passes:
            return (f"walking test passed ({n} conditions: upright ≥ {self.required_upright_s:g} s past the energy "
                    f"limit, distances within {100 * self.distance_tolerance:g} %)")
        return f"walking test failed: {'; '.join(self.failures)}"

    def to_dict(self) -> dict:
        return {"conditions": [asdict(c) for c in self.conditions], "passes": self.passes,
                "failures": list(self.failures), "required_upright_s": self.required_upright_s,
                "distance_tolerance": self.distance_tolerance, "summary": self.summary()}


@dataclass(frozen=True)
class SteadyWindow:
    """The steady cyclic part of a run: whole strides of one foot after the start-up."""

    start_s: float
    end_s: float
    stride_boundaries_s: tuple[float, ...]  # touchdown times, first = start, last = end
    reference_foot: str | None
    startup_end_s: float
    cyclic: bool  # False: no whole stride; the window is simply the rest of the run
    rule: str  # how it was chosen, in words

    @property
    def n_strides(self) -> int:
        return max(len(self.stride_boundaries_s) - 1, 0)

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s


@dataclass(frozen=True)
class GaitMetrics:
    """Gait of one run. Steady-window values unless named ``run_`` (whole run, start-up
    included, as the fitness sees it). NaN where a value does not exist (e.g. no stride)."""

    # steady window
    steady_start_s: float
    steady_end_s: float
    n_strides: int
    steady_rule: str
    stride_touchdowns_s: tuple[float, ...]  # reference-foot touchdowns bounding the strides
    reference_foot: str | None
    # speed and cost (gross muscle metabolic cost, see `cost_basis`)
    speed_m_per_s: float
    mean_metabolic_power_W: float
    mean_metabolic_power_W_per_kg: float
    cost_of_transport_J_per_m: float
    cost_of_transport_J_per_kg_m: float
    cost_of_transport_dimensionless: float  # J kg⁻¹ m⁻¹ ÷ g
    froude_number: float  # v² / (g L)
    # strides and contacts
    stride_length_m: float
    stride_frequency_per_s: float
    stride_period_cv: float  # coefficient of variation of stride periods (0 = perfectly periodic)
    duty_factor: float  # mean over both feet of the fraction of the stride on the ground
    duty_factor_right: float
    duty_factor_left: float
    double_support_fraction: float  # fraction of the window with both feet on
    flight_fraction: float  # fraction of the window with no foot on
    flight_phases_per_stride: float
    # posture
    stance_knee_flexion_peak_rad: float  # mean over stances of the peak knee flexion
    stance_knee_flexion_mean_rad: float
    heel_load_share: float  # heel share of the feet's normal impulse
    foot_posture: str  # "plantigrade" | "digitigrade" | "none"
    locomotion: str  # "walk" | "run" | "none"
    joint_flexion_range_rad: dict[str, tuple[float, float]]  # (min, max) per joint
    # label
    kinematic_label: str  # what the kinematics look like, robustness aside
    gait_label: str  # the label to report ("no robust gait" if the walking test failed)
    gait_label_reason: str
    robust: bool | None  # walking-test verdict; None = not run
    robustness: RobustnessResult | None
    # inputs and whole run
    body_mass_kg: float
    leg_length_m: float
    run_duration_s: float
    run_distance_m: float
    run_metabolic_energy_J: float
    run_cost_of_transport_J_per_m: float
    cost_basis: str = COST_BASIS

    def to_dict(self) -> dict:
        """JSON-ready dict (NaN → None)."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, RobustnessResult):
                value = value.to_dict()
            elif isinstance(value, dict):
                value = {k: [_json_number(x) for x in v] for k, v in value.items()}
            elif isinstance(value, tuple):
                value = [_json_number(x) for x in value]
            else:
                value = _json_number(value)
            out[f.name] = value
        return out


def _json_number(value):
    if isinstance(value, (float, np.floating)):
        return None if not math.isfinite(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


# ---------------------------------------------------------------------------------------
# Inputs


def check_trajectory(traj: pd.DataFrame, required: Sequence[str] = METRIC_COLUMNS) -> None:
    """Raise `TrajectoryError` listing every missing column, NaN and time fault together."""
    problems = []
    missing = [c for c in required if c not in traj.columns]
    if missing:
        problems.append(f"missing columns: {', '.join(missing)}")
    if "metabolic_energy_J" not in traj.columns and "metabolic_power_W" not in traj.columns:
        problems.append("missing columns: metabolic_energy_J or metabolic_power_W (need one)")
    if len(traj) < 2:
        problems.append(f"expected at least 2 samples, found {len(traj)}")
    present = [c for c in required if c in traj.columns]
    bad = [c for c in present if not np.all(np.isfinite(traj[c].to_numpy(dtype=float)))]
    if bad:
        problems.append(f"non-finite values in: {', '.join(bad)}")
    if "time_s" in traj.columns and len(traj) >= 2 and not np.all(np.diff(traj["time_s"].to_numpy(float)) > 0):
        problems.append("time_s: expected strictly increasing sample times")
    if problems:
        raise TrajectoryError(problems)


def load_trajectory(path: str | Path) -> pd.DataFrame:
    """Read ``trajectory.csv`` and check the columns the metrics need."""
    traj = pd.read_csv(path)
    check_trajectory(traj)
    return traj


def load_summary(path: str | Path) -> dict:
    """Read ``summary.json``; check it has a positive ``body_mass_kg`` and ``leg_length_m``."""
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    problems = []
    for key in ("body_mass_kg", "leg_length_m"):
        value = data.get(key)
        if not isinstance(value, (int, float)) or not value > 0:
            problems.append(f"{path}: {key}: expected a positive number, found {value!r}")
    if problems:
        raise TrajectoryError(problems)
    return data


def leg_length_from_morphology(morphology, side: str = "right") -> float:
    """Leg length L (m) for the Froude number: hip→knee + knee→ankle + ankle height (the
    lowest foot contact point's distal offset below the ankle in the standing pose)."""
    knee = morphology.joint(f"{side}_knee")
    ankle = morphology.joint(f"{side}_ankle")
    foot_points = [c for c in morphology.contacts if c.segment == ankle.child]
    ankle_height = max((c.position_m[0] for c in foot_points), default=0.0)
    return float(knee.position_m[0] + ankle.position_m[0] + ankle_height)


def startup_end_from_durations(durations_s: Sequence[float]) -> float:
    """End of the start-up (s): states 1 and 2 run once."""
    return float(durations_s[0] + durations_s[1])


# ---------------------------------------------------------------------------------------
# Contacts and the steady window


def runs(mask: np.ndarray) -> list[tuple[int, int, bool]]:
    """Maximal runs of equal values of a boolean array as (start, stop, value), stop exclusive."""
    if mask.size == 0:
        return []
    edges = np.flatnonzero(np.diff(mask.astype(np.int8))) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [mask.size]])
    return [(int(a), int(b), bool(mask[a])) for a, b in zip(starts, stops)]


def debounce(mask: np.ndarray, time_s: np.ndarray, min_phase_s: float) -> np.ndarray:
    """Fill interior off-gaps shorter than ``min_phase_s``, then drop shorter on-blips."""
    out = np.asarray(mask, bool).copy()
    if min_phase_s <= 0 or out.size < 2:
        return out
    t_end = time_s[-1] + (time_s[-1] - time_s[-2])

    def length(a, b):
        return (time_s[b] if b < out.size else t_end) - time_s[a]

    for a, b, value in runs(out):
        if not value and a > 0 and b < out.size and length(a, b) < min_phase_s:
            out[a:b] = True
    for a, b, value in runs(out):
        if value and length(a, b) < min_phase_s:
            out[a:b] = False
    return out


def foot_contacts(traj: pd.DataFrame, body_mass_kg: float,
                  settings: MetricSettings = MetricSettings()) -> dict[str, np.ndarray]:
    """Per foot, a boolean array: heel + toe normal force above the threshold, debounced."""
    t = traj["time_s"].to_numpy(float)
    threshold = settings.contact_threshold_body_weight * body_mass_kg * settings.gravity_m_per_s2
    out = {}
    for side in SIDES:
        force = (traj[f"{side}_heel_normal_force_N"].to_numpy(float)
                 + traj[f"{side}_toe_normal_force_N"].to_numpy(float))
        out[side] = debounce(force > threshold, t, settings.min_phase_s)
    return out


def touchdown_indices(on: np.ndarray) -> np.ndarray:
    """Sample indices where a foot goes from off to on."""
    on = np.asarray(on, bool)
    return np.flatnonzero(on[1:] & ~on[:-1]) + 1


def detect_startup_end(traj: pd.DataFrame, startup_end_s: float | None = None) -> float:
    """The given start-up end, else the first sample with controller state ≥ 3, else t0."""
    t = traj["time_s"].to_numpy(float)
    if startup_end_s is not None:
        return float(startup_end_s)
    if "state" in traj.columns:
        cyclic = np.flatnonzero(traj["state"].to_numpy() >= 3)
        if cyclic.size:
            return float(t[cyclic[0]])
        return float(t[-1])
    return float(t[0])


def steady_window(traj: pd.DataFrame, contacts: Mapping[str, np.ndarray], startup_end_s: float | None = None,
                  settings: MetricSettings = MetricSettings()) -> SteadyWindow:
    """Whole strides of the reference foot after the start-up (see the module docstring)."""
    t = traj["time_s"].to_numpy(float)
    begin = detect_startup_end(traj, startup_end_s)
    touchdowns = {side: t[touchdown_indices(contacts[side])] for side in SIDES}
    touchdowns = {side: td[td >= begin - 1e-12] for side, td in touchdowns.items()}
    foot = "left" if touchdowns["left"].size > touchdowns["right"].size else "right"
    td = touchdowns[foot]
    n = td.size - 1
    if n < 1:
        rule = (f"no whole stride after the start-up (ended {begin:.2f} s): window is the rest of the run, "
                f"{begin:.2f}–{t[-1]:.2f} s")
        return SteadyWindow(begin, float(t[-1]), (), None, begin, False, rule)
    skip = settings.settle_strides if n - settings.settle_strides >= settings.min_strides else 0
    bounds = tuple(float(x) for x in td[skip:])
    note = (f"dropping the first {skip} as transient" if skip else
            f"too few to drop {settings.settle_strides} as transient")
    rule = (f"{len(bounds) - 1} whole {foot}-foot strides (touchdown to touchdown) after the start-up "
            f"ended at {begin:.2f} s, {note}: {bounds[0]:.2f}–{bounds[-1]:.2f} s")
    return SteadyWindow(bounds[0], bounds[-1], bounds, foot, begin, True, rule)


# ---------------------------------------------------------------------------------------
# Metrics


def _sample_weights(t: np.ndarray) -> np.ndarray:
    """Time each sample stands for (until the next sample); the last repeats the previous step."""
    dt = np.diff(t)
    return np.concatenate([dt, dt[-1:]])


def _energy_at(traj: pd.DataFrame, times: Sequence[float]) -> np.ndarray:
    t = traj["time_s"].to_numpy(float)
    if "metabolic_energy_J" in traj.columns:
        energy = traj["metabolic_energy_J"].to_numpy(float)
    else:
        power = traj["metabolic_power_W"].to_numpy(float)
        energy = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    return np.interp(times, t, energy)


def classify_gait(*, cyclic: bool, speed_m_per_s: float, flight_phases_per_stride: float,
                  stance_knee_flexion_peak_rad: float, stance_knee_flexion_mean_rad: float,
                  heel_load_share: float, robustness: RobustnessResult | None = None,
                  settings: MetricSettings = MetricSettings()) -> tuple[str, str, str]:
    """(kinematic label, reported label, reason) by the rule in the module docstring."""
    deg = math.degrees
    if not cyclic:
        return "none", "no robust gait", "no whole stride after the start-up"
    if not speed_m_per_s >= settings.min_speed_m_per_s:
        return "none", "no robust gait", (f"forward speed {speed_m_per_s:.3f} m/s is below "
                                          f"{settings.min_speed_m_per_s:g} m/s")
    digitigrade = heel_load_share < settings.digitigrade_max_heel_share
    posture = (f"heels carry {100 * heel_load_share:.0f} % of the load "
               f"({'<' if digitigrade else '≥'} {100 * settings.digitigrade_max_heel_share:.0f} %)")
    if flight_phases_per_stride >= settings.run_min_flights_per_stride:
        label = "run"
        reason = f"{flight_phases_per_stride:.1f} flight phases per stride"
    else:
        if stance_knee_flexion_peak_rad < settings.stiff_knee_max_rad:
            knee = "stiff"
            knee_reason = (f"peak stance knee flexion {deg(stance_knee_flexion_peak_rad):.1f}° < "
                           f"{deg(settings.stiff_knee_max_rad):.0f}°")
        elif stance_knee_flexion_mean_rad >= settings.compliant_knee_min_rad:
            knee = "compliant"
            knee_reason = (f"mean stance knee flexion {deg(stance_knee_flexion_mean_rad):.1f}° ≥ "
                           f"{deg(settings.compliant_knee_min_rad):.0f}°")
        else:
            knee = "moderate"
            knee_reason = (f"stance knee flexion peak {deg(stance_knee_flexion_peak_rad):.1f}°, "
                           f"mean {deg(stance_knee_flexion_mean_rad):.1f}°")
        label = {("stiff", False): "compass (stiff-legged) walk", ("stiff", True): "digitigrade stiff-knee walk",
                 ("moderate", False): "walk", ("moderate", True): "digitigrade walk",
                 ("compliant", False): "compliant walk", ("compliant", True): "digitigrade compliant walk",
                 }[(knee, digitigrade)]
        reason = (f"{flight_phases_per_stride:.1f} flight phases per stride (< "
                  f"{settings.run_min_flights_per_stride:g}); {knee_reason}")
    reason = f"{reason}; {posture}"
    if robustness is None:
        return label, label, reason + "; walking test not run"
    if not robustness.passes:
        return label, "no robust gait", f"looks like a {label}, but the {robustness.summary()}"
    return label, label, f"{reason}; {robustness.summary()}"


def _stride_metrics(window: SteadyWindow, distance_m: float, flight: np.ndarray, mask: np.ndarray):
    """(stride length m, stride frequency 1/s, stride-period CV, flight phases per stride) of
    the window's whole strides; NaN without one."""
    n = window.n_strides
    if not n:
        return (math.nan,) * 4
    periods = np.diff(window.stride_boundaries_s)
    inside = [r for r in runs(flight) if r[2] and mask[r[0]:r[1]].any()]
    return distance_m / n, n / window.duration_s, float(np.std(periods) / np.mean(periods)), len(inside) / n


def _stance_knee_flexion(traj: pd.DataFrame, contacts: Mapping[str, np.ndarray], mask: np.ndarray):
    """(mean peak, mean of means) of knee flexion (rad) over the stances that start in the window."""
    peaks, means = [], []
    for side in SIDES:
        knee = traj[flexion_column(f"{side}_knee")].to_numpy(float)
        for a, b, value in runs(contacts[side]):
            if value and mask[a]:  # stances whose touchdown falls in the window
                peaks.append(knee[a:b].max())
                means.append(knee[a:b].mean())
    return (float(np.mean(peaks)) if peaks else math.nan), (float(np.mean(means)) if means else math.nan)


def _foot_loading(traj: pd.DataFrame, weights: np.ndarray, settings: MetricSettings):
    """(heel share of the feet's normal impulse over the window, foot posture)."""
    heel = sum((weights * traj[f"{s}_heel_normal_force_N"].to_numpy(float)).sum() for s in SIDES)
    toe = sum((weights * traj[f"{s}_toe_normal_force_N"].to_numpy(float)).sum() for s in SIDES)
    heel_share = float(heel / (heel + toe)) if heel + toe > 0 else math.nan
    if not math.isfinite(heel_share):
        return heel_share, "none"
    return heel_share, "digitigrade" if heel_share < settings.digitigrade_max_heel_share else "plantigrade"


def _joint_ranges(traj: pd.DataFrame, mask: np.ndarray) -> dict:
    """{joint: (min, max) flexion (rad)} over the window's samples."""
    ranges = {}
    for j in JOINTS:
        values = traj[flexion_column(j)].to_numpy(float)[mask]
        ranges[j] = (float(values.min()), float(values.max())) if values.size else (math.nan, math.nan)
    return ranges


def gait_metrics(traj: pd.DataFrame, body_mass_kg: float, leg_length_m: float, *,
                 startup_end_s: float | None = None, robustness: RobustnessResult | None = None,
                 settings: MetricSettings = MetricSettings()) -> GaitMetrics:
    """Metrics of a trajectory over its steady window (see the module docstring).

    ``body_mass_kg`` scales the contact threshold and the mass-specific costs; ``leg_length_m``
    (hip to ankle + ankle height) the Froude number; ``startup_end_s`` (sum of the first two
    controller durations) overrides the ``state`` column.
    """
    check_trajectory(traj)
    if not body_mass_kg > 0 or not leg_length_m > 0:
        raise TrajectoryError([f"expected positive body mass and leg length, found {body_mass_kg!r} kg, "
                               f"{leg_length_m!r} m"])
    g = settings.gravity_m_per_s2
    t = traj["time_s"].to_numpy(float)
    x = traj["hat_x_m"].to_numpy(float)
    contacts = foot_contacts(traj, body_mass_kg, settings)
    window = steady_window(traj, contacts, startup_end_s, settings)
    start, end = window.start_s, window.end_s
    duration = end - start
    nan = float("nan")

    distance = float(np.interp(end, t, x) - np.interp(start, t, x))
    energy = float(np.diff(_energy_at(traj, [start, end]))[0])
    speed = distance / duration if duration > 0 else nan
    power = energy / duration if duration > 0 else nan
    cot = energy / distance if distance > 0 else nan

    mask = (t >= start - 1e-12) & (t < end - 1e-12) if duration > 0 else np.zeros(t.size, bool)
    w = _sample_weights(t) * mask
    total_w = w.sum()

    def fraction(m):
        return float((w * m).sum() / total_w) if total_w > 0 else nan

    right, left = contacts["right"], contacts["left"]
    duty_r, duty_l = fraction(right), fraction(left)
    flight = ~right & ~left
    n = window.n_strides
    stride_length, stride_frequency, period_cv, flights_per_stride = _stride_metrics(window, distance, flight, mask)
    knee_peak, knee_mean = _stance_knee_flexion(traj, contacts, mask)
    heel_share, posture = _foot_loading(traj, w, settings)
    ranges = _joint_ranges(traj, mask)

    kinematic, label, reason = classify_gait(
        cyclic=window.cyclic, speed_m_per_s=speed, flight_phases_per_stride=flights_per_stride,
        stance_knee_flexion_peak_rad=knee_peak, stance_knee_flexion_mean_rad=knee_mean,
        heel_load_share=heel_share, robustness=robustness, settings=settings)
    locomotion = "none" if kinematic == "none" else ("run" if kinematic == "run" else "walk")

    run_distance = float(x[-1] - x[0])
    run_energy = float(np.diff(_energy_at(traj, [t[0], t[-1]]))[0])
    return GaitMetrics(
        steady_start_s=start, steady_end_s=end, n_strides=n, steady_rule=window.rule,
        stride_touchdowns_s=window.stride_boundaries_s, reference_foot=window.reference_foot,
        speed_m_per_s=speed, mean_metabolic_power_W=power, mean_metabolic_power_W_per_kg=power / body_mass_kg,
        cost_of_transport_J_per_m=cot, cost_of_transport_J_per_kg_m=cot / body_mass_kg,
        cost_of_transport_dimensionless=cot / body_mass_kg / g,
        froude_number=speed ** 2 / (g * leg_length_m),
        stride_length_m=stride_length, stride_frequency_per_s=stride_frequency, stride_period_cv=period_cv,
        duty_factor=0.5 * (duty_r + duty_l), duty_factor_right=duty_r, duty_factor_left=duty_l,
        double_support_fraction=fraction(right & left), flight_fraction=fraction(flight),
        flight_phases_per_stride=flights_per_stride,
        stance_knee_flexion_peak_rad=knee_peak, stance_knee_flexion_mean_rad=knee_mean,
        heel_load_share=heel_share, foot_posture=posture, locomotion=locomotion,
        joint_flexion_range_rad=ranges,
        kinematic_label=kinematic, gait_label=label, gait_label_reason=reason,
        robust=None if robustness is None else robustness.passes, robustness=robustness,
        body_mass_kg=float(body_mass_kg), leg_length_m=float(leg_length_m),
        run_duration_s=float(t[-1] - t[0]), run_distance_m=run_distance, run_metabolic_energy_J=run_energy,
        run_cost_of_transport_J_per_m=run_energy / run_distance if run_distance > 0 else nan,
    )


def speed_at_froude(froude_number: float, leg_length_m: float, gravity_m_per_s2: float = GRAVITY_M_PER_S2) -> float:
    """Speed (m s⁻¹) at Froude number v² / (g L) for leg length L (m)."""
    return math.sqrt(froude_number * gravity_m_per_s2 * leg_length_m)
