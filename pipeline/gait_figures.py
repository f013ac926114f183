"""Gait-cycle figures of one run (issue 22): ground reaction forces, muscle activations, the
metabolic cost by part and the stance landmarks, each over the steady strides.

**Strides**: `pipeline.strides` (heel strikes, steady strides, the joint angles beside Winter).

**Muscles** (`muscle_activation_cycle`): a muscle-tendon run's seven groups per leg
(`MTU_GROUPS`: ``<side>_<group>_activation`` and ``_excitation``), or a rigid run's six 2003
muscles. **Body mass** comes from the caller, else from ``traj.attrs["body_mass_kg"]``, which
`load_run` sets from the run's ``summary.json``; every public function also takes a run folder
(``trajectory.csv`` + ``summary.json``) in place of the table.

**Cost by part** (`cost_split`): the muscle–tendon model's cumulative Umberger (2003) energy by
part (``muscle_energy_{maintenance,shortening,work}_J``), the driving model's total
(``metabolic_energy_J``) and the other model's (``muscle_energy_other_model_J``), differenced over
the window from ``start_s`` to the end of the run and divided by body mass and the hip's forward
distance: J kg⁻¹ m⁻¹. With Umberger driving, total − sum of parts (``unattributed``) is mainly
what the per-muscle floor ``total ≥ 0`` (`pipeline.muscle_tendon.umberger_fibre_power`) adds back
when negative work would make a muscle's total negative.

**Stance landmarks** (`stance_landmarks`; the issue's acceptance: at least 10° plantarflexion in
late stance, knee 8–25° in early stance): per stride the peak ankle plantarflexion (ankle
flexion, + = plantarflexion) in late stance (30–60 % of the cycle; also over the samples the
reflex controller labels ``late_stance`` or ``liftoff`` when the ``<side>_phase`` column is there)
and the peak knee flexion in early stance (0–25 %); medians over the steady strides, degrees.
The joint angles beside Winter's pattern reuse `pipeline.gait_pattern` and `pipeline.figures`
on these strides (`joint_pattern`, `plot_joint_pattern`).

Figures: matplotlib's Agg canvas, ``<path_stem>.png`` and ``.svg`` written atomically
(`pipeline.figures`' saver); right leg red, left blue.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from pipeline import gait_pattern as gp
from pipeline.constants import GRAVITY_M_PER_S2
from pipeline.figures import SIDE_COLOURS, WINDOW_COLOUR, _save as save_figure
from pipeline.files import atomic_write_json
from pipeline.strides import (STEADY_START_S, Strides, _run, foot_forces, heel_strikes,  # noqa: F401
                              joint_pattern, load_run)
from pipeline.trajectory import MUSCLES, SIDES, flexion_column

PERCENT = np.linspace(0.0, 100.0, 101)
MTU_GROUPS = ("hip_flexor", "gluteus", "hamstrings", "vasti", "gastrocnemius", "soleus", "tibialis_anterior")
LATE_STANCE_PERCENT = (30.0, 60.0)
EARLY_STANCE_PERCENT = (0.0, 25.0)
LATE_STANCE_PHASES = ("late_stance", "liftoff")
PLANTARFLEXION_MIN_DEG = 10.0
EARLY_STANCE_KNEE_DEG = (8.0, 25.0)
ENERGY_PARTS = {"activation_maintenance": "muscle_energy_maintenance_J", "shortening": "muscle_energy_shortening_J",
                "work": "muscle_energy_work_J"}
ENERGETICS_NAMES = {"umberger2003": "Umberger 2003", "minetti_alexander": "Minetti & Alexander 1997"}


# ---------------------------------------------------------------------------------------
# The run and its strides


def cycles(t: np.ndarray, values: np.ndarray, strikes_s: Sequence[float],
           percent: np.ndarray = PERCENT) -> np.ndarray:
    """(n strides, len(percent)) array: ``values`` at ``percent`` of each stride (linear in time)."""
    s = np.asarray(strikes_s, float)
    if s.size < 2:
        return np.zeros((0, len(percent)))
    p = np.asarray(percent, float) / 100.0
    return np.array([np.interp(a + (b - a) * p, t, values) for a, b in zip(s[:-1], s[1:])])


def _mean_sd(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if not rows.shape[0]:
        return np.full(rows.shape[1], np.nan), np.full(rows.shape[1], np.nan)
    return rows.mean(axis=0), rows.std(axis=0)


# ---------------------------------------------------------------------------------------
# 1. Ground reaction forces


@dataclass(frozen=True)
class StrideForces:
    """One foot's ground reaction force over its steady strides, in body weights (m g):
    ``vertical_bw`` and ``fore_aft_bw`` (+ = forward) are (n strides, len(percent)) arrays."""

    side: str
    percent: np.ndarray
    vertical_bw: np.ndarray
    fore_aft_bw: np.ndarray
    strides: Strides
    body_mass_kg: float

    @property
    def n_strides(self) -> int:
        return self.strides.n_strides

    @property
    def peak_vertical_bw(self) -> np.ndarray:
        """Per stride, the peak vertical force (body weights) on the resampled cycle."""
        return self.vertical_bw.max(axis=1) if self.n_strides else np.zeros(0)

    @property
    def duty_factor(self) -> np.ndarray:
        """Per stride, the fraction of the stride the foot carries load (stance / stride)."""
        return self.strides.stance_percent / 100.0


def stride_ground_forces(traj: pd.DataFrame | str | Path, side: str = "right", body_mass_kg: float | None = None,
                         start_s: float = STEADY_START_S, percent: np.ndarray = PERCENT,
                         gravity_m_per_s2: float = GRAVITY_M_PER_S2) -> StrideForces:
    """The foot's vertical and fore-aft ground reaction force (÷ m g) at ``percent`` (0–100) of
    each steady stride, heel strike to heel strike of that foot (module docstring)."""
    traj, mass = _run(traj, body_mass_kg)
    strides = heel_strikes(traj, mass, side, start_s, gravity_m_per_s2=gravity_m_per_s2)
    t = traj["time_s"].to_numpy(float)
    vertical, fore_aft = foot_forces(traj, side)
    weight = mass * gravity_m_per_s2
    return StrideForces(side, np.asarray(percent, float), cycles(t, vertical / weight, strides.strikes_s, percent),
                        cycles(t, fore_aft / weight, strides.strikes_s, percent), strides, mass)


def _band(ax, percent, rows, colour, label):
    mean, sd = _mean_sd(rows)
    ax.fill_between(percent, mean - sd, mean + sd, color=colour, alpha=0.2, lw=0)
    ax.plot(percent, mean, color=colour, lw=2, label=label)


def plot_ground_forces(traj: pd.DataFrame | str | Path, body_mass_kg: float | None, path: str | Path,
                       start_s: float = STEADY_START_S) -> list[Path]:
    """Vertical and fore-aft ground reaction force (body weights) against % of the gait cycle,
    mean ± SD over the steady strides, each foot on its own heel-strike clock; writes
    ``<path>.png`` and ``.svg`` and returns both paths."""
    traj, mass = _run(traj, body_mass_kg)
    forces = {side: stride_ground_forces(traj, side, mass, start_s) for side in SIDES}
    fig = Figure(figsize=(7, 6.5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for side, f in forces.items():
        if f.n_strides:
            duty = float(np.mean(f.duty_factor))
            label = f"{side} foot: mean ± SD of {f.n_strides} strides, stance {100 * duty:.0f} %"
            _band(axes[0], f.percent, f.vertical_bw, SIDE_COLOURS[side], label)
            _band(axes[1], f.percent, f.fore_aft_bw, SIDE_COLOURS[side], label)
            for ax in axes:
                ax.axvline(100 * duty, color=SIDE_COLOURS[side], lw=0.8, ls=":")
    if not any(f.n_strides for f in forces.values()):
        axes[0].text(0.5, 0.5, f"no whole stride from {start_s:g} s", ha="center", va="center",
                     transform=axes[0].transAxes)
    axes[0].set_ylabel("vertical GRF (body weights)")
    axes[1].set_ylabel("fore-aft GRF (body weights, + forward)")
    for ax in axes:
        ax.axhline(0, color="#999999", lw=0.6)
        ax.grid(alpha=0.3)
    axes[0].axhline(1, color="#999999", lw=0.6, ls="--")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[1].set_xlabel("% of the gait cycle (that foot's heel strike to the next; dotted: toe-off)")
    axes[1].set_xlim(0, 100)
    fig.suptitle(f"Ground reaction forces over the steady strides (from {start_s:g} s; {mass:.1f} kg)", fontsize=11)
    return save_figure(fig, path)


# ---------------------------------------------------------------------------------------
# 2. Muscle activations


@dataclass(frozen=True)
class ActivationCycle:
    """Each muscle group's activation and excitation (0–1) over one leg's steady strides: mean
    and SD across strides per group; ``stance_end_percent`` the mean toe-off (% of the cycle)."""

    side: str
    percent: np.ndarray
    mean: Mapping[str, np.ndarray]
    sd: Mapping[str, np.ndarray]
    excitation_mean: Mapping[str, np.ndarray]
    n_strides: int
    stance_end_percent: float
    notes: tuple[str, ...] = field(default_factory=tuple)


def muscle_groups(traj: pd.DataFrame, side: str = "right") -> tuple[str, ...]:
    """The leg's muscle groups in the table: the muscle-tendon units (`MTU_GROUPS`) when their
    ``_fibre_length_m`` columns are there, else the 2003 model's six muscles."""
    if any(f"{side}_{g}_fibre_length_m" in traj.columns for g in MTU_GROUPS):
        return MTU_GROUPS
    return tuple(m[len(side) + 1:] for m in MUSCLES if m.startswith(f"{side}_"))


