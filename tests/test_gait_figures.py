"""pipeline/gait_figures.py against synthetic trajectories with hand-computed answers.

The synthetic walker: strides of T = 1 s, the right foot's load a half-sine of amplitude A body
weights over a stance of Ts = 0.6 s starting at each whole second (the left half a stride
later), heel and toe sharing it 40/60. A half-sine crosses the 2 % threshold δ = Ts/π ·
asin(0.02 / A) after it starts and before it ends, so the detected heel strikes are at k + δ
and the stance lasts Ts − 2δ.
"""
import ast
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline import gait_figures as gf

MASS_KG = 70.0
G = 9.81
T_S, STANCE_S, PEAK_BW, FORE_AFT_BW = 1.0, 0.6, 1.2, 0.2
DELTA_S = STANCE_S / math.pi * math.asin(0.02 / PEAK_BW)


def _half_sine(tau):
    """Load shape (0..1) at time ``tau`` (s) into the stride."""
    return np.where(tau < STANCE_S, np.sin(np.pi * np.clip(tau, 0, STANCE_S) / STANCE_S), 0.0)


def walker(duration_s=10.0, dt=0.001, bounce_at_s=None) -> pd.DataFrame:
    """The synthetic walker of the module docstring; ``bounce_at_s``: the right foot unloaded
    for 20 ms at that time (a heel bounce in stance)."""
    t = np.round(np.arange(0.0, duration_s + dt / 2, dt), 9)
    cols = {"time_s": t, "hip_x_m": 1.2 * t, "hat_x_m": 1.2 * t}
    weight = MASS_KG * G
    for side, lag in (("right", 0.0), ("left", 0.5)):
        tau = np.mod(t - lag, T_S)
        shape = np.where(t >= lag, _half_sine(tau), 0.0)
        if side == "right" and bounce_at_s is not None:
            shape = np.where(np.abs(t - bounce_at_s) < 0.01, 0.0, shape)
        fore = np.where(tau < STANCE_S, -np.sin(2 * np.pi * np.clip(tau, 0, STANCE_S) / STANCE_S), 0.0) * (t >= lag)
        for point, share in (("heel", 0.4), ("toe", 0.6)):
            cols[f"{side}_{point}_normal_force_N"] = share * PEAK_BW * weight * shape
            cols[f"{side}_{point}_friction_force_N"] = share * FORE_AFT_BW * weight * fore
    return pd.DataFrame(cols)


# ---------------------------------------------------------------------------------------
# strides and ground forces


def test_heel_strikes_are_threshold_crossings_after_3_s_and_stance_is_the_half_sine_above_it():
    strides = gf.heel_strikes(walker(), MASS_KG)
    assert strides.strikes_s == pytest.approx([k + DELTA_S for k in range(3, 10)], abs=2e-6)
    assert strides.n_strides == 6  # the stride begun at 9 s never ends in the record
    assert strides.stance_percent == pytest.approx([100 * (STANCE_S - 2 * DELTA_S) / T_S] * 6, abs=1e-3)
    assert strides.threshold_N == pytest.approx(0.02 * MASS_KG * G)


def test_a_heel_bounce_in_stance_does_not_start_a_stride():
    strides = gf.heel_strikes(walker(bounce_at_s=5.2), MASS_KG)
    assert strides.strikes_s == pytest.approx([k + DELTA_S for k in range(3, 10)], abs=2e-6)
    assert strides.stance_percent[2] == pytest.approx(100 * (STANCE_S - 2 * DELTA_S), abs=1e-3)


def test_ground_forces_are_the_half_sine_in_body_weights_with_known_peak_and_duty():
    forces = gf.stride_ground_forces(walker(), "right", MASS_KG)
    assert forces.vertical_bw.shape == (6, 101)
    tau = DELTA_S + forces.percent / 100 * T_S  # time into the synthetic stride
    expected = PEAK_BW * _half_sine(np.mod(tau, T_S))
    assert forces.vertical_bw.mean(axis=0) == pytest.approx(expected, abs=2e-3)
    assert forces.vertical_bw.std(axis=0) == pytest.approx(np.zeros(101), abs=1e-6)
    assert forces.peak_vertical_bw == pytest.approx([PEAK_BW] * 6, rel=2e-3)
    assert forces.duty_factor == pytest.approx([(STANCE_S - 2 * DELTA_S) / T_S] * 6, abs=1e-5)
    tau = np.mod(tau, T_S)
    fore = -FORE_AFT_BW * np.sin(2 * np.pi * np.clip(tau, 0, STANCE_S) / STANCE_S) * (tau < STANCE_S)
    assert forces.fore_aft_bw.mean(axis=0) == pytest.approx(fore, abs=2e-3)


