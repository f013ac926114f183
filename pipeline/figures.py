"""Figures and animations of runs (SPEC §6): the paper's Figs 5-14 and more.

Every ``plot_*`` function draws one figure with matplotlib's Agg canvas (no pyplot, no global
state) and writes ``<path_stem>.png`` and ``<path_stem>.svg``, returning both paths.
Colours: right leg red, left leg blue, trunk black, the steady window shaded grey.
`animate` renders a gait one frame at a time (bounded memory): a GIF always (Pillow, streamed),
an MP4 too when ``ffmpeg`` is on the PATH (raw frames piped to it).
"""
from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import GifImagePlugin, Image

from pipeline import human_cost
from pipeline.constants import GRAVITY_M_PER_S2
from pipeline.files import atomic_path
from pipeline.gait import GaitMetrics, MetricSettings, foot_contacts, runs
from pipeline.trajectory import CONTACTS, SIDES, STICK_POINTS

SIDE_COLOURS = {"right": "#d62728", "left": "#1f77b4"}
TRUNK_COLOUR = "#222222"
WINDOW_COLOUR = "#dddddd"
PNG_DPI = 150


def _save(fig: Figure, path_stem: str | Path) -> list[Path]:
    stem = Path(path_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    with atomic_path(paths[0]) as tmp:
        fig.savefig(tmp, dpi=PNG_DPI)
    with matplotlib.rc_context({"svg.fonttype": "none"}), atomic_path(paths[1]) as tmp:  # text stays text
        fig.savefig(tmp)
    return paths


def _shade_window(ax, metrics: GaitMetrics | None, label: bool = True) -> None:
    if metrics is not None and metrics.steady_end_s > metrics.steady_start_s:
        ax.axvspan(metrics.steady_start_s, metrics.steady_end_s, color=WINDOW_COLOUR, zorder=0,
                   label=f"steady window ({metrics.n_strides} strides)" if label else None)


def _column(traj: pd.DataFrame, name: str) -> np.ndarray:
    return traj[name].to_numpy(float)


# ---------------------------------------------------------------------------------------
# Search


def plot_fitness_curves(histories: Mapping[str, pd.DataFrame], path_stem: str | Path,
                        title: str = "Best fitness against generation") -> list[Path]:
    """Best fitness (distance, m) against generation, one line per trial (Figs 5, 7, 9).
    Each history needs ``generation`` and ``best_m`` (the optimiser's history.csv) or ``best``."""
    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.add_subplot()
    best_label, best_value = None, -math.inf
    for label, history in histories.items():
        column = "best_m" if "best_m" in history.columns else "best"
        ax.plot(history["generation"], history[column], lw=1.2, label=str(label), drawstyle="steps-post")
        final = float(np.max(history[column]))
        if final > best_value:
            best_label, best_value = label, final
    if best_label is not None:
        ax.set_title(f"{title}\n(best: {best_value:.2f} m, {best_label})", fontsize=11)
    else:
        ax.set_title(title, fontsize=11)
    ax.set_xlabel("generation")
    ax.set_ylabel("best fitness: distance walked (m)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    if 0 < len(histories) <= 12:
        ax.legend(fontsize=8, ncols=2 if len(histories) > 5 else 1, loc="upper left")
    return _save(fig, path_stem)


# ---------------------------------------------------------------------------------------
# Kinematics


class _Poses:
    """Stick-figure polylines at any time (linear interpolation between samples); the point
    columns are read once."""

    def __init__(self, traj: pd.DataFrame):
        self.t = _column(traj, "time_s")
        self.xy = {p: np.stack([_column(traj, f"{p}_x_m"), _column(traj, f"{p}_y_m")], axis=1)
                   for p in STICK_POINTS}

    def point(self, name: str, time_s: float) -> np.ndarray:
        i = int(np.clip(np.searchsorted(self.t, time_s) - 1, 0, self.t.size - 2))
        f = float(np.clip((time_s - self.t[i]) / (self.t[i + 1] - self.t[i]), 0.0, 1.0))
        return (1 - f) * self.xy[name][i] + f * self.xy[name][i + 1]

    def at(self, time_s: float) -> dict[str, np.ndarray]:
        """{"trunk": head→hip, "right"/"left": hip→knee→ankle→heel→toe→ankle}, (n, 2) arrays."""
        lines = {"trunk": np.stack([self.point("head", time_s), self.point("hip", time_s)])}
        for side in SIDES:
            lines[side] = np.stack([self.point(p, time_s) for p in
                                    ("hip", f"{side}_knee", f"{side}_ankle", f"{side}_heel", f"{side}_toe",
                                     f"{side}_ankle")])
        return lines


def _draw_pose(ax, lines: Mapping[str, np.ndarray], lw: float = 1.0, alpha: float = 1.0):
    artists = [ax.plot(*lines["left"].T, color=SIDE_COLOURS["left"], lw=lw, alpha=alpha, solid_capstyle="round")[0],
               ax.plot(*lines["trunk"].T, color=TRUNK_COLOUR, lw=lw * 1.6, alpha=alpha, solid_capstyle="round")[0],
               ax.plot(*lines["right"].T, color=SIDE_COLOURS["right"], lw=lw, alpha=alpha,
                       solid_capstyle="round")[0]]
    return artists


def plot_stick_figures(traj: pd.DataFrame, path_stem: str | Path, every_s: float = 0.2,
                       start_s: float | None = None, end_s: float | None = None,
                       row_length_m: float = 3.0, title: str = "Stick figures") -> list[Path]:
    """Overlay of stick figures every ``every_s`` seconds (Figs 6, 8, 10), laid out in rows
    of ``row_length_m`` metres of ground so long walks stay legible."""
    t = _column(traj, "time_s")
    start = t[0] if start_s is None else start_s
    end = t[-1] if end_s is None else end_s
    times = np.arange(start, end + 1e-9, every_s)
    poses = list(map(_Poses(traj).at, times))
    xs = np.concatenate([np.concatenate([p[k][:, 0] for k in p]) for p in poses])
    ys = np.concatenate([np.concatenate([p[k][:, 1] for k in p]) for p in poses])
    x0 = xs.min() - 0.1
    span = xs.max() + 0.1 - x0
    n_rows = max(1, math.ceil(span / row_length_m - 0.15))  # allow a row 15 % longer than asked
    row_length_m = max(span / n_rows, 2.0)  # short runs: keep the scale, leave space to the right
    top = max(ys.max(), 0.5) + 0.25
    height = top + 0.1
    fig = Figure(figsize=(10, 0.6 + n_rows * 10 * height / row_length_m + 0.3 * n_rows), layout="constrained")
    axes = fig.subplots(n_rows, 1, squeeze=False)[:, 0]
    hip_x = [p["trunk"][1, 0] for p in poses]
    label_every = 1 if len(times) <= 10 else max(1, int(round(1.0 / every_s)))  # time labels: each, or every 1 s
    for r, ax in enumerate(axes):
        lo, hi = x0 + r * row_length_m, x0 + (r + 1) * row_length_m
        ax.axhline(0, color="#8c6d46", lw=1.5, zorder=0)
        for k, pose in enumerate(poses):
            if lo - 1.0 <= hip_x[k] < hi + 1.0:  # figures straddling a row break appear in both rows
                _draw_pose(ax, pose, lw=0.9, alpha=0.85)
                if k % label_every == 0:
                    ax.text(pose["trunk"][0, 0], pose["trunk"][0, 1] + 0.05, f"{times[k]:.1f} s",
                            ha="center", va="bottom", fontsize=7, color="#555555", clip_on=True)
        ax.set_xlim(lo, hi)
        ax.set_ylim(-0.1, top)
        ax.set_aspect("equal")
        ax.set_ylabel("height (m)")
        ax.tick_params(labelsize=8)
    axes[-1].set_xlabel("forward position (m)")
    fig.suptitle(f"{title}: one figure every {every_s:g} s, {times[0]:.1f}–{times[-1]:.1f} s "
                 "(right leg red, left blue)", fontsize=10)
    return _save(fig, path_stem)


def plot_joint_angles(traj: pd.DataFrame, metrics: GaitMetrics, path_stem: str | Path) -> list[Path]:
    """Joint flexion (degrees; ankle flexion = plantarflexion) against % of the stride, every
    steady stride thin and their mean thick, both legs on the reference foot's stride clock."""
    t = _column(traj, "time_s")
    bounds = metrics.stride_touchdowns_s
    fig = Figure(figsize=(7, 7), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    phase = np.linspace(0, 100, 201)
    for ax, kind in zip(axes, ("hip", "knee", "ankle")):
        for side in SIDES:
            angle = np.degrees(_column(traj, f"{side}_{kind}_flexion_rad"))
            cycles = [np.interp(a + (b - a) * phase / 100, t, angle) for a, b in zip(bounds[:-1], bounds[1:])]
            for c in cycles:
                ax.plot(phase, c, color=SIDE_COLOURS[side], lw=0.5, alpha=0.35)
            if cycles:
                ax.plot(phase, np.mean(cycles, axis=0), color=SIDE_COLOURS[side], lw=2, label=f"{side} (mean)")
        ax.set_ylabel(f"{kind} flexion (°)" if kind != "ankle" else "ankle plantarflexion (°)")
        ax.axhline(0, color="#999999", lw=0.6)
        ax.grid(alpha=0.3)
    if bounds:
        axes[0].legend(fontsize=8, loc="upper right")
    foot = metrics.reference_foot or "right"
    axes[-1].set_xlabel(f"% of stride ({foot}-foot touchdown to touchdown)")
    fig.suptitle(f"Joint angles over {metrics.n_strides} steady strides "
                 f"({metrics.steady_start_s:.2f}–{metrics.steady_end_s:.2f} s)", fontsize=11)
    if not bounds:
        axes[1].text(0.5, 0.5, "no whole stride", ha="center", va="center", transform=axes[1].transAxes)
    return _save(fig, path_stem)


def plot_gait_pattern(cycle, pattern, comparison, path_stem: str | Path) -> list[Path]:
    """Hip, knee and ankle flexion (degrees; ankle flexion = plantarflexion) over the gait cycle:
    the published pattern (mean ± SD band where the source gives an SD) behind the model's mean
    over its steady strides (± SD across strides, shaded). ``cycle`` is a
    `pipeline.gait_pattern.JointCycle` (None: no whole stride), ``comparison`` its
    `PatternComparison` (None likewise), ``pattern`` a `GaitPattern`."""
    fig = Figure(figsize=(7, 8), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    colour = SIDE_COLOURS.get(getattr(cycle, "foot", "right"), "#d62728")
    for ax, kind in zip(axes, ("hip", "knee", "ankle")):
        published = np.degrees(pattern.flexion_rad[kind])
        if pattern.sd_rad is not None:
            sd = np.degrees(pattern.sd_rad[kind])
            ax.fill_between(pattern.percent, published - sd, published + sd, color="#bbbbbb", alpha=0.6, lw=0,
                            label="published ± SD")
        ax.plot(pattern.percent, published, color="#222222", lw=1.8, ls="--",
                label=f"published: {pattern.label}, {pattern.speed_m_per_s:.2f} m/s")
        if cycle is not None:
            mean, sd = np.degrees(cycle.mean_rad[kind]), np.degrees(cycle.sd_rad[kind])
            ax.fill_between(cycle.percent, mean - sd, mean + sd, color=colour, alpha=0.2, lw=0)
            ax.plot(cycle.percent, mean, color=colour, lw=2,
                    label=f"model ({cycle.foot} leg), {comparison.model_speed_m_per_s:.2f} m/s, "
                          f"mean ± SD of {cycle.n_strides} strides")
        if comparison is not None:
            ax.text(0.01, 0.97, f"RMS difference {comparison.rms_deg[kind]:.1f}°", transform=ax.transAxes,
                    va="top", fontsize=8)
        ax.set_ylabel(f"{kind} flexion (°)" if kind != "ankle" else "ankle plantarflexion (°)")
        ax.axhline(0, color="#999999", lw=0.6)
        ax.grid(alpha=0.3)
    if comparison is not None:
        a, b = comparison.late_stance_percent
        axes[2].axvspan(a, b, color=WINDOW_COLOUR, zorder=0, label="late stance (push-off window)")
        verdict = "push-off" if comparison.push_off else "no push-off"
        axes[2].set_title(f"peak late-stance plantarflexion: model {comparison.model_push_off_deg:.1f}° ({verdict}), "
                          f"published {comparison.published_push_off_deg:.1f}°", fontsize=9)
    else:
        axes[1].text(0.5, 0.5, "no whole stride of the model", ha="center", va="center", transform=axes[1].transAxes)
    foot = getattr(cycle, "foot", None) or "right"
    axes[-1].set_xlabel(f"% of the gait cycle ({foot} heel strike / touchdown to the next)")
    axes[-1].set_xlim(0, 100)
    handles, labels = axes[2].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", fontsize=8, ncols=1)
    fig.suptitle("Joint angles beside a published adult walking pattern", fontsize=11)
    return _save(fig, path_stem)


def plot_gait_diagram(traj: pd.DataFrame, metrics: GaitMetrics, path_stem: str | Path,
                      settings: MetricSettings = MetricSettings()) -> list[Path]:
    """Foot-contact diagram: bars where each heel and toe point carries load (above the
    foot threshold), with the feet's debounced contact and the flight phases."""
    t = _column(traj, "time_s")
    dt = np.diff(t)
    t_end = t[-1] + (dt[-1] if dt.size else 0.0)
    threshold = settings.contact_threshold_body_weight * metrics.body_mass_kg * settings.gravity_m_per_s2
    feet = foot_contacts(traj, metrics.body_mass_kg, settings)
    rows = [(f"{c.replace('_', ' ')}", _column(traj, f"{c}_normal_force_N") > threshold, SIDE_COLOURS[c.split('_')[0]])
            for c in CONTACTS]
    rows.insert(2, ("right foot", feet["right"], SIDE_COLOURS["right"]))
    rows.append(("left foot", feet["left"], SIDE_COLOURS["left"]))
    rows.append(("flight", ~feet["right"] & ~feet["left"], "#2ca02c"))
    fig = Figure(figsize=(10, 3.6), layout="constrained")
    ax = fig.add_subplot()
    _shade_window(ax, metrics)
    for r, (label, mask, colour) in enumerate(rows):
        spans = [(t[a], (t[b] if b < t.size else t_end) - t[a]) for a, b, v in runs(mask) if v]
        height = 0.8 if "foot" in label or label == "flight" else 0.5
        ax.broken_barh(spans, (r - height / 2, height), color=colour, alpha=0.9 if height > 0.6 else 0.55)
    ax.set_yticks(range(len(rows)), [r[0] for r in rows], fontsize=8)
    ax.set_ylim(len(rows) - 0.4, -0.6)
    ax.set_xlim(t[0], t_end)
    ax.set_xlabel("time (s)")
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
    ax.set_title(f"Foot contacts (load > {100 * settings.contact_threshold_body_weight:g} % body weight): "
                 f"duty factor {metrics.duty_factor:.2f}, double support {metrics.double_support_fraction:.2f}, "
                 f"flight {metrics.flight_fraction:.2f}, heel share {metrics.heel_load_share:.2f}", fontsize=10)
    return _save(fig, path_stem)


# ---------------------------------------------------------------------------------------
# Progress and energy (Figs 11-13)


def _steady_line(ax, x0, y0, slope, x_range, text, where=(0.03, 0.92)):
    xs = np.array(x_range)
    ax.plot(xs, y0 + slope * (xs - x0), "--", color="#ff7f0e", lw=1.4, label="steady-window mean")
    ax.text(*where, text, transform=ax.transAxes, va="top", fontsize=9,
            bbox=dict(boxstyle="round", fc="white", ec="#cccccc"))


def plot_displacement(traj: pd.DataFrame, path_stem: str | Path, metrics: GaitMetrics | None = None) -> list[Path]:
    """Forward displacement of the torso (hip) against time (Fig. 11)."""
    t, x = _column(traj, "time_s"), _column(traj, "hat_x_m")
    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.add_subplot()
    _shade_window(ax, metrics)
    ax.plot(t, x - x[0], color=TRUNK_COLOUR, lw=1.5, label="hip (HAT origin)")
    if metrics is not None and np.isfinite(metrics.speed_m_per_s):
        s = metrics.steady_start_s
        _steady_line(ax, s, np.interp(s, t, x) - x[0], metrics.speed_m_per_s, (s, metrics.steady_end_s),
                     f"steady speed {metrics.speed_m_per_s:.2f} m s⁻¹\n"
                     f"stride {metrics.stride_length_m:.2f} m at {metrics.stride_frequency_per_s:.2f} Hz")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("forward displacement (m)")
    ax.set_title("Forward displacement of the torso against time", fontsize=11)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, path_stem)


def plot_energy_vs_time(traj: pd.DataFrame, path_stem: str | Path, metrics: GaitMetrics | None = None) -> list[Path]:
    """Metabolic energy of the muscles against time, power on a second axis (Fig. 12)."""
    t, e = _column(traj, "time_s"), _column(traj, "metabolic_energy_J")
    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.add_subplot()
    _shade_window(ax, metrics)
    ax.plot(t, e - e[0], color=TRUNK_COLOUR, lw=1.5, label="metabolic energy (gross muscle cost)")
    if "metabolic_power_W" in traj.columns:
        ax2 = ax.twinx()
        ax2.plot(t, _column(traj, "metabolic_power_W"), color="#9467bd", lw=0.6, alpha=0.6)
        ax2.set_ylabel("metabolic power (W)", color="#9467bd")
        ax2.tick_params(axis="y", colors="#9467bd")
        ax2.set_ylim(bottom=0)
    if metrics is not None and np.isfinite(metrics.mean_metabolic_power_W):
        s = metrics.steady_start_s
        _steady_line(ax, s, np.interp(s, t, e) - e[0], metrics.mean_metabolic_power_W, (s, metrics.steady_end_s),
                     f"steady mean power {metrics.mean_metabolic_power_W:.0f} W "
                     f"({metrics.mean_metabolic_power_W_per_kg:.2f} W kg⁻¹)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("metabolic energy (J)")
    ax.set_title("Metabolic energy of the muscles against time", fontsize=11)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, path_stem)


def plot_energy_vs_distance(traj: pd.DataFrame, path_stem: str | Path,
                            metrics: GaitMetrics | None = None) -> list[Path]:
    """Metabolic energy against forward distance of the hip; the slope is the cost (Fig. 13)."""
    t, e, x = _column(traj, "time_s"), _column(traj, "metabolic_energy_J"), _column(traj, "hat_x_m")
    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(x - x[0], e - e[0], color="#bbbbbb", lw=1.5, label="whole run")
    if metrics is not None and metrics.steady_end_s > metrics.steady_start_s:
        m = (t >= metrics.steady_start_s) & (t <= metrics.steady_end_s)
        ax.plot(x[m] - x[0], e[m] - e[0], color=TRUNK_COLOUR, lw=1.5, label="steady window")
        if np.isfinite(metrics.cost_of_transport_J_per_m):
            s = metrics.steady_start_s
            xs = np.interp([s, metrics.steady_end_s], t, x) - x[0]
            _steady_line(ax, xs[0], np.interp(s, t, e) - e[0], metrics.cost_of_transport_J_per_m, xs,
                         f"steady cost {metrics.cost_of_transport_J_per_m:.0f} J m⁻¹ = "
                         f"{metrics.cost_of_transport_J_per_kg_m:.2f} J kg⁻¹ m⁻¹\n"
                         f"(gross muscle cost, no basal rate)")
    ax.set_xlabel("forward distance of the hip (m)")
    ax.set_ylabel("metabolic energy (J)")
    ax.set_title("Metabolic energy against distance travelled", fontsize=11)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, path_stem)


def plot_cost_vs_speed(predictions: Sequence[human_cost.CostPoint | GaitMetrics], path_stem: str | Path,
                       body_mass_kg: float = human_cost.REFERENCE_BODY_MASS_KG, labels: Sequence[str] | None = None,
                       speed_range_m_per_s: tuple[float, float] = (0.3, 2.4)) -> list[Path]:
    """Predicted cost against speed over the experimental human curve (Fig. 14), in J kg⁻¹ m⁻¹
    with J m⁻¹ at ``body_mass_kg`` on the right; each prediction's legend entry gives its J m⁻¹
    at its own body mass (a `GaitMetrics`' or a `CostPoint`'s ``body_mass_kg``, else
    ``body_mass_kg``). Sources are printed on the figure."""
    fig = Figure(figsize=(7.5, 5.2), layout="constrained")
    ax = fig.add_subplot()
    v = np.linspace(*speed_range_m_per_s, 300)
    ax.plot(v, human_cost.ralston_cost_J_per_kg_m(v), color="#555555", lw=2,
            label="human, gross: Ralston (1958) equation")
    v_opt, c_opt = human_cost.ralston_optimum()
    ax.plot([v_opt], [c_opt], "o", color="#555555", ms=5)
    ax.annotate(f"optimum {v_opt:.2f} m s⁻¹, {c_opt:.2f} J kg⁻¹ m⁻¹", (v_opt, c_opt),
                (v_opt + 0.1, c_opt - 0.9), fontsize=8, color="#555555",
                arrowprops=dict(arrowstyle="-", color="#999999"))
    band = human_cost.SPEED_AT_MIN_COT
    ax.axvspan(band.speed_m_per_s - band.speed_sd_m_per_s, band.speed_m_per_s + band.speed_sd_m_per_s,
               color="#cccccc", alpha=0.6, lw=0, label="human speed of minimum cost, 1.34 ± 0.03 m s⁻¹")
    a = human_cost.ALEXANDER_1992_POINT
    ax.plot([a.speed_m_per_s], [a.cost_J_per_kg_m], "s", color="#555555", ms=8, mfc="white", mew=1.5,
            label="human minimum, 230 J m⁻¹ (Alexander 1992b)")
    p = human_cost.SELLERS_2003_PREDICTION
    ax.plot([p.speed_m_per_s], [p.cost_J_per_kg_m], "D", color="#2ca02c", ms=7, mfc="white", mew=1.5,
            label="2003 model, 200 J m⁻¹ (Sellers et al. 2003)")
    markers = "o^vsP*Xh"
    top = 8.0
    for i, pred in enumerate(predictions):
        if isinstance(pred, GaitMetrics):
            speed, cost, own_mass = pred.speed_m_per_s, pred.cost_of_transport_J_per_kg_m, pred.body_mass_kg
            label = (labels[i] if labels else None) or f"this model: {pred.gait_label}"
        else:
            speed, cost, own_mass = pred.speed_m_per_s, pred.cost_J_per_kg_m, pred.body_mass_kg
            label = (labels[i] if labels else None) or pred.label
        mass = own_mass or body_mass_kg  # each prediction's J/m at its own body's mass
        if np.isfinite(speed) and np.isfinite(cost):
            top = max(top, 1.1 * cost)
            speed_range_m_per_s = (min(speed_range_m_per_s[0], speed - 0.1), max(speed_range_m_per_s[1], speed + 0.1))
            ax.plot([speed], [cost], markers[i % len(markers)], ms=9, color=SIDE_COLOURS["right"] if i == 0 else None,
                    label=f"{label} ({cost * mass:.0f} J m⁻¹ at {mass:.1f} kg, gross muscle cost)")
    ax.set_xlim(*speed_range_m_per_s)
    ax.set_ylim(0, top)  # every prediction stays on the chart
    ax.set_xlabel("speed (m s⁻¹)")
    ax.set_ylabel("cost of transport (J kg⁻¹ m⁻¹)")
    right = ax.secondary_yaxis("right", functions=(lambda c: c * body_mass_kg, lambda j: j / body_mass_kg))
    right.set_ylabel(f"cost of transport at {body_mass_kg:.2f} kg (J m⁻¹)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="lower right", framealpha=0.95)
    ax.set_title("Predicted cost of transport against the human experimental curve", fontsize=11)
    fig.text(0.01, 0.005, "Sources: " + human_cost.RALSTON_1958 + ";\n" + human_cost.ALEXANDER_1992 + "; "
             + human_cost.JEB_2019_MIN_COT + " (speed of minimum cost).\nHuman data are gross (resting rate "
             "included); the model's are gross muscle cost without a basal rate.", fontsize=6, color="#555555",
             va="bottom")
    fig.get_layout_engine().set(rect=(0, 0.06, 1, 0.94))
    return _save(fig, path_stem)


# ---------------------------------------------------------------------------------------
# Animation


def _fixed_palette() -> Image.Image:
    """256 colours: white→colour ramps of the drawing colours (anti-aliased edges) + greys."""
    colours = [(0xd6, 0x27, 0x28), (0x1f, 0x77, 0xb4), (0x22, 0x22, 0x22), (0x8c, 0x6d, 0x46),
               (0x2c, 0xa0, 0x2c), (0xff, 0x7f, 0x0e), (0x99, 0x99, 0x99)]
    pal = []
    for g in np.linspace(0, 255, 32):
        pal += [int(g)] * 3
    for c in colours:
        for f in np.linspace(0, 1, 32)[1:]:
            pal += [int(round(255 + (ci - 255) * f)) for ci in c]
    pal += [255, 255, 255] * (256 - len(pal) // 3)
    image = Image.new("P", (1, 1))
    image.putpalette(pal[:768])
    return image


class _GifStream:
    """Write an animated GIF frame by frame (Pillow's header/frame encoders, a fixed palette)."""

    def __init__(self, path: Path, frame_ms: int):
        self.fp = open(path, "wb")
        self.frame_ms = frame_ms
        self.palette = _fixed_palette()
        self.started = False

    def write(self, rgb: Image.Image) -> None:
        """Append one RGB frame."""
        frame = rgb.quantize(palette=self.palette, dither=Image.Dither.NONE)
        if not self.started:
            header, _ = GifImagePlugin.getheader(frame, None, {"loop": 0, "duration": self.frame_ms})
            for chunk in header:
                self.fp.write(chunk)
            self.started = True
        for chunk in GifImagePlugin.getdata(frame, duration=self.frame_ms):
            self.fp.write(chunk)

    def close(self) -> None:
        self.fp.write(b";")
        self.fp.close()


class _Mp4Stream:
    """Pipe raw RGB frames to ffmpeg (H.264, yuv420p)."""

    def __init__(self, path: Path, ffmpeg: str, size: tuple[int, int], fps: float):
        self.path = path
        self.proc = subprocess.Popen(
            [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
             "-s", f"{size[0]}x{size[1]}", "-r", f"{fps:g}", "-i", "-", "-an", "-vcodec", "libx264",
             "-pix_fmt", "yuv420p", str(path)],
            stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def write(self, rgb: Image.Image) -> None:
        """Append one RGB frame."""
        self.proc.stdin.write(rgb.tobytes())

    def close(self) -> None:
        _, err = self.proc.communicate()
        if self.proc.returncode != 0:
            raise RuntimeError(f"ffmpeg failed writing {self.path}: {err.decode(errors='replace').strip()}")


def _smoothed(t: np.ndarray, x: np.ndarray, window_s: float) -> np.ndarray:
    """Centred moving average over ``window_s`` (for a calm camera)."""
    n = max(1, int(round(window_s / np.median(np.diff(t)))))
    if n <= 1 or x.size < n:
        return x
    kernel = np.ones(n) / n
    padded = np.concatenate([np.full(n // 2, x[0]), x, np.full(n - 1 - n // 2, x[-1])])
    return np.convolve(padded, kernel, mode="valid")


class _Track:
    """The ground of an animation: a line, a mark every 0.5 m (longer at whole metres) as one
    artist, and the metre numbers in view as a few reused texts below it."""

    def __init__(self, ax, x_min: float, x_max: float, view_width_m: float):
        self.ax, self.view_width_m = ax, view_width_m
        ax.axhline(0, color="#8c6d46", lw=2)
        marks = np.arange(math.floor(x_min), math.ceil(x_max) + 1, 0.5)
        xs = np.repeat(marks, 3)
        ys = np.column_stack([np.zeros_like(marks), np.where(marks % 1, -0.05, -0.1), np.full_like(marks, np.nan)])
        ax.plot(xs, ys.ravel(), color="#8c6d46", lw=1)
        self.labels = [ax.text(0, -0.12, "", fontsize=8, ha="center", va="top", clip_on=False)
                       for _ in range(int(view_width_m) + 2)]

    def centre_on(self, centre: float) -> None:
        """Move the view to ``centre`` (m) and number the whole metres in it."""
        lo, hi = centre - self.view_width_m / 2, centre + self.view_width_m / 2
        self.ax.set_xlim(lo, hi)
        metres = iter(range(math.ceil(lo), math.floor(hi) + 1))
        for label in self.labels:
            m = next(metres, None)
            label.set_visible(m is not None)
            if m is not None:
                label.set_position((m, -0.12))
                label.set_text(f"{m}")


def animate(traj: pd.DataFrame, path: str | Path, fps: float = 25.0, *, speed: float = 1.0,
            size_px: tuple[int, int] = (800, 450), view_height_m: float | None = None, title: str = "",
            body_mass_kg: float | None = None, mp4: bool | None = None) -> list[Path]:
    """Animate a run: moving camera on the hip (smoothed over 1 s), ground line with metre
    marks, time stamp and distance; loaded contact points shown as dots. The view is
    ``view_height_m`` tall (default: the highest head position + 0.45 m). Writes ``path`` as a GIF
    and, when ffmpeg is found (or ``mp4`` is True), ``path`` with suffix .mp4 too. ``speed`` > 1
    plays faster than real time. Frames are rendered and written one at a time."""
    path = Path(path).with_suffix(".gif")
    path.parent.mkdir(parents=True, exist_ok=True)
    t = _column(traj, "time_s")
    frame_times = np.arange(t[0], t[-1] + 1e-9, speed / fps)
    width, height = (size_px[0] // 2) * 2, (size_px[1] // 2) * 2
    dpi = 100
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.02, 0.08, 0.96, 0.84))
    ax.set_aspect("equal")
    ax.set_axis_off()  # the track's marks and metre labels are drawn as artists (`_Track`): cheaper per frame
    if view_height_m is None:  # tallest pose + margin
        view_height_m = float(np.clip(np.max(_column(traj, "head_y_m")) + 0.45, 1.0, 4.0))
    view_width_m = view_height_m * (width * 0.96) / (height * 0.84)
    ax.set_ylim(-0.15, view_height_m - 0.15)
    x_min = float(np.min(_column(traj, "hat_x_m"))) - view_width_m
    x_max = float(np.max(_column(traj, "hat_x_m"))) + view_width_m
    track = _Track(ax, x_min, x_max, view_width_m)
    poses = _Poses(traj)
    artists = _draw_pose(ax, poses.at(frame_times[0]), lw=3)
    threshold = 0.01 * (body_mass_kg or human_cost.REFERENCE_BODY_MASS_KG) * GRAVITY_M_PER_S2
    contact_dots = {c: ax.plot([], [], "o", ms=6, color=SIDE_COLOURS[c.split("_")[0]])[0] for c in CONTACTS}
    stamp = fig.text(0.02, 0.95, "", fontsize=11, family="monospace", va="top")
    if title:
        fig.text(0.98, 0.95, title, fontsize=10, ha="right", va="top")
    camera = _smoothed(t, _column(traj, "hat_x_m"), 1.0)
    x0 = _column(traj, "hat_x_m")[0]
    forces = {c: _column(traj, f"{c}_normal_force_N") for c in CONTACTS}
    writers = [_GifStream(path, int(round(1000 / fps)))]
    ffmpeg = shutil.which("ffmpeg")
    if mp4 is None:
        mp4 = ffmpeg is not None
    if mp4:
        if ffmpeg is None:
            raise FileNotFoundError("ffmpeg: not found on the PATH (needed for MP4)")
        writers.append(_Mp4Stream(path.with_suffix(".mp4"), ffmpeg, (width, height), fps))
    try:
        for ti in frame_times:
            pose = poses.at(ti)
            for artist, key in zip(artists, ("left", "trunk", "right")):
                artist.set_data(pose[key][:, 0], pose[key][:, 1])
            for c, dot in contact_dots.items():
                loaded = np.interp(ti, t, forces[c]) > threshold
                side, point = c.split("_")
                xy = pose[side][3 if point == "heel" else 4]
                dot.set_data([xy[0]], [xy[1]] if loaded else [np.nan])
            track.centre_on(float(np.interp(ti, t, camera)))
            hip = pose["trunk"][1, 0]
            stamp.set_text(f"t = {ti:6.2f} s   x = {hip - x0:6.2f} m")
            canvas.draw()
            rgb = Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba()).convert("RGB")
            for w in writers:
                w.write(rgb)
    finally:
        for w in writers:
            w.close()
    return [path] + ([path.with_suffix(".mp4")] if mp4 else [])
