"""Tests for pipeline/muscle_tendon_model.py in the compiled model (issue 22): the MTU geometry,
the tendon's generalised forces and their Jacobian, anatomy of the torques, the per-step fibre
update and its retry, and that the 2003 rigid model is untouched.

References are independent of the code under test: MTU lengths from
`pipeline.morphology.mtu_length_m` (a separate Python implementation of Geyer & Herr 2010's
geometry) and, for one unit, from the span table's numbers written out here; velocities and
Jacobians from central finite differences; tendon forces from F_max (ε/ε_ref)², ε_ref = 0.04
(REFLEX.md "GH muscles"); torque signs from anatomy (which way each muscle turns each joint),
with the flexion sense checked against the body's geometry.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pipeline import muscle_tendon as mt
from pipeline import muscle_tendon_model as mtm
from pipeline.errors import UserError
from pipeline.model import BodyModel
from pipeline.morphology import load_morphology, mtu_length_m, mtu_moment_arms_m
from pipeline.settings import ModelSettings

REPO = Path(__file__).resolve().parents[1]
HUMAN_DIR = REPO / "morphologies" / "human"
EPS_REF = 0.04          # GH tendon strain at F_max
W = 0.56                # GH force-length width
C_FL = math.log(0.05)   # GH force-length shape

# Anatomy: the sense (+1 flexion, −1 extension) each muscle group turns each joint kind it
# crosses (ankle flexion = plantarflexion). Written from anatomy, not from the span table.
ANATOMY = {
    "hip_flexor": {"hip": +1},
    "gluteus": {"hip": -1},
    "hamstrings": {"hip": -1, "knee": +1},
    "vasti": {"knee": -1},
    "gastrocnemius": {"knee": +1, "ankle": +1},
    "soleus": {"ankle": +1},
    "tibialis_anterior": {"ankle": -1},
}


@pytest.fixture(scope="module")
def human():
    return load_morphology(HUMAN_DIR)


@pytest.fixture(scope="module")
def model(human):
    return BodyModel(human, ModelSettings(muscle_model="muscle_tendon"))


def _random_flexion(model, rng, margin=0.05):
    """{joint name: flexion (rad)} drawn inside each joint's range of motion (less a margin)."""
    body = model.body
    out = {}
    for j, name in enumerate(body.joint_names):
        sign = body.joint_flexion_sign[j]
        lo, hi = sorted((sign * body.joint_lower[j], sign * body.joint_upper[j]))
        out[name] = float(rng.uniform(lo + margin, hi - margin))
    return out


def _q_of(model, flexion, root=(0.3, 1.4, 0.1)):
    """Coordinates with the joints at ``flexion`` (rad) and the HAT at ``root`` (x, y, angle)."""
    body = model.body
    q = np.zeros(model.ncoord)
    q[0], q[1], q[2] = root
    for j, name in enumerate(body.joint_names):
        q[body.joint_coord[j]] = body.joint_flexion_sign[j] * flexion[name]
    return q


def _lengths(model, q, qt=None):
    n = len(model.morphology.muscle_tendon_units)
    lengths, velocities = np.empty(n), np.empty(n)
    mtm.mtu_lengths(model.mtu, np.asarray(q, float), np.zeros(model.ncoord) if qt is None else np.asarray(qt, float),
                    lengths, velocities)
    return lengths, velocities


def _set_strains(model, q, strains: dict):
    """Fibres at equilibrium (activation 0.01) in pose q, then the named units' fibres set so that
    their tendons have the given strain: l_CE = (l_MTU − l_slack (1 + ε)) / cos α."""
    units = model.morphology.muscle_tendon_units
    mtm.initialise_fibres(model.mtu, np.asarray(q, float), 0.01)
    state = mtm.state_view(model.mtu)
    lengths, _ = _lengths(model, q)
    for i, u in enumerate(units):
        if u.name in strains:
            state[i, mtm.X_LCE] = (lengths[i] - u.tendon_slack_length_m * (1.0 + strains[u.name])) / u.cos_pennation
    return state