def test_left_foot_strides_start_half_a_stride_later_and_the_start_time_picks_the_strides():
    forces = gf.stride_ground_forces(walker(), "left", MASS_KG, start_s=6.0)
    assert forces.strides.strikes_s == pytest.approx([k + 0.5 + DELTA_S for k in range(6, 10)], abs=2e-6)
    assert forces.n_strides == 3


def test_body_mass_comes_from_the_run_folders_summary(tmp_path):
    walker().to_csv(tmp_path / "trajectory.csv", index=False)
    (tmp_path / "summary.json").write_text(json.dumps({"body_mass_kg": MASS_KG,
                                                       "settings": {"model": {"energetics": "umberger2003"}}}))
    forces = gf.stride_ground_forces(tmp_path)
    assert forces.body_mass_kg == MASS_KG and forces.n_strides == 6
    assert gf.load_run(tmp_path).attrs == {"body_mass_kg": MASS_KG, "energetics": "umberger2003"}
    with pytest.raises(ValueError, match="positive body mass"):
        gf.stride_ground_forces(walker())


def test_plot_ground_forces_writes_a_png(tmp_path):
    paths = gf.plot_ground_forces(walker(), MASS_KG, tmp_path / "grf")
    assert paths[0].name == "grf.png" and paths[0].stat().st_size > 0 and paths[1].suffix == ".svg"


# ---------------------------------------------------------------------------------------
# muscle activations


def _with_activations(traj):
    """Soleus activation a_k sin²(π τ) in stride k (τ s into it), a_k = 0.3 in even strides,
    0.5 in odd; excitation the same; gluteus activation 0 with excitation 0.4 (a dead column)."""
    t = traj["time_s"].to_numpy()
    k = np.floor(t).astype(int)
    activation = np.where(k % 2 == 0, 0.3, 0.5) * np.sin(np.pi * (t - k)) ** 2
    return traj.assign(right_soleus_activation=activation, right_soleus_excitation=activation,
                       right_soleus_fibre_length_m=0.04, right_gluteus_activation=0.0, right_gluteus_excitation=0.4)


def test_activation_cycle_mean_and_sd_across_alternating_strides():
    cycle = gf.muscle_activation_cycle(_with_activations(walker()), MASS_KG)
    assert set(cycle.mean) == {"soleus", "gluteus"} and cycle.n_strides == 6
    shape = np.sin(np.pi * (DELTA_S + cycle.percent / 100)) ** 2
    assert cycle.mean["soleus"][1:-1] == pytest.approx(0.4 * shape[1:-1], abs=1e-5)  # 3 strides of each
    assert cycle.sd["soleus"][1:-1] == pytest.approx(0.1 * shape[1:-1], abs=1e-5)
    assert cycle.stance_end_percent == pytest.approx(100 * (STANCE_S - 2 * DELTA_S), abs=1e-3)
    assert cycle.notes == ("right_gluteus_activation is 0 throughout while right_gluteus_excitation is not "
                           "(max 0.40)",)


def test_a_rigid_model_run_gets_the_2003_muscles_and_a_muscle_tendon_run_the_units():
    rigid = walker().assign(right_hip_extensor_activation=0.2, right_ankle_flexor_activation=0.1)
    assert gf.muscle_groups(rigid) == ("hip_extensor", "hip_flexor", "knee_extensor", "knee_flexor",
                                       "ankle_extensor", "ankle_flexor")
    cycle = gf.muscle_activation_cycle(rigid, MASS_KG)
    assert list(cycle.mean) == ["hip_extensor", "ankle_flexor"]
    assert cycle.mean["hip_extensor"] == pytest.approx(np.full(101, 0.2))
    assert gf.muscle_groups(walker().assign(right_soleus_fibre_length_m=0.04)) == gf.MTU_GROUPS


def test_plot_muscle_activations_writes_a_png(tmp_path):
    paths = gf.plot_muscle_activations(_with_activations(walker()), tmp_path / "act", MASS_KG)
    assert paths[0].suffix == ".png" and paths[0].stat().st_size > 0


# ---------------------------------------------------------------------------------------
# cost by part


