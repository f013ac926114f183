"""Evaluate a genome: simulate from the standing pose until a fall, the energy limit or a
time cap (SPEC §4), and optionally record the trajectory.

Stop rules (checked at the start of every accepted solver step):

- **energy limit**: the metabolic energy reaches ``energy_limit_J``. The distance is the hip's
  forward position interpolated to the instant the limit is crossed. With
  ``run_past_limit_s`` > 0 the simulation goes on that long to see whether the model stays
  upright (the walking test of SPEC §4); the distance is still the one at the limit.
- **fall**: the hip drops below ``fall_hip_fraction`` of its standing height, or a knee
  touches the floor, or the top of the HAT drops below the hip's standing height (trunk
  pitched over). Distance = hip position at the fall.
- **time limit**: ``time_limit_s`` of simulated time without reaching the energy limit (a
  model that stands still, or walks too economically to spend it). The watch past the energy
  limit (``run_past_limit_s``) may run beyond the cap: a limit reached in time is always
  followed by the full watch, so the cap never cuts it short.
- **diverged**: NaN/inf or runaway coordinates, or the solver fails: fitness 0.

Fitness is the forward distance of the HAT origin (hip) in metres.
"""
from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass, replace

import numpy as np
from numba import njit

from pipeline import controller_layout as layout
from pipeline.components import pack_controller
from pipeline.controller import (CHANNELS, GENOME_LENGTH, N_STATES, Controller, HeelStrikeSchedule,
                                 swapped_levels)
from pipeline.files import atomic_write_json as write_json_atomic  # noqa: F401 (the old name, re-exported)
from pipeline.model import BodyModel, point_positions
from pipeline.morphology import Morphology, load_morphology
from pipeline.settings import SimulationSettings, genome_settings, resolved_settings  # noqa: F401 (re-exported)
from pipeline.trajectory import (CONTACT_QUANTITIES, MUSCLE_QUANTITIES, contact_column, flexion_column, muscle_column,
                                 point_columns)

STOP_REASONS = ("energy_limit", "fall", "time_limit", "diverged")

# bits of `watch_points`' answer
FALLEN, RIGHT_FOOT_DOWN, LEFT_FOOT_DOWN = 1, 2, 4
# further bits of `step_check`'s answer: the run stops, and why
STOP_DIVERGED, STOP_ENERGY_LIMIT, STOP_FALL, STOP_TIME_LIMIT = 8, 16, 32, 64
STOP = STOP_DIVERGED | STOP_ENERGY_LIMIT | STOP_FALL | STOP_TIME_LIMIT

# `step_check`'s state array (one per run; NaN = not yet); S_MARK_*: the time, hip position and
# energy at the first step start at or after the mark time (a steady window's start)
(S_LAST_END, S_T, S_PREV_E, S_PREV_X, S_PREV_T, S_LIMIT_T, S_LIMIT_X, S_FALL_X, S_FALL_T, S_FALL_E,
 S_MARK_T, S_MARK_X, S_MARK_E) = range(13)
STATE_LENGTH = 13
# `step_check`'s constants: watched points, then the stop rules, then the mark time (s; inf: none)
(P_N_KNEES, P_N_RIGHT, P_HIP_MIN_Y, P_HEAD_MIN_Y, P_ENERGY_MASS, P_ENERGY_LIMIT, P_RUN_PAST, P_TIME_LIMIT,
 P_MARK_T) = range(9)


def new_step_state() -> np.ndarray:
    """A fresh `step_check` state: time 0, no energy limit reached, no fall."""
    state = np.zeros(STATE_LENGTH)
    state[S_LIMIT_T:] = np.nan
    return state


