"""Search objective: the least metabolic energy per metre at a prescribed mean speed.

The paper's fitness (distance on a fixed energy budget, no resting cost) rewards slow gaits,
so the speed it finds says little. Sellers et al. (2005) instead optimised A.L. 288-1 for the
least cost at set speeds; this objective does the same for any species.

**The window.** The run is simulated from the standing pose as usual; the *window* starts at
``window_start_s`` (after the start-up, so its transient is left out) and ends where the run
ends (the energy limit, a fall, or the time cap). Over it: mean speed v = Δx_hip / Δt and
muscle-only gross cost C = ΔE / (m Δx_hip) (J kg⁻¹ m⁻¹, the model's muscles, no resting rate,
`pipeline.metabolism.MUSCLE_ONLY_GROSS`). The steady window of the analysis (`pipeline.gait`:
whole strides) is what reports judge; the search's window is the same idea without a
trajectory, so the report should re-check the speed there. The window's ends are not trimmed
to whole strides: give it many strides (the shipped human on 3000 J from 2.5 s: 17 s, 0.729 m/s,
3.26 J/kg/m; on 800 J: 4 s at 0.60 m/s, the gait still speeding up), or the part strides and the
start-up's tail bias the speed.

**Constraint handling: feasibility first** (Deb 2000, Comput Methods Appl Mech Eng 186:311).
A run is *feasible* when it reached the energy limit (no fall: the walking test will ask that
again later) and its mean speed is within ``speed_tolerance`` (5 %) of the target. Its
violation is

    V = max(0, |v / v* − 1| − tolerance) + (0 if the energy limit was reached else 1)

(+1 more, and no speed term, if the run ended before the window began; with ``start_up_grade``
then also + (1 − the fraction of the time to the window's start that the run lasted), so that
among runs that all fall during the start-up the one that stood longer ranks higher: without it
every such run scores the same, and CMA-ES stops on the flat fitness (`tolflatfitness`: a
chimpanzee search stopped so after 25 evaluations). Every feasible run ranks above every
infeasible one; feasible runs rank by lower cost, infeasible ones by lower
violation. The optimisers here maximise one number (reported as ``distance_m``), so the rank is
encoded as a score:

    feasible:   score = 2 + 1 / (1 + C)        (in (2, 3]: cheaper is higher)
    infeasible: score = 1 / (1 + V)            (in (0, 1]: closer is higher)

No penalty weight to tune, and a roulette wheel never sees a negative fitness. Targets for other
species at the same Froude number v²/(g L) as the human's: `speed_at_froude`.

**The walking test inside the objective** (``walking_test=True``). A gait that holds the speed
but falls at mass ×1.05 is no gait (SPEC §4), and a search that never asks finds such gaits
(the human at 1.3 m/s did). With the option, the reference run also watches 2 s past the energy
limit, and a run feasible there goes on to the other three conditions, cheapest first (mass
×0.95, ×1.05, half the step), stopping at the first that fails `robustness.condition_holds`.
Its violation becomes

    V = W · (conditions not passed) / (conditions)      (W = ``WALKING_TEST_WEIGHT`` = 0.5)

counting the reference's own watch past the limit as a condition, so a gait that survives more
of the test ranks higher (with ``walking_test_grade`` every condition is run and a failed one
still earns a part, `condition_credit`: GRADED_CREDIT × how far it got — its distance against the
reference's, or the reference's time upright past the limit against the 2 s asked — so that among
gaits failing the same conditions the nearer ones rank higher, which a pass/fail count cannot
show CMA-ES); a run infeasible at the reference gets V + W (its other conditions
unrun, counted as failed). Every walking-test failure thus ranks above every run that misses
the speed or falls, and below every gait that passes.

**A kinematic term** (``kinematic_weight`` > 0, off by default; issue 22's diagnosis of the
human's long-stride gait). A feasible gait's score is then

    score = 2 + 1 / (1 + C + w · R)

with R the mean over hip, knee and ankle of the right leg's RMS difference (degrees) from a
published joint-angle pattern (``kinematic_pattern``, default Winter's, `pipeline.gait_pattern`)
over the steady strides from ``window_start_s`` (`pipeline.strides.joint_pattern`; R = 90° with
no whole stride), w in J kg⁻¹ m⁻¹ per degree. It is a *start-finding* device (a tracking term, as
predictive simulations start from tracking solutions), never a result: a gait searched with it
is judged, and shipped, only after a search without it, and the verdict's cost stays C. The
reference run is then recorded (`Simulator.run(record=True)`), which costs more per run.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from pipeline.gait import speed_at_froude  # noqa: F401  (re-exported: the search's targets)
from pipeline.speed_window import (DEFAULT_SPEED_TOLERANCE, DEFAULT_WINDOW_START_S, CostAtSpeed,  # noqa: F401
                                   SpeedWindow, cost_at_speed, window_from_trajectory)

WALKING_TEST_WEIGHT = 0.5


GRADED_CREDIT = 0.9  # the most a failed condition earns under walking_test_grade (a pass earns 1)


def condition_credit(condition, reference, is_reference: bool) -> float:
    """A walking-test condition's part (0–1): 1 if it holds (`robustness.condition_holds`), else
    GRADED_CREDIT × how far it got: the reference's time upright past the energy limit over the
    2 s asked (0 if it fell before), another condition's distance over the reference's (capped at 1)."""
    from pipeline.robustness import PAST_LIMIT_S, condition_holds

    if condition_holds(condition, reference):
        return 1.0
    if is_reference:
        reached = condition.upright_after_limit_s / PAST_LIMIT_S if condition.reached_energy_limit else 0.0
        return GRADED_CREDIT * min(1.0, max(0.0, reached))
    far = condition.distance_m / reference.distance_m if reference.distance_m > 0 else 0.0
    return GRADED_CREDIT * min(1.0, max(0.0, far))


def with_walking_test(verdict: CostAtSpeed, passed: float, of: int,
                      weight: float = WALKING_TEST_WEIGHT) -> CostAtSpeed:
    """``verdict`` with the walking test's outcome folded in (module docstring): ``passed`` of
    ``of`` conditions held (the reference's watch past the limit counts as one; a sum of
    `condition_credit` parts under ``walking_test_grade``)."""
    if not 0 <= passed <= of or of < 1:
        raise ValueError(f"expected 0 <= passed <= of and of >= 1, found passed={passed!r}, of={of!r}")
    if not verdict.feasible:
        violation = verdict.violation + weight
        return replace(verdict, violation=violation, distance_m=1.0 / (1.0 + violation),
                       walking_test_passed=passed, walking_test_run=of)
    if passed == of:
        return replace(verdict, walking_test_passed=passed, walking_test_run=of)
    violation = weight * (of - passed) / of
    return replace(verdict, violation=violation, feasible=False, distance_m=1.0 / (1.0 + violation),
                   walking_test_passed=passed, walking_test_run=of)


def window_from_evaluation(evaluation) -> SpeedWindow | None:
    """The window of a `pipeline.simulate.Evaluation` run with ``window_start_s``: from its
    marked start to the run's end (the energy limit, the fall or the time cap)."""
    if evaluation.window_start_s is None or evaluation.stop_reason == "diverged":
        return None
    return SpeedWindow(evaluation.window_start_s, evaluation.simulated_time_s, evaluation.window_start_hip_x_m,
                       evaluation.distance_m, evaluation.window_start_energy_J, evaluation.metabolic_energy_J)


