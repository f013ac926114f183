"""Tests for the reflex controller (issue 22): pipeline/reflex.py (components, the gait state
machine, Geyer & Herr 2010's stance and swing laws, neural delays), the reflex encoding and
settings, and a reflex run end to end.

Expected excitations are worked out by hand from the laws as REFLEX.md states them ("GH reflex
laws"), with GH2010's gains as transcribed there; the state machine's transitions from its
description (SCONE's GaitStateController); delays from d = round(delay / step).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from pipeline import muscle_tendon_model as mtm
from pipeline import reflex
from pipeline.encoding import EncodingError, ReflexEncoding, make_encoding
from pipeline.settings import (ControllerSettings, ModelSettings, SettingsError, SimulationSettings, genome_settings,
                               merge_settings)
from pipeline.simulate import Simulator

REPO = Path(__file__).resolve().parents[1]
HUMAN_DIR = REPO / "morphologies" / "human"
GH_GENOME = HUMAN_DIR / "genomes" / "reflex_gh2010.json"
G = 9.81
STEP_S = 0.002

# GH2010 as transcribed in REFLEX.md ("GH reflex laws", the GH column) and the delays
GH2010 = {
    "ankle.sol_force_gain": 1.2, "ankle.ta_length_gain": 1.1, "ankle.ta_length_offset": 0.71,
    "ankle.sol_ta_inhibition": 0.3, "ankle.gas_force_gain": 1.1, "knee.vas_force_gain": 1.15,
    "knee.vas_s0": 0.09, "trunk.kp": 1.91, "double_support.delta_s": 0.25, "swing.hfl_length_gain": 0.35,
    "swing.hfl_length_offset": 0.60, "swing.ham_hfl_inhibition": 4.0, "swing.ham_length_offset": 0.85,
    "swing.lean_gain": 1.15, "swing.ham_force_gain": 0.65, "swing.glu_force_gain": 0.4,
    "base.s0": 0.01, "trunk.balance_s0": 0.05, "knee.overextension_gain": 2.0,
    "delays.ankle_s": 0.020, "delays.knee_s": 0.010, "delays.hip_s": 0.005,
}

# the muscle groups by name (pipeline.muscle_tendon_model.GROUPS: the order the laws write)
SOL, GAS, TA, VAS, HAM, GLU, HFL = (mtm.GROUPS.index(g) for g in (
    "soleus", "gastrocnemius", "tibialis_anterior", "vasti", "hamstrings", "gluteus", "hip_flexor"))


def _gh_gains() -> np.ndarray:
    """The kernel's gain array written by hand in SI (not via `pack_gains`): GH2010's values,
    k_d 0.25 per rad/s, θ_ref 0.105 rad, knee over-extension below 10° of flexion."""
    g = np.zeros(len(reflex.GAINS))
    for name, value in {"s0": 0.01, "sol_force": 1.2, "gas_force": 1.1, "ta_length": 1.1, "ta_length_offset": 0.71,
                        "sol_ta": 0.3, "vas_force": 1.15, "vas_s0": 0.09, "knee_gain": 2.0,
                        "knee_offset_rad": math.radians(10.0), "balance_s0": 0.05, "kp": 1.91, "kd": 0.25,
                        "lean_ref_rad": 0.105, "load_scaled": 1.0, "delta_s": 0.25, "hfl_length": 0.35,
                        "hfl_length_offset": 0.60, "ham_hfl": 4.0, "ham_length_offset": 0.85, "lean_gain": 1.15,
                        "ham_force": 0.65, "glu_force": 0.4, "load_threshold": 0.1, "late_stance_L": 0.0,
                        "landing_L": 0.1}.items():
        g[reflex.G[name]] = value
    return g


def _sensors(**values) -> np.ndarray:
    """One leg's sensor vector, named by the SN_* suffix in lower case (f_sol=…, knee=…)."""
    d = np.zeros(reflex.SENSORS)
    for name, v in values.items():
        d[getattr(reflex, "SN_" + name.upper())] = v
    return d


DELAYED = dict(f_sol=0.6, f_gas=0.4, f_vas=0.7, f_ham=0.3, f_glu=0.2, l_ta=0.9, l_hfl=0.8, l_ham=1.0, knee=0.3,
               knee_rate=-0.5, load=0.8, trunk=0.2, trunk_rate=0.3, foot=0.1)


# ---------------------------------------------------------------------------------------
# components


