"""Tests for pipeline/muscle_tendon.py: the Geyer & Herr (2010) muscle–tendon unit, its fibre
dynamics and the fibre's metabolic power.

Expected numbers are worked out by hand from the published equations (written in each test),
not taken from the code under test. The MTU used in most tests is GH's soleus (REFLEX.md "GH
muscles"): F_max 4000 N, l_opt 0.04 m, l_slack 0.26 m, vmax 6 l_opt/s.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from pipeline import muscle, muscle_tendon as mt

F_MAX, L_OPT, L_SLACK, VMAX = 4000.0, 0.04, 0.26, 6.0   # soleus: N, m, m, l_opt/s


def _fibre_force_along_tendon(l_ce, active_force, cos_pennation=1.0):
    """cos × (active CE force + parallel − buffer) in N, the right-hand side of the balance."""
    l_norm = l_ce / L_OPT
    passive = F_MAX * (mt.parallel_force(l_norm) - mt.buffer_force(l_norm))
    return cos_pennation * (active_force + passive)


# ---------------------------------------------------------------------------------------
# element forces


def test_force_length_is_one_at_optimal_length_and_five_percent_at_one_plus_minus_width():
    assert mt.force_length(1.0) == pytest.approx(1.0, abs=1e-15)
    # exp(ln 0.05 × |±W/W|³) = 0.05
    assert mt.force_length(1.0 + 0.56) == pytest.approx(0.05, rel=1e-12)
    assert mt.force_length(1.0 - 0.56) == pytest.approx(0.05, rel=1e-12)
    # half the width: exp(ln 0.05 / 8) = 0.05^0.125 = 0.687656
    assert mt.force_length(1.28) == pytest.approx(0.687656, rel=1e-5)


def test_force_velocity_is_one_isometric_zero_at_vmax_and_N_at_minus_vmax():
    assert mt.force_velocity(0.0) == pytest.approx(1.0, abs=1e-15)
    assert mt.force_velocity(1.0) == pytest.approx(0.0, abs=1e-15)
    assert mt.force_velocity(-1.0) == pytest.approx(1.5, abs=1e-15)
    # beyond ±vmax the velocity is clipped
    assert mt.force_velocity(3.0) == pytest.approx(0.0, abs=1e-15)
    assert mt.force_velocity(-3.0) == pytest.approx(1.5, abs=1e-15)
    # concentric v̄ = 0.2: (1 − 0.2)/(1 + 5 × 0.2) = 0.4
    assert mt.force_velocity(0.2) == pytest.approx(0.4, rel=1e-12)
    # eccentric v̄ = −0.5: 1.5 + 0.5 × 0.5/(7.56 × 5 × (−0.5) − 1) = 1.5 − 0.25/19.9 = 1.4874372
    assert mt.force_velocity(-0.5) == pytest.approx(1.5 - 0.25 / 19.9, rel=1e-12)


def test_force_velocity_is_continuous_at_zero_and_falls_with_shortening_speed():
    assert mt.force_velocity(1e-12) == pytest.approx(1.0, abs=1e-9)
    assert mt.force_velocity(-1e-12) == pytest.approx(1.0, abs=1e-9)
    v = np.linspace(-1.0, 1.0, 4001)
    f = np.array([mt.force_velocity(x) for x in v])
    assert np.all(np.diff(f) < 0.0)


def test_force_velocity_inverse_round_trips_and_saturates():
    for v in np.linspace(-1.0, 1.0, 801):
        assert mt.force_velocity_inverse(mt.force_velocity(v)) == pytest.approx(v, abs=1e-12)
    for f in np.linspace(0.0, 1.5, 301):
        assert mt.force_velocity(mt.force_velocity_inverse(f)) == pytest.approx(f, abs=1e-12)
    # no force: shortening at vmax; N or more: lengthening at vmax
    assert mt.force_velocity_inverse(-0.3) == 1.0
    assert mt.force_velocity_inverse(0.0) == 1.0
    assert mt.force_velocity_inverse(1.5) == -1.0
    assert mt.force_velocity_inverse(2.0) == -1.0
    # f_v = 0.4 is v̄ = (1 − 0.4)/(1 + 5 × 0.4) = 0.2
    assert mt.force_velocity_inverse(0.4) == pytest.approx(0.2, rel=1e-12)


def test_tendon_force_is_fmax_at_reference_strain_and_zero_when_slack():
    assert mt.tendon_force(0.04) == pytest.approx(1.0, rel=1e-12)
    assert mt.tendon_force(0.02) == pytest.approx(0.25, rel=1e-12)      # (0.02/0.04)²
    assert mt.tendon_force(0.0) == 0.0
    assert mt.tendon_force(-0.01) == 0.0
    # stiffness: d/dε (ε/0.04)² = 2ε/0.0016; at ε = 0.02: 25
    assert mt.tendon_stiffness(0.02) == pytest.approx(25.0, rel=1e-12)
    assert mt.tendon_stiffness(-0.01) == 0.0
    for eps in (0.005, 0.03, 0.06):
        h = 1e-7
        slope = (mt.tendon_force(eps + h) - mt.tendon_force(eps - h)) / (2 * h)
        assert mt.tendon_stiffness(eps) == pytest.approx(slope, rel=1e-6)


def test_parallel_element_pulls_only_beyond_optimal_and_buffer_pushes_only_below_one_minus_width():
    assert mt.parallel_force(1.0) == 0.0
    assert mt.parallel_force(0.7) == 0.0
    assert mt.parallel_force(1.28) == pytest.approx(0.25, rel=1e-12)     # (0.28/0.56)²
    assert mt.parallel_force(1.56) == pytest.approx(1.0, rel=1e-12)      # F_max at 1 + W
    assert mt.buffer_force(0.44) == 0.0                                  # 1 − W
    assert mt.buffer_force(0.8) == 0.0
    assert mt.buffer_force(0.30) == pytest.approx(0.25, rel=1e-12)       # (0.14/0.28)²
    assert mt.buffer_force(0.16) == pytest.approx(1.0, rel=1e-12)        # (0.28/0.28)²
    # both are continuous where they engage
    assert mt.parallel_force(1.0 + 1e-9) < 1e-15
    assert mt.buffer_force(0.44 - 1e-9) < 1e-15


def test_numpy_references_agree_with_the_compiled_kernels():
    l_norm = np.linspace(0.2, 1.8, 161)
    v = np.linspace(-1.5, 1.5, 151)
    eps = np.linspace(-0.02, 0.08, 101)
    np.testing.assert_allclose(mt.force_length_array(l_norm), [mt.force_length(x) for x in l_norm],
                               rtol=1e-14)
    np.testing.assert_allclose(mt.force_velocity_array(v), [mt.force_velocity(x) for x in v],
                               rtol=1e-14)
    np.testing.assert_allclose(mt.tendon_force_array(eps), [mt.tendon_force(x) for x in eps],
                               rtol=1e-14)


# ---------------------------------------------------------------------------------------
# static equilibrium and fibre dynamics


def test_equilibrium_fibre_length_at_hand_computed_balances():
    # a = 1, fibre at l_opt: f_l = 1, no passive force, tendon at F_max: ε = 0.04,
    # so l_MTU = l_opt + 1.04 l_slack
    l_mtu = L_OPT + 1.04 * L_SLACK
    assert mt.equilibrium_fibre_length(l_mtu, 1.0, F_MAX, L_OPT, L_SLACK, 1.0) == pytest.approx(
        L_OPT, abs=1e-9)
    # pennation cos = 0.9: the tendon carries 0.9 F_max, ε = 0.04 √0.9
    cos = 0.9
    l_mtu = cos * L_OPT + L_SLACK * (1.0 + 0.04 * math.sqrt(cos))
    assert mt.equilibrium_fibre_length(l_mtu, 1.0, F_MAX, L_OPT, L_SLACK, cos) == pytest.approx(
        L_OPT, abs=1e-9)
    # a = 1 at l_norm = 1 + W: f_l = 0.05, f_PE = 1, tendon 1.05 F_max, ε = 0.04 √1.05
    l_ce = 1.56 * L_OPT
    l_mtu = l_ce + L_SLACK * (1.0 + 0.04 * math.sqrt(1.05))
    assert mt.equilibrium_fibre_length(l_mtu, 1.0, F_MAX, L_OPT, L_SLACK, 1.0) == pytest.approx(
        l_ce, abs=1e-9)


def test_slack_mtu_equilibrium_has_zero_fibre_force_held_by_the_buffer():
    # l_MTU = l_slack: no taut-tendon balance; the active fibre sits where f_l = f_BE (< 1 − W)
    l_ce = mt.equilibrium_fibre_length(L_SLACK, 1.0, F_MAX, L_OPT, L_SLACK, 1.0)
    l_norm = l_ce / L_OPT
    assert 0.05 < l_norm < 0.44
    assert mt.force_length(l_norm) == pytest.approx(mt.buffer_force(l_norm), abs=1e-9)


@pytest.mark.parametrize("activation", [0.01, 0.2, 1.0])
@pytest.mark.parametrize("stretch", [0.6, 1.0, 1.3, 1.6])
@pytest.mark.parametrize("dt", [0.0005, 0.002, 0.005])
def test_fibre_step_from_isometric_equilibrium_keeps_the_length(activation, stretch, dt):
    l_mtu = L_SLACK + stretch * L_OPT
    l_eq = mt.equilibrium_fibre_length(l_mtu, activation, F_MAX, L_OPT, L_SLACK, 1.0)
    l_new, v, f_t, f_a = mt.fibre_step(l_eq, l_mtu, activation, dt, F_MAX, L_OPT, L_SLACK, 1.0, VMAX)
    assert l_new == pytest.approx(l_eq, abs=1e-9)
    assert abs(v) < 1e-6
    assert f_t == pytest.approx(_fibre_force_along_tendon(l_new, f_a), rel=1e-6, abs=1e-9)


# Why an implicit step: the explicit (forward) Euler step of the same fibre, v̄ from
# f_v⁻¹((f_SE − f_PE + f_BE) / (a f_l)) at the step's start, is not stable here. For the
# soleus stretched from l_MTU = 0.30 m to 0.31 m at a = 0.01 and dt = 2 ms it never settles:
# it chatters about the equilibrium (+0.40 mm, −0.08 mm, +0.40 mm, …) with v̄ flipping
# between about ±1, because the tendon's stiffness over a f_l |df_v/dv̄| makes the fibre's
# time constant far below dt (at a = 0.1 it converges). The implicit step below settles.
@pytest.mark.parametrize("activation", [0.01, 1.0])
def test_stretched_mtu_held_fixed_relaxes_monotonically_to_equilibrium_without_overshoot(activation):
    dt = 0.002
    l_ce = mt.equilibrium_fibre_length(0.30, activation, F_MAX, L_OPT, L_SLACK, 1.0)
    l_mtu = 0.31                                  # stretched by 1 cm and held
    l_eq = mt.equilibrium_fibre_length(l_mtu, activation, F_MAX, L_OPT, L_SLACK, 1.0)
    assert l_eq > l_ce + 0.005
    lengths = [l_ce]
    for _ in range(2000):                          # 4 s
        lengths.append(mt.fibre_step(lengths[-1], l_mtu, activation, dt, F_MAX, L_OPT, L_SLACK,
                                     1.0, VMAX)[0])
    lengths = np.array(lengths)
    assert np.all(np.diff(lengths) >= -1e-12)      # only lengthens
    assert lengths.max() <= l_eq + 1e-9           # never past the equilibrium
    assert lengths[-1] == pytest.approx(l_eq, abs=1e-6)
    # no step is faster than vmax: 6 l_opt/s × 0.04 m × 2 ms = 0.48 mm
    assert np.max(np.diff(lengths)) <= 0.00048 + 1e-12


def test_fibre_step_satisfies_the_force_balance():
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(3000):
        a = rng.uniform(0.01, 1.0)
        dt = rng.uniform(1e-4, 5e-3)
        cos = math.cos(rng.uniform(0.0, 0.5))
        l_mtu = L_SLACK + rng.uniform(0.3, 1.7) * L_OPT
        if rng.uniform() < 0.5:                    # anywhere, often out of one step's reach
            l_old = rng.uniform(0.3, 1.6) * L_OPT
        else:                                      # near the static balance
            l_eq = mt.equilibrium_fibre_length(l_mtu, a, F_MAX, L_OPT, L_SLACK, cos)
            l_old = l_eq + rng.uniform(-1.5, 1.5) * VMAX * L_OPT * dt
        l_new, v, f_t, f_a = mt.fibre_step(l_old, l_mtu, a, dt, F_MAX, L_OPT, L_SLACK, cos, VMAX)
        assert v == pytest.approx((l_old - l_new) / dt, rel=1e-12, abs=1e-12)
        assert abs(v) <= VMAX * L_OPT * (1 + 1e-12)
        # the returned forces are those of the returned state
        strain = (l_mtu - l_new * cos) / L_SLACK - 1.0
        assert f_t == pytest.approx(F_MAX * mt.tendon_force(strain), rel=1e-12, abs=1e-12)
        f_v = mt.force_velocity(v / (VMAX * L_OPT))
        assert f_a == pytest.approx(a * F_MAX * mt.force_length(l_new / L_OPT) * f_v, rel=1e-12)
        if abs(v) < VMAX * L_OPT * (1 - 1e-9):     # inside the bracket: the balance holds
            scale = max(f_t, 1e-3 * F_MAX)
            assert abs(f_t - _fibre_force_along_tendon(l_new, f_a, cos)) <= 1e-6 * scale
            checked += 1
    assert checked > 1000


def test_out_of_reach_balance_moves_the_fibre_at_maximal_speed():
    dt = 0.002
    step = VMAX * L_OPT * dt                                 # 0.48 mm
    # fibre at l_opt in an MTU stretched 10 cm beyond: the tendon far exceeds 1.5 F_max
    l_new, v, _, f_a = mt.fibre_step(L_OPT, L_SLACK + L_OPT + 0.1, 1.0, dt, F_MAX, L_OPT, L_SLACK,
                                     1.0, VMAX)
    assert l_new == pytest.approx(L_OPT + step, rel=1e-12)
    assert v == pytest.approx(-VMAX * L_OPT, rel=1e-9)
    assert f_a == pytest.approx(1.5 * F_MAX * mt.force_length((L_OPT + step) / L_OPT), rel=1e-9)
    # a fully active fibre at l_opt in an MTU 2 cm too short for a taut tendon (l_SE 0.24 m)
    # shortens at vmax: no force, f_v = 0
    l_new, v, f_t, f_a = mt.fibre_step(L_OPT, L_SLACK + L_OPT - 0.02, 1.0, dt, F_MAX, L_OPT,
                                       L_SLACK, 1.0, VMAX)
    assert l_new == pytest.approx(L_OPT - step, rel=1e-12)
    assert f_t == 0.0 and f_a == pytest.approx(0.0, abs=1e-9)


def test_rising_activation_shortens_the_fibre_and_raises_force_to_the_isometric_level():
    dt = 0.001
    l_mtu = L_SLACK + 1.2 * L_OPT
    a = mt.MIN_ACTIVATION
    l_ce = mt.equilibrium_fibre_length(l_mtu, a, F_MAX, L_OPT, L_SLACK, 1.0)
    l_full = mt.equilibrium_fibre_length(l_mtu, 1.0, F_MAX, L_OPT, L_SLACK, 1.0)
    strain_full = (l_mtu - l_full) / L_SLACK - 1.0
    f_full = F_MAX * (strain_full / 0.04) ** 2                 # the a = 1 isometric force
    lengths, forces, speeds = [l_ce], [], []
    for _ in range(1500):                                    # 1.5 s with full excitation
        a = mt.activation_step(a, 1.0, dt, mt.MIN_ACTIVATION)
        l_ce, v, f_t, _ = mt.fibre_step(l_ce, l_mtu, a, dt, F_MAX, L_OPT, L_SLACK, 1.0, VMAX)
        lengths.append(l_ce)
        forces.append(f_t)
        speeds.append(v)
    assert np.all(np.diff(lengths) <= 1e-12)                  # it shortens
    assert np.all(np.array(speeds) >= -1e-9)
    assert np.all(np.diff(forces) >= -1e-6)                   # the force only rises
    assert forces[-1] == pytest.approx(f_full, rel=1e-3)
    assert lengths[-1] == pytest.approx(l_full, abs=1e-6)
    assert max(forces) <= f_full * (1 + 1e-6)


def _elastic_energy(l_ce, l_mtu):
    """Tendon + parallel + buffer elastic energy (J), the integrals of the element forces:
    tendon F_max l_slack ε³/(3 ε_ref²); parallel F_max l_opt (x − 1)³/(3 W²) for x > 1;
    buffer F_max l_opt (1 − W − x)³/(3 (W/2)²) for x < 1 − W (x = l_norm, cos = 1)."""
    eps = max((l_mtu - l_ce) / L_SLACK - 1.0, 0.0)
    x = l_ce / L_OPT
    e = F_MAX * L_SLACK * eps ** 3 / (3 * 0.04 ** 2)
    e += F_MAX * L_OPT * max(x - 1.0, 0.0) ** 3 / (3 * 0.56 ** 2)
    e += F_MAX * L_OPT * max(0.44 - x, 0.0) ** 3 / (3 * 0.28 ** 2)
    return e


def test_slow_stretch_of_an_active_mtu_makes_the_fibre_absorb_work_and_conserves_energy():
    dt, a = 0.001, 0.5
    l_mtu = L_SLACK + L_OPT
    l_ce = mt.equilibrium_fibre_length(l_mtu, a, F_MAX, L_OPT, L_SLACK, 1.0)
    e0 = _elastic_energy(l_ce, l_mtu)
    f_prev = F_MAX * mt.tendon_force((l_mtu - l_ce) / L_SLACK - 1.0)
    work_in = work_ce = 0.0
    for _ in range(1000):                                   # 2 cm in 1 s: 0.02 m/s
        l_mtu += 0.02 * dt
        l_ce, v, f_t, f_a = mt.fibre_step(l_ce, l_mtu, a, dt, F_MAX, L_OPT, L_SLACK, 1.0, VMAX)
        work_in += 0.5 * (f_prev + f_t) * 0.02 * dt
        work_ce += f_a * v * dt
        f_prev = f_t
    assert work_ce < 0.0                                     # the lengthening fibre absorbs work
    # work done on the MTU = elastic energy stored − work done by the contractile element
    stored = _elastic_energy(l_ce, l_mtu) - e0
    assert work_in == pytest.approx(stored - work_ce, rel=1e-3)


def test_quick_release_makes_the_fibre_shorten_and_do_positive_work_into_the_tendon():
    dt, a = 0.001, 1.0
    l_mtu = L_SLACK + 1.4 * L_OPT
    l_ce = mt.equilibrium_fibre_length(l_mtu, a, F_MAX, L_OPT, L_SLACK, 1.0)
    l_mtu -= 0.005                                          # released by 5 mm, then held
    e0 = _elastic_energy(l_ce, l_mtu)
    work_ce = 0.0
    for _ in range(1000):
        l_ce, v, _, f_a = mt.fibre_step(l_ce, l_mtu, a, dt, F_MAX, L_OPT, L_SLACK, 1.0, VMAX)
        assert v >= -1e-9
        work_ce += f_a * v * dt
    assert work_ce > 0.0
    # with l_MTU fixed the fibre's shortening re-stretches the tendon: the contractile
    # element's work is the elastic energy gained (the parallel element gives some back)
    assert work_ce == pytest.approx(_elastic_energy(l_ce, l_mtu) - e0, rel=0.01)


# ---------------------------------------------------------------------------------------
# activation, mass and energetics


def test_activation_step_is_the_exact_first_order_response():
    a_min = mt.MIN_ACTIVATION
    # from 0.01 to u = 1 over one time constant: 1 − 0.99 e⁻¹ = 0.6358000
    assert mt.activation_step(0.01, 1.0, 0.01, a_min) == pytest.approx(1.0 - 0.99 * math.exp(-1.0), rel=1e-12)
    assert mt.activation_step(0.01, 1.0, 0.01, a_min) == pytest.approx(0.6358, abs=1e-4)
    # two half steps equal one whole step (the update is exact, not a discretisation)
    half = mt.activation_step(mt.activation_step(0.3, 0.8, 0.004, a_min), 0.8, 0.004, a_min)
    assert half == pytest.approx(mt.activation_step(0.3, 0.8, 0.008, a_min), rel=1e-12)
    # excitation is clipped to [minimum activation, 1]
    assert mt.activation_step(0.01, 0.0, 0.05, a_min) == pytest.approx(0.01, rel=1e-12)
    assert mt.activation_step(0.5, 3.0, 0.01, a_min) == pytest.approx(mt.activation_step(0.5, 1.0, 0.01, a_min))
    # a lower floor lets a silent muscle relax further: 0.01 → 0.001 after 5 τ
    relaxed = mt.activation_step(0.01, 0.0, 0.05, 0.001)
    assert relaxed == pytest.approx(0.001 + 0.009 * math.exp(-5.0), rel=1e-12)


def test_soleus_muscle_mass_from_specific_tension_and_density():
    # 4000 N / 0.25e6 Pa × 1059.7 kg/m³ × 0.04 m = 0.016 m² × 42.388 kg/m² = 0.678208 kg
    assert mt.muscle_mass_kg(4000.0, 0.04) == pytest.approx(0.678208, rel=1e-9)


def test_umberger_power_of_a_shortening_fibre_below_optimal_length_by_hand():
    # excitation 0.6 > activation 0.5, so A = 0.6; f = 0.5, S = 1.5, l_norm = 0.9 (no scaling)
    # h_AM = (128 × 0.5 + 25) × 0.6^0.6 × 1.5 = 89 × 0.736022 × 1.5 = 98.2590 W/kg
    # v = 0.12 m/s, l_opt = 0.05 m: v̄ = 2.4 l_opt/s; Vmax = 12: α_ST = 100/4.8 = 20.8333,
    # α_FT = 153/12 = 12.75; h_S = (min(50, 100) × 0.5 + 30.6 × 0.5) × 0.36 × 1.5 = 21.762 W/kg
    # m = 0.2 kg: AM = 19.6518 W, S = 4.3524 W; work = 500 N × 0.12 m/s = 60 W
    total, am, s, work = mt.umberger_fibre_power(0.6, 0.5, 0.9, 0.12, 500.0, 0.2, 0.5, 12.0, 0.05)
    assert am == pytest.approx(0.2 * 89 * 0.6 ** 0.6 * 1.5, rel=1e-12)
    assert am == pytest.approx(19.6518, abs=1e-3)
    assert s == pytest.approx(4.3524, rel=1e-9)
    assert work == pytest.approx(60.0, rel=1e-12)
    assert total == pytest.approx(19.6518 + 4.3524 + 60.0, abs=1e-3)
    assert total == pytest.approx(am + s + work, rel=1e-14)


def test_umberger_power_of_a_lengthening_fibre_beyond_optimal_length_by_hand():
    # excitation 0.3 < activation 0.5: A = 0.4; f = 0.3; l_norm = 1.28: f_l = 0.05^0.125 = 0.687656
    # h_AM = (128 × 0.3 + 25) × 0.4^0.6 × 1.5 × (0.4 + 0.6 f_l) = 63.4 × 0.577080 × 1.5 × 0.812594
    #      = 44.5960 W/kg
    # v = −0.06 m/s, l_opt 0.05 m: v̄ = −1.2/s; h_S = 4 × 20.8333 × 1.2 × 0.4 × 1.5 × f_l
    #      = 60 × 0.687656 = 41.2594 W/kg
    # m = 0.2 kg: heat 17.1711 W; work = 200 N × (−0.06 m/s) = −12 W; total 5.1711 W
    f_l = 0.05 ** 0.125
    total, am, s, work = mt.umberger_fibre_power(0.3, 0.5, 1.28, -0.06, 200.0, 0.2, 0.3, 12.0, 0.05)
    assert am == pytest.approx(0.2 * 63.4 * 0.4 ** 0.6 * 1.5 * (0.4 + 0.6 * f_l), rel=1e-12)
    assert am == pytest.approx(8.9192, abs=1e-3)
    assert s == pytest.approx(0.2 * 60.0 * f_l, rel=1e-12)
    assert work == pytest.approx(-12.0, rel=1e-12)
    assert total == pytest.approx(17.1711 - 12.0, abs=1e-3)
    # 300 N instead: 17.1711 − 18 < 0, and the total is not allowed below zero
    total, _, _, work = mt.umberger_fibre_power(0.3, 0.5, 1.28, -0.06, 300.0, 0.2, 0.3, 12.0, 0.05)
    assert work == pytest.approx(-18.0) and total == 0.0


def test_umberger_heat_floor_of_one_watt_per_kg_is_shared_in_proportion():
    # A = 0.001, f = 0: h_AM = 25 × 0.001^0.6 × 1.5 = 25 × 0.0158489 × 1.5 = 0.594335 W/kg;
    # lengthening v̄ = −2.4/s: h_S = 4 × 20.8333 × 2.4 × 0.001 × 1.5 = 0.3 W/kg; the sum
    # 0.894335 W/kg is raised to 1 W/kg, each part by 1/0.894335
    total, am, s, work = mt.umberger_fibre_power(0.001, 0.001, 1.0, -0.12, 0.0, 1.0, 0.0, 12.0, 0.05)
    h_am = 25 * 0.001 ** 0.6 * 1.5
    assert am == pytest.approx(h_am / (h_am + 0.3), rel=1e-9)
    assert s == pytest.approx(0.3 / (h_am + 0.3), rel=1e-9)
    assert am + s == pytest.approx(1.0, rel=1e-12)
    assert work == 0.0 and total == pytest.approx(1.0, rel=1e-12)


def test_umberger_fibre_heat_equals_muscle_py_at_or_below_optimal_length():
    # muscle.py's x = v / vmax (m/s) with vmax = vmax_lengths_per_s × l_opt: α_ST v̄ = 250 x
    l_opt, vmax_l, mass = 0.06, 10.0, 0.3
    for a in (0.01, 0.2, 0.7, 1.0):
        for x in np.linspace(-1.0, 1.0, 41):
            for f in (0.0, 0.5, 0.8):
                for l_norm in (0.6, 1.0):
                    v = x * vmax_l * l_opt
                    total, am, s, work = mt.umberger_fibre_power(a, a, l_norm, v, 0.0, mass, f,
                                                                 vmax_l, l_opt)
                    heat = float(muscle.umberger_heat_rate_W_per_kg(a, x, f))
                    assert am + s == pytest.approx(mass * heat, rel=1e-12)
                    assert total == pytest.approx(mass * heat, rel=1e-12)


def test_minetti_alexander_fibre_power_equals_muscle_metabolic_power():
    f_max, vmax_m_per_s = 4000.0, VMAX * L_OPT          # the fibre's F_max and vmax (0.24 m/s)
    for a in (0.01, 0.5, 1.0):
        for v in np.linspace(-0.3, 0.3, 25):
            expected = float(muscle.metabolic_power(a, f_max, vmax_m_per_s, v))
            assert mt.minetti_alexander_fibre_power(a, v, f_max, vmax_m_per_s) == pytest.approx(
                expected, rel=1e-12)
    # isometric: α T0 vmax φ(0) = 1 × 4000 × 0.24 × 0.054 = 51.84 W
    assert mt.minetti_alexander_fibre_power(1.0, 0.0, f_max, vmax_m_per_s) == pytest.approx(51.84)


def test_kernels_are_callable_from_compiled_code():
    @njit
    def one_step(l_ce, l_mtu, a, u, dt):
        a = mt.activation_step(a, u, dt, mt.MIN_ACTIVATION)
        l_new, v, f_t, f_a = mt.fibre_step(l_ce, l_mtu, a, dt, 4000.0, 0.04, 0.26, 1.0, 6.0)
        p = mt.umberger_fibre_power(u, a, l_new / 0.04, v, f_a, mt.muscle_mass_kg(4000.0, 0.04),
                                    0.5, 6.0, 0.04)[0]
        p += mt.minetti_alexander_fibre_power(a, v, 4000.0, 0.24)
        return l_new, f_t, p, mt.equilibrium_fibre_length(l_mtu, a, 4000.0, 0.04, 0.26, 1.0)

    l_new, f_t, p, l_eq = one_step(0.04, 0.30, 0.5, 0.5, 0.002)
    assert 0.0 < l_new < 0.30 and f_t > 0.0 and p > 0.0 and l_eq > 0.0
