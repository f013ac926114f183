"""The cost-at-speed measurement: a run's window, its mean speed and muscle-only cost, and the
objective's verdict on them, as pure functions of a run's numbers.

The search's objective (`pipeline.cost_at_speed`, whose docstring defines the window, the
feasibility rule and the score) and the reports that re-check a shipped gait (`pipeline.report`,
`pipeline.human_speeds`) both use these, so a report measures exactly what the search scored
without importing the search.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from pipeline.metabolism import MUSCLE_ONLY_GROSS

DEFAULT_SPEED_TOLERANCE = 0.05
DEFAULT_WINDOW_START_S = 3.0


@dataclass(frozen=True)
class SpeedWindow:
    """Hip position (m) and metabolic energy (J) at the start and the end of a window (s)."""

    start_s: float
    end_s: float
    start_hip_x_m: float
    end_hip_x_m: float
    start_energy_J: float
    end_energy_J: float

    @property
    def speed_m_per_s(self) -> float:
        return (self.end_hip_x_m - self.start_hip_x_m) / (self.end_s - self.start_s)


@dataclass(frozen=True)
class CostAtSpeed:
    """The objective's verdict on one run; ``distance_m`` is the score the optimiser maximises."""

    target_speed_m_per_s: float
    speed_m_per_s: float | None
    cost_J_per_kg_m: float | None      # muscle-only gross, over the window
    speed_error: float | None          # v / v* − 1
    violation: float                   # 0 when feasible
    feasible: bool
    distance_m: float                  # the score (not a distance): feasible in (2, 3], infeasible in (0, 1]
    reached_energy_limit: bool
    window_s: float | None = None
    cost_basis: str = MUSCLE_ONLY_GROSS
    walking_test_passed: int | None = None  # conditions passed (of walking_test_run), None if not asked
    walking_test_run: int | None = None
    kinematic_rms_deg: float | None = None  # with the search's kinematic term only (pipeline.cost_at_speed)

    def to_dict(self) -> dict:
        return asdict(self)


def cost_at_speed(window: SpeedWindow | None, target_speed_m_per_s: float, body_mass_kg: float,
                  reached_energy_limit: bool, speed_tolerance: float = DEFAULT_SPEED_TOLERANCE,
                  survived_fraction: float = 1.0) -> CostAtSpeed:
    """Score one run (`pipeline.cost_at_speed`'s docstring: window, feasibility, score): a pure
    function of its window and outcome.
    ``survived_fraction``: of the time to the window's start, the part the run lasted (0–1); used
    only when there is no window (the run ended first)."""
    if not (target_speed_m_per_s > 0 and body_mass_kg > 0 and speed_tolerance >= 0
            and 0.0 <= survived_fraction <= 1.0):
        raise ValueError(f"expected a positive target speed and body mass, a tolerance >= 0 and a survived "
                         f"fraction in [0, 1], found {target_speed_m_per_s!r}, {body_mass_kg!r}, "
                         f"{speed_tolerance!r}, {survived_fraction!r}")
    fall = 0.0 if reached_energy_limit else 1.0
    duration = None if window is None else window.end_s - window.start_s
    if window is None or not duration > 0:
        violation = 1.0 + fall + (1.0 - survived_fraction)
        return CostAtSpeed(target_speed_m_per_s, None, None, None, violation, False, 1.0 / (1.0 + violation),
                           reached_energy_limit, duration)
    speed = window.speed_m_per_s
    distance = window.end_hip_x_m - window.start_hip_x_m
    cost = (window.end_energy_J - window.start_energy_J) / (body_mass_kg * distance) if distance > 0 else None
    error = speed / target_speed_m_per_s - 1.0
    violation = max(0.0, abs(error) - speed_tolerance) + fall
    if cost is None or not math.isfinite(cost):
        violation = max(violation, 1.0)  # no forward progress over the window
    feasible = violation == 0.0
    score = 2.0 + 1.0 / (1.0 + cost) if feasible else 1.0 / (1.0 + violation)
    return CostAtSpeed(target_speed_m_per_s, speed, cost, error, violation, feasible, score, reached_energy_limit,
                       duration)


def window_from_trajectory(traj, start_s: float) -> SpeedWindow | None:
    """The window of a recorded trajectory (``time_s``, ``hip_x_m`` or, as ``simulate`` writes
    it, ``hat_x_m`` (the HAT's origin is the hip), ``metabolic_energy_J`` columns) from
    ``start_s`` (interpolated) to its last sample."""
    t = np.asarray(traj["time_s"], float)
    if t.size < 2 or start_s >= t[-1]:
        return None
    x = np.asarray(traj["hip_x_m"] if "hip_x_m" in traj else traj["hat_x_m"], float)
    e = np.asarray(traj["metabolic_energy_J"], float)
    return SpeedWindow(float(start_s), float(t[-1]), float(np.interp(start_s, t, x)), float(x[-1]),
                       float(np.interp(start_s, t, e)), float(e[-1]))