def test_every_component_declares_its_own_parameters_with_defaults_inside_bounds():
    every = reflex.reflex_parameters()
    assert len(set(every.names)) == len(every.names)
    for c in reflex.COMPONENTS:
        params = c.parameters
        assert len(params) > 0, c.name
        for p in params:
            assert p.name.startswith(c.name + "."), p.name
            assert p.low < p.high and p.low <= p.default <= p.high, p.name
            assert p.doc, p.name  # each says what it is (units may be empty: a switch)
    assert sum(len(c.parameters) for c in reflex.COMPONENTS) == len(every)


def test_parameter_defaults_are_gh2010_as_transcribed_in_reflex_md():
    every = reflex.reflex_parameters()
    for name, value in GH2010.items():
        assert every[name].default == pytest.approx(value, abs=1e-12), name
    # θ_ref 0.105 rad = 6.0°; φ_off 2.97 rad of GH's knee angle = π − 2.97 rad = 9.8° of flexion
    assert math.radians(every["trunk.lean_ref_deg"].default) == pytest.approx(0.105, abs=0.001)
    assert every["knee.overextension_flexion_deg"].default == pytest.approx(math.degrees(math.pi - 2.97), abs=0.5)


def test_packed_gains_are_the_defaults_in_si():
    units = reflex.BodyUnits(0.9, G)
    g = reflex.pack_gains({}, units)
    assert g[reflex.K_SOL_FORCE] == 1.2 and g[reflex.K_TA_LENGTH_OFFSET] == 0.71 and g[reflex.K_VAS_S0] == 0.09
    assert g[reflex.K_LEAN_REF_RAD] == pytest.approx(math.radians(6.0), rel=1e-12)
    assert g[reflex.K_KNEE_OFFSET_RAD] == pytest.approx(math.radians(10.0), rel=1e-12)
    assert g[reflex.K_LANDING_L] == 0.1 and g[reflex.K_LOAD_THRESHOLD] == 0.1
    with pytest.raises(Exception, match="bogus"):
        reflex.pack_gains({"ankle.bogus": 1.0}, units)


def test_trunk_rate_gain_in_body_units_packs_to_gh_0_25_per_rad_per_s():
    """k_d is declared per (rad / √(L/g)) with default 0.25/0.3 ("GH's 0.25 per rad/s in body
    units, √(L/g) = 0.3 s"). A rate θ̇ rad/s is θ̇ √(L/g) in body units, so the excitation
    k_d,body θ̇ √(L/g) needs k_d,SI = k_d,body × √(L/g): for a leg with √(L/g) = 0.3 s exactly
    (L = 0.09 g m) that is GH's 0.25 per rad/s; it also grows as √L across bodies."""
    units = reflex.BodyUnits(0.09 * G, G)
    assert units.time_s == pytest.approx(0.3, rel=1e-12)
    assert reflex.pack_gains({}, units)[reflex.K_KD] == pytest.approx(0.25, rel=1e-9)
    long_leg = reflex.BodyUnits(4 * 0.09 * G, G)  # √(L/g) doubles
    assert reflex.pack_gains({}, long_leg)[reflex.K_KD] == pytest.approx(0.5, rel=1e-9)


# ---------------------------------------------------------------------------------------
# the laws by hand


def _stance(d, phase=reflex.EARLY_STANCE, gains=None):
    out = np.full(7, np.nan)
    reflex._stance_laws(d, phase, _gh_gains() if gains is None else gains, out)
    return out


def _swing(d, lean_takeoff, gains=None):
    out = np.full(7, np.nan)
    reflex._swing_laws(d, lean_takeoff, _gh_gains() if gains is None else gains, out)
    return out


def test_stance_ankle_laws_by_hand():
    out = _stance(_sensors(**DELAYED))
    assert out[SOL] == pytest.approx(0.01 + 1.2 * 0.6, abs=1e-14)                          # 0.73
    assert out[GAS] == pytest.approx(0.01 + 1.1 * 0.4, abs=1e-14)                          # 0.45
    assert out[TA] == pytest.approx(0.01 + 1.1 * (0.9 - 0.71) - 0.3 * 0.6, abs=1e-14)      # 0.039
    # a TA shorter than its offset: no length term, only the soleus inhibition
    short_ta = _stance(_sensors(**{**DELAYED, "l_ta": 0.6}))
    assert short_ta[TA] == pytest.approx(0.01 - 0.3 * 0.6, abs=1e-14)