def _slacken_all(model, q):
    """Every fibre as long as its MTU (l_CE cos α = l_MTU): tendon strain −1, no force."""
    lengths, _ = _lengths(model, q)
    state = mtm.state_view(model.mtu)
    for i, u in enumerate(model.morphology.muscle_tendon_units):
        state[i, mtm.X_LCE] = lengths[i] / u.cos_pennation
    return state


def _forces(model, q, qt=None):
    out, _, _ = model.forces(0.0, q, np.zeros(model.ncoord) if qt is None else qt, detail=False)
    return out


# ---------------------------------------------------------------------------------------
# geometry


def test_compiled_mtu_lengths_equal_the_morphology_reference_at_random_poses(model):
    rng = np.random.default_rng(22)
    units = model.morphology.muscle_tendon_units
    assert len(units) == 14
    for _ in range(8):
        flexion = _random_flexion(model, rng)
        root = (rng.uniform(-1, 1), rng.uniform(0.5, 1.5), rng.uniform(-0.5, 0.5))
        lengths, _ = _lengths(model, _q_of(model, flexion, root))
        expected = np.array([mtu_length_m(u, flexion) for u in units])
        np.testing.assert_allclose(lengths, expected, rtol=0, atol=1e-13)


def test_right_hamstrings_length_by_hand_from_the_span_table(human, model):
    """GH geometry written out for the right hamstrings (REFLEX.md, scaled ×0.876 in the table):
    l = l_opt + l_slack + ρ_h r0_h (θ_hip − 25°) − ρ_k r0_k (sin θ_knee − sin 0)."""
    ham = [i for i, u in enumerate(human.muscle_tendon_units) if u.name == "right_hamstrings"][0]
    hip, knee = math.radians(40.0), math.radians(35.0)
    flexion = {name: 0.0 for name in model.body.joint_names}
    flexion.update(right_hip=hip, right_knee=knee)
    lengths, _ = _lengths(model, _q_of(model, flexion))
    by_hand = (0.0876 + 0.27156 + 0.7 * 0.07008 * (hip - math.radians(25.0))
               - 0.7 * 0.0438 * (math.sin(knee) - math.sin(0.0)))
    assert lengths[ham] == pytest.approx(by_hand, abs=1e-12)


def test_mtu_lengthening_velocity_is_the_derivative_of_length_along_the_joint_velocity(model):
    rng = np.random.default_rng(7)
    units = model.morphology.muscle_tendon_units
    body = model.body
    h = 1e-6
    for _ in range(5):
        flexion = _random_flexion(model, rng, margin=0.1)
        omega = {name: float(rng.normal()) for name in body.joint_names}  # flexion rates, rad/s
        qt = np.zeros(model.ncoord)
        qt[:3] = rng.normal(size=3)  # the HAT's own motion does not stretch any unit
        for j, name in enumerate(body.joint_names):
            qt[body.joint_coord[j]] = body.joint_flexion_sign[j] * omega[name]
        _, velocities = _lengths(model, _q_of(model, flexion), qt)
        plus = {k: flexion[k] + h * omega[k] for k in flexion}
        minus = {k: flexion[k] - h * omega[k] for k in flexion}
        fd = np.array([(mtu_length_m(u, plus) - mtu_length_m(u, minus)) / (2 * h) for u in units])
        # central differences: truncation h² l''' ~ 1e-14, round-off 1e-16 × 0.4 m / 1e-6 ~ 1e-10 m/s
        np.testing.assert_allclose(velocities, fd, rtol=0, atol=1e-8)


# ---------------------------------------------------------------------------------------
# forces