def start_up_survived(evaluation, window_start_s: float) -> float:
    """Of the time to ``window_start_s`` (s), the part a `pipeline.simulate.Evaluation` run lasted (0–1)."""
    if window_start_s <= 0:
        return 1.0
    return min(1.0, max(0.0, evaluation.simulated_time_s / window_start_s))


NO_STRIDE_RMS_DEG = 90.0  # R of a run with no whole stride after the window's start


def with_kinematic_term(verdict: CostAtSpeed, rms_deg: float, weight: float) -> CostAtSpeed:
    """``verdict`` with the kinematic term (module docstring): a feasible one's score becomes
    2 + 1 / (1 + C + weight × rms_deg); an infeasible one is returned as it is."""
    if not verdict.feasible or weight <= 0:
        return verdict
    return replace(verdict, distance_m=2.0 + 1.0 / (1.0 + verdict.cost_J_per_kg_m + weight * rms_deg),
                   kinematic_rms_deg=float(rms_deg))


def pattern_rms_deg(simulator, samples: dict, body_mass_kg: float, start_s: float, pattern) -> float:
    """R: the mean of the right leg's hip, knee and ankle RMS difference (deg) from ``pattern`` over
    the recorded run's steady strides from ``start_s``; `NO_STRIDE_RMS_DEG` without a whole stride."""
    from pipeline.strides import joint_pattern

    _, comparison, _ = joint_pattern(simulator.trajectory_table(samples), body_mass_kg, "right", start_s, pattern)
    if comparison is None:
        return NO_STRIDE_RMS_DEG
    return float(np.mean([comparison.rms_deg[joint] for joint in ("hip", "knee", "ankle")]))


