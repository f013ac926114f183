"""pipeline.human_speeds: the human's gaits at prescribed speeds against issue 22's "done when".

The arithmetic is checked on hand-built inputs with hand-computed answers; one end-to-end run
replays the shipped `reflex_gh2010.json` (it falls near 1.2 s), the edge where no window exists.
"""
import csv
import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline import human_speeds as hs
from pipeline.cli import main
from pipeline.errors import UserError
from pipeline.metabolism import NetCostRelation

ROOT = Path(__file__).resolve().parents[1]
HUMAN = ROOT / "morphologies" / "human"
GH2010 = ROOT / "morphologies" / "human" / "genomes" / "reflex_gh2010.json"
RELATION = NetCostRelation((1.0, 2.0), (2.0, 3.0), "measured", "test", "hand-built")


# ---------------------------------------------------------------------------------------
# The window's cost on a synthetic trajectory


def _trajectory(end_s=10.0):
    """Hip at 1.25 m/s after a start-up; driving energy 350 W, the other model 280 W, Umberger's
    parts 210 + 105 + 35 W, each with a start-up offset: from 3 s to 10 s, 8.75 m and 2450 J."""
    t = np.round(np.arange(0.0, end_s + 1e-9, 0.01), 10)
    x = np.where(t < 2.0, 0.2 * t ** 2, 1.25 * t - 1.7)
    return pd.DataFrame({"time_s": t, "hat_x_m": x, "metabolic_energy_J": 350.0 * t + 900.0,
                         "muscle_energy_other_model_J": 280.0 * t + 500.0,
                         "muscle_energy_maintenance_J": 210.0 * t + 40.0,
                         "muscle_energy_shortening_J": 105.0 * t, "muscle_energy_work_J": 35.0 * t - 10.0})


def test_window_cost_is_the_energy_over_mass_and_distance_from_3_s_to_the_end():
    # 70 kg: 2450 J / (70 kg × 8.75 m) = 4.0 J/kg/m; 1960 / 612.5 = 3.2; parts 1470, 735, 245 J
    out = hs.window_costs(_trajectory(), 70.0, 1.3, True, "umberger2003")
    assert out["start_s"] == 3.0 and out["end_s"] == pytest.approx(10.0)
    assert out["speed_m_per_s"] == pytest.approx(1.25)
    assert out["speed_error"] == pytest.approx(1.25 / 1.3 - 1)
    assert out["umberger"] == pytest.approx(4.0) and out["minetti_alexander"] == pytest.approx(3.2)
    assert (out["activation_maintenance"], out["shortening"], out["work"]) == pytest.approx((2.4, 1.2, 0.4))
    assert out["score"] == pytest.approx(2.0 + 1.0 / (1.0 + 4.0))  # the objective's feasible score


def test_under_minetti_alexander_the_driving_column_is_theirs_and_the_other_umbergers():
    out = hs.window_costs(_trajectory(), 70.0, 1.3, True, "minetti_alexander")
    assert out["minetti_alexander"] == pytest.approx(4.0) and out["umberger"] == pytest.approx(3.2)


def test_a_run_shorter_than_the_window_start_has_no_window():
    assert hs.window_costs(_trajectory(end_s=2.5), 70.0, 1.3, False, "umberger2003") is None


# ---------------------------------------------------------------------------------------
# The measured net and the ratio


def test_measured_net_is_linear_between_rows_and_the_ratio_is_model_over_it():
    net, ratio = hs.measured_net(1.5, 5.0, RELATION)  # 2.5 J/kg/m halfway
    assert net == pytest.approx(2.5) and ratio == pytest.approx(2.0)
    assert hs.measured_net(2.5, 5.0, RELATION) == (None, None)  # outside the rows: never extrapolated
    assert hs.measured_net(1.25, None, RELATION) == (pytest.approx(2.25), None)


# ---------------------------------------------------------------------------------------
# The verdicts on hand-built rows