def test_stance_vasti_force_law_and_knee_overextension_term_by_hand():
    # knee flexed 0.3 rad (> 10° = 0.1745 rad): no over-extension term
    assert _stance(_sensors(**DELAYED))[VAS] == pytest.approx(0.09 + 1.15 * 0.7, abs=1e-14)   # 0.895
    # nearly straight (0.05 rad) and extending (flexion rate < 0): − k_φ (φ_off − flexion)
    straight = _stance(_sensors(**{**DELAYED, "knee": 0.05, "knee_rate": -0.5}))
    assert straight[VAS] == pytest.approx(0.895 - 2.0 * (math.radians(10.0) - 0.05), abs=1e-14)  # 0.64594
    # nearly straight but flexing: no term
    flexing = _stance(_sensors(**{**DELAYED, "knee": 0.05, "knee_rate": +0.5}))
    assert flexing[VAS] == pytest.approx(0.895, abs=1e-14)


def test_stance_hip_balance_with_load_scaling_by_hand():
    # leaning forward past θ_ref: k_p (0.2 − 0.105) + k_d 0.3 = 0.18145 + 0.075 = 0.25645 > 0,
    # × the leg's load 0.8 on the hip extensors (GLU, HAM), nothing extra on HFL
    pd = 1.91 * (0.2 - 0.105) + 0.25 * 0.3
    out = _stance(_sensors(**DELAYED))
    assert out[GLU] == pytest.approx(0.05 + 0.8 * pd, abs=1e-14)
    assert out[HAM] == pytest.approx(0.05 + 0.8 * pd, abs=1e-14)
    assert out[HFL] == pytest.approx(0.05, abs=1e-14)
    # leaning back: k_p (−0.1 − 0.105) + k_d (−0.2) < 0: the hip flexor pulls the trunk forward
    back = _stance(_sensors(**{**DELAYED, "trunk": -0.1, "trunk_rate": -0.2}))
    pd_back = 1.91 * (-0.1 - 0.105) + 0.25 * -0.2
    assert back[HFL] == pytest.approx(0.05 - 0.8 * pd_back, abs=1e-14)
    assert back[GLU] == pytest.approx(0.05, abs=1e-14) and back[HAM] == pytest.approx(0.05, abs=1e-14)
    # without load scaling (SCONE): the full term
    gains = _gh_gains()
    gains[reflex.K_LOAD_SCALED] = 0.0
    assert _stance(_sensors(**DELAYED), gains=gains)[GLU] == pytest.approx(0.05 + pd, abs=1e-14)
    # an unloaded stance leg has no balance term at all
    assert _stance(_sensors(**{**DELAYED, "load": 0.0}))[GLU] == pytest.approx(0.05, abs=1e-14)


def test_liftoff_shifts_gluteus_down_and_hip_flexor_up_by_delta_s():
    early = _stance(_sensors(**DELAYED), reflex.EARLY_STANCE)
    late = _stance(_sensors(**DELAYED), reflex.LATE_STANCE)
    liftoff = _stance(_sensors(**DELAYED), reflex.LIFTOFF)
    np.testing.assert_array_equal(early, late)
    assert liftoff[GLU] == pytest.approx(early[GLU] - 0.25, abs=1e-14)
    assert liftoff[HFL] == pytest.approx(early[HFL] + 0.25, abs=1e-14)
    others = [SOL, GAS, TA, VAS, HAM]
    np.testing.assert_array_equal(liftoff[others], early[others])


def test_swing_laws_by_hand():
    d = _sensors(**DELAYED)
    lean_to = 0.3
    out = _swing(d, lean_to)
    assert out[SOL] == out[GAS] == out[VAS] == pytest.approx(0.01, abs=1e-15)
    assert out[TA] == pytest.approx(0.01 + 1.1 * (0.9 - 0.71), abs=1e-14)                     # no SOL inhibition
    assert out[HAM] == pytest.approx(0.01 + 0.65 * 0.3, abs=1e-14)
    assert out[GLU] == pytest.approx(0.01 + 0.4 * 0.2, abs=1e-14)
    # HFL: S0 + G_HFL [l_HFL − 0.60]₊ − G_HAMHFL [l_HAM − 0.85]₊ + k_lean (θ_TO − θ_ref)
    assert out[HFL] == pytest.approx(0.01 + 0.35 * 0.2 - 4.0 * 0.15 + 1.15 * (0.3 - 0.105), abs=1e-14)
    slack_ham = _swing(_sensors(**{**DELAYED, "l_ham": 0.8, "l_hfl": 0.5}), lean_to)
    assert slack_ham[HFL] == pytest.approx(0.01 + 1.15 * (0.3 - 0.105), abs=1e-14)
    # the lean term is the take-off lean, not the current trunk angle
    np.testing.assert_array_equal(_swing(_sensors(**{**DELAYED, "trunk": -0.4}), lean_to), out)