def muscle_activation_cycle(traj: pd.DataFrame | str | Path, body_mass_kg: float | None = None, side: str = "right",
                            start_s: float = STEADY_START_S, groups: Sequence[str] | None = None,
                            percent: np.ndarray = PERCENT) -> ActivationCycle:
    """Activation (``<side>_<group>_activation``, 0–1) and excitation of each muscle group
    (`muscle_groups` unless given) over the leg's steady strides (mean ± SD, module docstring).
    Groups without columns are left out; a group whose activation is zero throughout while its
    excitation is not gets a note."""
    traj, mass = _run(traj, body_mass_kg)
    groups = muscle_groups(traj, side) if groups is None else groups
    strides = heel_strikes(traj, mass, side, start_s)
    t = traj["time_s"].to_numpy(float)
    mean, sd, excitation, notes = {}, {}, {}, []
    for group in groups:
        column = f"{side}_{group}_activation"
        if column not in traj.columns:
            continue
        mean[group], sd[group] = _mean_sd(cycles(t, traj[column].to_numpy(float), strides.strikes_s, percent))
        exc_column = f"{side}_{group}_excitation"
        if exc_column in traj.columns:
            exc = traj[exc_column].to_numpy(float)
            excitation[group] = _mean_sd(cycles(t, exc, strides.strikes_s, percent))[0]
            if not np.any(traj[column].to_numpy(float)) and np.any(exc):
                notes.append(f"{column} is 0 throughout while {exc_column} is not (max {exc.max():.2f})")
    stance = strides.stance_percent
    return ActivationCycle(side, np.asarray(percent, float), mean, sd, excitation, strides.n_strides,
                           float(np.mean(stance)) if stance.size else math.nan, tuple(notes))


