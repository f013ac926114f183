"""The speed-constrained search objective (pipeline/cost_at_speed.py): known windows give known
costs and constraint values; the ranking is feasibility first; the simulator marks the window."""
from pathlib import Path

import numpy as np
import pytest

from pipeline import cost_at_speed as cas
from trajectory_factory import synthetic_trajectory

MASS = 68.04
HUMAN = Path(__file__).resolve().parents[1] / "morphologies" / "human"


def synthetic_window(speed=1.0, power=200.0):
    # start-up ends at 0.6 s; 2.6 s and 8.6 s are whole strides after it, where the ripples vanish
    traj = synthetic_trajectory(speed_m_per_s=speed, metabolic_power_W=power, duration_s=8.6, body_mass_kg=MASS)
    return cas.window_from_trajectory(traj, 2.6)


def test_a_window_at_a_known_speed_and_power_gives_the_known_cost_and_no_violation():
    window = synthetic_window(speed=1.0, power=200.0)
    assert window.speed_m_per_s == pytest.approx(1.0, abs=1e-9)
    result = cas.cost_at_speed(window, 1.0, MASS, reached_energy_limit=True)
    # 200 W at 1 m/s for 68.04 kg: 200 / 68.04 = 2.9394 J/kg/m, muscle-only gross
    assert result.cost_J_per_kg_m == pytest.approx(2.9394, abs=1e-4)
    assert result.feasible and result.violation == 0.0 and result.speed_error == pytest.approx(0.0, abs=1e-9)
    assert result.distance_m == pytest.approx(2 + 1 / (1 + 200 / 68.04))
    assert result.window_s == pytest.approx(6.0) and "muscle-only" in result.cost_basis


def test_speed_off_target_is_a_violation_beyond_the_tolerance():
    window = synthetic_window(speed=1.0, power=200.0)
    # target 1.2 m/s: error 1/1.2 − 1 = −0.1667, violation 0.1667 − 0.05 = 0.1167
    result = cas.cost_at_speed(window, 1.2, MASS, reached_energy_limit=True)
    assert not result.feasible and result.speed_error == pytest.approx(-1 / 6)
    assert result.violation == pytest.approx(1 / 6 - 0.05)
    assert result.distance_m == pytest.approx(1 / (1 + 1 / 6 - 0.05))
    # within ±5 %: 1.04 m/s target is feasible, 1.06 is not
    assert cas.cost_at_speed(window, 1.04, MASS, True).feasible
    assert not cas.cost_at_speed(window, 1.06, MASS, True).feasible


def test_a_fall_or_a_missing_window_is_infeasible():
    window = synthetic_window()
    fell = cas.cost_at_speed(window, 1.0, MASS, reached_energy_limit=False)
    assert not fell.feasible and fell.violation == pytest.approx(1.0) and fell.distance_m == pytest.approx(0.5)
    none = cas.cost_at_speed(None, 1.0, MASS, reached_energy_limit=False)
    assert none.violation == pytest.approx(2.0) and none.speed_m_per_s is None
    with pytest.raises(ValueError):
        cas.cost_at_speed(window, 0.0, MASS, True)


def test_runs_that_fall_before_the_window_rank_by_how_long_they_stood():
    # without the grade every such run scored 1 / 3 and CMA-ES stopped on the flat fitness
    early = cas.cost_at_speed(None, 1.0, MASS, reached_energy_limit=False, survived_fraction=0.2)
    late = cas.cost_at_speed(None, 1.0, MASS, reached_energy_limit=False, survived_fraction=0.9)
    assert early.violation == pytest.approx(2.8) and late.violation == pytest.approx(2.1)
    assert early.distance_m < late.distance_m < 1 / 3 + 1e-12
    reached = cas.cost_at_speed(synthetic_window(), 1.0, MASS, reached_energy_limit=False)  # fell in the window
    assert late.distance_m < reached.distance_m
    with pytest.raises(ValueError):
        cas.cost_at_speed(None, 1.0, MASS, False, survived_fraction=1.5)


def test_the_start_up_survived_is_the_run_time_over_the_window_start():
    class Run:
        simulated_time_s = 1.2
    assert cas.start_up_survived(Run(), 3.0) == pytest.approx(0.4)
    Run.simulated_time_s = 7.0
    assert cas.start_up_survived(Run(), 3.0) == 1.0