# ---------------------------------------------------------------------------------------
# the state machine


def _legs(load, foot, trunk=(0.0, 0.0)):
    s = np.zeros((2, reflex.SENSORS))
    for leg in range(2):
        s[leg, reflex.SN_LOAD] = load[leg]
        s[leg, reflex.SN_FOOT] = foot[leg]
        s[leg, reflex.SN_TRUNK] = trunk[leg]
    return s


def test_gait_state_machine_walks_one_leg_through_a_stride():
    """Thresholds: stance above 0.1 body weights, late stance once the foot is behind 0.0 L,
    landing once the swinging foot is ahead of 0.1 L (the GaitStateMachine defaults)."""
    gains = reflex.pack_gains({}, reflex.BodyUnits(0.9, G))
    assert (gains[reflex.K_LOAD_THRESHOLD], gains[reflex.K_LATE_STANCE_L], gains[reflex.K_LANDING_L]) == (0.1, 0.0, 0.1)
    r = reflex.new_reflex_state((0.02, 0.01, 0.005), STEP_S)
    phases = lambda: (int(r[reflex.R_PHASE]), int(r[reflex.R_PHASE + 1]))  # noqa: E731
    E, LS, LO, SW, LA = reflex.EARLY_STANCE, reflex.LATE_STANCE, reflex.LIFTOFF, reflex.SWING, reflex.LANDING
    # right loaded with its foot ahead: early stance; left unloaded behind: swing, its lean kept
    reflex.update_phases(r, _legs((0.6, 0.0), (0.2, -0.3), trunk=(0.05, 0.08)), gains)
    assert phases() == (E, SW)
    assert r[reflex.R_LEAN_TO + 1] == 0.08
    # right foot still ahead of the hip (0.05 L): early stance; left swinging forward, not yet
    # past the landing line
    reflex.update_phases(r, _legs((0.9, 0.0), (0.05, 0.05)), gains)
    assert phases() == (E, SW)
    # right foot behind the hip: late stance; left past 0.1 L ahead: landing
    reflex.update_phases(r, _legs((0.9, 0.0), (-0.05, 0.15)), gains)
    assert phases() == (LS, LA)
    # left lands (loaded, ahead of the right): left early stance, right liftoff
    reflex.update_phases(r, _legs((0.5, 0.5), (-0.1, 0.2)), gains)
    assert phases() == (LO, E)
    # right unloaded: swing, the take-off trunk lean recorded
    reflex.update_phases(r, _legs((0.05, 0.9), (-0.2, 0.1), trunk=(0.07, 0.07)), gains)
    assert phases() == (SW, E)
    assert r[reflex.R_LEAN_TO] == 0.07
    # still behind the landing line: swing; the recorded lean is the take-off one
    reflex.update_phases(r, _legs((0.0, 0.9), (0.05, -0.05), trunk=(0.2, 0.2)), gains)
    assert phases() == (SW, LS)
    assert r[reflex.R_LEAN_TO] == 0.07
    # right ahead of the landing line: landing; then loaded: early stance
    reflex.update_phases(r, _legs((0.0, 0.9), (0.15, -0.1)), gains)
    assert phases()[0] == LA
    reflex.update_phases(r, _legs((0.4, 0.6), (0.2, -0.15)), gains)
    assert phases() == (E, LO)


def test_a_trailing_leg_waits_in_late_stance_until_the_other_leg_is_loaded_ahead():
    gains = reflex.pack_gains({}, reflex.BodyUnits(0.9, G))
    r = reflex.new_reflex_state((0.02, 0.01, 0.005), STEP_S)
    reflex.update_phases(r, _legs((0.9, 0.0), (-0.1, 0.3)), gains)  # the other foot ahead but unloaded
    assert int(r[reflex.R_PHASE]) == reflex.LATE_STANCE
    reflex.update_phases(r, _legs((0.9, 0.5), (-0.1, -0.2)), gains)  # the other loaded but behind
    assert int(r[reflex.R_PHASE]) == reflex.LATE_STANCE
    reflex.update_phases(r, _legs((0.9, 0.05), (-0.1, 0.2)), gains)  # ahead, below the load threshold
    assert int(r[reflex.R_PHASE]) == reflex.LATE_STANCE
    reflex.update_phases(r, _legs((0.9, 0.15), (-0.1, 0.2)), gains)
    assert int(r[reflex.R_PHASE]) == reflex.LIFTOFF