def _with_energy(traj):
    """Cumulative energies linear in time: parts 100, 50, 30 W; the driving total 190 W; the
    other model 150 W."""
    t = traj["time_s"].to_numpy()
    return traj.assign(muscle_energy_maintenance_J=100 * t, muscle_energy_shortening_J=50 * t,
                       muscle_energy_work_J=30 * t, metabolic_energy_J=190 * t, muscle_energy_other_model_J=150 * t)


def test_cost_split_is_the_window_energy_per_kg_per_metre():
    split = gf.cost_split(_with_energy(walker()), MASS_KG)  # 3 → 10 s: 7 s, 8.4 m
    per = 7.0 / (MASS_KG * 8.4)
    assert split["activation_maintenance"] == pytest.approx(100 * per)
    assert split["shortening"] == pytest.approx(50 * per)
    assert split["work"] == pytest.approx(30 * per)
    assert split["sum"] == pytest.approx(180 * per)
    assert split["total"] == pytest.approx(190 * per)
    assert split["other_model_total"] == pytest.approx(150 * per)
    assert split["unattributed"] == pytest.approx(10 * per)
    assert (split["start_s"], split["end_s"]) == pytest.approx((3.0, 10.0))
    assert split["distance_m"] == pytest.approx(8.4) and split["speed_m_per_s"] == pytest.approx(1.2)
    later = gf.cost_split(_with_energy(walker()), MASS_KG, start_s=5.0)
    assert later["total"] == pytest.approx(190 * 5.0 / (MASS_KG * 6.0))


def test_cost_split_of_a_rigid_model_run_has_only_the_total():
    split = gf.cost_split(walker().assign(metabolic_energy_J=lambda d: 190 * d["time_s"]), MASS_KG)
    assert math.isnan(split["activation_maintenance"]) and math.isnan(split["other_model_total"])
    assert split["total"] == pytest.approx(190 / (MASS_KG * 1.2))


def test_cost_by_muscle_integrates_each_group_over_the_window_both_legs_summed():
    """Right soleus 100 W and left soleus 60 W with activations 0.2 and 0.4, right vasti 40 W
    rising to a 0.9 activation peak, from 3 s to 10 s (7 s, 8.4 m): by hand, per kg per metre."""
    traj = walker()
    t = traj["time_s"].to_numpy()
    traj = traj.assign(right_soleus_power_W=100.0, right_soleus_activation=0.2,
                       left_soleus_power_W=60.0, left_soleus_activation=0.4,
                       right_vasti_power_W=40.0, right_vasti_activation=0.9 * t / t[-1],
                       metabolic_power_W=999.0)  # the run's total power column is not a muscle
    by = gf.cost_by_muscle(traj, MASS_KG)
    per = 7.0 / (MASS_KG * 8.4)
    assert list(by) == ["soleus", "vasti"]  # dearest first
    assert by["soleus"]["cost_J_per_kg_m"] == pytest.approx(160 * per)
    assert by["soleus"]["mean_activation"] == pytest.approx(0.3)
    assert by["soleus"]["peak_activation"] == pytest.approx(0.4)
    assert by["vasti"]["cost_J_per_kg_m"] == pytest.approx(40 * per)
    assert by["vasti"]["peak_activation"] == pytest.approx(0.9)
    assert gf.cost_by_muscle(walker(), MASS_KG) == {}  # no muscle-tendon units


def test_plot_cost_split_writes_a_png(tmp_path):
    traj = _with_energy(walker())
    traj.attrs["energetics"] = "umberger2003"
    paths = gf.plot_cost_split(traj, MASS_KG, tmp_path / "cost")
    assert paths[0].suffix == ".png" and paths[0].stat().st_size > 0


# ---------------------------------------------------------------------------------------
# stance landmarks


PLANTAR_PEAKS_DEG = [12.0, 18.0, 15.0, 4.0, 30.0, 16.0, 20.0, 11.0, 14.0, 13.0, 9.0]  # stride k = 0..10
KNEE_PEAKS_DEG = [10.0, 20.0, 14.0, 30.0, 12.0, 16.0, 22.0, 18.0, 11.0, 9.0, 8.0]