def test_ranking_is_feasibility_first_then_cost_then_violation():
    cheap_but_slow = cas.cost_at_speed(synthetic_window(speed=0.8, power=50.0), 1.0, MASS, True)
    dear_but_on_speed = cas.cost_at_speed(synthetic_window(speed=1.0, power=600.0), 1.0, MASS, True)
    cheaper_on_speed = cas.cost_at_speed(synthetic_window(speed=1.0, power=300.0), 1.0, MASS, True)
    closer = cas.cost_at_speed(synthetic_window(speed=0.9, power=600.0), 1.0, MASS, True)
    assert cheaper_on_speed.distance_m > dear_but_on_speed.distance_m > closer.distance_m > cheap_but_slow.distance_m
    assert all(r.distance_m > 0 for r in (cheap_but_slow, closer))


def test_froude_matched_speed():
    # the human at 1.3 m/s with a 0.875 m leg: Fr = 1.69 / (9.81 × 0.875) = 0.1969; A.L. 288-1 (0.525 m)
    fr = 1.3 ** 2 / (9.81 * 0.875)
    assert cas.speed_at_froude(fr, 0.875) == pytest.approx(1.3)
    assert cas.speed_at_froude(fr, 0.525) == pytest.approx(1.3 * (0.525 / 0.875) ** 0.5)


def test_simulator_marks_the_window_start_and_the_factory_scores_a_real_walk():
    from pipeline.controller import load_genome
    from pipeline.simulate import SimulationSettings, Simulator, genome_settings

    best = HUMAN / "genomes" / "best.json"
    settings = {**genome_settings(best), "energy_limit_J": 500.0}
    sim = Simulator(HUMAN, SimulationSettings.from_dict(settings))
    genome = load_genome(best)
    plain = sim.run(genome)
    marked = sim.run(genome, window_start_s=1.5)
    assert plain.window_start_s is None and marked.distance_m == plain.distance_m  # marking changes nothing
    assert 1.5 <= marked.window_start_s < 1.5 + 0.0021 and 0 < marked.window_start_hip_x_m < marked.distance_m
    assert 0 < marked.window_start_energy_J < marked.metabolic_energy_J == pytest.approx(500.0)
    window = cas.window_from_evaluation(marked)
    assert window.end_s == marked.simulated_time_s and window.end_hip_x_m == marked.distance_m
    fitness = cas.make_cost_at_speed_fitness(str(HUMAN), window.speed_m_per_s, settings, window_start_s=1.5)
    scored = fitness(genome)
    mass = sim.morphology.total_mass_kg
    assert scored.feasible and scored.speed_m_per_s == pytest.approx(window.speed_m_per_s)
    expected = (marked.metabolic_energy_J - marked.window_start_energy_J) / (
        mass * (marked.distance_m - marked.window_start_hip_x_m))
    assert scored.cost_J_per_kg_m == pytest.approx(expected)
    assert sim.run(genome, window_start_s=100.0).window_start_s is None  # the run ended first


def test_walking_test_ranks_between_the_speed_and_a_pass():
    on_speed = cas.cost_at_speed(synthetic_window(speed=1.0, power=300.0), 1.0, MASS, True)
    off_speed = cas.cost_at_speed(synthetic_window(speed=0.9, power=300.0), 1.0, MASS, True)
    passes = cas.with_walking_test(on_speed, 4, 4)
    three = cas.with_walking_test(on_speed, 3, 4)
    one = cas.with_walking_test(on_speed, 1, 4)
    missed = cas.with_walking_test(off_speed, 1, 4)
    assert passes.feasible and passes.distance_m == on_speed.distance_m and passes.violation == 0
    assert not three.feasible and three.violation == pytest.approx(0.5 * 1 / 4)
    assert one.violation == pytest.approx(0.5 * 3 / 4)
    assert missed.violation == pytest.approx(off_speed.violation + 0.5)
    scores = [passes.distance_m, three.distance_m, one.distance_m, missed.distance_m]
    assert scores == sorted(scores, reverse=True) and len(set(scores)) == 4
    with pytest.raises(ValueError):
        cas.with_walking_test(on_speed, 5, 4)