def test_flexion_sign_matches_the_body_geometry(model):
    """The flexion sense used below, checked against the skeleton: hip flexion swings the knee
    forward, knee flexion swings the ankle back, ankle flexion (plantarflexion) lowers the toes."""
    body = model.body
    seg = {n: i for i, n in enumerate(body.segment_names)}
    q0 = model.standing_q
    d = 0.05
    for j, name in enumerate(body.joint_names):
        side, kind = name.split("_", 1)
        q = q0.copy()
        q[body.joint_coord[j]] += body.joint_flexion_sign[j] * d
        if kind == "hip":
            point = (seg[f"{side}_shank"], (0.0, 0.0))  # the knee
            before, after = (model.positions(x, [point[0]], [point[1]])[0, 0] for x in (q0, q))
            assert after > before + 0.01, name
        elif kind == "knee":
            point = (seg[f"{side}_foot"], (0.0, 0.0))  # the ankle
            before, after = (model.positions(x, [point[0]], [point[1]])[0, 0] for x in (q0, q))
            assert after < before - 0.01, name
        else:
            foot = [i for i, c in enumerate(model.morphology.contacts) if c.side == side]
            toe = max(foot, key=lambda i: model.contact_positions(q0)[i, 0])
            before, after = model.contact_positions(q0)[toe, 1], model.contact_positions(q)[toe, 1]
            assert after < before - 0.002, name


@pytest.mark.parametrize("group", list(ANATOMY))
def test_each_mtu_turns_its_joints_the_anatomical_way_and_only_its_joints(model, group):
    """A unit whose fibre is shorter than equilibrium (tendon taut) adds torque in the anatomical
    sense (flexion_sign × generalised force) on each joint it crosses, on both sides, at random
    poses in range; nothing on the joints it does not cross nor on the HAT's x, y, angle (the
    tendon's pull is internal to the body)."""
    rng = np.random.default_rng(100 + list(ANATOMY).index(group))  # deterministic per group
    body = model.body
    units = model.morphology.muscle_tendon_units
    for side in ("right", "left"):
        i = [k for k, u in enumerate(units) if u.group == group and u.side == side][0]
        unit = units[i]
        for _ in range(4):
            # a pose in range (in the air: no contact) where the fibre, shortened from its
            # equilibrium (activation 0.01) by 2 % of the tendon's slack length and at least to a
            # 2 % tendon strain (a slack-tendon equilibrium has a negative one), is still at least
            # 0.3 l_opt long (a very flexed knee and plantarflexed ankle leave the gastrocnemius
            # shorter than its tendon's slack length: no fibre can stretch it there)
            for _ in range(200):
                q = _q_of(model, _random_flexion(model, rng), root=(0.0, 2.0, 0.2))
                state = _set_strains(model, q, {})
                lengths, _ = _lengths(model, q)
                shorter = min(state[i, mtm.X_LCE] - 0.02 * unit.tendon_slack_length_m,
                              lengths[i] - 1.02 * unit.tendon_slack_length_m) / unit.cos_pennation
                if shorter > 0.3 * unit.optimal_fibre_length_m:
                    break
            before = _forces(model, q)
            state[i, mtm.X_LCE] = shorter
            assert lengths[i] - shorter * unit.cos_pennation > 1.019 * unit.tendon_slack_length_m  # taut
            delta = _forces(model, q) - before
            for j, name in enumerate(body.joint_names):
                jside, kind = name.split("_", 1)
                c = body.joint_coord[j]
                expected = ANATOMY[group].get(kind) if jside == side else None
                if expected is None:
                    assert delta[c] == 0.0, (unit.name, name)
                else:
                    assert expected * body.joint_flexion_sign[j] * delta[c] > 1.0, (unit.name, name, delta[c])
            np.testing.assert_array_equal(delta[:3], 0.0)