def plot_muscle_activations(traj: pd.DataFrame | str | Path, path: str | Path, body_mass_kg: float | None = None,
                            side: str = "right", start_s: float = STEADY_START_S) -> list[Path]:
    """One small panel per muscle group: activation (0–1) over the gait cycle, mean ± SD over the
    leg's steady strides, mean excitation dashed, stance | swing at the mean toe-off; writes
    ``<path>.png`` and ``.svg`` and returns both paths."""
    cycle = muscle_activation_cycle(traj, body_mass_kg, side, start_s)
    groups = list(cycle.mean) or ["(no muscle-tendon columns)"]
    n_cols = 2
    n_rows = math.ceil(len(groups) / n_cols)
    fig = Figure(figsize=(8, 1.9 * n_rows + 0.8), layout="constrained")
    axes = fig.subplots(n_rows, n_cols, sharex=True, sharey=True, squeeze=False).ravel()
    colour = SIDE_COLOURS.get(side, "#d62728")
    for ax, group in zip(axes, groups):
        if group in cycle.mean:
            mean, sd = cycle.mean[group], cycle.sd[group]
            ax.fill_between(cycle.percent, np.clip(mean - sd, 0, 1), np.clip(mean + sd, 0, 1), color=colour,
                            alpha=0.2, lw=0)
            ax.plot(cycle.percent, mean, color=colour, lw=1.8, label="activation")
            if group in cycle.excitation_mean:
                ax.plot(cycle.percent, cycle.excitation_mean[group], color="#555555", lw=0.8, ls="--",
                        label="excitation")
        if math.isfinite(cycle.stance_end_percent):
            ax.axvspan(cycle.stance_end_percent, 100, color=WINDOW_COLOUR, zorder=0)
        ax.set_title(group.replace("_", " "), fontsize=9)
        ax.set_ylim(0, 1.05)
        ax.set_xlim(0, 100)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    for ax in axes[len(groups):]:
        ax.set_visible(False)
    axes[0].legend(fontsize=7, loc="upper right")
    for ax in axes[max(len(groups) - n_cols, 0):len(groups)]:
        ax.set_xlabel("% of the gait cycle", fontsize=8)
    stance = (f"stance 0–{cycle.stance_end_percent:.0f} %, swing shaded" if math.isfinite(cycle.stance_end_percent)
              else f"no whole stride from {start_s:g} s")
    fig.suptitle(f"{side.capitalize()} leg muscle activations over {cycle.n_strides} steady strides ({stance})"
                 + ("".join(f"\n{n}" for n in cycle.notes)), fontsize=10)
    return save_figure(fig, path)