# ---------------------------------------------------------------------------------------
# delays, retries, clipping


def _units():
    """Fourteen units as the human's: both sides, every group (unit_group, unit_side arrays)."""
    group = np.array([g for side in range(2) for g in range(7)], dtype=np.int64)
    side = np.array([side for side in range(2) for g in range(7)], dtype=np.int64)
    return group, side


def _unit(group, side):
    g, s = _units()
    return int(np.flatnonzero((g == group) & (s == side))[0])


def _stance_sensors(**changes):
    """Both legs loaded with their feet ahead of the hip (early stance, never late stance)."""
    s = np.zeros((2, reflex.SENSORS))
    for leg in range(2):
        s[leg] = _sensors(**{**DELAYED, "load": 0.6, "foot": 0.2, "knee": 0.3, **changes})
    return s


def _step_response(sensor, new_value, group, step_s, n=60, step_at=30):
    """Excitation of the right leg's ``group`` unit, call by call, when ``sensor`` of both legs
    steps to ``new_value`` at call ``step_at`` (both legs in early stance throughout), with the
    default parameters packed for a 0.9 m leg; also the gains."""
    values = dict(zip(reflex.reflex_parameters().names, reflex.reflex_parameters().defaults))
    gains = reflex.pack_gains(values, reflex.BodyUnits(0.9, G))
    delays = reflex.component("delays").delays_s(values)
    assert delays == (0.020, 0.010, 0.005)
    r = reflex.new_reflex_state(delays, step_s)
    buffer = reflex.new_buffer(r)
    unit_group, unit_side = _units()
    excitation = np.zeros(14)
    base = _stance_sensors()
    stepped = _stance_sensors(**{sensor: new_value})
    reflex.fill_buffer(buffer, base)
    trace = []
    for k in range(n):
        reflex.reflex_excitations(r, buffer, stepped if k >= step_at else base, gains, unit_group, unit_side,
                                  excitation)
        trace.append(excitation[_unit(group, 0)])
        assert int(r[reflex.R_PHASE]) == int(r[reflex.R_PHASE + 1]) == reflex.EARLY_STANCE
    return np.array(trace), gains


@pytest.mark.parametrize("sensor, new_value, delay_s, group, before, after", [
    # soleus force (ankle class, 20 ms = 10 steps of 2 ms): S_SOL = 0.01 + 1.2 F_SOL
    ("f_sol", 0.3, 0.020, SOL, 0.01 + 1.2 * 0.6, 0.01 + 1.2 * 0.3),
    # vasti force (knee class, 10 ms = 5 steps): S_VAS = 0.09 + 1.15 F_VAS
    ("f_vas", 0.2, 0.010, VAS, 0.09 + 1.15 * 0.7, 0.09 + 1.15 * 0.2),
])
def test_a_sensor_step_reaches_the_excitation_exactly_the_delay_in_steps_later(sensor, new_value, delay_s, group,
                                                                                before, after):
    d = int(round(delay_s / STEP_S))
    assert d * STEP_S == pytest.approx(delay_s, rel=1e-12)  # a whole number of steps: no interpolation
    trace, _ = _step_response(sensor, new_value, group, STEP_S)
    np.testing.assert_allclose(trace[:30 + d], before, rtol=0, atol=1e-14)
    np.testing.assert_allclose(trace[30 + d:], after, rtol=0, atol=1e-14)


def test_the_hip_delay_is_5_ms_at_any_step_interpolated_between_steps():
    """The hip class (trunk lean, 5 ms): at a 1 ms step a step change arrives exactly 5 steps
    later; at 2 ms (2.5 steps, pipeline.reflex: read by linear interpolation) the excitation is
    halfway after 2 steps and complete after 3. S_GLU = 0.05 + load 0.6 × [k_p (θ − θ_ref) +
    k_d θ̇]₊ with θ̇ = 0.3 rad/s (k_d as packed), linear in θ while the bracket is positive."""
    trace_1ms, gains = _step_response("trunk", 0.35, GLU, 0.001)
    pd = lambda th: gains[reflex.K_KP] * (th - gains[reflex.K_LEAN_REF_RAD]) + gains[reflex.K_KD] * 0.3  # noqa
    assert pd(0.2) > 0.0
    before, after = 0.05 + 0.6 * pd(0.2), 0.05 + 0.6 * pd(0.35)
    assert after - before > 0.05
    np.testing.assert_allclose(trace_1ms[:35], before, rtol=0, atol=1e-14)
    np.testing.assert_allclose(trace_1ms[35:], after, rtol=0, atol=1e-14)
    trace_2ms, _ = _step_response("trunk", 0.35, GLU, 0.002)
    np.testing.assert_allclose(trace_2ms[:32], before, rtol=0, atol=1e-14)
    assert trace_2ms[32] == pytest.approx(0.5 * (before + after), abs=1e-14)
    np.testing.assert_allclose(trace_2ms[33:], after, rtol=0, atol=1e-14)