@njit(cache=True)
def watch_points(q, ints, floats, segments, points, n_knees, n_right, hip_min_y, head_min_y, out):
    """The per-step look at the body, compiled (one call instead of several numpy ones).

    ``points`` (on ``segments``): the knees, the top of the HAT, the right foot's contact
    points, then the left's. Returns bit flags: `FALLEN` (hip below ``hip_min_y`` m, a knee
    on the floor, or the top of the HAT below ``head_min_y`` m), `RIGHT_FOOT_DOWN`,
    `LEFT_FOOT_DOWN` (a contact point of that foot below the floor)."""
    point_positions(q, ints, floats, segments, points, out)
    flags = 0
    fallen = q[1] < hip_min_y or out[n_knees, 1] < head_min_y
    for i in range(n_knees):
        if out[i, 1] <= 0.0:
            fallen = True
    if fallen:
        flags |= 1
    start = n_knees + 1
    for i in range(start, out.shape[0]):
        if out[i, 1] < 0.0:
            flags |= 2 if i < start + n_right else 4
    return flags


@njit(cache=True)
def step_check(t_end, q, qt, ints, floats, segments, points, constants, out, state):
    """The stop rules of the module docstring, once per solver step, compiled.

    Exudyn passes ``t_end``, the time at the END of the step about to be taken, while ``q``,
    ``qt`` are still those at its start: the start is the end of the last accepted step (a
    retried step is called again with a smaller end time). Updates ``state`` (see
    `new_step_state`: the step's start time ``S_T`` s, the energy limit's interpolated time
    and hip position, the fall's position, time and energy) and returns `watch_points`' bits
    plus one `STOP` bit if the run should stop here."""
    if t_end > state[S_LAST_END]:
        state[S_T] = state[S_LAST_END]
    state[S_LAST_END] = t_end
    t = state[S_T]
    energy = qt[qt.shape[0] - 1] * constants[P_ENERGY_MASS]
    x = q[0]
    if not (math.isfinite(x) and math.isfinite(energy) and abs(q[1]) < 1e3 and abs(q[2]) < 1e3):
        return STOP_DIVERGED
    if math.isnan(state[S_MARK_T]) and t >= constants[P_MARK_T]:
        state[S_MARK_T] = t
        state[S_MARK_X] = x
        state[S_MARK_E] = energy
    flags = watch_points(q, ints, floats, segments, points, int(constants[P_N_KNEES]), int(constants[P_N_RIGHT]),
                         constants[P_HIP_MIN_Y], constants[P_HEAD_MIN_Y], out)
    limit = constants[P_ENERGY_LIMIT]
    if math.isnan(state[S_LIMIT_T]) and energy >= limit:
        e0 = state[S_PREV_E]
        w = (limit - e0) / (energy - e0) if energy > e0 else 1.0
        state[S_LIMIT_T] = state[S_PREV_T] + w * (t - state[S_PREV_T])
        state[S_LIMIT_X] = state[S_PREV_X] + w * (x - state[S_PREV_X])
        if constants[P_RUN_PAST] <= 0:
            return flags | STOP_ENERGY_LIMIT
    state[S_PREV_E] = energy
    state[S_PREV_X] = x
    state[S_PREV_T] = t
    if flags & FALLEN:
        state[S_FALL_X] = x
        state[S_FALL_T] = t
        state[S_FALL_E] = energy
        return flags | STOP_FALL
    if math.isnan(state[S_LIMIT_T]):
        if t >= constants[P_TIME_LIMIT]:  # only reached when the solver runs past the cap (run_past > 0)
            return flags | STOP_TIME_LIMIT
    elif t - state[S_LIMIT_T] >= constants[P_RUN_PAST]:
        return flags | STOP_ENERGY_LIMIT
    return flags