# ---------------------------------------------------------------------------------------
# 3. Metabolic cost by part


def _at(traj: pd.DataFrame, column: str, times: Sequence[float]) -> np.ndarray:
    return np.interp(times, traj["time_s"].to_numpy(float), traj[column].to_numpy(float))


def _window_distance(traj: pd.DataFrame, start_s: float) -> tuple[list[float], float]:
    """([start, end] s of the window ``start_s`` → the run's end, the hip's forward travel over it, m)."""
    t = traj["time_s"].to_numpy(float)
    window = [max(float(start_s), float(t[0])), float(t[-1])]
    x_column = "hip_x_m" if "hip_x_m" in traj.columns else "hat_x_m"
    return window, float(np.diff(_at(traj, x_column, window))[0])


def cost_split(traj: pd.DataFrame | str | Path, body_mass_kg: float | None = None,
               start_s: float = STEADY_START_S) -> dict:
    """Metabolic cost by part over ``start_s`` → the end of the run (module docstring).

    Keys in J kg⁻¹ m⁻¹: ``activation_maintenance``, ``shortening``, ``work`` (Umberger's parts;
    NaN without their columns), ``sum`` (of the three), ``total`` (the driving model,
    ``metabolic_energy_J``), ``other_model_total`` (NaN without its column), ``unattributed``
    (total − sum); and ``start_s``, ``end_s`` (s), ``distance_m`` (hip), ``speed_m_per_s``,
    ``body_mass_kg``, ``energetics`` (the driving model's name, if the run says)."""
    traj, mass = _run(traj, body_mass_kg)
    window, distance = _window_distance(traj, start_s)
    scale = 1.0 / (mass * distance) if distance > 0 else math.nan

    def per_kg_m(column):
        return float(np.diff(_at(traj, column, window))[0]) * scale if column in traj.columns else math.nan

    out = {name: per_kg_m(column) for name, column in ENERGY_PARTS.items()}
    out["sum"] = sum(out[name] for name in ENERGY_PARTS)
    out["total"] = per_kg_m("metabolic_energy_J")
    out["other_model_total"] = per_kg_m("muscle_energy_other_model_J")
    out["unattributed"] = out["total"] - out["sum"]
    duration = window[1] - window[0]
    out.update(start_s=window[0], end_s=window[1], distance_m=distance, body_mass_kg=mass,
               speed_m_per_s=distance / duration if duration > 0 else math.nan,
               energetics=traj.attrs.get("energetics"))
    return out