BASE = hs.SpeedRow(
    target_speed_m_per_s=1.0, gait_file="speed_1.0.json", run_dir="r", muscle_model="muscle_tendon",
    energetics="umberger2003", stop_reason="energy_limit", run_end_s=10.0, window_start_s=3.0, window_end_s=10.0,
    speed_m_per_s=1.0, speed_error_percent=0.0, cost_umberger_J_per_kg_m=3.0, cost_minetti_alexander_J_per_kg_m=2.5,
    cost_activation_maintenance_J_per_kg_m=None, cost_shortening_J_per_kg_m=None, cost_work_J_per_kg_m=None,
    measured_net_J_per_kg_m=2.0, ratio_model_to_measured=1.5, stride_frequency_Hz=0.9, duty_factor=0.6, n_strides=5,
    plantarflexion_late_stance_deg=15.0, knee_flexion_early_stance_deg=15.0, rms_hip_deg=5.0, rms_knee_deg=5.0,
    rms_ankle_deg=5.0, walking_test=hs.PASSED_IN_SEARCH, search_fitness=2.25, search_cost_J_per_kg_m=3.0,
    replayed_score=2.25, replay_matches_search=True, searched_on_this_body=True, cost_basis=hs.COST_BASIS)


def _grid(costs, ratios=None):
    ratios = ratios or [1.2] * len(costs)
    return [replace(BASE, target_speed_m_per_s=v, cost_umberger_J_per_kg_m=c, ratio_model_to_measured=q)
            for v, c, q in zip(hs.GRID_SPEEDS_M_PER_S, costs, ratios)]


def _check(checks, start):
    return next(c for c in checks if c.name.startswith(start))


def test_u_shape_passes_when_the_cheapest_speed_is_in_1_0_to_1_4_and_fails_outside():
    good = hs.u_shape_check(_grid([4.0, 3.5, 3.1, 3.0, 3.2, 3.9]))
    assert good.passes and good.value == 1.2
    assert hs.u_shape_check(_grid([4.0, 3.5, 3.1, 3.0, 2.9, 3.9])).passes  # 1.4: the edge is inside
    falling = hs.u_shape_check(_grid([2.0, 3.5, 3.1, 3.0, 3.2, 3.9]))
    assert not falling.passes and falling.value == 0.6


def test_u_shape_fails_with_missing_when_a_speed_has_no_gait_or_no_cost():
    rows = _grid([4.0, 3.5, 3.1, 3.0, 3.2, 3.9])
    missing = hs.u_shape_check(rows[1:])
    assert not missing.passes and "missing 0.6 m/s" in missing.measured
    uncosted = hs.u_shape_check([replace(rows[0], cost_umberger_J_per_kg_m=None)] + rows[1:])
    assert not uncosted.passes and "no cost at 0.6 m/s" in uncosted.measured


def test_ratio_checks_judge_every_gait_from_0_8_to_1_5_within_a_factor_1_5_and_the_15_percent_goal():
    rows = _grid([3.0] * 6, [9.0, 1.4, 0.7, 1.1, 1.45, 9.0])  # 0.6 and 1.6 m/s are outside the range
    within, goal = hs.ratio_checks(rows)
    assert within.passes and not goal.passes
    assert "0.8 m/s 1.40×" in within.measured and "1.0 m/s 0.70×" in within.measured
    assert "1.4 m/s +45 %" in goal.measured and "0.6 m/s" not in goal.measured
    assert within.value == pytest.approx(1.45)  # the worst point, by factor
    close = hs.ratio_checks(_grid([3.0] * 6, [1.0, 1.1, 0.9, 1.15, 0.87, 1.0]))
    assert all(c.passes for c in close)