def make_cost_at_speed_fitness(morphology_dir: str, target_speed_m_per_s: float, settings: dict | None = None,
                               window_start_s: float = DEFAULT_WINDOW_START_S,
                               speed_tolerance: float = DEFAULT_SPEED_TOLERANCE, walking_test: bool = False,
                               start_up_grade: bool = False, walking_test_grade: bool = False,
                               kinematic_weight: float = 0.0, kinematic_pattern: str | None = None):
    """Factory for ``python -m pipeline evolve --factory pipeline.cost_at_speed:make_cost_at_speed_fitness``
    (``factory_kwargs``: ``target_speed_m_per_s``, optionally ``window_start_s``, ``speed_tolerance``,
    ``walking_test``, ``start_up_grade``): builds the model(s) once, returns ``(genome, controller=None) -> CostAtSpeed``
    (``controller``: a `ControllerSettings` for the run, as a servo encoding decodes it, in place of
    ``settings``' own). ``walking_test``: the module docstring's walking test inside the objective.
    ``start_up_grade``: runs that end before the window rank by how long they stood (off by
    default: the objective of the settings files written before it, which record no such key).
    ``walking_test_grade``: every walking-test condition run, a failed one credited by how far it got
    (`condition_credit`; off by default, as ``start_up_grade``). ``kinematic_weight`` (J kg⁻¹ m⁻¹
    per degree) and ``kinematic_pattern`` (a gait-pattern CSV; default Winter's): the module
    docstring's kinematic term, off at 0."""
    from pipeline.morphology import load_morphology
    from pipeline.robustness import conditions
    from pipeline.simulate import SimulationSettings, Simulator

    sim_settings = SimulationSettings.from_dict(settings)
    morphology = load_morphology(morphology_dir)
    runs = conditions(sim_settings, cheapest_first=True) if walking_test else [("search step", sim_settings)]
    simulators = [(label, Simulator(morphology, condition)) for label, condition in runs]
    for _, simulator in simulators:
        simulator.run(np.zeros(35))  # warm up (compiles and caches the solver path)
    mass = morphology.total_mass_kg * sim_settings.model.mass_scale
    if kinematic_weight < 0:
        raise ValueError(f"kinematic_weight: expected a number >= 0 (J/kg/m per degree), found {kinematic_weight!r}")
    pattern = None
    if kinematic_weight > 0:
        from pipeline.gait_pattern import DEFAULT_GAIT_PATTERN, load_gait_pattern
        pattern = load_gait_pattern(kinematic_pattern or DEFAULT_GAIT_PATTERN)

    def fitness(genome, controller=None) -> CostAtSpeed:
        label, reference = simulators[0]
        run = reference.run(genome, record=pattern is not None, window_start_s=window_start_s, controller=controller)
        evaluation, samples = run if pattern is not None else (run, None)
        verdict = cost_at_speed(window_from_evaluation(evaluation), target_speed_m_per_s, mass,
                                evaluation.reached_energy_limit, speed_tolerance,
                                start_up_survived(evaluation, window_start_s) if start_up_grade else 1.0)
        if walking_test:
            verdict = with_walking_test(verdict, *_walking_test_passed(simulators, label, evaluation, genome,
                                                                      controller, run_rest=verdict.feasible,
                                                                      graded=walking_test_grade))
        if pattern is None or not verdict.feasible:
            return verdict
        return with_kinematic_term(verdict, pattern_rms_deg(reference, samples, mass, window_start_s, pattern),
                                   kinematic_weight)

    return fitness


def _walking_test_passed(simulators, label, evaluation, genome, controller, run_rest: bool,
                         graded: bool = False) -> tuple[float, int]:
    """(conditions passed, conditions) of the walking test, cheapest first, stopping at the first
    failure; only the reference's own watch past the limit unless ``run_rest``. ``graded``: every
    condition run and the sum of their `condition_credit` parts returned instead."""
    from pipeline.robustness import condition_holds, condition_outcome

    reference = condition_outcome(label, simulators[0][1], evaluation)
    if graded:
        credit = condition_credit(reference, reference, is_reference=True)
        for other_label, simulator in simulators[1:] if run_rest else ():
            outcome = condition_outcome(other_label, simulator, simulator.run(genome, controller=controller))
            credit += condition_credit(outcome, reference, is_reference=False)
        return credit, len(simulators)
    passed = 0
    if condition_holds(reference, reference):
        passed = 1
        for other_label, simulator in simulators[1:] if run_rest else ():
            outcome = condition_outcome(other_label, simulator, simulator.run(genome, controller=controller))
            if not condition_holds(outcome, reference):
                break
            passed += 1
    return passed, len(simulators)


def _resolved_settings(settings: dict | None) -> dict:
    from pipeline.simulate import resolved_settings

    return resolved_settings(settings)


make_cost_at_speed_fitness.resolved_settings = _resolved_settings
