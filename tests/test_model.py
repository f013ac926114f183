"""Physics tests of pipeline/model.py (SPEC §1–2) on the human 2003 morphology.

Reference values are derived here from the morphology tables with our own planar forward
kinematics (`Kinematics`), never from the code under test: body weight, lever-free statics,
the compound-pendulum period from the table inertias (parallel-axis theorem), mechanical
energy from segment masses, centres of mass and inertias, muscle path lengths and their
finite-difference derivatives, and the moment arms printed in SPEC §2.

Some tests need the HAT held still in the air (pendulum, joint limits without a floor). The
model offers no such option, so these add three Exudyn coordinate constraints (HAT x, y,
angle fixed) to a `BodyModel`'s own system: everything else — the kinematic tree, its
inertias, gravity and the compiled force function — is the model under test.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pipeline.controller import CHANNELS
from pipeline.model import BodyModel, ModelSettings
from pipeline.morphology import load_morphology
from pipeline import muscle as muscle_ref

REPO = Path(__file__).resolve().parents[1]
HUMAN_DIR = REPO / "morphologies" / "human"
G = 9.81
HUMAN_MASS_KG = 68.04  # SPEC §1: 39 + 2 (10.36 + 3.16 + 1.00)
NCOORD = 10            # hat x, y, angle, six joints, metabolic energy
SPEC_MOMENT_ARMS_M = {  # SPEC §2, |dL/dθ| in the standing pose
    "hip_extensor": 0.088, "hip_flexor": 0.056, "knee_extensor": 0.066,
    "knee_flexor": 0.026, "ankle_extensor": 0.057, "ankle_flexor": 0.054,
}


# ---------------------------------------------------------------------------------------
# independent planar kinematics from the tables


def _table_to_world(p):
    """Table point (x_distal, y_anterior) in the standing pose → (forward, up)."""
    return np.array([p[1], -p[0]], dtype=float)


def _rotate(angle, v):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


class Kinematics:
    """Forward kinematics of a morphology written from SPEC §1 (not from the model):
    q = [hip x, hip y, HAT angle, one counter-clockwise relative angle per joint, ...]."""

    def __init__(self, morphology, coordinate_names):
        self.m = morphology
        self.coord = {name: i for i, name in enumerate(coordinate_names)}
        self.joint_of = {j.child: j for j in morphology.joints}
        self.seg = {s.name: s for s in morphology.segments}

    def frames(self, q):
        origin, angle = {}, {}
        for s in self.m.segments:  # parents come first
            if s.parent is None:
                origin[s.name] = np.array([q[0], q[1]], dtype=float)
                angle[s.name] = q[2]
            else:
                j = self.joint_of[s.name]
                origin[s.name] = origin[s.parent] + _rotate(angle[s.parent], _table_to_world(j.position_m))
                angle[s.name] = angle[s.parent] + q[self.coord[j.name]]
        return origin, angle

    def point(self, q, segment, p, frames=None):
        origin, angle = frames or self.frames(q)
        return origin[segment] + _rotate(angle[segment], _table_to_world(p))

    def path_length(self, q, m, frames=None):
        f = frames or self.frames(q)
        pts = [self.point(q, p.segment, p.position_m, f) for p in m.path]
        return sum(float(np.linalg.norm(b - a)) for a, b in zip(pts[:-1], pts[1:]))

    def lengths(self, q):
        f = self.frames(q)
        return np.array([self.path_length(q, m, f) for m in self.m.muscles])

    def length_gradients(self, q, h=1e-6):
        """∂L/∂q (nmus, ncoord) by central differences."""
        q = np.asarray(q, dtype=float)
        grad = np.zeros((len(self.m.muscles), len(q)))
        for c in range(len(q)):
            dq = np.zeros(len(q))
            dq[c] = h
            grad[:, c] = (self.lengths(q + dq) - self.lengths(q - dq)) / (2 * h)
        return grad

    def mechanical_energy(self, q, qt, settings: ModelSettings, g=G):
        """Energies in J: kinetic, of which that of the centre of mass, gravitational, contact
        springs and limit springs."""
        q = np.asarray(q, dtype=float)
        qt = np.asarray(qt, dtype=float)
        h = 1e-6
        fp, fm, f0 = self.frames(q + h * qt), self.frames(q - h * qt), self.frames(q)
        kinetic = gravity = mass = 0.0
        momentum = np.zeros(2)
        for s in self.m.segments:
            v = (self.point(None, s.name, s.com_m, fp) - self.point(None, s.name, s.com_m, fm)) / (2 * h)
            w = (fp[1][s.name] - fm[1][s.name]) / (2 * h)
            kinetic += 0.5 * s.mass_kg * float(v @ v) + 0.5 * s.inertia_about_com_kg_m2 * w * w
            gravity += s.mass_kg * g * self.point(None, s.name, s.com_m, f0)[1]
            momentum += s.mass_kg * v
            mass += s.mass_kg
        contact = 0.0
        for c in self.m.contacts:
            y = self.point(None, c.segment, c.position_m, f0)[1]
            if y < 0:
                contact += 0.5 * settings.contact_stiffness_N_per_m * y * y
        limit = 0.0
        for j in self.m.joints:
            lo, hi = j.angle_range_rad
            th = q[self.coord[j.name]]
            over = max(th - hi, 0.0) + max(lo - th, 0.0)
            limit += 0.5 * settings.limit_stiffness_N_m_per_rad * over * over
        return {"kinetic": kinetic, "kinetic_cm": 0.5 * float(momentum @ momentum) / mass, "gravity": gravity,
                "contact": contact, "limit": limit}


# ---------------------------------------------------------------------------------------
# simulation helpers


def solver_settings(end_s, step_s=0.002, spectral_radius=0.8):
    """The Simulator's Exudyn settings (`pipeline.simulate.solver_settings`) for ``end_s`` s,
    at Newton 1e-5 with the Newton matrix kept across steps (Exudyn's default)."""
    import exudyn as exu

    from pipeline.simulate import SimulationSettings
    from pipeline.simulate import solver_settings as simulator_settings

    return simulator_settings(exu, SimulationSettings(step_s=step_s, time_limit_s=end_s, spectral_radius=spectral_radius,
                                                      newton_relative_tolerance=1e-5,
                                                      newton_jacobian_every_step=False))


def simulate(model: BodyModel, q0, qt0, end_s, step_s=0.002, spectral_radius=0.8):
    """Run the model's own Exudyn system from (q0, qt0); return times, q, qt at the start of
    every step and at the end."""
    import exudyn as exu

    exu.config.printToConsole = False
    mbs = model.mbs
    mbs.systemData.SetODE2Coordinates(list(map(float, q0)), exu.ConfigurationType.Initial)
    mbs.systemData.SetODE2Coordinates_t(list(map(float, qt0)), exu.ConfigurationType.Initial)
    rec = []
    step_start = [0.0]

    def pre_step(mbs, t):
        # Exudyn passes the time at the END of the step about to be taken, with the coordinates
        # still those of its start: label each sample with the start time (the previous t)
        rec.append((step_start[0], np.array(mbs.systemData.GetODE2Coordinates()),
                    np.array(mbs.systemData.GetODE2Coordinates_t())))
        step_start[0] = t
        return True

    mbs.SetPreStepUserFunction(pre_step)
    mbs.SolveDynamic(solver_settings(end_s, step_s, spectral_radius), updateInitialValues=False)
    rec.append((mbs.systemData.GetTime(), np.array(mbs.systemData.GetODE2Coordinates()),
                np.array(mbs.systemData.GetODE2Coordinates_t())))
    return (np.array([r[0] for r in rec]), np.array([r[1] for r in rec]), np.array([r[2] for r in rec]))


def hold_hat(model: BodyModel, hat_xy_angle) -> None:
    """Fix HAT x, y and angle at the given values with Exudyn coordinate constraints."""
    from exudyn.itemInterface import MarkerNodeCoordinate, NodePointGround, ObjectConnectorCoordinate

    mbs = model.mbs
    ground = mbs.AddNode(NodePointGround())
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    for c, value in enumerate(hat_xy_angle):
        m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=model.node, coordinate=c))
        mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m_ground, m], offset=float(value)))
    mbs.Assemble()