def test_ratio_checks_fail_beyond_a_factor_1_5_either_way_or_with_a_speed_missing():
    assert not hs.ratio_checks(_grid([3.0] * 6, [1.0, 1.51, 1.0, 1.0, 1.0, 1.0]))[0].passes
    assert not hs.ratio_checks(_grid([3.0] * 6, [1.0, 1.0, 0.66, 1.0, 1.0, 1.0]))[0].passes
    rows = [r for r in _grid([3.0] * 6, [1.0] * 6) if r.target_speed_m_per_s != 1.2]
    within, goal = hs.ratio_checks(rows)
    assert not within.passes and not goal.passes and "1.2 m/s missing" in within.measured
    walk = replace(BASE, target_speed_m_per_s=1.3, ratio_model_to_measured=None, note="no window: fell")
    within = hs.ratio_checks(_grid([3.0] * 6, [1.0] * 6) + [walk])[0]  # 1.3 m/s is in the range too
    assert not within.passes and "1.3 m/s none (no window: fell)" in within.measured


def _walk(**changes):
    return hs.walk_checks([replace(BASE, target_speed_m_per_s=1.3, **changes)])


def test_the_1_3_gait_checks_at_their_thresholds():
    assert all(c.passes for c in _walk(speed_error_percent=-5.0, plantarflexion_late_stance_deg=10.0,
                                       knee_flexion_early_stance_deg=8.0, rms_hip_deg=10.0))
    assert _check(_walk(knee_flexion_early_stance_deg=25.0), "1.3 m/s gait: knee").passes
    for change, name in ((dict(speed_error_percent=5.1), "1.3 m/s gait holds"),
                         (dict(plantarflexion_late_stance_deg=9.9), "1.3 m/s gait: ≥ 10°"),
                         (dict(knee_flexion_early_stance_deg=7.9), "1.3 m/s gait: knee"),
                         (dict(knee_flexion_early_stance_deg=25.1), "1.3 m/s gait: knee"),
                         (dict(rms_ankle_deg=10.1), "1.3 m/s gait: ankle"),
                         (dict(rms_knee_deg=None), "1.3 m/s gait: knee within")):
        checks = _walk(**change)
        assert not _check(checks, name).passes, change
        assert sum(not c.passes for c in checks) == 1, change


def test_the_walking_test_passes_only_if_passed_in_search_and_the_replay_walks_as_searched():
    name = "1.3 m/s gait passes the walking test"
    assert _check(_walk(), name).passes
    assert not _check(_walk(walking_test="not recorded"), name).passes
    fell = _check(_walk(stop_reason="fall", run_end_s=1.6), name)
    assert not fell.passes and "the replay stops at 1.60 s (fall)" in fell.measured
    assert not _check(_walk(replay_matches_search=False), name).passes
    assert not _check(_walk(searched_on_this_body=False), name).passes
    assert _check(_walk(searched_on_this_body=None), name).passes  # not recorded: not held against it


def test_without_a_1_3_gait_every_one_of_its_checks_fails_missing():
    checks = hs.walk_checks(_grid([3.0] * 6))
    assert len(checks) == 7 and not any(c.passes for c in checks)
    assert all(c.measured.startswith("missing") for c in checks)


def test_a_rigid_2003_gait_fails_the_new_model_check():
    rigid = replace(BASE, muscle_model="rigid_2003", energetics="minetti_alexander")
    assert hs.new_model_check([BASE]).passes and not hs.new_model_check([BASE, rigid]).passes
    assert hs.cost_basis("muscle_tendon", "umberger2003") == hs.COST_BASIS
    assert "no Umberger cost" in hs.cost_basis("rigid_2003", "minetti_alexander")


def test_gaits_on_different_activation_floors_or_muscle_masses_fail_the_one_basis_check():
    """A curve across speeds compares like with like: each row's cost basis names its floor and
    muscle-mass basis where they are not the defaults, and rows on two bases fail the check."""
    floor = hs.cost_basis("muscle_tendon", "umberger2003", 0.001)
    masses = hs.cost_basis("muscle_tendon", "umberger2003", 0.01, "muscle_force")
    assert "activation floor 0.001" in floor and "muscle_force" in masses and "floor" not in masses
    light = replace(BASE, cost_basis=masses)
    assert hs.new_model_check([light, replace(light, target_speed_m_per_s=1.0)]).passes
    check = hs.new_model_check([BASE, light])
    assert not check.passes and "2 cost bases" in check.measured
    assert hs.rows_cost_basis([light]) == masses