def cost_by_muscle(traj: pd.DataFrame | str | Path, body_mass_kg: float | None = None,
                   start_s: float = STEADY_START_S) -> dict[str, dict]:
    """Each muscle–tendon group's share of the driving model's cost over ``start_s`` → the end,
    both legs summed: ``{group: {"cost_J_per_kg_m", "mean_activation", "peak_activation"}}``
    from the trajectory's ``<side>_<group>_power_W`` and ``_activation`` columns (trapezoid
    rule over the window; activations averaged over both legs, time-weighted). Empty for a run
    without muscle–tendon units. The groups' costs add up to the window's total."""
    traj, mass = _run(traj, body_mass_kg)
    units = [c[:-len("_power_W")] for c in traj.columns
             if c.endswith("_power_W") and f"{c[:-len('_power_W')]}_activation" in traj]
    t = traj["time_s"].to_numpy(float)
    keep = t >= start_s
    if not units or keep.sum() < 2:
        return {}
    t = t[keep]
    _, distance = _window_distance(traj, start_s)  # the same distance as cost_split's
    duration = t[-1] - t[0]
    out: dict[str, dict] = {}
    for unit in units:
        _, _, group = unit.partition("_")
        power = traj[f"{unit}_power_W"].to_numpy(float)[keep]
        activation = traj[f"{unit}_activation"].to_numpy(float)[keep]
        row = out.setdefault(group, {"cost_J_per_kg_m": 0.0, "mean_activation": 0.0, "peak_activation": 0.0})
        row["cost_J_per_kg_m"] += float(np.trapezoid(power, t)) / (mass * distance)
        row["mean_activation"] += float(np.trapezoid(activation, t)) / duration / 2.0
        row["peak_activation"] = max(row["peak_activation"], float(activation.max()))
    return dict(sorted(out.items(), key=lambda item: -item[1]["cost_J_per_kg_m"]))


def _model_names(energetics: str | None) -> tuple[str, str]:
    """(driving model, other model) for labels."""
    if energetics == "umberger2003":
        return ENERGETICS_NAMES["umberger2003"], ENERGETICS_NAMES["minetti_alexander"]
    if energetics:
        return ENERGETICS_NAMES.get(energetics, energetics), ENERGETICS_NAMES["umberger2003"]
    return "driving model", "other model"