def with_locked_joints(morphology, names=None):
    """The morphology with the range of the named joints (all if None) shrunk to the standing
    angle, so the stiff range-of-motion limit springs lock them."""
    joints = tuple(dataclasses.replace(j, extension_limit_rad=0.0, flexion_limit_rad=0.0)
                   if names is None or j.name in names else j for j in morphology.joints)
    return dataclasses.replace(morphology, joints=joints)


def hold_levels(model: BodyModel, levels) -> None:
    """Constant signed channel levels (CHANNELS order) for 500 s."""
    model.set_controller(np.full(5, 100.0), np.tile(np.asarray(levels, dtype=float), (5, 1)))


# ---------------------------------------------------------------------------------------
# fixtures: each model is built once per module


@pytest.fixture(scope="module")
def human():
    return load_morphology(HUMAN_DIR)


@pytest.fixture(scope="module")
def model(human):
    return BodyModel(human)


@pytest.fixture(scope="module")
def kin(human, model):
    assert model.body.coordinate_names == ["hat_x", "hat_y", "hat_angle", "right_hip", "left_hip", "right_knee",
                                           "left_knee", "right_ankle", "left_ankle", "metabolic_energy"]
    return Kinematics(human, model.body.coordinate_names)


@pytest.fixture(scope="module")
def conservative():
    """A model with every dissipative term off (contact and limit damping, friction)."""
    settings = ModelSettings(contact_damping_N_s_per_m=0.0, friction_coefficient=0.0,
                             limit_damping_N_m_s_per_rad=0.0, joint_damping_N_m_s_per_rad=0.0)
    return BodyModel(load_morphology(HUMAN_DIR), settings)