# ---------------------------------------------------------------------------------------
# What the gait files record, and finding them


def _gait_file(path, fitness, target=1.3, walking_test=True, direct=False):
    kwargs = {"target_speed_m_per_s": target, "walking_test": walking_test}
    evaluator = ({"factory": hs.COST_AT_SPEED, "kwargs": kwargs} if direct else
                 {"factory": "pipeline.encoding:make_fitness",
                  "kwargs": {"objective": hs.COST_AT_SPEED, "objective_kwargs": kwargs}})
    path.write_text(json.dumps({"genome": [0.0] * 35, "fitness_m": fitness, "settings": {"evaluator": evaluator}}))
    return path


def test_the_walking_test_and_cost_are_read_from_the_searchs_score(tmp_path):
    passed = hs.search_record(_gait_file(tmp_path / "a.json", 2.25))
    assert passed.walking_test == hs.PASSED_IN_SEARCH and passed.search_cost_J_per_kg_m == pytest.approx(3.0)
    direct = hs.search_record(_gait_file(tmp_path / "b.json", 2.25, direct=True))
    assert direct.target_speed_m_per_s == 1.3 and direct.walking_test == hs.PASSED_IN_SEARCH
    assert hs.search_record(_gait_file(tmp_path / "c.json", 0.8)).walking_test.startswith("not passed")
    assert hs.search_record(_gait_file(tmp_path / "d.json", 2.25, walking_test=False)).walking_test == "not recorded"
    assert hs.search_record(GH2010).walking_test == "not recorded"


def test_a_replay_matches_the_search_when_its_cost_is_within_1_percent():
    record = hs.SearchRecord(2.25, 1.3, True)  # C = 3
    assert hs.replay_matches(record, 2.0 + 1.0 / (1.0 + 3.02))
    assert not hs.replay_matches(record, 2.0 + 1.0 / (1.0 + 3.05))
    assert not hs.replay_matches(record, 0.5) and not hs.replay_matches(record, None)
    assert hs.replay_matches(hs.SearchRecord(None, None, None), 2.2) is None


def test_find_gaits_takes_speed_files_and_walk_1_3_unless_a_speed_1_3_is_given(tmp_path):
    for name in ("speed_0.6.json", "speed_1.0.json", "walk_1.3.json", "notes.json"):
        (tmp_path / name).write_text("{}")
    assert {v: p.name for v, p in hs.find_gaits(tmp_path).items()} == {
        0.6: "speed_0.6.json", 1.0: "speed_1.0.json", 1.3: "walk_1.3.json"}
    (tmp_path / "speed_1.3.json").write_text("{}")
    assert hs.find_gaits(tmp_path)[1.3].name == "speed_1.3.json"
    assert hs.missing_speeds(hs.find_gaits(tmp_path)) == [0.8, 1.2, 1.4, 1.6]
    (tmp_path / "speed_1.json").write_text("{}")
    with pytest.raises(UserError, match="one gait file per speed"):
        hs.find_gaits(tmp_path)


def test_find_gaits_names_the_folder_and_the_expected_names_when_there_is_none(tmp_path):
    (tmp_path / "walk_1.3.json").write_text("{}")
    with pytest.raises(UserError, match=r"expected gait files named speed_<v>.json \(speed_0.6.json.*speed_1.0.json"):
        hs.find_gaits(tmp_path)


def test_a_gait_searched_for_another_speed_is_refused_by_name(tmp_path):
    path = _gait_file(tmp_path / "speed_1.0.json", 2.25, target=1.3)
    with pytest.raises(UserError, match=r"speed_1.0.json: settings.evaluator: its search targeted 1.3 m/s, not the 1.0"):
        hs.check_gaits({1.0: path})