def test_begin_reflex_step_twice_with_the_same_start_restores_phases_lean_and_slot():
    gains = reflex.pack_gains({}, reflex.BodyUnits(0.9, G))
    r = reflex.new_reflex_state((0.02, 0.01, 0.005), STEP_S)
    buffer = reflex.new_buffer(r)
    unit_group, unit_side = _units()
    excitation = np.zeros(14)
    base = _stance_sensors()
    reflex.fill_buffer(buffer, base)
    assert int(r[reflex.R_SLOTS]) < 13
    for k in range(13):  # a few accepted steps: the slot wraps round the ring buffer
        assert reflex.begin_reflex_step(r, k * STEP_S)
        reflex.reflex_excitations(r, buffer, base, gains, unit_group, unit_side, excitation)
    t = 13 * STEP_S
    assert reflex.begin_reflex_step(r, t)
    at_start = r.copy()
    # the step's attempt moves the slot and sends the right leg into swing (unloaded)
    lifted = _legs((0.0, 0.9), (-0.3, 0.2), trunk=(0.12, 0.12))
    reflex.reflex_excitations(r, buffer, lifted, gains, unit_group, unit_side, excitation)
    assert int(r[reflex.R_PHASE]) == reflex.SWING and r[reflex.R_LEAN_TO] == 0.12
    assert r[reflex.R_SLOT] != at_start[reflex.R_SLOT]
    assert not reflex.begin_reflex_step(r, t)  # the retry
    for field in (reflex.R_SLOT, reflex.R_PHASE, reflex.R_PHASE + 1, reflex.R_LEAN_TO, reflex.R_LEAN_TO + 1):
        assert r[field] == at_start[field], field
    # and the redone step gives the same excitations as a step never tried before
    reflex.reflex_excitations(r, buffer, base, gains, unit_group, unit_side, excitation)
    redone = excitation.copy()
    r2 = reflex.new_reflex_state((0.02, 0.01, 0.005), STEP_S)
    buffer2 = reflex.new_buffer(r2)
    reflex.fill_buffer(buffer2, base)
    for k in range(14):
        reflex.begin_reflex_step(r2, k * STEP_S)
        reflex.reflex_excitations(r2, buffer2, base, gains, unit_group, unit_side, excitation)
    np.testing.assert_array_equal(redone, excitation)
    assert reflex.begin_reflex_step(r, t + STEP_S)  # the next start is a new step


def test_excitations_are_clipped_to_pre_activation_and_one():
    gains = _gh_gains()
    r = reflex.new_reflex_state((0.02, 0.01, 0.005), STEP_S)
    buffer = reflex.new_buffer(r)
    unit_group, unit_side = _units()
    excitation = np.full(14, np.nan)
    # a huge soleus force: S_SOL = 0.01 + 1.2 × 5 ≫ 1; S_TA = 0.01 − 0.3 × 5 < 0; no TA length term
    s = _stance_sensors(f_sol=5.0, l_ta=0.5)
    reflex.fill_buffer(buffer, s)
    reflex.reflex_excitations(r, buffer, s, gains, unit_group, unit_side, excitation)
    for leg in range(2):
        assert excitation[_unit(SOL, leg)] == 1.0
        assert excitation[_unit(TA, leg)] == 0.0  # the muscle model raises it to its floor
    assert np.all((excitation >= 0.0) & (excitation <= 1.0))
    # in range values pass unchanged: S_GAS = 0.01 + 1.1 × 0.4
    assert excitation[_unit(GAS, 0)] == pytest.approx(0.45, abs=1e-14)