def plot_cost_split(traj: pd.DataFrame | str | Path, body_mass_kg: float | None, path: str | Path,
                    start_s: float = STEADY_START_S) -> list[Path]:
    """A stacked bar of Umberger's parts (activation–maintenance, shortening, work; J kg⁻¹ m⁻¹;
    negative work below zero) beside the driving and the other model's totals, over ``start_s``
    → the end; writes ``<path>.png`` and ``.svg`` and returns both paths."""
    split = cost_split(traj, body_mass_kg, start_s)
    driving, other = _model_names(split["energetics"])
    fig = Figure(figsize=(6.5, 5), layout="constrained")
    ax = fig.add_subplot()
    colours = {"activation_maintenance": "#8c564b", "shortening": "#ff7f0e", "work": "#2ca02c"}
    up = down = 0.0
    for name, colour in colours.items():
        value = split[name] if math.isfinite(split[name]) else 0.0
        bottom = up if value >= 0 else down
        ax.bar(0, value, bottom=bottom, color=colour, width=0.6,
               label=f"{name.replace('_', '–')} {split[name]:.2f}")
        up, down = (up + value, down) if value >= 0 else (up, down + value)
    if math.isfinite(split["sum"]):
        ax.hlines(split["sum"], -0.3, 0.3, color="black", lw=1.5, label=f"sum of the parts {split['sum']:.2f}")
    bars = [(1, split["total"], f"{driving} total", "#444444"), (2, split["other_model_total"], f"{other} total",
                                                                  "#aaaaaa")]
    for x, value, label, colour in bars:
        ax.bar(x, value if math.isfinite(value) else 0.0, color=colour, width=0.6, label=f"{label} {value:.2f}")
    ax.set_xticks([0, 1, 2], ["Umberger 2003\nby part", f"{driving}\n(drives the run)", other])
    top = max([up] + [v for _, v, _, _ in bars if math.isfinite(v)])
    ax.set_ylim(min(down, 0.0) * 1.1, top * 1.45 if top > 0 else 1.0)  # room for the legend
    ax.axhline(0, color="#999999", lw=0.6)
    ax.set_ylabel("metabolic cost (J kg⁻¹ m⁻¹, muscle-only gross)")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"Cost by part, {split['start_s']:.1f}–{split['end_s']:.1f} s: {split['distance_m']:.2f} m at "
                 f"{split['speed_m_per_s']:.2f} m/s (sum of parts {split['sum']:.2f}; total − sum "
                 f"{split['unattributed']:.2f})", fontsize=9)
    return save_figure(fig, path)


# ---------------------------------------------------------------------------------------
# 4. Stance landmarks and the joint angles beside Winter's pattern


@dataclass(frozen=True)
class StanceLandmarks:
    """Per steady stride and their medians (degrees): peak ankle plantarflexion in late stance
    (by % of the cycle, and by the controller's phase column: NaN without it) and peak knee
    flexion in early stance, with the issue's acceptance verdicts."""

    side: str
    n_strides: int
    plantarflexion_deg: float
    plantarflexion_phase_deg: float
    early_knee_flexion_deg: float
    per_stride_plantarflexion_deg: tuple[float, ...]
    per_stride_plantarflexion_phase_deg: tuple[float, ...]
    per_stride_early_knee_flexion_deg: tuple[float, ...]
    late_stance_percent: tuple[float, float] = LATE_STANCE_PERCENT
    early_stance_percent: tuple[float, float] = EARLY_STANCE_PERCENT

    @property
    def push_off(self) -> bool:
        """At least `PLANTARFLEXION_MIN_DEG` plantarflexion in late stance (by % of the cycle)."""
        return bool(self.plantarflexion_deg >= PLANTARFLEXION_MIN_DEG)

    @property
    def early_knee_ok(self) -> bool:
        """Peak early-stance knee flexion within `EARLY_STANCE_KNEE_DEG`."""
        lo, hi = EARLY_STANCE_KNEE_DEG
        return bool(lo <= self.early_knee_flexion_deg <= hi)

    def to_dict(self) -> dict:
        out = {k: getattr(self, k) for k in self.__dataclass_fields__}
        out.update(push_off=self.push_off, early_knee_ok=self.early_knee_ok,
                   plantarflexion_min_deg=PLANTARFLEXION_MIN_DEG, early_stance_knee_deg=list(EARLY_STANCE_KNEE_DEG))
        return {k: list(v) if isinstance(v, tuple) else v for k, v in out.items()}