def test_tendon_generalised_force_is_minus_force_times_length_gradient_by_hand(model):
    """Right hamstrings alone (all others slack), tendon strain 2.5 %: F = F_max (ε/ε_ref)²
    = 3645 × (0.025/0.04)² = 1423.83 N (GH's 3000 N × 0.8505 / ρ 0.7); Q_c = −F ∂l/∂q_c with ∂l/∂θ_hip = ρ r0 = 0.7 × 0.07008
    (constant arm, extensor) and ∂l/∂θ_knee = −ρ r0 cos(θ_knee − 0) = −0.7 × 0.0438 cos θ_knee
    (cosine arm, flexor), ∂θ/∂q = flexion sign."""
    body = model.body
    units = model.morphology.muscle_tendon_units
    i = [k for k, u in enumerate(units) if u.name == "right_hamstrings"][0]
    flexion = {name: 0.0 for name in body.joint_names}
    flexion.update(right_hip=math.radians(30.0), right_knee=math.radians(50.0), left_hip=math.radians(-5.0))
    q = _q_of(model, flexion, root=(0.0, 2.0, 0.0))
    mtm.initialise_fibres(model.mtu, q, 0.01)
    state = _slacken_all(model, q)
    slack = _forces(model, q)
    strain = 0.025
    lengths, _ = _lengths(model, q)
    state[i, mtm.X_LCE] = lengths[i] - 0.27156 * (1.0 + strain)  # pennation 0
    delta = _forces(model, q) - slack
    force = 3645.0 * (strain / EPS_REF) ** 2
    assert force == pytest.approx(1423.828125, rel=1e-12)
    assert mt.tendon_force(strain) * 3645.0 == pytest.approx(force, rel=1e-12)
    arms = {"right_hip": 0.7 * 0.07008, "right_knee": -0.7 * 0.0438 * math.cos(flexion["right_knee"])}
    # and the morphology's reference moment arms agree with the hand values
    for joint, arm in mtu_moment_arms_m(units[i], flexion).items():
        assert arm == pytest.approx(arms[joint], rel=1e-12)
    expected = np.zeros(model.ncoord)
    for j, name in enumerate(body.joint_names):
        if name in arms:
            expected[body.joint_coord[j]] = -force * arms[name] * body.joint_flexion_sign[j]
    np.testing.assert_allclose(delta, expected, rtol=1e-10, atol=1e-9)