@pytest.fixture(scope="module")
def flight(conservative):
    """1 m above the floor, thrown up at 1 m/s with the HAT and every joint spinning (0.1 ms
    steps, trapezoidal rule: the limit springs met in flight are stiff)."""
    q0 = conservative.standing_q.copy()
    q0[1] += 1.0
    qt0 = np.zeros(NCOORD)
    qt0[:3] = [0.5, 1.0, 1.0]
    qt0[3:9] = [3.0, -2.0, -4.0, 3.0, 5.0, -5.0]  # hips, knees, ankles (coordinate order)
    hold_levels(conservative, np.zeros(6))
    return simulate(conservative, q0, qt0, 0.4, step_s=0.0001, spectral_radius=1.0)


# ---------------------------------------------------------------------------------------
# geometry


def test_positions_match_independent_kinematics(human, model, kin):
    rng = np.random.default_rng(5)
    segs = {n: i for i, n in enumerate(model.body.segment_names)}
    for _ in range(10):
        q = np.zeros(NCOORD)
        q[:3] = [rng.uniform(-1, 1), rng.uniform(0.5, 2), rng.uniform(-1, 1)]
        q[3:9] = rng.uniform(-1.5, 1.5, 6)
        frames = kin.frames(q)
        for s in human.segments:
            got = model.positions(q, [segs[s.name]] * 2, [_table_to_world((0, 0)), _table_to_world(s.com_m)])
            np.testing.assert_allclose(got[0], frames[0][s.name], atol=1e-12)
            np.testing.assert_allclose(got[1], kin.point(q, s.name, s.com_m, frames), atol=1e-12)
        want = [kin.point(q, c.segment, c.position_m, frames) for c in human.contacts]
        np.testing.assert_allclose(model.contact_positions(q), want, atol=1e-12)
        com = sum(s.mass_kg * kin.point(q, s.name, s.com_m, frames) for s in human.segments) / HUMAN_MASS_KG
        np.testing.assert_allclose(model.centre_of_mass(q), com, atol=1e-12)
        np.testing.assert_allclose(model.muscle_lengths(q), kin.lengths(q), atol=1e-12)


def test_standing_pose_is_upright_on_the_floor(model):
    q = model.standing_q
    np.testing.assert_array_equal(q[[0, 2, 3, 4, 5, 6, 7, 8, 9]], 0.0)
    # hip 0.826 m above the ankle, contact points 0.05 m below it (SPEC §1), less the static sink
    sink = HUMAN_MASS_KG * G / (4 * ModelSettings().contact_stiffness_N_per_m)
    assert q[1] == pytest.approx(0.826 + 0.05 - sink, abs=1e-9)
    np.testing.assert_allclose(model.contact_positions(q)[:, 1], -sink, atol=1e-9)