def _with_angles(traj):
    """Per stride k (τ s into it): ankle −2° plus a plantarflexion bump P_k sin(π(τ − 0.3)/0.3)
    over 0.3–0.6 s and a 40° spike at 0.62–0.64 s (after 60 % of the cycle, in the liftoff
    phase); knee K_k sin(π τ/0.25) over 0–0.25 s, 0 elsewhere; phases: early stance < 0.3 s,
    late stance < 0.5, liftoff < 0.65, swing < 0.9, landing."""
    t = traj["time_s"].to_numpy()
    k = np.floor(t).astype(int)
    tau = t - k
    bump = np.where((tau >= 0.3) & (tau <= 0.6), np.sin(np.pi * (tau - 0.3) / 0.3), 0.0)
    ankle = -2.0 + np.take(PLANTAR_PEAKS_DEG, k) * bump + np.where((tau >= 0.62) & (tau <= 0.64), 40.0, 0.0)
    knee = np.take(KNEE_PEAKS_DEG, k) * np.where(tau <= 0.25, np.sin(np.pi * tau / 0.25), 0.0)
    phase = np.select([tau < 0.3, tau < 0.5, tau < 0.65, tau < 0.9], ["early_stance", "late_stance", "liftoff",
                                                                       "swing"], "landing")
    return traj.assign(right_ankle_flexion_rad=np.radians(ankle), right_knee_flexion_rad=np.radians(knee),
                       right_phase=phase)


def test_stance_landmarks_are_medians_of_the_per_stride_peaks():
    marks = gf.stance_landmarks(_with_angles(walker()), MASS_KG)  # strides 3..8
    assert marks.n_strides == 6
    assert marks.per_stride_plantarflexion_deg == pytest.approx([p - 2.0 for p in PLANTAR_PEAKS_DEG[3:9]], abs=1e-6)
    assert marks.plantarflexion_deg == pytest.approx(13.0)  # median of 4, 30, 16, 20, 11, 14, less 2
    assert marks.per_stride_plantarflexion_phase_deg == pytest.approx([38.0] * 6)  # the spike, in liftoff
    assert marks.per_stride_early_knee_flexion_deg == pytest.approx(KNEE_PEAKS_DEG[3:9], abs=1e-6)
    assert marks.early_knee_flexion_deg == pytest.approx(17.0)
    assert marks.push_off and marks.early_knee_ok


def test_stance_landmarks_fail_the_acceptance_outside_its_ranges():
    traj = _with_angles(walker())
    traj["right_knee_flexion_rad"] *= 2.0  # median 34°
    traj["right_ankle_flexion_rad"] = np.radians(-5.0)  # never plantarflexed
    marks = gf.stance_landmarks(traj, MASS_KG)
    assert marks.early_knee_flexion_deg == pytest.approx(34.0) and not marks.early_knee_ok
    assert marks.plantarflexion_deg == pytest.approx(-5.0) and not marks.push_off
    assert marks.to_dict()["push_off"] is False


def test_joint_pattern_reuses_gait_pattern_on_these_strides_and_plots(tmp_path):
    traj = _with_angles(walker()).assign(right_hip_flexion_rad=0.1)
    cycle, comparison, pattern = gf.joint_pattern(traj, MASS_KG)
    assert cycle.n_strides == 6 and comparison.model_speed_m_per_s == pytest.approx(1.2)
    assert pattern.label.startswith("Winter")
    paths = gf.plot_joint_pattern(traj, tmp_path / "pattern", MASS_KG)
    assert paths[0].suffix == ".png" and paths[0].stat().st_size > 0


def test_write_gait_figures_writes_four_figures_and_the_json(tmp_path):
    traj = _with_energy(_with_activations(_with_angles(walker(dt=0.005))))
    traj = traj.assign(right_hip_flexion_rad=0.1, left_ankle_flexion_rad=0.0, left_knee_flexion_rad=0.0)
    traj.to_csv(tmp_path / "trajectory.csv", index=False)
    (tmp_path / "summary.json").write_text(json.dumps({"body_mass_kg": MASS_KG}))
    data = gf.write_gait_figures(tmp_path, tmp_path / "figs")
    assert all((tmp_path / "figs" / f"{name}.png").exists() for name in data["figures"])
    saved = json.loads((tmp_path / "figs" / "gait_figures.json").read_text())
    assert saved["landmarks"]["right"]["plantarflexion_deg"] == pytest.approx(13.0)


def test_every_function_in_gait_figures_is_at_most_60_lines():
    tree = ast.parse(Path(gf.__file__).read_text(encoding="utf-8"))
    long = [f"{n.name} ({n.end_lineno - n.lineno + 1})" for n in ast.walk(tree)
            if isinstance(n, ast.FunctionDef) and n.end_lineno - n.lineno + 1 > 60]
    assert not long
