"""A run's steady strides and its joint angles beside a published pattern, from its trajectory
table: what the gait figures (`pipeline.gait_figures`), the human-speeds judge and, for a
kinematic term, the search (`pipeline.cost_at_speed`) share. No plotting here.

**Strides.** A foot's heel strike is the moment the normal force summed over its contact points
(``<side>_<point>_normal_force_N``, e.g. heel and toe) rises above ``threshold_body_weight``
(2 %) of body weight after the foot has been unloaded for at least ``min_unloaded_s`` (0.1 s:
a heel that bounces in stance does not start a stride); the crossing time is interpolated
linearly between samples. A stride runs from one heel strike of that foot to the next; the
steady strides are those whose heel strike is at or after ``start_s`` (3 s), and the unfinished
stride at the end (which holds any fall) is never used. The foot leaves the ground (toe-off)
where the force last falls below the threshold before the next strike; stance = strike to
toe-off. Quantities are put on 0–100 % of each stride by linear interpolation in time, and
mean ± SD (ddof 0) are taken across strides.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline import gait_pattern as gp
from pipeline.constants import GRAVITY_M_PER_S2

STEADY_START_S = 3.0
THRESHOLD_BODY_WEIGHT = 0.02
MIN_UNLOADED_S = 0.1


def load_run(run_dir: str | Path) -> pd.DataFrame:
    """A run folder's ``trajectory.csv``, with ``attrs`` ``body_mass_kg`` (kg) and
    ``energetics`` (the driving energetics model's name) from its ``summary.json`` when present."""
    run_dir = Path(run_dir)
    traj = pd.read_csv(run_dir / "trajectory.csv")
    summary_path = run_dir / "summary.json"
    if summary_path.exists():
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
        if summary.get("body_mass_kg"):
            traj.attrs["body_mass_kg"] = float(summary["body_mass_kg"])
        energetics = ((summary.get("settings") or {}).get("model") or {}).get("energetics")
        if energetics:
            traj.attrs["energetics"] = str(energetics)
    return traj


def _run(traj: pd.DataFrame | str | Path, body_mass_kg: float | None = None) -> tuple[pd.DataFrame, float]:
    """(table, body mass kg): a run folder is read with `load_run`; the mass is the one given,
    else the table's ``attrs``."""
    if not isinstance(traj, pd.DataFrame):
        traj = load_run(traj)
    mass = body_mass_kg if body_mass_kg is not None else traj.attrs.get("body_mass_kg")
    if mass is None or not float(mass) > 0:
        raise ValueError(f"expected a positive body mass (kg), given or in the run's summary.json; found {mass!r}")
    return traj, float(mass)


def foot_forces(traj: pd.DataFrame, side: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertical, fore-aft) ground reaction force on one foot (N; fore-aft + = forward), summed
    over its contact points' ``_normal_force_N`` and ``_friction_force_N`` columns."""
    points = [c[:-len("_normal_force_N")] for c in traj.columns
              if c.startswith(f"{side}_") and c.endswith("_normal_force_N")]
    if not points:
        raise ValueError(f"expected {side}_<point>_normal_force_N columns, found none")
    vertical = sum(traj[f"{p}_normal_force_N"].to_numpy(float) for p in points)
    fore_aft = sum(traj[f"{p}_friction_force_N"].to_numpy(float) if f"{p}_friction_force_N" in traj.columns
                   else np.zeros(len(traj)) for p in points)
    return vertical, fore_aft


@dataclass(frozen=True)
class Strides:
    """One foot's steady strides: heel strikes (s; n + 1 for n strides) and each stride's
    toe-off (s), with the threshold (N) that found them."""

    side: str
    strikes_s: tuple[float, ...]
    toe_offs_s: tuple[float, ...]
    threshold_N: float

    @property
    def n_strides(self) -> int:
        return max(len(self.strikes_s) - 1, 0)

    @property
    def stance_percent(self) -> np.ndarray:
        """Per stride, stance as % of the stride (the duty factor × 100)."""
        s = np.asarray(self.strikes_s)
        return 100.0 * (np.asarray(self.toe_offs_s) - s[:-1]) / np.diff(s) if self.n_strides else np.zeros(0)


def _crossing(t: np.ndarray, f: np.ndarray, i: int, threshold: float) -> float:
    """Time (s) where ``f`` crosses ``threshold`` between samples i − 1 and i (linear)."""
    if i <= 0 or f[i] == f[i - 1]:
        return float(t[i])
    return float(t[i - 1] + (threshold - f[i - 1]) / (f[i] - f[i - 1]) * (t[i] - t[i - 1]))


def heel_strikes(traj: pd.DataFrame | str | Path, body_mass_kg: float | None = None, side: str = "right",
                 start_s: float = STEADY_START_S, threshold_body_weight: float = THRESHOLD_BODY_WEIGHT,
                 min_unloaded_s: float = MIN_UNLOADED_S, gravity_m_per_s2: float = GRAVITY_M_PER_S2) -> Strides:
    """The foot's steady strides by the rule in the module docstring (times in s)."""
    traj, mass = _run(traj, body_mass_kg)
    t = traj["time_s"].to_numpy(float)
    force, _ = foot_forces(traj, side)
    threshold = threshold_body_weight * mass * gravity_m_per_s2
    on = force > threshold
    rises = np.flatnonzero(on[1:] & ~on[:-1]) + 1
    falls = np.flatnonzero(~on[1:] & on[:-1]) + 1
    strikes, offs = [], []
    for i in rises:
        before = falls[falls < i]
        unloaded_since = _crossing(t, force, before[-1], threshold) if before.size else -math.inf
        strike = _crossing(t, force, i, threshold)
        if strike - unloaded_since >= min_unloaded_s:
            if strikes:  # the previous stride's toe-off: the last unloading before this strike
                offs.append(unloaded_since)
            strikes.append(strike)
    keep = [k for k, s in enumerate(strikes) if s >= start_s - 1e-12]
    strikes = [strikes[k] for k in keep]
    offs = [offs[k] for k in keep[:-1]] if len(keep) > 1 else []
    return Strides(side, tuple(strikes), tuple(offs), threshold)


def joint_pattern(traj: pd.DataFrame | str | Path, body_mass_kg: float | None = None, side: str = "right",
                  start_s: float = STEADY_START_S, pattern: gp.GaitPattern | None = None):
    """(`gait_pattern.JointCycle`, `gait_pattern.PatternComparison`, pattern) of the leg's steady
    strides beside the published pattern (Winter's, by default); the cycle and comparison are
    None without a whole stride. Model speed: the hip's distance over the strides ÷ their time."""
    traj, mass = _run(traj, body_mass_kg)
    pattern = pattern if pattern is not None else gp.load_gait_pattern()
    strikes = heel_strikes(traj, mass, side, start_s).strikes_s
    if len(strikes) < 2:
        return None, None, pattern
    x_column = "hip_x_m" if "hip_x_m" in traj.columns else "hat_x_m"
    ends = [strikes[0], strikes[-1]]
    x = np.interp(ends, traj["time_s"].to_numpy(float), traj[x_column].to_numpy(float))
    speed = float((x[1] - x[0]) / (ends[1] - ends[0]))
    cycle = gp.model_cycle(traj, strikes, side)
    return cycle, gp.compare(cycle, pattern, speed), pattern