# ---------------------------------------------------------------------------------------
# statics: standing on the floor


def test_standing_contact_force_equals_body_weight(human):
    """Joints locked by their limit springs, released on the floor from the standing pose:
    after 0.5 s the four contact normal forces carry the body weight."""
    locked = BodyModel(with_locked_joints(human))
    hold_levels(locked, np.zeros(6))
    t, q, qt = simulate(locked, locked.standing_q, np.zeros(NCOORD), 1.0)
    weight = HUMAN_MASS_KG * G
    ncon = len(locked.body.contact_names)
    total, lowest = [], []
    for ti, qi, qti in zip(t, q, qt):
        _, det, _ = locked.forces(ti, qi, qti)
        total.append(det[5, :ncon].sum())
        lowest.append(det[8, :ncon].min())
    total = np.array(total)
    settled = t >= 0.5
    error = np.abs(total[settled] / weight - 1.0)
    penetration = -np.min(lowest)
    assert error.max() < 0.02, f"summed normal force off body weight by {100 * error.max():.2f} %"
    assert penetration < 0.003, f"penetration {1000 * penetration:.2f} mm"
    assert np.all(np.abs(q[:, 3:9]) < math.radians(0.5))  # the lock held: still standing


# ---------------------------------------------------------------------------------------
# joint limits


@pytest.fixture(scope="module")
def suspended(human):
    """The full model with the HAT held 1 m above its standing height (feet clear of the floor)."""
    m = BodyModel(human)
    q0 = m.standing_q.copy()
    q0[1] += 1.0
    hold_hat(m, q0[:3])
    return m, q0


@pytest.mark.parametrize("right_sign", [+1.0, -1.0], ids=["right-flexors-left-extensors",
                                                          "right-extensors-left-flexors"])
def test_joint_limits_hold_under_full_activation(human, suspended, right_sign):
    """Every muscle group at full activation drives its joint into the limit it pulls towards
    (HAT held in the air, so each of the 12 limits is reached): overshoot ≤ 2°."""
    m, q0 = suspended
    hold_levels(m, [right_sign] * 3 + [-right_sign] * 3)
    t, q, _ = simulate(m, q0, np.zeros(NCOORD), 1.0)
    joints = {j.name: j for j in human.joints}
    coord = m.body.coordinate_names
    for ch, name in enumerate(CHANNELS):
        level = right_sign if ch < 3 else -right_sign
        joint = joints[name]
        lo, hi = joint.angle_range_rad
        theta = q[:, coord.index(name)]
        # flexors (positive level) push towards flexion_sign × flexion limit
        towards_upper = (level > 0) == (joint.flexion_sign > 0)
        limit = hi if towards_upper else lo
        overshoot = (theta.max() - hi) if towards_upper else (lo - theta.min())
        assert abs(theta[-1] - limit) < math.radians(1.0), f"{name} did not reach its limit"
        assert math.degrees(overshoot) <= 2.0, f"{name}: {math.degrees(overshoot):.2f} deg past the limit"


def test_joint_limits_hold_when_the_body_collapses(human, model):
    """Zero activation on the floor: the body folds onto its hip and knee flexion limits under
    its own weight; no limit is passed by more than 2°."""
    hold_levels(model, np.zeros(6))
    t, q, _ = simulate(model, model.standing_q, np.zeros(NCOORD), 1.5)
    coord = model.body.coordinate_names
    worst = 0.0
    for j in human.joints:
        lo, hi = j.angle_range_rad
        theta = q[:, coord.index(j.name)]
        worst = max(worst, theta.max() - hi, lo - theta.min())
    assert math.degrees(worst) <= 2.0
    knee = q[:, coord.index("right_knee")]
    assert knee.min() < math.radians(-88)  # it did fold onto the knee flexion limit


# ---------------------------------------------------------------------------------------
# dynamics: compound pendulum