def test_each_unit_gets_its_own_legs_and_groups_excitation():
    """The units' (group, side) select the law's output: the human's units as ReflexRun maps
    them, right leg loaded (stance) and left unloaded (swing)."""
    from pipeline.morphology import load_morphology

    units = load_morphology(HUMAN_DIR).muscle_tendon_units
    unit_group = np.array([mtm.GROUPS.index(u.group) for u in units], dtype=np.int64)
    unit_side = np.array([mtm.SIDES.index(u.side) for u in units], dtype=np.int64)
    gains = _gh_gains()
    r = reflex.new_reflex_state((0.02, 0.01, 0.005), STEP_S)
    buffer = reflex.new_buffer(r)
    s = _stance_sensors()
    s[1, reflex.SN_LOAD] = 0.0
    s[1, reflex.SN_F_SOL] = 0.2
    reflex.fill_buffer(buffer, s)
    excitation = np.zeros(len(units))
    reflex.reflex_excitations(r, buffer, s, gains, unit_group, unit_side, excitation)
    by_name = dict(zip((u.name for u in units), excitation))
    assert by_name["right_soleus"] == pytest.approx(0.01 + 1.2 * 0.6, abs=1e-14)   # stance: force reflex
    assert by_name["left_soleus"] == pytest.approx(0.01, abs=1e-14)                # swing: S0
    assert by_name["right_vasti"] == pytest.approx(0.09 + 1.15 * 0.7, abs=1e-14)
    assert by_name["left_gluteus"] == pytest.approx(0.01 + 0.4 * 0.2, abs=1e-14)   # swing GLU
    assert by_name["right_tibialis_anterior"] == pytest.approx(0.01 + 1.1 * 0.19 - 0.3 * 0.6, abs=1e-14)


# ---------------------------------------------------------------------------------------
# the encoding


def test_reflex_encoding_decodes_to_a_reflex_controller_with_the_values():
    enc = ReflexEncoding()
    every = reflex.reflex_parameters()
    assert enc.parameters.names == every.names
    x = every.low + 0.37 * (every.high - every.low)
    genome, controller = enc.decode(x)
    assert genome.shape == (35,) and not genome.any()
    assert controller["kind"] == "reflex"
    assert controller["reflex"] == pytest.approx(dict(zip(every.names, x)), abs=1e-12)
    # a controller settings object takes it (the decoded dict is valid settings)
    assert ControllerSettings(**controller).kind == "reflex"


def test_reflex_encoding_round_trips_the_genome_files_recorded_reflex_values():
    data = json.loads(GH_GENOME.read_text())
    recorded = data["settings"]["simulation"]["controller"]
    enc = make_encoding("reflex", HUMAN_DIR)
    x = enc.encode(np.asarray(data["genome"]), recorded)
    assert enc.decode(x)[1]["reflex"] == pytest.approx(recorded["reflex"], abs=1e-12)
    np.testing.assert_allclose(enc.start(GH_GENOME), x, rtol=0, atol=1e-12)


def test_reflex_encoding_with_free_and_fixed_parameters():
    enc = ReflexEncoding(free=["ankle.sol_force_gain", "trunk.kp"], fixed={"knee.vas_s0": 0.12})
    assert enc.parameters.names == ("ankle.sol_force_gain", "trunk.kp")
    _, controller = enc.decode([1.5, 2.0])
    assert controller["reflex"] == {"knee.vas_s0": 0.12, "ankle.sol_force_gain": 1.5, "trunk.kp": 2.0}


@pytest.mark.parametrize("kwargs", [{"free": ["ankle.sol_gain_typo"]}, {"fixed": {"nobody.x": 1.0}}])
def test_unknown_reflex_parameter_names_are_an_encoding_error(kwargs):
    with pytest.raises(EncodingError, match="unknown"):
        ReflexEncoding(**kwargs)
    with pytest.raises(EncodingError):
        make_encoding("reflex", HUMAN_DIR, **kwargs)


# ---------------------------------------------------------------------------------------
# settings and runs


def test_unknown_controller_kind_and_muscle_model_are_settings_errors():
    with pytest.raises(SettingsError, match="kind"):
        ControllerSettings(kind="bogus")
    with pytest.raises(SettingsError, match="muscle_model"):
        ModelSettings(muscle_model="bogus")
    with pytest.raises(SettingsError):
        SimulationSettings.from_dict({"controller": {"kind": "bogus"}})