def test_graded_walking_test_credits_a_failed_condition_by_how_far_it_got():
    from pipeline.gait import RobustnessCondition

    def run(distance, upright, reached=True, label="search step"):
        return RobustnessCondition(label, 0.002, 1.0, distance, upright, reached)

    reference = run(20.0, 2.5)
    assert cas.condition_credit(reference, reference, is_reference=True) == 1.0
    assert cas.condition_credit(run(20.0, 1.0), run(20.0, 1.0), is_reference=True) == pytest.approx(0.9 * 0.5)
    assert cas.condition_credit(run(8.0, 0.0, reached=False), run(8.0, 0.0, reached=False), True) == 0.0
    # another condition that fell at 5 m of the reference's 20 m: 0.9 x 5 / 20; one within 10 %: a pass
    assert cas.condition_credit(run(5.0, 0.0, False, "mass x1.05"), reference, False) == pytest.approx(0.225)
    assert cas.condition_credit(run(19.0, 2.5, True, "mass x0.95"), reference, False) == 1.0
    on_speed = cas.cost_at_speed(synthetic_window(speed=1.0, power=300.0), 1.0, MASS, True)
    nearer = cas.with_walking_test(on_speed, 1.0 + 0.9 + 0.9 * 0.9 + 0.225, 4)
    further = cas.with_walking_test(on_speed, 1.0 + 0.225 * 3, 4)
    assert not nearer.feasible and nearer.violation == pytest.approx(0.5 * (4 - 2.935) / 4)
    assert nearer.distance_m > further.distance_m > cas.with_walking_test(on_speed, 1, 4).distance_m


def test_walking_test_inside_the_objective_runs_the_four_conditions():
    from pipeline.controller import load_genome
    from pipeline.robustness import walking_test
    from pipeline.simulate import SimulationSettings, genome_settings

    best = HUMAN / "genomes" / "best.json"
    settings = genome_settings(best)
    genome = load_genome(best)
    verdict = walking_test(HUMAN, genome, SimulationSettings.from_dict(settings))
    assert verdict.passes  # the shipped gait passes: so must the objective's own test
    plain = cas.make_cost_at_speed_fitness(str(HUMAN), 0.72, settings)(genome)
    fitness = cas.make_cost_at_speed_fitness(str(HUMAN), plain.speed_m_per_s, settings, walking_test=True)
    scored = fitness(genome)
    assert scored.feasible and (scored.walking_test_passed, scored.walking_test_run) == (4, 4)
    assert scored.cost_J_per_kg_m == pytest.approx(plain.cost_J_per_kg_m)  # the watch past the limit changes nothing
    fallen = fitness(genome * 0.0)  # no controller: it falls at the reference
    assert not fallen.feasible and fallen.walking_test_passed == 0 and fallen.violation > 1.5
    graded = cas.make_cost_at_speed_fitness(str(HUMAN), plain.speed_m_per_s, settings, walking_test=True,
                                            walking_test_grade=True)
    assert graded(genome) == scored  # a gait that passes every condition scores the same graded


def test_with_the_start_up_grade_a_fall_before_the_window_scores_by_the_time_it_stood():
    from pipeline.controller import load_genome
    from pipeline.simulate import SimulationSettings, Simulator, genome_settings
    from pipeline.morphology import load_morphology

    best = HUMAN / "genomes" / "best.json"
    settings = genome_settings(best)
    limp = load_genome(best) * 0.0  # no muscle drive: the body folds within the start-up
    fell = Simulator(load_morphology(HUMAN), SimulationSettings.from_dict(settings)).run(limp)
    assert not fell.reached_energy_limit and 0.0 < fell.simulated_time_s < 3.0
    flat = cas.make_cost_at_speed_fitness(str(HUMAN), 1.0, settings, window_start_s=3.0)(limp)
    graded = cas.make_cost_at_speed_fitness(str(HUMAN), 1.0, settings, window_start_s=3.0,
                                            start_up_grade=True)(limp)
    assert flat.violation == pytest.approx(2.0)
    assert graded.violation == pytest.approx(3.0 - fell.simulated_time_s / 3.0)