def test_analytic_jacobian_with_taut_tendons_matches_central_finite_differences(model):
    """∂f/∂q and ∂f/∂q̇ of `BodyModel.derivatives` (tree + limits + MTU forces) against central
    differences of its f, with four tendons stretched 3 % (two of them biarticular, so their
    hip-knee and knee-ankle couplings are tested) and the others at equilibrium, body in the air.

    Tolerance: with h = 1e-6 the truncation error h² f'''/6 is ~1e-9 of |J| and the round-off
    ε_mach |f| / h ~ 2e-16 × 1e3 N / 1e-6 ~ 2e-7 N m/rad, against max |J| ~ 3e3 N m/rad: 1e-7 of
    max |J| is far above both and far below any missing or wrong term (the biarticular
    couplings are ~1e2, one percent of a diagonal term is ~30)."""
    rng = np.random.default_rng(3)
    body = model.body
    q = _q_of(model, _random_flexion(model, rng, margin=0.15), root=(0.0, 2.0, 0.15))
    qt = np.zeros(model.ncoord)
    qt[:-1] = rng.normal(scale=0.5, size=model.ncoord - 1)
    _set_strains(model, q, {"right_soleus": 0.03, "left_hamstrings": 0.03, "right_gastrocnemius": 0.03,
                            "left_vasti": 0.03})
    f, Jq, Jv = model.derivatives(0.0, q, qt)
    n = model.ncoord
    Jq_fd, Jv_fd = np.zeros((n, n)), np.zeros((n, n))
    h = 1e-6
    for c in range(n - 1):
        dq = np.zeros(n)
        dq[c] = h
        Jq_fd[:, c] = (model.derivatives(0.0, q + dq, qt)[0] - model.derivatives(0.0, q - dq, qt)[0]) / (2 * h)
        Jv_fd[:, c] = (model.derivatives(0.0, q, qt + dq)[0] - model.derivatives(0.0, q, qt - dq)[0]) / (2 * h)
    scale = np.abs(Jq_fd).max()
    assert scale > 1e3  # the stretched tendons dominate
    np.testing.assert_allclose(Jq, Jq_fd, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(Jv, Jv_fd, rtol=0, atol=1e-7 * max(np.abs(Jv_fd).max(), 1.0))
    coord = {name: body.joint_coord[j] for j, name in enumerate(body.joint_names)}
    # the biarticular couplings are there (not only a diagonal)
    assert abs(Jq[coord["left_hip"], coord["left_knee"]]) > 10.0
    assert abs(Jq[coord["right_knee"], coord["right_ankle"]]) > 10.0


# ---------------------------------------------------------------------------------------
# the per-step fibre update


def _fresh(human, energetics="umberger2003"):
    return BodyModel(human, ModelSettings(muscle_model="muscle_tendon", energetics=energetics))


def test_retried_step_restores_the_fibre_state_and_takes_back_the_total_energy(human):
    """`begin_step` twice with the same start (the solver redoes a failed step from its start):
    the fibres and activations are back at the step's start, and redoing the step gives the
    first attempt's state and total energies, not twice the energy."""
    model = _fresh(human)
    q = model.standing_q.copy()
    qt = np.zeros(model.ncoord)
    qt[model.body.joint_coord[0]] = 1.0   # the right hip flexing: the fibres move and work
    mtm.initialise_fibres(model.mtu, q, 0.01)
    excitation = np.full(14, 0.5)
    dt = 0.002
    # one accepted step first, so the retried one does not start from zero energy
    assert mtm.begin_step(model.mtu, 0.0, dt)
    mtm.advance_units(model.mtu, q, qt, excitation, dt)
    start_state = mtm.state_view(model.mtu)[:, [mtm.X_LCE, mtm.X_ACT]].copy()
    start_energy = mtm.global_view(model.mtu)[[mtm.G_E_TOTAL, mtm.G_E_OTHER]].copy()
    assert mtm.begin_step(model.mtu, dt, 2 * dt)
    mtm.advance_units(model.mtu, q, qt, excitation, dt)
    first_state = mtm.state_view(model.mtu).copy()
    first_energy = mtm.global_view(model.mtu)[[mtm.G_E_TOTAL, mtm.G_E_OTHER]].copy()
    assert np.all(first_energy > start_energy)
    assert not mtm.begin_step(model.mtu, dt, 2 * dt)  # a retry
    np.testing.assert_array_equal(mtm.state_view(model.mtu)[:, [mtm.X_LCE, mtm.X_ACT]], start_state)
    np.testing.assert_allclose(mtm.global_view(model.mtu)[[mtm.G_E_TOTAL, mtm.G_E_OTHER]], start_energy,
                               rtol=1e-12)
    mtm.advance_units(model.mtu, q, qt, excitation, dt)
    np.testing.assert_array_equal(mtm.state_view(model.mtu), first_state)
    np.testing.assert_allclose(mtm.global_view(model.mtu)[[mtm.G_E_TOTAL, mtm.G_E_OTHER]], first_energy,
                               rtol=1e-12)
    # a retry with half the step (the solver's step reduction): the energy is the start's plus
    # half a step's power, the failed attempt's is gone
    assert not mtm.begin_step(model.mtu, dt, 1.5 * dt)
    mtm.advance_units(model.mtu, q, qt, excitation, 0.5 * dt)
    power = mtm.global_view(model.mtu)[[mtm.G_POWER, mtm.G_POWER_OTHER]]
    np.testing.assert_allclose(mtm.global_view(model.mtu)[[mtm.G_E_TOTAL, mtm.G_E_OTHER]],
                               start_energy + power * 0.5 * dt, rtol=1e-12)


def test_retried_step_does_not_double_the_energy_parts(human):
    """The report's cost split (activation-maintenance, shortening, work: G_E_MAINTENANCE,
    G_E_SHORTENING, G_E_WORK, written to the trajectory as muscle_energy_*_J) must be taken back
    on a retried step like the total, else every retry counts the step twice."""
    model = _fresh(human)
    q = model.standing_q.copy()
    qt = np.zeros(model.ncoord)
    qt[model.body.joint_coord[0]] = 1.0
    mtm.initialise_fibres(model.mtu, q, 0.01)
    excitation = np.full(14, 0.5)
    parts = [mtm.G_E_MAINTENANCE, mtm.G_E_SHORTENING, mtm.G_E_WORK]
    assert mtm.begin_step(model.mtu, 0.0, 0.002)
    mtm.advance_units(model.mtu, q, qt, excitation, 0.002)
    once = mtm.global_view(model.mtu)[parts].copy()
    assert np.all(np.abs(once) > 0.0)
    assert not mtm.begin_step(model.mtu, 0.0, 0.002)
    mtm.advance_units(model.mtu, q, qt, excitation, 0.002)
    np.testing.assert_allclose(mtm.global_view(model.mtu)[parts], once, rtol=1e-12)


def test_held_pose_with_constant_excitation_settles_at_the_static_fibre_equilibrium(human):
    """At a fixed pose (q̇ = 0) and constant excitation u the per-step update converges to the
    static balance at activation u: F_max (ε/ε_ref)² = cos α F_max (u f_l + f_PE − f_BE) with
    f_l = exp(ln 0.05 |(l/l_opt − 1)/0.56|³) (written out here), the same fibre length as
    `equilibrium_fibre_length`, no fibre velocity, the MTU length unchanged; the energy is the
    sum of the steps' power × dt."""
    model = _fresh(human)
    rng = np.random.default_rng(5)
    q = _q_of(model, _random_flexion(model, rng, margin=0.2), root=(0.0, 2.0, 0.0))
    units = model.morphology.muscle_tendon_units
    mtm.initialise_fibres(model.mtu, q, 0.01)
    lengths, _ = _lengths(model, q)
    u = 0.3
    excitation = np.full(len(units), u)
    dt = 0.002
    energy = 0.0
    for k in range(1000):  # 2 s
        mtm.begin_step(model.mtu, k * dt, (k + 1) * dt)
        mtm.advance_units(model.mtu, q, np.zeros(model.ncoord), excitation, dt)
        energy += mtm.global_view(model.mtu)[mtm.G_POWER] * dt
    state = mtm.state_view(model.mtu)
    np.testing.assert_allclose(state[:, mtm.X_ACT], u, rtol=1e-12)
    np.testing.assert_allclose(state[:, mtm.X_LMTU], lengths, rtol=0, atol=1e-15)
    np.testing.assert_allclose(state[:, mtm.X_VCE], 0.0, atol=1e-9)
    for i, unit in enumerate(units):
        lce = state[i, mtm.X_LCE]
        eq = mt.equilibrium_fibre_length(lengths[i], u, unit.max_isometric_force_N, unit.optimal_fibre_length_m,
                                         unit.tendon_slack_length_m, unit.cos_pennation)
        assert lce == pytest.approx(eq, rel=1e-7), unit.name
        x = lce / unit.optimal_fibre_length_m
        strain = (lengths[i] - lce * unit.cos_pennation) / unit.tendon_slack_length_m - 1.0
        tendon = unit.max_isometric_force_N * (max(strain, 0.0) / EPS_REF) ** 2
        f_l = math.exp(C_FL * abs((x - 1.0) / W) ** 3)
        f_pe = ((x - 1.0) / W) ** 2 if x > 1.0 else 0.0
        f_be = ((1.0 - W - x) / (W / 2)) ** 2 if x < 1.0 - W else 0.0
        fibre = unit.cos_pennation * unit.max_isometric_force_N * (u * f_l + f_pe - f_be)
        assert tendon == pytest.approx(fibre, rel=1e-6, abs=1e-6 * unit.max_isometric_force_N), unit.name
        assert state[i, mtm.X_FORCE] == pytest.approx(tendon, rel=1e-6, abs=1e-9), unit.name
        assert tendon > 0.0, unit.name  # a taut tendon: the balance is not the trivial slack one
    assert mtm.global_view(model.mtu)[mtm.G_E_TOTAL] == pytest.approx(energy, rel=1e-12)


@pytest.mark.parametrize("floor", [0.01, 0.001])
def test_silent_units_relax_to_the_minimum_activation_and_pay_umberger_heat_there(human, floor):
    """With zero excitation every unit's activation falls to ModelSettings.minimum_activation
    (GH's 0.01 by default), and its activation–maintenance heat there is Umberger's
    1.5 (128 f_FT + 25) A^0.6 W/kg times its mass F_max / 0.25 MPa × 1059.7 kg/m³ × l_opt (written
    out here), at least the 1 W/kg floor: the floor's cost the searched gaits pay while a muscle is
    silent."""
    model = BodyModel(human, ModelSettings(muscle_model="muscle_tendon", energetics="umberger2003",
                                           minimum_activation=floor))
    assert mtm.minimum_activation(model.mtu) == floor
    q = model.standing_q.copy()
    units = model.morphology.muscle_tendon_units
    mtm.initialise_fibres(model.mtu, q, 0.2)
    dt = 0.002
    for k in range(200):  # 0.4 s = 40 τ
        mtm.begin_step(model.mtu, k * dt, (k + 1) * dt)
        mtm.advance_units(model.mtu, q, np.zeros(model.ncoord), np.zeros(len(units)), dt)
    state = mtm.state_view(model.mtu)
    np.testing.assert_allclose(state[:, mtm.X_ACT], floor, rtol=1e-9)
    np.testing.assert_allclose(state[:, mtm.X_EXC], floor, rtol=0)
    heat = 0.0
    for i, unit in enumerate(units):
        mass = unit.max_isometric_force_N / 0.25e6 * 1059.7 * unit.optimal_fibre_length_m
        rate = 1.5 * (128.0 * unit.fast_twitch_fraction + 25.0) * floor ** 0.6
        x = state[i, mtm.X_LCE] / unit.optimal_fibre_length_m
        if x > 1.0:  # lengthened: Umberger scales the rate by 0.4 + 0.6 f_l
            rate *= 0.4 + 0.6 * math.exp(C_FL * abs((x - 1.0) / W) ** 3)
        heat += mass * max(rate, 1.0)
    assert mtm.global_view(model.mtu)[mtm.G_P_MAINTENANCE] == pytest.approx(heat, rel=1e-6)


def test_minimum_activation_is_checked_and_kept_out_of_default_settings_identity():
    with pytest.raises(Exception, match="minimum_activation"):
        ModelSettings(minimum_activation=0.0)
    assert "minimum_activation" not in ModelSettings().as_dict()
    assert ModelSettings(minimum_activation=0.001).as_dict()["minimum_activation"] == 0.001


def test_the_muscle_force_basis_takes_each_units_mass_from_gh_s_own_force(human):
    """``muscle_mass_basis="muscle_force"``: each unit's mass is F_max × ρ / 0.25 MPa × 1059.7 kg/m³ ×
    l_opt (written out; ρ its spans' length factor), so the soleus, hip flexor and gluteus (ρ 0.5,
    F_max = GH's × 2) weigh half what the default fibre-force basis gives them and the others (ρ 0.7)
    0.7 of it; the silent floor's heat (the same state under both) scales with those masses, and
    nothing else in the step changes."""
    units = human.muscle_tendon_units
    ratios = {}
    for u in units:
        rho = sum(s.length_factor for s in u.spans) / len(u.spans)
        by_hand = u.max_isometric_force_N * rho / 0.25e6 * 1059.7 * u.optimal_fibre_length_m
        assert mtm.unit_muscle_mass_kg(u, "muscle_force") == pytest.approx(by_hand, rel=1e-12)
        ratios[u.group] = mtm.unit_muscle_mass_kg(u, "muscle_force") / mtm.unit_muscle_mass_kg(u)
    assert ratios["soleus"] == pytest.approx(0.5) and ratios["hip_flexor"] == pytest.approx(0.5)
    assert ratios["vasti"] == pytest.approx(0.7) and ratios["hamstrings"] == pytest.approx(0.7)
    per_leg = sum(mtm.unit_muscle_mass_kg(u, "muscle_force") for u in units if u.side == "right")
    assert 4.0 < per_leg < 5.0  # 4.6 kg a leg (7.5 on the fibre-force basis)
    with pytest.raises(ValueError, match="muscle mass basis"):
        mtm.unit_muscle_mass_kg(units[0], "volume")
    states, powers = [], []
    for basis in ("fibre_force", "muscle_force"):
        model = BodyModel(human, ModelSettings(muscle_model="muscle_tendon", energetics="umberger2003",
                                               muscle_mass_basis=basis))
        q = model.standing_q.copy()
        mtm.initialise_fibres(model.mtu, q, 0.01)
        for k in range(200):  # silent, standing still: the fibres settle, heat only
            mtm.begin_step(model.mtu, k * 0.002, (k + 1) * 0.002)
            mtm.advance_units(model.mtu, q, np.zeros(model.ncoord), np.zeros(len(units)), 0.002)
        states.append(mtm.state_view(model.mtu)[:, [mtm.X_LCE, mtm.X_ACT, mtm.X_FORCE]].copy())
        powers.append(mtm.state_view(model.mtu)[:, mtm.X_POWER].copy())
    np.testing.assert_array_equal(states[0], states[1])
    expected = [ratios[u.group] for u in units]
    np.testing.assert_allclose(powers[1] / powers[0], expected, rtol=1e-6)


def test_muscle_mass_basis_is_checked_and_kept_out_of_default_settings_identity():
    with pytest.raises(Exception, match="muscle_mass_basis"):
        ModelSettings(muscle_mass_basis="volume")
    assert "muscle_mass_basis" not in ModelSettings().as_dict()
    assert ModelSettings(muscle_mass_basis="muscle_force").as_dict()["muscle_mass_basis"] == "muscle_force"


# ---------------------------------------------------------------------------------------
# the 2003 rigid model


def test_default_rigid_2003_model_has_no_mtu_block_and_reads_only_its_controller(human):
    model = BodyModel(human)
    assert model.settings.muscle_model == "rigid_2003"
    assert model.mtu.size == 0
    assert model.tail.shape == model.controller.shape
    np.testing.assert_array_equal(model.tail, model.controller)
    assert np.shares_memory(model.tail, model.controller)


def test_rigid_2003_forces_do_not_depend_on_the_muscle_tendon_tables(human):
    """The same body with and without the optional MTU tables gives identical forces, power
    and Jacobian under the default settings, with a random controller schedule active."""
    stripped = dataclasses.replace(human, muscle_tendon_units=())
    rng = np.random.default_rng(11)
    levels = rng.uniform(-1, 1, size=(5, 6))
    results = []
    for morphology in (human, stripped):
        model = BodyModel(morphology)
        model.set_controller(np.full(5, 0.3), levels, trunk_reflex=(0.5, 0.1))
        q = model.standing_q.copy()
        q[3] += 0.2
        qt = np.linspace(-0.3, 0.3, model.ncoord)
        qt[-1] = 0.0
        out, det, power = model.forces(0.1, q, qt)
        f, Jq, Jv = model.derivatives(0.1, q, qt)
        results.append((out, det, power, f, Jq, Jv))
    for a, b in zip(*results):
        np.testing.assert_array_equal(a, b)
    assert results[0][2] > 0.0  # the rigid muscles are active


def test_muscle_tendon_model_needs_the_tables_and_the_generic_ode2_formulation(human):
    with pytest.raises(UserError, match="muscle_tendon_units.csv"):
        BodyModel(dataclasses.replace(human, muscle_tendon_units=()), ModelSettings(muscle_model="muscle_tendon"))
    with pytest.raises(UserError, match="generic_ode2"):
        BodyModel(human, ModelSettings(muscle_model="muscle_tendon", formulation="kinematic_tree"))