def test_leg_swings_as_compound_pendulum(human):
    """HAT held, knee and ankle locked: the leg is one rigid body about the hip. Its
    small-angle period 2π √(I_hip / (m g d)) from the tables (parallel-axis theorem)."""
    seg = {s.name: s for s in human.segments}
    thigh, shank, foot = seg["right_thigh"], seg["right_shank"], seg["right_foot"]
    knee_x, ankle_x = 0.396, 0.826  # SPEC Table 1: below the hip along the leg
    # (distal, anterior) CM of each segment in the hip frame
    parts = [(thigh.mass_kg, (thigh.com_m[0], thigh.com_m[1]), thigh.inertia_about_com_kg_m2),
             (shank.mass_kg, (knee_x + shank.com_m[0], shank.com_m[1]), shank.inertia_about_com_kg_m2),
             (foot.mass_kg, (ankle_x + foot.com_m[0], foot.com_m[1]), foot.inertia_about_com_kg_m2)]
    mass = sum(p[0] for p in parts)
    distal = sum(p[0] * p[1][0] for p in parts) / mass
    anterior = sum(p[0] * p[1][1] for p in parts) / mass
    d = math.hypot(distal, anterior)
    inertia_hip = sum(p[2] + p[0] * (p[1][0] ** 2 + p[1][1] ** 2) for p in parts)
    assert inertia_hip == pytest.approx(0.54 + (0.13 - 3.16 * 0.174 ** 2) + 3.16 * 0.570 ** 2
                                        + (0.018 - 0.116 ** 2) + (0.826 ** 2 + 0.116 ** 2), rel=1e-12)
    period = 2 * math.pi * math.sqrt(inertia_hip / (mass * G * d))
    # equilibrium: CM straight below the hip, i.e. the leg turned back (clockwise) by atan(ant/dist)
    equilibrium = -math.atan2(anterior, distal)

    m = BodyModel(with_locked_joints(human, {"right_knee", "right_ankle", "left_knee", "left_ankle"}))
    q0 = m.standing_q.copy()
    q0[1] += 0.5
    hold_hat(m, q0[:3])
    hip = m.body.coordinate_names.index("right_hip")
    q0[hip] = equilibrium + math.radians(5.0)
    hold_levels(m, np.zeros(6))
    t, q, _ = simulate(m, q0, np.zeros(NCOORD), 3.2, step_s=0.001)
    a = q[:, hip] - equilibrium
    i = np.flatnonzero(np.sign(a[:-1]) != np.sign(a[1:]))
    crossings = t[i] - a[i] * (t[i + 1] - t[i]) / (a[i + 1] - a[i])
    assert len(crossings) >= 4
    measured = np.concatenate([np.diff(crossings[0::2]), np.diff(crossings[1::2])])
    error = abs(measured.mean() / period - 1)
    assert error < 0.01, f"period {measured.mean():.4f} s, analytic {period:.4f} s"
    # it swings about the analytic equilibrium (checks the leg's CM position too)
    assert 0.5 * (a.max() + a.min()) == pytest.approx(0.0, abs=math.radians(0.05))
    # knee and ankle stayed locked
    for name in ("right_knee", "right_ankle"):
        assert np.abs(q[:, m.body.coordinate_names.index(name)]).max() < math.radians(0.05)


# ---------------------------------------------------------------------------------------
# dynamics: energy conservation


def _energies(kin, model, q, qt, every=1):
    rows = [kin.mechanical_energy(qi, qti, model.settings) for qi, qti in zip(q[::every], qt[::every])]
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def test_energy_is_conserved_in_flight(conservative, kin, flight):
    """Thrown into the air with every joint spinning (muscles off, no contact): T + V from the
    table masses, CMs and inertias stays constant; so does the internal part (kinetic energy
    relative to the centre of mass + limit springs met in flight), which is what a wrong
    segment inertia or CM would upset (a 10 % error in a thigh or shank inertia or 5 % in the
    HAT's moves it by over 1 %)."""
    t, q, qt = flight
    assert np.all([conservative.contact_positions(qi)[:, 1].min() > 0 for qi in q[::10]])  # no contact
    e = _energies(kin, conservative, q, qt, every=10)
    total = e["kinetic"] + e["gravity"] + e["contact"] + e["limit"]
    internal = e["kinetic"] - e["kinetic_cm"] + e["limit"]
    assert e["limit"].max() > 0.1  # joints did bounce off limits in flight
    drift = np.abs(total - total[0]).max() / total[0]
    internal_drift = np.abs(internal - internal[0]).max() / internal[0]
    assert drift < 0.01, f"T + V drift {100 * drift:.4f} %"
    assert internal_drift < 0.005, f"internal energy drift {100 * internal_drift:.3f} % of {internal[0]:.1f} J"