def test_the_shipped_human_gait_at_1_3_m_per_s_holds_its_speed_and_walks():
    """``morphologies/human/genomes/walk_1.3.json`` (issue 15: a human gait at 1.2-1.4 m/s; since
    session 13 the muscle-tendon model's, issue 22) and the rigid model's that it was
    (``walk_1.3_rigid_2003.json``) replay with the settings they record (6000 J): over the window
    from 3 s the mean speed is within 5 % of 1.3 m/s, and each passes the walking test inside the
    objective (four conditions)."""
    from pipeline.controller import load_genome
    from pipeline.simulate import genome_settings

    for name, model in (("walk_1.3.json", "muscle_tendon"), ("walk_1.3_rigid_2003.json", "rigid_2003")):
        shipped = HUMAN / "genomes" / name
        settings = genome_settings(shipped)
        assert settings["energy_limit_J_per_kg"] == pytest.approx(88.18)
        assert settings.get("model", {}).get("muscle_model", "rigid_2003") == model
        scored = cas.make_cost_at_speed_fitness(str(HUMAN), 1.3, settings, window_start_s=3.0,
                                                walking_test=True)(load_genome(shipped))
        assert scored.feasible and (scored.walking_test_passed, scored.walking_test_run) == (4, 4)
        assert 1.2 <= scored.speed_m_per_s <= 1.4 and abs(scored.speed_error) <= 0.05
        assert 2.0 < scored.cost_J_per_kg_m < 10.0  # muscle-only gross; the value itself is reported, not pinned


def test_the_kinematic_term_lowers_a_feasible_score_by_the_pattern_distance_only():
    """The start-finding kinematic term (module docstring): score 2 + 1/(1 + C + w R) when feasible,
    the cost left as it is; an infeasible verdict untouched."""
    window = synthetic_window(speed=1.0, power=200.0)
    feasible = cas.cost_at_speed(window, 1.0, MASS, reached_energy_limit=True)
    judged = cas.with_kinematic_term(feasible, 12.0, 0.1)
    assert judged.distance_m == pytest.approx(2 + 1 / (1 + 200 / 68.04 + 1.2))
    assert judged.cost_J_per_kg_m == feasible.cost_J_per_kg_m and judged.kinematic_rms_deg == 12.0
    assert 2 < judged.distance_m < feasible.distance_m
    fell = cas.cost_at_speed(window, 1.0, MASS, reached_energy_limit=False)
    assert cas.with_kinematic_term(fell, 12.0, 0.1) == fell
    assert cas.with_kinematic_term(feasible, 12.0, 0.0) == feasible


def test_the_kinematic_term_measures_the_shipped_gait_as_the_human_speeds_judge_does():
    """On the shipped 1.3 m/s reflex gait R is the mean of the hip, knee and ankle RMS that
    `human-speeds` reported for its replay (reports/human_muscle_tendon/human_speeds.csv)."""
    import csv

    from pipeline.controller import load_genome
    from pipeline.simulate import genome_settings

    shipped = HUMAN / "genomes" / "speed_1.3.json"
    row = next(r for r in csv.DictReader(open(HUMAN.parents[1] / "reports" / "human_muscle_tendon" / "human_speeds.csv"))
               if float(r["target_speed_m_per_s"]) == 1.3)
    reported = np.mean([float(row[f"rms_{joint}_deg"]) for joint in ("hip", "knee", "ankle")])
    settings = genome_settings(shipped)
    plain = cas.make_cost_at_speed_fitness(str(HUMAN), 1.3, settings, window_start_s=3.0)(load_genome(shipped))
    judged = cas.make_cost_at_speed_fitness(str(HUMAN), 1.3, settings, window_start_s=3.0,
                                            kinematic_weight=0.1)(load_genome(shipped))
    assert plain.feasible and judged.kinematic_rms_deg == pytest.approx(reported, abs=0.01)
    assert judged.cost_J_per_kg_m == plain.cost_J_per_kg_m
    assert judged.distance_m == pytest.approx(2 + 1 / (1 + plain.cost_J_per_kg_m + 0.1 * reported), abs=1e-4)
    with pytest.raises(ValueError, match="kinematic_weight"):
        cas.make_cost_at_speed_fitness(str(HUMAN), 1.3, settings, kinematic_weight=-1.0)