def _window_peak(t, values, a, b, window_percent, extra=None) -> float:
    """Peak of ``values`` over the samples in ``window_percent`` of the stride a → b (and in
    ``extra``, a boolean mask, if given); NaN if none."""
    u = 100.0 * (t - a) / (b - a)
    inside = (u >= window_percent[0]) & (u <= window_percent[1]) if window_percent else (t >= a) & (t < b)
    if extra is not None:
        inside &= extra
    return float(values[inside].max()) if inside.any() else math.nan


def _median(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.median(finite)) if finite else math.nan


def stance_landmarks(traj: pd.DataFrame | str | Path, body_mass_kg: float | None = None, side: str = "right",
                     start_s: float = STEADY_START_S) -> StanceLandmarks:
    """Peak late-stance plantarflexion and peak early-stance knee flexion (degrees) per steady
    stride of ``side`` and their medians (module docstring)."""
    traj, mass = _run(traj, body_mass_kg)
    strides = heel_strikes(traj, mass, side, start_s)
    t = traj["time_s"].to_numpy(float)
    ankle = np.degrees(traj[flexion_column(f"{side}_ankle")].to_numpy(float))
    knee = np.degrees(traj[flexion_column(f"{side}_knee")].to_numpy(float))
    phase_column = f"{side}_phase"
    late = traj[phase_column].isin(LATE_STANCE_PHASES).to_numpy() if phase_column in traj.columns else None
    bounds = list(zip(strides.strikes_s[:-1], strides.strikes_s[1:]))
    plantar = [_window_peak(t, ankle, a, b, LATE_STANCE_PERCENT) for a, b in bounds]
    by_phase = [_window_peak(t, ankle, a, b, None, late) if late is not None else math.nan for a, b in bounds]
    knee_peaks = [_window_peak(t, knee, a, b, EARLY_STANCE_PERCENT) for a, b in bounds]
    return StanceLandmarks(side, strides.n_strides, _median(plantar), _median(by_phase), _median(knee_peaks),
                           tuple(plantar), tuple(by_phase), tuple(knee_peaks))


def plot_joint_pattern(traj: pd.DataFrame | str | Path, path: str | Path, body_mass_kg: float | None = None,
                       side: str = "right", start_s: float = STEADY_START_S) -> list[Path]:
    """Hip, knee and ankle angles over the leg's steady strides beside Winter's pattern
    (`pipeline.figures.plot_gait_pattern`); writes ``<path>.png`` and ``.svg``."""
    from pipeline.figures import plot_gait_pattern

    cycle, comparison, pattern = joint_pattern(traj, body_mass_kg, side, start_s)
    return plot_gait_pattern(cycle, pattern, comparison, path)


def write_gait_figures(run_dir: str | Path, out_dir: str | Path | None = None,
                       start_s: float = STEADY_START_S) -> dict:
    """All four figures of a run folder into ``out_dir`` (default: the run folder) and
    ``gait_figures.json`` (landmarks of both legs, the cost split, stride counts); returns the
    JSON's content with the figure paths."""
    traj, mass = _run(run_dir)
    out = Path(out_dir if out_dir is not None else run_dir)
    paths = {"ground_forces": plot_ground_forces(traj, mass, out / "ground_forces", start_s),
             "muscle_activations": plot_muscle_activations(traj, out / "muscle_activations", mass, "right", start_s),
             "cost_split": plot_cost_split(traj, mass, out / "cost_split", start_s),
             "joint_pattern": plot_joint_pattern(traj, out / "joint_pattern", mass, "right", start_s)}
    data = {"run": str(run_dir), "start_s": start_s, "body_mass_kg": mass,
            "landmarks": {side: stance_landmarks(traj, mass, side, start_s).to_dict() for side in SIDES},
            "cost_split_J_per_kg_m": cost_split(traj, mass, start_s),
            "cost_by_muscle": cost_by_muscle(traj, mass, start_s),
            "figures": {k: [str(p) for p in v] for k, v in paths.items()}}
    atomic_write_json(out / "gait_figures.json", data)
    return data
