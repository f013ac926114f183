"""``python -m pipeline analyse RESULT_DIR``: gait metrics, figures and animation of one run.

Reads ``trajectory.csv`` and ``summary.json`` (and ``robustness.json`` if present) from
RESULT_DIR; writes ``metrics.json``, the figures (PNG + SVG) and ``animation.gif`` (+ .mp4 when
ffmpeg is found) to ``--out`` (default RESULT_DIR/analysis). Fitness histories given with
``--history`` (the optimiser's ``history.csv``: ``generation``, ``best_m``) add the fitness-curve
figure, one line per file. A published joint-angle pattern given with ``--gait-pattern`` (the
human's, `pipeline.gait_pattern`) adds ``gait_pattern.json`` (RMS difference per joint, the
late-stance push-off) and the ``gait_pattern`` figure.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import pandas as pd

from pipeline import figures, gait_pattern
from pipeline.controller import Controller, ControllerSettings
from pipeline.files import atomic_write_json
from pipeline.gait import (GaitMetrics, RobustnessResult, gait_metrics, load_summary, load_trajectory,
                           startup_end_from_durations)
from pipeline.settings import genome_settings


def startup_end_from_summary(summary: dict) -> float | None:
    """Start-up end (s) from ``summary.json``: ``startup_end_s`` or ``controller.durations_s``
    (top level or under ``settings``), else the ``genome`` decoded with ``settings.controller``
    (or, in a summary without settings, those its ``genome_file`` records); None if none is there (the trajectory's ``state`` column is used then)."""
    settings = summary.get("settings") or {}
    for place in (summary, settings):
        if isinstance(place.get("startup_end_s"), (int, float)):
            return float(place["startup_end_s"])
        durations = (place.get("controller") or {}).get("durations_s")
        if isinstance(durations, list) and len(durations) >= 2:
            return startup_end_from_durations(durations)
    if isinstance(summary.get("genome"), list):
        controller = settings.get("controller")
        if controller is None and summary.get("genome_file"):  # an old summary: the genome file's own settings
            controller = genome_settings(summary["genome_file"]).get("controller")
        options = {k: v for k, v in (controller or {}).items() if k in ControllerSettings.__dataclass_fields__}
        controller = Controller.from_genome(summary["genome"], ControllerSettings(**options))
        return startup_end_from_durations(controller.durations_s)
    return None


def analyse_result(result_dir: str | Path, out_dir: str | Path | None = None, *, animation: bool = True,
                   fps: float = 25.0, histories: Sequence[str | Path] = (),
                   startup_end_s: float | None = None,
                   pattern_csv: str | Path | None = None) -> tuple[GaitMetrics, list[Path]]:
    """Compute the metrics of one result folder and write metrics.json and the figures."""
    result_dir = Path(result_dir)
    out = Path(out_dir) if out_dir is not None else result_dir / "analysis"
    for name in ("trajectory.csv", "summary.json"):
        if not (result_dir / name).is_file():
            raise FileNotFoundError(f"{result_dir / name}: expected a simulation result (trajectory.csv, summary.json)")
    traj = load_trajectory(result_dir / "trajectory.csv")
    summary = load_summary(result_dir / "summary.json")
    robustness = None
    if (result_dir / "robustness.json").is_file():
        robustness = RobustnessResult.from_dict(json.loads((result_dir / "robustness.json").read_text("utf-8")))
    if startup_end_s is None:
        startup_end_s = startup_end_from_summary(summary)
    metrics = gait_metrics(traj, summary["body_mass_kg"], summary["leg_length_m"], startup_end_s=startup_end_s,
                           robustness=robustness)
    out.mkdir(parents=True, exist_ok=True)
    record = {"result_dir": str(result_dir), "stop_reason": summary.get("stop_reason"), "fell": summary.get("fell"),
              "summary_distance_m": summary.get("distance_m"),
              "summary_metabolic_energy_J": summary.get("metabolic_energy_J"),
              "metrics": metrics.to_dict()}
    atomic_write_json(out / "metrics.json", record)

    written = [out / "metrics.json"]
    written += figures.plot_displacement(traj, out / "fig11_displacement", metrics)
    written += figures.plot_energy_vs_time(traj, out / "fig12_energy_time", metrics)
    written += figures.plot_energy_vs_distance(traj, out / "fig13_energy_distance", metrics)
    written += figures.plot_cost_vs_speed([metrics], out / "fig14_cost_speed", labels=[f"this run: {metrics.gait_label}"])
    written += figures.plot_stick_figures(traj, out / "stick_figures", title=metrics.gait_label.capitalize())
    written += figures.plot_joint_angles(traj, metrics, out / "joint_angles")
    written += figures.plot_gait_diagram(traj, metrics, out / "gait_diagram")
    if pattern_csv is not None:
        written += pattern_comparison(traj, metrics, pattern_csv, out)
    if histories:
        tables = {Path(h).stem if len(histories) == 1 else f"{Path(h).parent.name}/{Path(h).stem}": pd.read_csv(h)
                  for h in histories}
        written += figures.plot_fitness_curves(tables, out / "fitness_curves")
    if animation:
        written += figures.animate(traj, out / "animation.gif", fps=fps, title=metrics.gait_label,
                                   body_mass_kg=metrics.body_mass_kg)
    return metrics, written


def pattern_comparison(traj: pd.DataFrame, metrics: GaitMetrics, pattern_csv: str | Path, out: Path) -> list[Path]:
    """``gait_pattern.json`` and the ``gait_pattern`` figure: the run's steady strides (reference
    foot) beside the published pattern in ``pattern_csv``."""
    pattern = gait_pattern.load_gait_pattern(pattern_csv)
    cycle = comparison = None
    if metrics.n_strides >= 1 and metrics.reference_foot:
        cycle = gait_pattern.model_cycle(traj, metrics.stride_touchdowns_s, metrics.reference_foot)
        comparison = gait_pattern.compare(cycle, pattern, metrics.speed_m_per_s)
    record = {"pattern_csv": str(pattern_csv), "source": pattern.source, "subjects": pattern.subjects,
              "published_speed_m_per_s": pattern.speed_m_per_s,
              "published_cadence_steps_per_min": pattern.cadence_steps_per_min,
              "comparison": comparison.to_dict() if comparison else None,
              "note": None if comparison else "no whole stride of the model: nothing to compare"}
    atomic_write_json(out / "gait_pattern.json", record)
    return [out / "gait_pattern.json"] + figures.plot_gait_pattern(cycle, pattern, comparison, out / "gait_pattern")


# ---------------------------------------------------------------------------------------
# The steady state a shipped gait records (`pipeline.ship`)

STEADY_KEYS = ("speed_m_per_s", "mean_metabolic_power_W", "cost_of_transport_J_per_m", "cost_of_transport_J_per_kg_m",
               "stride_length_m", "stride_frequency_per_s", "stride_period_cv", "duty_factor",
               "double_support_fraction", "flight_fraction", "heel_load_share", "stance_knee_flexion_mean_rad",
               "foot_posture", "gait_label", "n_strides", "steady_start_s", "steady_end_s")


def steady_state(morphology_dir: str | Path, candidate: str | Path, work: Path) -> dict:
    """Steady-state metrics (`STEADY_KEYS`) of a gait file, simulated into ``work/run`` and measured
    the way the reports measure them (`analyse_result`); what ``ship`` records."""
    from pipeline.settings import SimulationSettings
    from pipeline.simulate import record_run

    run = work / "run"
    record_run(morphology_dir, candidate, SimulationSettings.from_dict(genome_settings(candidate)), run)
    metrics, _ = analyse_result(run, animation=False)
    data = metrics.to_dict()
    return {k: data[k] for k in STEADY_KEYS if k in data}