def test_energy_is_conserved_through_a_bounce(conservative, kin):
    """Dropped 5 cm from the standing pose with contact damping, friction and limit damping
    off: flight, touch-down, the legs folding into their (spring) limits and the rebound keep
    T + V_gravity + V_contact + V_limit within 1 %. (Trapezoidal rule, spectral radius 1.)"""
    q0 = conservative.standing_q.copy()
    q0[1] += 0.05
    hold_levels(conservative, np.zeros(6))
    t, q, qt = simulate(conservative, q0, np.zeros(NCOORD), 0.6, step_s=0.00025, spectral_radius=1.0)
    e = _energies(kin, conservative, q, qt, every=2)
    total = e["kinetic"] + e["gravity"] + e["contact"] + e["limit"]
    lowest = np.array([conservative.contact_positions(qi)[:, 1].min() for qi in q])
    assert lowest.min() < -0.005      # it did land, hard
    assert e["limit"].max() > 1.0     # and met joint limits
    drift = np.abs(total - total[0]).max() / total[0]
    assert drift < 0.01, f"energy drift {100 * drift:.2f} %"


# ---------------------------------------------------------------------------------------
# muscles


def _random_state(rng, human, coordinate_names):
    q = np.zeros(NCOORD)
    q[:3] = [rng.uniform(-1, 1), rng.uniform(2.5, 3.5), rng.uniform(-0.5, 0.5)]  # clear of the floor
    for j in human.joints:
        lo, hi = j.angle_range_rad
        q[coordinate_names.index(j.name)] = rng.uniform(lo + 0.05, hi - 0.05)  # inside the range
    qt = np.zeros(NCOORD)
    qt[:9] = rng.normal(0, 1.0, 9)
    qt[3:9] *= 3.0
    return q, qt