def test_default_settings_dict_has_no_kind_or_muscle_model_so_old_identities_hold():
    out = SimulationSettings().as_dict()
    assert "kind" not in out["controller"] and "reflex" not in out["controller"]
    assert "muscle_model" not in out["model"]
    reflexive = SimulationSettings(model=ModelSettings(muscle_model="muscle_tendon"),
                                   controller=ControllerSettings(kind="reflex", reflex={"trunk.kp": 2.0})).as_dict()
    assert reflexive["controller"]["kind"] == "reflex" and reflexive["controller"]["reflex"] == {"trunk.kp": 2.0}
    assert reflexive["model"]["muscle_model"] == "muscle_tendon"
    # and from_dict of the dict gives the same settings back
    assert SimulationSettings.from_dict(reflexive).as_dict() == reflexive


def test_muscle_tendon_model_with_the_pattern_generator_is_a_clear_error():
    # in the settings themselves (a SettingsError the CLI reports, naming both keys) ...
    with pytest.raises(SettingsError, match="muscle_model, controller.kind"):
        SimulationSettings(model=ModelSettings(muscle_model="muscle_tendon"), time_limit_s=0.1)
    with pytest.raises(SettingsError, match="'rigid_2003' with 'reflex'"):
        SimulationSettings(controller=ControllerSettings(kind="reflex"), time_limit_s=0.1)
    # ... and at run time, for a controller handed to run() that does not fit the model
    sim = Simulator(HUMAN_DIR, SimulationSettings(time_limit_s=0.1))
    with pytest.raises(ValueError, match="muscle_tendon"):
        sim.run(np.zeros(35), controller=ControllerSettings(kind="reflex"))


@pytest.fixture(scope="module")
def reflex_settings():
    """The shipped GH2010 start file's settings with a 2 s cap."""
    recorded = genome_settings(GH_GENOME)
    return SimulationSettings.from_dict(merge_settings(recorded, {"time_limit_s": 2.0,
                                                                  "time_limit_sqrt_L_over_g": None}))


def test_a_reflex_run_replays_deterministically(reflex_settings):
    assert reflex_settings.controller.kind == "reflex"
    assert reflex_settings.model.muscle_model == "muscle_tendon"
    genome = np.zeros(35)
    sim = Simulator(HUMAN_DIR, reflex_settings)
    first = sim.run(genome)
    again = sim.run(genome)
    fresh = Simulator(HUMAN_DIR, reflex_settings).run(genome)
    assert first.simulated_time_s > 0.2 and first.metabolic_energy_J > 0.0
    for other in (again, fresh):
        assert other.distance_m == pytest.approx(first.distance_m, abs=1e-12)
        assert other.metabolic_energy_J == pytest.approx(first.metabolic_energy_J, abs=1e-12)
        assert other.simulated_time_s == first.simulated_time_s
        assert other.stop_reason == first.stop_reason


def test_a_reflex_run_starts_on_the_floor_leaning_forward_and_its_sensors_read_lean_and_leading_foot(reflex_settings):
    """`ReflexRun.initial_state`: the start pose's trunk leans forward by start.trunk_lean_deg
    (the head ahead of the hip), the lowest contact on the floor, the body moving forward at
    start.speed √(g L); the sensors read that lean as a positive trunk angle."""
    from pipeline.neuromuscular import gather_sensors
    from pipeline.reflex_run import ReflexRun

    sim = Simulator(HUMAN_DIR, reflex_settings)
    run = ReflexRun(sim, reflex_settings.controller.reflex)
    q, qt = run.initial_state()
    model = sim.model
    lean = math.radians(run.values["start.trunk_lean_deg"])
    seg = model.body.segment_names.index(model.morphology.root.name)
    head = model.positions(q, [seg], [(0.0, model.morphology.root.length_m)])[0]
    hip = model.positions(q, [seg], [(0.0, 0.0)])[0]
    assert math.atan2(head[0] - hip[0], head[1] - hip[1]) == pytest.approx(lean, abs=1e-12)
    assert model.contact_positions(q)[:, 1].min() == pytest.approx(0.0, abs=0.01)
    assert qt[0] == pytest.approx(run.values["start.speed"] * math.sqrt(G * model.leg_length_m()), rel=1e-3)
    mtm.initialise_fibres(model.mtu, q, 0.01)
    gather_sensors(q, qt, model.ints, model.floats, model.tail, run.detail, run.contact_side, run.constants,
                   run.unit_group, run.unit_side, run.sensors)
    np.testing.assert_allclose(run.sensors[:, reflex.SN_TRUNK], lean, rtol=1e-12)
    # the leading (right) foot is ahead of the trailing one
    assert run.sensors[0, reflex.SN_FOOT] > run.sensors[1, reflex.SN_FOOT]