def body_limits(settings: SimulationSettings, mass_kg: float, leg_length_m: float,
                gravity_m_per_s2: float) -> SimulationSettings:
    """``settings`` with its per-body limits (``energy_limit_J_per_kg``,
    ``time_limit_sqrt_L_over_g``), where set, resolved into ``energy_limit_J`` (J) and
    ``time_limit_s`` (s) for a body of ``mass_kg`` and ``leg_length_m``."""
    out = settings
    if settings.energy_limit_J_per_kg is not None:
        out = replace(out, energy_limit_J=settings.energy_limit_J_per_kg * mass_kg)
    if settings.time_limit_sqrt_L_over_g is not None:
        out = replace(out, time_limit_s=settings.time_limit_sqrt_L_over_g * math.sqrt(leg_length_m / gravity_m_per_s2))
    return out


@dataclass(frozen=True)
class Evaluation:
    """The outcome of one simulation. ``distance_m`` is the fitness."""

    distance_m: float
    metabolic_energy_J: float
    simulated_time_s: float
    stop_reason: str
    fell: bool
    reached_energy_limit: bool
    limit_time_s: float | None           # when the energy limit was reached
    upright_after_limit_s: float | None  # how long it stayed upright past the limit (≤ run_past_limit_s)
    final_hip_x_m: float
    wall_time_s: float = 0.0
    # with ``Simulator.run(..., window_start_s=T)``: the time (s), hip position (m) and metabolic
    # energy (J) at the first step start at or after T, None if the run ended before T
    window_start_s: float | None = None
    window_start_hip_x_m: float | None = None
    window_start_energy_J: float | None = None

    def to_dict(self) -> dict:
        return asdict(self)


def solver_settings(exu, settings: SimulationSettings):
    """Exudyn's simulation settings for one run of ``settings``: ``time_limit_s`` in steps of
    ``step_s`` (plus ``run_past_limit_s`` and two steps, so that an energy limit reached by the
    cap is watched in full), implicit generalised-α, dense solver, no output files."""
    s = settings
    sim = exu.SimulationSettings()
    steps = int(round(s.time_limit_s / s.step_s))
    if s.run_past_limit_s > 0:
        steps += int(math.ceil(s.run_past_limit_s / s.step_s)) + 2
    sim.timeIntegration.numberOfSteps = steps
    sim.timeIntegration.endTime = steps * s.step_s
    sim.timeIntegration.verboseMode = 0
    sim.timeIntegration.newton.relativeTolerance = s.newton_relative_tolerance
    sim.timeIntegration.newton.absoluteTolerance = 1e-6
    sim.timeIntegration.generalizedAlpha.spectralRadius = s.spectral_radius
    sim.timeIntegration.newton.numericalDifferentiation.forODE2 = False
    sim.timeIntegration.newton.modifiedNewtonJacUpdatePerStep = s.newton_jacobian_every_step
    sim.solution.file.write = False
    sim.solution.sensors.active = False
    sim.show.globalTimers = False
    sim.show.computationTime = False
    sim.linearSolver.solverType = exu.LinearSolverType.EXUdense
    return sim