def test_the_csv_has_units_in_its_column_names_and_empty_cells_for_none():
    text = hs.rows_csv([replace(BASE, ratio_model_to_measured=None)])
    header, row = text.splitlines()
    columns = header.split(",")
    for name in ("speed_m_per_s", "cost_umberger_J_per_kg_m", "measured_net_J_per_kg_m", "stride_frequency_Hz",
                 "rms_hip_deg", "cost_basis"):
        assert name in columns
    values = dict(zip(columns, next(csv.reader([row]))))
    assert values["ratio_model_to_measured"] == "" and values["cost_basis"] == hs.COST_BASIS


# ---------------------------------------------------------------------------------------
# End to end: a shipped gait that falls before the window (the replay is simulate's)


def test_a_gait_that_falls_before_3_s_is_judged_no_window_not_a_crash(tmp_path, capsys):
    genomes = tmp_path / "genomes"
    genomes.mkdir()
    shutil.copy(GH2010, genomes / "speed_1.3.json")
    out = tmp_path / "out"
    assert main(["human-speeds", "--genomes", str(genomes), "--morphology", str(HUMAN), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "no window: the run ended at" in printed and "missing 0.6, 0.8, 1.0, 1.2, 1.4, 1.6 m/s" in printed
    row = json.loads((out / "human_speeds.json").read_text())["rows"][0]
    assert row["speed_m_per_s"] is None and row["ratio_model_to_measured"] is None and row["stop_reason"] == "fall"
    assert row["run_end_s"] < hs.WINDOW_START_S
    md = (out / "human_speeds.md").read_text()
    assert "**FAIL** U-shape" in md and "no window" in md
    assert (out / "cost_speed.png").is_file() and (out / "human_speeds.csv").is_file()
    assert main(["simulate", str(HUMAN), str(genomes / "speed_1.3.json"), "--out", str(tmp_path / "sim")]) == 0
    replayed = out / "runs" / "speed_1.3" / "trajectory.csv"
    assert replayed.read_bytes() == (tmp_path / "sim" / "trajectory.csv").read_bytes()


def test_the_command_names_the_folder_when_it_holds_no_speed_files(tmp_path, capsys):
    assert main(["human-speeds", "--genomes", str(tmp_path), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert str(tmp_path) in err and "speed_0.6.json" in err and "found no speed_<v>.json" in err


def test_a_gait_searched_on_another_body_says_so(tmp_path):
    from pipeline.optimise.checkpoint import hash_folder

    path = _gait_file(tmp_path / "speed_1.3.json", 2.25)
    data = json.loads(path.read_text())
    data["settings"]["evaluator"]["morphology_sha256"] = hash_folder(HUMAN)
    path.write_text(json.dumps(data))
    assert hs.body_note(hs.search_record(path), HUMAN) == "" and hs.same_body(hs.search_record(path), HUMAN)
    data["settings"]["evaluator"]["morphology_sha256"] = "0" * 64
    path.write_text(json.dumps(data))
    assert hs.body_note(hs.search_record(path), HUMAN).startswith("searched on another body: ")
    assert hs.same_body(hs.search_record(path), HUMAN) is False
    assert hs.body_note(hs.search_record(GH2010), HUMAN) == ""  # records no digest
    assert hs.same_body(hs.search_record(GH2010), HUMAN) is None


def test_the_cost_by_muscle_table_gives_each_groups_share_of_the_total():
    lines = hs.by_muscle_lines({"hip_flexor": {"cost_J_per_kg_m": 3.0, "mean_activation": 0.1, "peak_activation": 0.6},
                                "soleus": {"cost_J_per_kg_m": 1.0, "mean_activation": 0.2, "peak_activation": 1.0}})
    text = "\n".join(lines)
    assert "both legs summed: 4.00 J/kg/m" in text
    assert "| hip flexor | 3.00 | 75% | 0.100 | 0.60 |" in text
    assert "| soleus | 1.00 | 25% | 0.200 | 1.00 |" in text
    assert hs.by_muscle_lines({}) == []


def test_a_floor_0001_candidate_replays_with_its_floor_as_its_search_scored_it(tmp_path):
    """morphologies/human/genomes/floor_0.001/: the gait records minimum_activation 0.001, and the
    plain `simulate` command replays it to its search's score (within 1 %), passing the walking
    test in search; at GH's floor (0.01) the same genome is another gait."""
    gait = HUMAN / "genomes" / "floor_0.001" / "speed_1.2.json"
    data = json.loads(gait.read_text())
    assert data["settings"]["simulation"]["model"]["minimum_activation"] == 0.001
    assert main(["simulate", str(HUMAN), str(gait), "--out", str(tmp_path / "sim")]) == 0
    row = hs.judge_run(1.2, gait, tmp_path / "sim", RELATION)
    assert row.walking_test == "passed in search"
    assert row.replay_matches_search is True
    assert row.cost_umberger_J_per_kg_m == pytest.approx(row.search_cost_J_per_kg_m, rel=0.01)
    del data["settings"]["simulation"]["model"]["minimum_activation"]
    other = tmp_path / "speed_1.2.json"
    other.write_text(json.dumps(data))
    assert main(["simulate", str(HUMAN), str(other), "--out", str(tmp_path / "sim_0.01")]) == 0
    summary = json.loads((tmp_path / "sim_0.01" / "summary.json").read_text())
    replayed = json.loads((tmp_path / "sim" / "summary.json").read_text())
    assert summary["distance_m"] != pytest.approx(replayed["distance_m"], rel=1e-3)


def test_the_shipped_1_3_gait_replays_on_gh_s_muscle_masses_as_its_search_scored_it(tmp_path):
    """morphologies/human/genomes/speed_1.3.json records muscle_mass_basis muscle_force, and the plain
    `simulate` command replays it to its search's score (within 1 %), passing the walking test in
    search; its row's cost basis says so. On the default fibre-force masses the same genome makes
    the same strides (the energy is integrated in the same solve, so the runs agree to the solver's
    tolerance at first and part later) and pays more heat: 0.5-0.7x on GH's masses (the units' rho).
    """
    gait = HUMAN / "genomes" / "speed_1.3.json"
    data = json.loads(gait.read_text())
    assert data["settings"]["simulation"]["model"]["muscle_mass_basis"] == "muscle_force"
    assert main(["simulate", str(HUMAN), str(gait), "--out", str(tmp_path / "sim")]) == 0
    row = hs.judge_run(1.3, gait, tmp_path / "sim", RELATION)
    assert row.walking_test == "passed in search" and row.replay_matches_search is True
    assert row.cost_umberger_J_per_kg_m == pytest.approx(row.search_cost_J_per_kg_m, rel=0.01)
    assert "muscle_force" in row.cost_basis
    del data["settings"]["simulation"]["model"]["muscle_mass_basis"]
    other = tmp_path / "speed_1.3.json"
    other.write_text(json.dumps(data))
    assert main(["simulate", str(HUMAN), str(other), "--out", str(tmp_path / "fibre")]) == 0
    light = pd.read_csv(tmp_path / "sim" / "trajectory.csv")
    heavy = pd.read_csv(tmp_path / "fibre" / "trajectory.csv")
    i, j = (int(np.searchsorted(t["time_s"], 2.0)) for t in (light, heavy))  # rows within 2 ms of 2 s
    assert abs(light["time_s"].iloc[i] - heavy["time_s"].iloc[j]) < 0.002
    assert abs(light["hip_x_m"].iloc[i] - heavy["hip_x_m"].iloc[j]) < 0.01
    ratio = light["muscle_energy_maintenance_J"].iloc[i] / heavy["muscle_energy_maintenance_J"].iloc[j]
    assert 0.5 < ratio < 0.7