def test_muscle_tension_and_power_equal_reference(human, model, kin):
    rng = np.random.default_rng(17)
    nmus = len(human.muscles)
    assert model.body.muscle_names == [m.name for m in human.muscles]
    T0 = np.array([m.pcsa_m2 * human.specific_tension_N_per_m2 for m in human.muscles])
    vmax = np.array([human.vmax_lengths_per_s * m.resting_length_m for m in human.muscles])
    assert T0[0] == pytest.approx(0.014 * 200000) and vmax[0] == pytest.approx(6 * 0.26)
    for _ in range(25):
        q, qt = _random_state(rng, human, model.body.coordinate_names)
        levels = rng.uniform(-1, 1, 6)
        levels[rng.integers(0, 6)] = 0.0
        hold_levels(model, levels)
        _, det, power = model.forces(0.0, q, qt)
        # activation: the channel's level for flexors if positive, |level| for extensors if negative
        act = np.array([max(levels[CHANNELS.index(m.joint)] * (1 if m.action == "flexor" else -1), 0.0)
                        for m in human.muscles])
        h = 1e-6
        v = -(kin.lengths(q + h * qt) - kin.lengths(q - h * qt)) / (2 * h)
        np.testing.assert_allclose(det[0, :nmus], act, atol=1e-15)
        np.testing.assert_allclose(det[3, :nmus], kin.lengths(q), rtol=1e-12)
        np.testing.assert_allclose(det[4, :nmus], v, rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(det[1, :nmus], muscle_ref.tension(act, T0, vmax, v, human.force_velocity_k),
                                   rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(det[2, :nmus], muscle_ref.metabolic_power(act, T0, vmax, v),
                                   rtol=1e-6, atol=1e-6)
        assert power == pytest.approx(det[2, :nmus].sum(), rel=1e-12)


def test_generalised_muscle_force_is_minus_tension_times_dL_dq(human, model, kin):
    """Virtual work: with the feet off the floor and joints inside their ranges only muscles
    act, and Q = −Σ T ∂L/∂q with ∂L/∂q by finite differences of our own path lengths."""
    rng = np.random.default_rng(23)
    for _ in range(15):
        q, qt = _random_state(rng, human, model.body.coordinate_names)
        levels = rng.uniform(-1, 1, 6)
        hold_levels(model, levels)
        out, det, power = model.forces(0.0, q, qt)
        grad = kin.length_gradients(q)
        tension = det[1, :len(human.muscles)]
        expected = -(tension[:, None] * grad).sum(axis=0)
        scale = np.abs(tension).max()
        np.testing.assert_allclose(out[:9], expected[:9], rtol=1e-6, atol=1e-6 * scale)
        # the energy coordinate is driven by the total metabolic power
        assert out[9] == pytest.approx(power, rel=1e-12)
    # no activation: no muscle force at all
    hold_levels(model, np.zeros(6))
    out, _, power = model.forces(0.0, q, qt)
    np.testing.assert_allclose(out, 0.0, atol=1e-12)
    assert power == 0.0


def test_shortening_velocity_is_minus_dL_dt_along_a_motion(conservative, flight):
    """Along the simulated flight, the model's shortening velocity equals −dL/dt of its path
    lengths (central differences in time), away from the instants when a stiff joint limit is
    engaged (there the 1 ms difference cannot follow the jolt)."""
    t, q, qt = flight
    lengths = np.array([conservative.muscle_lengths(qi) for qi in q])
    nmus = lengths.shape[1]
    v = np.array([conservative.forces(ti, qi, qti)[1][4, :nmus] for ti, qi, qti in zip(t, q, qt)])
    dLdt = (lengths[2:] - lengths[:-2]) / (t[2:] - t[:-2])[:, None]
    joints = q[:, conservative.body.joint_coord]
    engaged = ((joints > conservative.body.joint_upper) | (joints < conservative.body.joint_lower)).any(axis=1)
    near = engaged.copy()
    for shift in (-2, -1, 1, 2):
        near |= np.roll(engaged, shift)
    smooth = ~near[1:-1]
    assert smooth.mean() > 0.8
    vmax = np.abs(v).max()
    assert vmax > 0.3  # the muscles did change length
    err = np.abs(v[1:-1] + dLdt)[smooth]
    assert err.max() < 2e-5 * vmax, f"|v + dL/dt| up to {err.max():.2e} m/s"


@pytest.mark.parametrize("group", list(SPEC_MOMENT_ARMS_M))
def test_standing_moment_arms_match_spec(human, model, group):
    """|dL/dθ| in the standing pose (finite differences of the model's path lengths) within
    2 mm of SPEC §2; flexors shorten and extensors lengthen with flexion."""
    q = model.standing_q
    h = 1e-6
    joints = {j.name: j for j in human.joints}
    for side in ("right", "left"):
        name = f"{side}_{group}"
        i = model.body.muscle_names.index(name)
        mus = human.muscles[i]
        c = model.body.coordinate_names.index(mus.joint)
        dq = np.zeros(NCOORD)
        dq[c] = h
        dL = (model.muscle_lengths(q + dq)[i] - model.muscle_lengths(q - dq)[i]) / (2 * h)
        per_flexion = dL * joints[mus.joint].flexion_sign
        assert abs(dL) == pytest.approx(SPEC_MOMENT_ARMS_M[group], abs=0.002), name
        assert (per_flexion < 0) == (mus.action == "flexor"), name


def test_swapped_pass_drives_the_other_leg(human, model):
    rng = np.random.default_rng(29)
    levels = rng.uniform(-1, 1, (5, 6))
    model.set_controller([0.1] * 5, levels)
    q = model.standing_q.copy()
    q[1] += 1.0
    nmus = len(human.muscles)
    sign = np.array([1.0 if m.action == "flexor" else -1.0 for m in human.muscles])
    channel = [CHANNELS.index(m.joint) for m in human.muscles]
    for t, state, swapped in [(0.05, 0, False), (0.15, 1, False), (0.25, 2, False), (0.45, 4, False),
                              (0.55, 2, True), (0.65, 3, True), (0.85, 2, False)]:
        _, det, _ = model.forces(t, q, np.zeros(NCOORD))
        row = levels[state][[3, 4, 5, 0, 1, 2]] if swapped else levels[state]
        expected = np.maximum(row[channel] * sign, 0.0)
        np.testing.assert_allclose(det[0, :nmus], expected, atol=1e-15, err_msg=f"t={t}")