class Simulator:
    """One morphology's model, built once; `run` evaluates genomes one after another."""

    def __init__(self, morphology: Morphology | str | os.PathLike, settings: SimulationSettings = SimulationSettings()):
        import exudyn as exu

        if not isinstance(morphology, Morphology):
            morphology = load_morphology(morphology)
        self.morphology = morphology
        self.model = BodyModel(morphology, settings.model)
        settings = body_limits(settings, morphology.total_mass_kg, self.model.leg_length_m(),
                               settings.model.gravity_m_per_s2)
        self.settings = settings
        self.exu = exu
        exu.config.printToConsole = False
        self.standing_hip_height_m = float(self.model.standing_q[1])
        self.body_scale = self.model.body_scale()  # what dimensionless controller settings are scaled by
        body = self.model.body
        seg = {n: i for i, n in enumerate(body.segment_names)}
        hat = morphology.root
        # points watched by the fall test: knees (shank origins) and the top of the HAT
        self._knee_points = [(seg[j.child], (0.0, 0.0)) for j in morphology.joints if j.kind == "knee"]
        self._head = (seg[hat.name], (0.0, hat.length_m))  # model frame: straight up from the hip
        # watched each step: knees, top of the HAT, then each foot's contact points (feedback)
        feet = {side: [c for c in morphology.contacts if c.side == side] for side in ("right", "left")}
        self._watch_segments = np.array([p[0] for p in self._knee_points] + [self._head[0]]
                                        + [seg[c.segment] for side in ("right", "left") for c in feet[side]],
                                        dtype=np.int64)
        self._watch_points = np.array([p[1] for p in self._knee_points] + [self._head[1]]
                                      + [(c.position_m[1], -c.position_m[0]) for side in ("right", "left")
                                         for c in feet[side]], dtype=float)
        watched = (len(self._knee_points), len(feet["right"]),
                   settings.fall_hip_fraction * self.standing_hip_height_m, self.standing_hip_height_m)
        self._watch_args = (self.model.ints, self.model.floats, self._watch_segments, self._watch_points,
                            *watched, np.zeros((len(self._watch_segments), 2)))
        # `step_check`'s constants (P_*): the watched points' counts and heights, then the stop rules
        self._step_constants = np.array([*watched, settings.model.energy_mass, settings.energy_limit_J,
                                         settings.run_past_limit_s, settings.time_limit_s, math.inf], dtype=float)
        self._sim = solver_settings(self.exu, self.settings)
        self._recording = None
        self.mbs = self.model.mbs
        self._state = None
        self._step_state = new_step_state()
        self._reflex = None
        self.mbs.SetPreStepUserFunction(self._make_pre_step())

    # --- the per-step check (the only Python run each step)

    def _make_pre_step(self):
        """Exudyn's pre-step function: `step_check` on the coordinates at the step's start,
        then (only when the run needs them) the stance reflex's foot flags, the heel-strike
        schedule and the recording; ``False`` stops the solver."""
        system = self.mbs.systemData
        get_q, get_qt = system.GetODE2Coordinates, system.GetODE2Coordinates_t
        model = self.model
        args = (model.ints, model.floats, self._watch_segments, self._watch_points, self._step_constants,
                self._watch_args[-1], self._step_state)
        step = self._step_state

        def pre_step(mbs, t_end):
            q = get_q()
            qt = get_qt()
            flags = step_check(t_end, q, qt, *args)
            if flags & STOP_DIVERGED:
                self._state["stop_reason"] = "diverged"
                return False
            if self._reflex is not None:
                self._reflex.step(step[S_T], t_end, q, qt)
            if self._slow_pre_step:
                self._feedback_and_record(flags, step[S_T], q, qt)
            if flags & STOP:
                self._state["stop_reason"] = ("fall" if flags & STOP_FALL else "time_limit" if flags & STOP_TIME_LIMIT
                                              else "energy_limit")
                return False
            return True

        return pre_step

    def _feedback_and_record(self, flags: int, t: float, q, qt) -> None:
        """The pre-step's optional part: stance-reflex foot flags, the heel-strike schedule
        (its state decided here and held over the step), a recorded sample."""
        st = self._state
        controller = self.model.controller
        if self._stance_reflex:
            layout.set_stance(controller, bool(flags & RIGHT_FOOT_DOWN), bool(flags & LEFT_FOOT_DOWN))
        schedule = st["schedule"]
        if schedule is not None:
            # foot-contact feedback: decide the state here, hold its levels over the step
            down = bool(flags & (RIGHT_FOOT_DOWN if schedule.swing_side() == "right" else LEFT_FOOT_DOWN))
            state, swapped = schedule.update(t, down)
            layout.hold_state(controller, swapped_levels(self._levels, state, swapped))
            st["state"] = (state + 1, swapped)
        if self._recording is not None and t >= st["next_output"] - 1e-12:
            state = st["state"] if self._reflex is None else self._reflex.phases()
            self._recording.append((t, q.copy(), qt.copy(), state, controller.copy(), self.model.mtu.copy()))
            st["next_output"] += 1.0 / self.settings.output_rate_Hz

    def _fallen(self, q) -> bool:
        """The fall rule of the module docstring at coordinates ``q``."""
        return bool(watch_points(np.asarray(q, dtype=float), *self._watch_args) & FALLEN)

    # --- public

    def run(self, genome, record: bool = False, controller: ControllerSettings | None = None,
            window_start_s: float | None = None) -> Evaluation | tuple[Evaluation, dict]:
        """Simulate one genome. With ``record`` also return the raw samples
        ``{"time_s", "q", "qt"}`` at ``output_rate_Hz`` (see `trajectory_table`). ``controller``:
        this run's controller settings in place of ``settings.controller`` (the model is the
        same; only the controller array and the pre-step's flags change). With
        ``window_start_s`` the evaluation also holds the hip position and energy at that time
        (the start of a steady window, e.g. for `pipeline.cost_at_speed`)."""
        import time

        cs = self.settings.controller if controller is None else controller
        controller_array = self.model.controller
        pack_controller(controller_array, genome, cs, self.body_scale)  # checks the genome
        self._reflex = self._start_reflex(cs)
        # the packed schedule (servo targets in rad on servoed channels), for the heel-strike
        # schedule and the trajectory's state column
        self._levels = layout.view(controller_array, "levels").reshape(N_STATES, len(CHANNELS)).copy()
        controller = Controller(layout.view(controller_array, "durations_s").copy(), self._levels, cs)
        self._controller = controller
        self._stance_reflex = cs.trunk_reflex_hips == "stance"
        schedule = HeelStrikeSchedule(controller.durations_s) if cs.swing_ends_at_heel_strike else None
        self._state = {"schedule": schedule, "state": None, "stop_reason": None, "next_output": 0.0}
        self._step_state[:] = new_step_state()
        self._step_constants[P_MARK_T] = math.inf if window_start_s is None else float(window_start_s)
        self._recording = [] if record else None
        self._slow_pre_step = self._stance_reflex or schedule is not None or record
        started = time.perf_counter()
        try:
            self.mbs.SolveDynamic(self._sim, updateInitialValues=False)
            failed = False
        except Exception:  # Exudyn raises SolverError when Newton fails even at the minimum step
            failed = True
        wall = time.perf_counter() - started
        q = self.mbs.systemData.GetODE2Coordinates()
        qt = self.mbs.systemData.GetODE2Coordinates_t()
        t_end = float(self.mbs.systemData.GetTime())
        energy = float(qt[-1] * self.settings.model.energy_mass)
        step = self._step_state
        limit_time = float(step[S_LIMIT_T])
        reached = not math.isnan(limit_time)
        reason = self._state["stop_reason"]
        if failed or not np.all(np.isfinite(q)):
            reason = "diverged"
        elif reason is None:
            reason = "energy_limit" if reached else "time_limit"
        upright_after = None
        if reached:
            upright_after = min(max(t_end - limit_time, 0.0), self.settings.run_past_limit_s)
        if reason == "diverged":
            distance = 0.0
        elif reached:
            distance = float(step[S_LIMIT_X])
        elif reason == "fall":
            distance = float(step[S_FALL_X])
            t_end = float(step[S_FALL_T])
        else:
            distance = float(q[0])
        evaluation = Evaluation(
            distance_m=distance,
            metabolic_energy_J=self.settings.energy_limit_J if reached else float(step[S_FALL_E]) if reason == "fall"
            else (energy if math.isfinite(energy) else 0.0),
            simulated_time_s=limit_time if reached else t_end,
            stop_reason=reason,
            fell=reason == "fall",
            reached_energy_limit=reached,
            limit_time_s=limit_time if reached else None,
            upright_after_limit_s=upright_after,
            final_hip_x_m=float(q[0]) if math.isfinite(q[0]) else 0.0,
            wall_time_s=wall,
            **self._window_start(),
        )
        if not record:
            return evaluation
        samples = self._recording
        self._recording = None
        return evaluation, {"time_s": np.array([s[0] for s in samples]), "q": np.array([s[1] for s in samples]),
                            "qt": np.array([s[2] for s in samples]), "state": [s[3] for s in samples],
                            "controller": np.array([s[4] for s in samples]),
                            "muscle_tendon": np.array([s[5] for s in samples])}

    def _start_reflex(self, cs):
        """For a reflex controller (``kind: reflex``): set the run's initial state and return the
        per-step `pipeline.reflex_run.ReflexRun`; None for the pattern generator."""
        if cs.kind != "reflex":
            if self.settings.model.muscle_model == "muscle_tendon":
                raise ValueError("model.muscle_model 'muscle_tendon' is driven by reflexes: "
                                 "controller.kind must be 'reflex'")
            return None
        from pipeline.reflex_run import ReflexRun

        if self.settings.model.muscle_model != "muscle_tendon":
            raise ValueError("controller.kind 'reflex' needs model.muscle_model 'muscle_tendon'")
        # the pattern generator stays silent: no levels, unit durations (no zero-length period)
        layout.view(self.model.controller, "levels")[:] = 0.0
        layout.view(self.model.controller, "durations_s")[:] = 1.0
        run = ReflexRun(self, cs.reflex)
        run.set_initial_state()
        return run

    def _reflex_columns(self, block, recorded) -> dict:
        """A sample's muscle-tendon columns (`pipeline.trajectory.MTU_QUANTITIES`) and leg phases."""
        from pipeline import muscle_tendon_model as mtm
        from pipeline.reflex import PHASES
        from pipeline.trajectory import MTU_QUANTITIES

        state = mtm.state_view(block)
        fields = (mtm.X_EXC, mtm.X_ACT, mtm.X_FORCE, mtm.X_LCE, mtm.X_VCE, mtm.X_LMTU, mtm.X_POWER)
        row = {}
        for i, unit in enumerate(self.morphology.muscle_tendon_units):
            for quantity, f in zip(MTU_QUANTITIES, fields):
                row[muscle_column(unit.name, quantity)] = state[i, f]
        glob = mtm.global_view(block)
        for name, f in (("maintenance", mtm.G_E_MAINTENANCE), ("shortening", mtm.G_E_SHORTENING),
                        ("work", mtm.G_E_WORK), ("other_model", mtm.G_E_OTHER)):
            row[f"muscle_energy_{name}_J"] = glob[f]
        if recorded is not None and len(recorded) > 2:
            row["right_phase"], row["left_phase"] = PHASES[recorded[2]], PHASES[recorded[3]]
        return row

    def _window_start(self) -> dict:
        """The marked window start of the last run (`Evaluation`'s ``window_start_*``)."""
        step = self._step_state
        if math.isnan(step[S_MARK_T]):
            return {}
        return {"window_start_s": float(step[S_MARK_T]), "window_start_hip_x_m": float(step[S_MARK_X]),
                "window_start_energy_J": float(step[S_MARK_E])}

    def trajectory_table(self, samples: dict):
        """Turn raw samples into the trajectory DataFrame (columns: `pipeline.trajectory`)."""
        import pandas as pd

        model = self.model
        body = model.body
        morph = self.morphology
        controller = self._controller
        seg = {n: i for i, n in enumerate(body.segment_names)}
        hat = morph.root
        named_points = [("head", seg[hat.name], (0.0, hat.length_m)), ("hip", seg[hat.name], (0.0, 0.0))]
        for j in morph.joints:
            if j.kind in ("knee", "ankle"):
                named_points.append((j.name, seg[j.child], (0.0, 0.0)))
        for c in morph.contacts:
            named_points.append((c.name, seg[c.segment], (c.position_m[1], -c.position_m[0])))
        seg_idx = np.array([p[1] for p in named_points])
        local = np.array([p[2] for p in named_points], dtype=float)
        rows = []
        states = samples.get("state") or [None] * len(samples["time_s"])
        # the controller array the solver held over each sample's step (feedback and servo
        # targets included)
        held = samples["controller"]
        for i, (t, q, qt, recorded) in enumerate(zip(samples["time_s"], samples["q"], samples["qt"], states)):
            row = {"time_s": t}
            state, swapped = recorded[:2] if recorded is not None else controller.state_at(t)
            row["state"] = state
            row["swapped"] = int(swapped)
            row["hat_x_m"], row["hat_y_m"], row["hat_angle_rad"] = q[0], q[1], q[2]
            for j, name in enumerate(body.joint_names):
                row[flexion_column(name)] = body.joint_flexion_sign[j] * q[body.joint_coord[j]]
            pts = model.positions(q, seg_idx, local)
            for (name, _, _), p in zip(named_points, pts):
                x_column, y_column = point_columns(name)
                row[x_column], row[y_column] = p
            row["com_x_m"], row["com_y_m"] = model.centre_of_mass(q)
            model.controller[:] = held[i]
            if model.mtu.size:
                model.mtu[:] = samples["muscle_tendon"][i]
                row.update(self._reflex_columns(samples["muscle_tendon"][i], recorded))
            _, det, power = model.forces(t, q, qt)
            # the 2003 rigid muscles (silent, and not written, when muscle-tendon units drive the body)
            for m, name in enumerate(() if model.mtu.size else body.muscle_names):
                for k, quantity in enumerate(MUSCLE_QUANTITIES):  # rows 0..3 of the force details
                    row[muscle_column(name, quantity)] = det[k, m]
            for c, name in enumerate(body.contact_names):
                for k, quantity in enumerate(CONTACT_QUANTITIES):  # rows 5 and 6
                    row[contact_column(name, quantity)] = det[5 + k, c]
            row["metabolic_power_W"] = power
            row["metabolic_energy_J"] = qt[-1] * self.settings.model.energy_mass
            rows.append(row)
        return pd.DataFrame(rows)


def make_fitness(morphology_dir: str, settings: dict | None = None):
    """Factory for search workers: build the model once, return ``genome -> Evaluation``."""
    simulator = Simulator(morphology_dir, SimulationSettings.from_dict(settings))
    simulator.run(np.zeros(GENOME_LENGTH))  # warm up (compiles and caches the solver path)
    return simulator.run


make_fitness.resolved_settings = resolved_settings


def record_run(morphology, genome_file, settings: SimulationSettings, out, sources: dict | None = None) -> Evaluation:
    """Simulate the genome in ``genome_file`` under ``settings`` and write ``out``/
    ``trajectory.csv`` and ``summary.json`` (the evaluation, the body, the settings used and,
    in ``sources``, where each came from), atomically. Returns the evaluation."""
    from pathlib import Path

    from pipeline.controller import load_genome
    from pipeline.files import atomic_path, atomic_write_json

    genome = load_genome(genome_file)
    simulator = Simulator(morphology, settings)
    evaluation, samples = simulator.run(genome, record=True)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table = simulator.trajectory_table(samples)
    with atomic_path(out / "trajectory.csv") as tmp:
        table.to_csv(tmp, index=False, float_format="%.6g")
    summary = evaluation.to_dict()
    summary.update({
        "morphology": str(morphology), "species": simulator.morphology.species,
        "genome_file": str(genome_file), "genome": genome.tolist(),
        "body_mass_kg": simulator.morphology.total_mass_kg * simulator.settings.model.mass_scale,
        "leg_length_m": simulator.standing_hip_height_m,
        "settings": simulator.settings.as_dict(), **(sources or {}),
    })
    atomic_write_json(out / "summary.json", summary)
    return evaluation
