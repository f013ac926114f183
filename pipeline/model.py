"""Exudyn planar musculoskeletal model built from a `Morphology` (SPEC §1–2).

One ``ObjectKinematicTree`` holds the body in minimal coordinates: HAT x, y (m) and angle
(rad), then one hinge angle per joint in tree order (counter-clockwise, relative to the
parent, 0 in the standing pose). One extra prismatic coordinate on its own branch integrates
the metabolic energy: a unit "energy mass" driven by the total metabolic power P (W) has
velocity ∫P dt / m_E, so the solver integrates the energy with its own accepted time steps
(no Python per step, no double counting when a step is retried).

Every force that is not gravity or inertia comes from **one** compiled (numba) function,
`evaluate_body` (core `_body_forces`): muscles as multipoint paths (Eq. 1; generalised force
−T ∂L/∂q, length rate ∂L/∂q · q̇), stiff damped range-of-motion limits, and heel/toe contact with the floor
(one-sided spring–damper normal force, regularised Coulomb friction). The controller is a
pure function of time evaluated inside that function too.

Coordinates in the model frame: x forward, y up; a table point (x_distal, y_anterior)
becomes (y_anterior, −x_distal).

Two Exudyn formulations of the same equations (``ModelSettings.formulation``):

- ``"kinematic_tree"``: the ``ObjectKinematicTree`` above; Exudyn computes the tree's mass
  matrix, gravity and velocity terms (CRB) and differentiates everything numerically for the
  Newton matrix (2 × 10 residual evaluations, each a Python call, per Jacobian).
- ``"generic_ode2"``: one ``NodeGenericODE2`` with the same coordinates and one
  ``ObjectGenericODE2``, M(q) q̈ = f(t, q, q̇), whose mass matrix, forces and Jacobian are all
  compiled here: M(q) = Σ m J_cmᵀ J_cm + I_cm j_ωᵀ j_ω, f = `evaluate_body` − Σ m J_cmᵀ (g e_y +
  J̇_cm q̇), and ∂f/∂q, ∂f/∂q̇ analytic (`ode2_derivatives`). Exudyn's sign convention for the
  Jacobian user function: it returns −f_q ∂f/∂q − f_qt ∂f/∂q̇ (the derivative of the
  left-hand side −f; Exudyn passes f_q = +1 when it assembles −∂RHS/∂q). Same equations
  and, at the same solver settings, the same Newton iterations as the tree
  (tests/test_formulation.py); one compiled call per Newton residual (Exudyn's second call,
  for f, is answered from the first) and one per Jacobian instead of 20. The default.
  (Exudyn leaves ∂(M(q) q̈)/∂q out of the Newton matrix in both.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from pipeline.controller import CHANNELS
from pipeline import controller_layout as layout
from pipeline.controller_layout import CONTROLLER_LENGTH, feedback_levels, has_feedback_compiled
from pipeline.morphology import Morphology
from pipeline import muscle_tendon_model as mtm
from pipeline.muscle import (MUSCLE_DENSITY_KG_PER_M3, metabolic_power_scalar, tension_scalar,
                             umberger_power_gradient_scalar)
from pipeline.settings import (ENERGETICS_MODELS, FORMULATIONS,  # noqa: F401 (re-exported: settings live in
                               ModelSettings)                    # pipeline.settings)



# the controller array the compiled code reads: see pipeline.controller_layout (FIELDS)

# layout of the packed integer array (header then tables)
_I_NSEG, _I_NCOORD, _I_NMUS, _I_NPATH, _I_NCONTACT, _I_NJOINT, _I_NFLOAT, _I_NDYN = range(8)
_I_HEADER = 8


@dataclass
class BodyArrays:
    """The morphology as flat arrays for the compiled force function (built once per model)."""

    segment_names: list
    joint_names: list
    muscle_names: list
    contact_names: list
    coordinate_names: list
    seg_parent: np.ndarray       # (nseg,) index of parent segment, −1 for the root
    seg_offset: np.ndarray       # (nseg, 2) origin in the parent's frame (model coordinates)
    seg_coord: np.ndarray        # (nseg,) coordinate index of the segment's own rotation
    seg_chain: np.ndarray        # (nseg, ncoord) 1 if the coordinate moves the segment
    seg_mass: np.ndarray
    seg_com: np.ndarray          # (nseg, 2)
    seg_inertia_com: np.ndarray
    path_seg: np.ndarray         # (npath,) segment of each path point
    path_local: np.ndarray       # (npath, 2)
    muscle_start: np.ndarray     # (nmus + 1,) first path point of each muscle
    muscle_channel: np.ndarray   # (nmus,) controller channel 0..5
    muscle_sign: np.ndarray      # (nmus,) +1 flexor (positive level), −1 extensor
    muscle_T0: np.ndarray        # (nmus,) N
    muscle_vmax: np.ndarray      # (nmus,) m/s
    contact_seg: np.ndarray
    contact_local: np.ndarray    # (ncontact, 2)
    joint_coord: np.ndarray      # (njoint,) coordinate index of each joint
    joint_lower: np.ndarray      # (njoint,) rad, counter-clockwise angle
    joint_upper: np.ndarray
    joint_flexion_sign: np.ndarray
    k_force_velocity: float
    joint_kind: list             # (njoint,) "hip", "knee" or "ankle"
    muscle_mass_kg: np.ndarray = None   # (nmus,) PCSA × fibre length × density (Umberger energetics)


def _model_point(p) -> tuple[float, float]:
    """Table (x_distal, y_anterior) → model (x forward, y up)."""
    return (p[1], -p[0])


def model_joint(joint, morphology: Morphology, settings: ModelSettings):
    """The joint as the model builds it: under ``muscle_model: muscle_tendon`` its range of motion from
    the morphology's muscle_tendon_joint_limits.csv where that lists it (Geyer & Herr's soft-limit
    angles for the human), else joints.csv's."""
    limits = morphology.muscle_tendon_joint_limits.get(joint.name)
    if settings.muscle_model != "muscle_tendon" or limits is None:
        return joint
    return replace(joint, extension_limit_rad=limits[0], flexion_limit_rad=limits[1])


def body_arrays(morphology: Morphology, settings: ModelSettings = ModelSettings()) -> BodyArrays:
    segs = list(morphology.segments)
    names = [s.name for s in segs]
    index = {n: i for i, n in enumerate(names)}
    joint_of_child = {j.child: j for j in morphology.joints}
    # coordinates: 0 x, 1 y, 2 root angle, then one per joint in segment order, last the energy
    coord_names = ["hat_x", "hat_y", f"{segs[0].name}_angle"]
    seg_coord = np.zeros(len(segs), dtype=np.int64)
    seg_coord[0] = 2
    joints_in_order = []
    for i, s in enumerate(segs[1:], start=1):
        seg_coord[i] = len(coord_names)
        coord_names.append(joint_of_child[s.name].name)
        joints_in_order.append(joint_of_child[s.name])
    coord_names.append("metabolic_energy")
    ncoord = len(coord_names)
    seg_parent = np.array([-1] + [index[s.parent] for s in segs[1:]], dtype=np.int64)
    seg_offset = np.zeros((len(segs), 2))
    for i, s in enumerate(segs[1:], start=1):
        seg_offset[i] = _model_point(joint_of_child[s.name].position_m)
    chain = np.zeros((len(segs), ncoord))
    for i in range(len(segs)):
        chain[i, 0] = chain[i, 1] = 1.0
        k = i
        while k >= 0:
            chain[i, seg_coord[k]] = 1.0
            k = seg_parent[k]
    ms = settings.mass_scale
    seg_mass = np.array([s.mass_kg * ms for s in segs])
    seg_com = np.array([_model_point(s.com_m) for s in segs])
    seg_inertia_com = np.array([s.inertia_about_com_kg_m2 * ms for s in segs])

    path_seg, path_local, starts, channel, sign, t0, vmax = [], [], [0], [], [], [], []
    for m in morphology.muscles:
        for p in m.path:
            path_seg.append(index[p.segment])
            path_local.append(_model_point(p.position_m))
        starts.append(len(path_seg))
        channel.append(CHANNELS.index(m.joint))
        sign.append(1.0 if m.action == "flexor" else -1.0)
        t0.append(morphology.max_tension_N(m, settings.muscle_length_convention))
        vmax.append(morphology.vmax_m_per_s(m, settings.muscle_length_convention))
    contacts = list(morphology.contacts)
    ranges = np.array([model_joint(j, morphology, settings).angle_range_rad for j in joints_in_order])
    return BodyArrays(
        segment_names=names,
        joint_names=[j.name for j in joints_in_order],
        muscle_names=[m.name for m in morphology.muscles],
        contact_names=[c.name for c in contacts],
        coordinate_names=coord_names,
        seg_parent=seg_parent, seg_offset=seg_offset, seg_coord=seg_coord, seg_chain=chain,
        seg_mass=seg_mass, seg_com=seg_com, seg_inertia_com=seg_inertia_com,
        path_seg=np.array(path_seg, dtype=np.int64), path_local=np.array(path_local, dtype=float),
        muscle_start=np.array(starts, dtype=np.int64), muscle_channel=np.array(channel, dtype=np.int64),
        muscle_sign=np.array(sign), muscle_T0=np.array(t0), muscle_vmax=np.array(vmax),
        contact_seg=np.array([index[c.segment] for c in contacts], dtype=np.int64),
        contact_local=np.array([_model_point(c.position_m) for c in contacts], dtype=float),
        joint_coord=np.array([seg_coord[index[j.child]] for j in joints_in_order], dtype=np.int64),
        joint_lower=ranges[:, 0].copy(),
        joint_upper=ranges[:, 1].copy(),
        joint_flexion_sign=np.array([j.flexion_sign for j in joints_in_order]),
        joint_kind=[j.kind for j in joints_in_order],
        k_force_velocity=morphology.force_velocity_k,
        muscle_mass_kg=np.array([m.pcsa_m2 * settings.fibre_length_fraction * m.resting_length_m
                                 * MUSCLE_DENSITY_KG_PER_M3 for m in morphology.muscles]),
    )


# ---------------------------------------------------------------------------------------
# Packing: two flat arrays keep the compiled call's argument list (and dispatch cost) short.

_F_SCALARS = 10  # k_c, d_c, mu, v_eps, k_lim, d_lim, d_joint, k_fv, energy_mass, energetics (0 MA, 1 Umberger)


def joint_stiffness(body: BodyArrays, settings: ModelSettings) -> np.ndarray:
    """(njoint,) passive spring stiffness of each joint (N m/rad) from its kind."""
    by_kind = {"hip": settings.hip_stiffness_N_m_per_rad, "knee": settings.knee_stiffness_N_m_per_rad,
               "ankle": settings.ankle_stiffness_N_m_per_rad}
    return np.array([by_kind.get(kind, 0.0) for kind in body.joint_kind], dtype=float)


def pack(body: BodyArrays, settings: ModelSettings) -> tuple[np.ndarray, np.ndarray]:
    nseg, ncoord = body.seg_chain.shape
    ints = np.zeros(_I_HEADER, dtype=np.int64)
    ints[_I_NSEG] = nseg
    ints[_I_NCOORD] = ncoord
    ints[_I_NMUS] = len(body.muscle_names)
    ints[_I_NPATH] = len(body.path_seg)
    ints[_I_NCONTACT] = len(body.contact_seg)
    ints[_I_NJOINT] = len(body.joint_coord)
    ints = np.concatenate([ints, body.seg_parent, body.seg_coord, body.path_seg, body.muscle_start,
                           body.muscle_channel, body.contact_seg, body.joint_coord]).astype(np.int64)
    scalars = np.array([settings.contact_stiffness_N_per_m, settings.contact_damping_N_s_per_m,
                        settings.friction_coefficient, settings.friction_velocity_m_per_s,
                        settings.limit_stiffness_N_m_per_rad, settings.limit_damping_N_m_s_per_rad,
                        settings.joint_damping_N_m_s_per_rad, body.k_force_velocity, settings.energy_mass,
                        float(ENERGETICS_MODELS.index(settings.energetics))])
    # the tail, read from the end (`_energetics_arrays`, `_body_forces`): per-muscle mass (kg) and
    # fast-twitch fraction, then the passive joint stiffnesses
    nmus = len(body.muscle_names)
    floats = np.concatenate([scalars, body.seg_offset.ravel(), body.seg_chain.ravel(), body.path_local.ravel(),
                             body.muscle_sign, body.muscle_T0, body.muscle_vmax, body.contact_local.ravel(),
                             body.joint_lower, body.joint_upper, body.muscle_mass_kg,
                             np.full(nmus, settings.fast_twitch_fraction), joint_stiffness(body, settings)])
    ints[_I_NFLOAT] = len(floats)
    ints[_I_NDYN] = _D_SCALARS + 4 * nseg  # length of `pack_dynamics`
    return np.ascontiguousarray(ints), np.ascontiguousarray(floats)


@njit(cache=True)
def _unpack(ints, floats):
    nseg = ints[_I_NSEG]
    ncoord = ints[_I_NCOORD]
    nmus = ints[_I_NMUS]
    npath = ints[_I_NPATH]
    ncon = ints[_I_NCONTACT]
    njoint = ints[_I_NJOINT]
    i = _I_HEADER
    seg_parent = ints[i:i + nseg]; i += nseg
    seg_coord = ints[i:i + nseg]; i += nseg
    path_seg = ints[i:i + npath]; i += npath
    muscle_start = ints[i:i + nmus + 1]; i += nmus + 1
    muscle_channel = ints[i:i + nmus]; i += nmus
    contact_seg = ints[i:i + ncon]; i += ncon
    joint_coord = ints[i:i + njoint]; i += njoint
    f = _F_SCALARS
    seg_offset = floats[f:f + 2 * nseg].reshape((nseg, 2)); f += 2 * nseg
    seg_chain = floats[f:f + nseg * ncoord].reshape((nseg, ncoord)); f += nseg * ncoord
    path_local = floats[f:f + 2 * npath].reshape((npath, 2)); f += 2 * npath
    muscle_sign = floats[f:f + nmus]; f += nmus
    muscle_T0 = floats[f:f + nmus]; f += nmus
    muscle_vmax = floats[f:f + nmus]; f += nmus
    contact_local = floats[f:f + 2 * ncon].reshape((ncon, 2)); f += 2 * ncon
    joint_lower = floats[f:f + njoint]; f += njoint
    joint_upper = floats[f:f + njoint]; f += njoint
    return (nseg, ncoord, nmus, npath, ncon, njoint, seg_parent, seg_coord, path_seg, muscle_start,
            muscle_channel, contact_seg, joint_coord, seg_offset, seg_chain, path_local, muscle_sign,
            muscle_T0, muscle_vmax, contact_local, joint_lower, joint_upper)


@njit(cache=True)
def segment_frames(q, seg_parent, seg_coord, seg_offset, origin, angle):
    """Fill each segment's origin (nseg, 2) and absolute angle (nseg,) from coordinates q."""
    nseg = seg_parent.shape[0]
    for s in range(nseg):
        p = seg_parent[s]
        if p < 0:
            origin[s, 0] = q[0]
            origin[s, 1] = q[1]
            angle[s] = q[seg_coord[s]]
        else:
            c = math.cos(angle[p])
            sn = math.sin(angle[p])
            origin[s, 0] = origin[p, 0] + c * seg_offset[s, 0] - sn * seg_offset[s, 1]
            origin[s, 1] = origin[p, 1] + sn * seg_offset[s, 0] + c * seg_offset[s, 1]
            angle[s] = angle[p] + q[seg_coord[s]]


@njit(cache=True)
def _point_jacobian(px, py, s, origin, seg_parent, seg_coord, jac):
    """∂(px, py)/∂q for a point fixed on segment s: jac (2, ncoord), zero first."""
    jac[:, :] = 0.0
    jac[0, 0] = 1.0
    jac[1, 1] = 1.0
    k = s
    while k >= 0:
        c = seg_coord[k]
        # rotation about the origin of segment k (its joint): e_z × (P − O_k)
        jac[0, c] = -(py - origin[k, 1])
        jac[1, c] = px - origin[k, 0]
        k = seg_parent[k]


@njit(cache=True)
def _chain(s, seg_parent, chain):
    """Segments from ``s`` up to the root into ``chain``; returns their number."""
    n = 0
    k = s
    while k >= 0:
        chain[n] = k
        n += 1
        k = seg_parent[k]
    return n


@njit(cache=True)
def _add_point_hessian(px, py, s, fx, fy, scale, origin, seg_parent, seg_coord, H):
    """H += scale · Σ_c F_c ∂²P_c/∂q∂q for a point P fixed on segment s and a fixed vector F.
    On a planar tree ∂²P/∂q_a∂q_b = −(P − O_d) for rotation coordinates a, b on P's chain,
    with O_d the joint (origin) of whichever of the two segments is farther from the root;
    zero for the translations."""
    k = s
    while k >= 0:
        ck = seg_coord[k]
        v = -scale * (fx * (px - origin[k, 0]) + fy * (py - origin[k, 1]))
        H[ck, ck] += v
        a = seg_parent[k]
        while a >= 0:
            ca = seg_coord[a]
            H[ck, ca] += v
            H[ca, ck] += v
            a = seg_parent[a]
        k = seg_parent[k]


@njit(cache=True)
def _point_velocity_gradient(px, py, s, qt, origin, seg_parent, seg_coord, chain, dv):
    """dv (2, ncoord) = ∂(J q̇)/∂q for a point fixed on segment s (zero first)."""
    dv[:, :] = 0.0
    n = _chain(s, seg_parent, chain)
    for b in range(n):          # differentiate by the coordinate of chain[b]
        cb = seg_coord[chain[b]]
        for a in range(n):      # velocity contribution of the coordinate of chain[a]
            d = chain[a] if a < b else chain[b]   # the segment farther from the root
            w = qt[seg_coord[chain[a]]]
            dv[0, cb] -= w * (px - origin[d, 0])
            dv[1, cb] -= w * (py - origin[d, 1])


@njit(cache=True)
def _tension_slope(activation, max_tension, vmax, shortening_velocity, k):
    """∂T/∂v of `tension_scalar` (N s/m); 0 where x = v/vmax is clamped."""
    x = shortening_velocity / vmax
    if x > 1.0 or x < -1.0:
        return 0.0
    if x >= 0.0:
        d = 1.0 + x / k
        fp = -(1.0 + 1.0 / k) / (d * d)
    else:
        d = 1.0 - 7.56 * x / k
        fp = -0.8 * (1.0 + 7.56 / k) / (d * d)
    return activation * max_tension * fp / vmax


@njit(cache=True)
def _power_slope(activation, max_tension, vmax, shortening_velocity):
    """∂P/∂v of `metabolic_power_scalar` (W s/m); 0 where x is clamped."""
    x = shortening_velocity / vmax
    if x > 1.0 or x < -1.0:
        return 0.0
    num = 0.054 + 0.506 * x + 2.46 * x * x
    den = 1.0 - 1.13 * x + 12.8 * x * x - 1.64 * x * x * x
    dnum = 0.506 + 4.92 * x
    dden = -1.13 + 25.6 * x - 4.92 * x * x
    return activation * max_tension * (dnum * den - num * dden) / (den * den)


@njit(cache=True, inline="always")
def _limit_forces(q, qt, floats, njoint, joint_coord, joint_lower, joint_upper, out, Jq, Jv, want_jac):
    """Range-of-motion limits (one-sided spring–damper, never pulling into the limit), joint
    damping and passive joint springs (slack at the standing angle 0) added to ``out``."""
    k_lim = floats[4]; d_lim = floats[5]; d_joint = floats[6]
    over_ref = 0.01  # rad: limit damping reaches half its value 0.6 deg past the limit
    stiffness = floats[floats.shape[0] - njoint:]
    for j in range(njoint):
        c = joint_coord[j]
        theta = q[c]
        omega = qt[c]
        torque = -d_joint * omega - stiffness[j] * theta
        if want_jac:
            Jv[c, c] -= d_joint
            Jq[c, c] -= stiffness[j]
        if theta > joint_upper[j]:
            over = theta - joint_upper[j]
            g = over / (over + over_ref)
            limit = k_lim * over + d_lim * g * omega
            if limit > 0.0:
                torque -= limit
                if want_jac:
                    gp = over_ref / ((over + over_ref) * (over + over_ref))
                    Jq[c, c] -= k_lim + d_lim * gp * omega
                    Jv[c, c] -= d_lim * g
        elif theta < joint_lower[j]:
            over = joint_lower[j] - theta
            g = over / (over + over_ref)
            limit = k_lim * over - d_lim * g * omega
            if limit > 0.0:
                torque += limit
                if want_jac:
                    gp = over_ref / ((over + over_ref) * (over + over_ref))
                    Jq[c, c] -= k_lim - d_lim * gp * omega
                    Jv[c, c] -= d_lim * g
        out[c] += torque


@njit(cache=True, inline="always")
def _contact_jacobian(px, py, s, qt, normal, friction, vy, pen, root, phi, jac, origin, seg_parent, seg_coord,
                      chain, dv, dn_q, dfr_q, k_c, d_c, mu, v_eps, pen_ref, n1, Jq, Jv):
    """Add one touching contact point's force derivatives to ``Jq``, ``Jv``:
    N = k pen − d w(pen) v_y with pen = −P_y;  F = −mu N φ(v_x)."""
    _point_velocity_gradient(px, py, s, qt, origin, seg_parent, seg_coord, chain, dv)
    w = pen / (pen + pen_ref)
    wp = pen_ref / ((pen + pen_ref) * (pen + pen_ref))
    dphi = v_eps * v_eps / (root * root * root)
    for cc in range(n1):
        dn_q[cc] = -(k_c - d_c * wp * vy) * jac[1, cc] - d_c * w * dv[1, cc]
        dfr_q[cc] = -mu * (phi * dn_q[cc] + normal * dphi * dv[0, cc])
    for r in range(n1):
        jx = jac[0, r]
        jy = jac[1, r]
        if jx == 0.0 and jy == 0.0:
            continue
        for cc in range(n1):
            Jq[r, cc] += jx * dfr_q[cc] + jy * dn_q[cc]
            dn_v = -d_c * w * jac[1, cc]
            Jv[r, cc] += jx * (-mu * (phi * dn_v + normal * dphi * jac[0, cc])) + jy * dn_v
    _add_point_hessian(px, py, s, friction, normal, 1.0, origin, seg_parent, seg_coord, Jq)


@njit(cache=True, inline="always")
def _contact_forces(q, qt, floats, origin, angle, ncoord, ncon, seg_parent, seg_coord, contact_seg, contact_local,
                    jac, chain, dv, dn_q, dfr_q, out, detail, Jq, Jv, want_jac):
    """Ground contact at each contact point (normal spring–damper, regularised Coulomb
    friction) added to ``out``; diagnostics in ``detail`` rows 5–8. ``jac``, ``chain``,
    ``dv``, ``dn_q``, ``dfr_q``: scratch arrays."""
    k_c = floats[0]; d_c = floats[1]; mu = floats[2]; v_eps = floats[3]
    pen_ref = 1e-3   # m: contact damping reaches half its value at 1 mm penetration
    n1 = ncoord - 1
    want_detail = detail.shape[0] > 0
    for i in range(ncon):
        s = contact_seg[i]
        c = math.cos(angle[s])
        sn = math.sin(angle[s])
        px = origin[s, 0] + c * contact_local[i, 0] - sn * contact_local[i, 1]
        py = origin[s, 1] + sn * contact_local[i, 0] + c * contact_local[i, 1]
        normal = 0.0
        friction = 0.0
        if py < 0.0:
            _point_jacobian(px, py, s, origin, seg_parent, seg_coord, jac)
            vx = 0.0
            vy = 0.0
            for cc in range(n1):
                vx += jac[0, cc] * qt[cc]
                vy += jac[1, cc] * qt[cc]
            # damping fades in with penetration (no force jump at touch-down)
            pen = -py
            w = pen / (pen + pen_ref)
            normal = k_c * pen - d_c * w * vy
            if normal < 0.0:
                normal = 0.0
            root = math.sqrt(vx * vx + v_eps * v_eps)
            phi = vx / root
            friction = -mu * normal * phi
            for cc in range(n1):
                out[cc] += jac[0, cc] * friction + jac[1, cc] * normal
            if want_jac and normal > 0.0:
                _contact_jacobian(px, py, s, qt, normal, friction, vy, pen, root, phi, jac, origin, seg_parent,
                                  seg_coord, chain, dv, dn_q, dfr_q, k_c, d_c, mu, v_eps, pen_ref, n1, Jq, Jv)
        if want_detail:
            detail[5, i] = normal
            detail[6, i] = friction
            detail[7, i] = px
            detail[8, i] = py


@njit(cache=True, inline="always")
def _muscle_path(a0, a1, path_seg, path_local, origin, angle, seg_parent, seg_coord, n1, pts, grad, jac, pj,
                 want_jac):
    """One muscle's path (points a0..a1−1): the points (model frame) into ``pts``, G = ∂L/∂q into
    ``grad`` and, if ``want_jac``, each point's Jacobian into ``pj``. Returns the length L (m)."""
    for k in range(a0, a1):
        s = path_seg[k]
        c = math.cos(angle[s])
        sn = math.sin(angle[s])
        pts[k - a0, 0] = origin[s, 0] + c * path_local[k, 0] - sn * path_local[k, 1]
        pts[k - a0, 1] = origin[s, 1] + sn * path_local[k, 0] + c * path_local[k, 1]
    grad[:] = 0.0
    length = 0.0
    for k in range(a0, a1):
        i = k - a0
        # unit vectors towards the previous and next path points (Eq. 1 directions)
        ux = 0.0
        uy = 0.0
        if k > a0:
            dx = pts[i - 1, 0] - pts[i, 0]
            dy = pts[i - 1, 1] - pts[i, 1]
            d = math.sqrt(dx * dx + dy * dy)
            ux += dx / d
            uy += dy / d
            length += d
        if k < a1 - 1:
            dx = pts[i + 1, 0] - pts[i, 0]
            dy = pts[i + 1, 1] - pts[i, 1]
            d = math.sqrt(dx * dx + dy * dy)
            ux += dx / d
            uy += dy / d
        # the force on this point is T (ux, uy); ∂L/∂P_i = −(ux, uy)
        _point_jacobian(pts[i, 0], pts[i, 1], path_seg[k], origin, seg_parent, seg_coord, jac)
        for c in range(n1):
            grad[c] -= ux * jac[0, c] + uy * jac[1, c]
        if want_jac:
            pj[i, :, :] = jac
    return length


@njit(cache=True, inline="always")
def _path_hessian(a0, a1, path_seg, origin, seg_parent, seg_coord, n1, pts, pj, hess):
    """H = ∂G/∂q of one muscle's path into ``hess``: Σ_seg ΔJᵀ (I − e eᵀ)/d ΔJ + Σ_points
    (∂L/∂P)·∂²P/∂q² (points and point Jacobians from `_muscle_path`)."""
    hess[:, :] = 0.0
    for k in range(a0, a1 - 1):
        i = k - a0
        dx = pts[i + 1, 0] - pts[i, 0]
        dy = pts[i + 1, 1] - pts[i, 1]
        d = math.sqrt(dx * dx + dy * dy)
        ex = dx / d
        ey = dy / d
        axx = (1.0 - ex * ex) / d
        axy = -ex * ey / d
        ayy = (1.0 - ey * ey) / d
        for r in range(n1):
            djx = pj[i + 1, 0, r] - pj[i, 0, r]
            djy = pj[i + 1, 1, r] - pj[i, 1, r]
            if djx == 0.0 and djy == 0.0:
                continue
            wx = axx * djx + axy * djy
            wy = axy * djx + ayy * djy
            for c in range(n1):
                hess[r, c] += wx * (pj[i + 1, 0, c] - pj[i, 0, c]) + wy * (pj[i + 1, 1, c] - pj[i, 1, c])
        # ∂L/∂P_i = −e and ∂L/∂P_{i+1} = +e for this piece of the path
        _add_point_hessian(pts[i + 1, 0], pts[i + 1, 1], path_seg[k + 1], ex, ey, 1.0, origin,
                           seg_parent, seg_coord, hess)
        _add_point_hessian(pts[i, 0], pts[i, 1], path_seg[k], ex, ey, -1.0, origin,
                           seg_parent, seg_coord, hess)


@njit(cache=True, inline="always")
def _muscle_jacobian(activation, sign, max_tension, vmax, k_fv, velocity, tension, power, pslope, pda, umberger,
                     qt, n1, grad, hess, hqt, ch, dlev_q, dlev_qt, feedback, Jq, Jv):
    """Add one active muscle's force and power derivatives to ``Jq``, ``Jv`` (rows 0..n1−1 the
    force −T G, row n1 the power P), path Hessian in ``hess``; ``dlev_q[ch]``,
    ``dlev_qt[ch]``: its channel's ∂level/∂q, ∂level/∂q̇ (read with ``feedback``). ``pslope``, ``pda``: ∂P/∂v and P/a
    (Umberger's, computed with P; recomputed here for Minetti-Alexander)."""
    for r in range(n1):
        acc = 0.0
        for c in range(n1):
            acc += hess[r, c] * qt[c]
        hqt[r] = acc
    # f = −T G, v = −G·q̇: ∂f/∂q = T' G (H q̇)ᵀ − T H, ∂f/∂q̇ = T' G Gᵀ; P likewise
    slope = _tension_slope(activation, max_tension, vmax, velocity, k_fv)
    if not umberger:  # Minetti-Alexander: P is linear in the activation
        pslope = _power_slope(activation, max_tension, vmax, velocity)
        pda = power / activation
    for r in range(n1):
        gr = grad[r]
        for c in range(n1):
            Jq[r, c] += slope * gr * hqt[c] - tension * hess[r, c]
            Jv[r, c] += slope * gr * grad[c]
    for c in range(n1):
        Jq[n1, c] -= pslope * hqt[c]
        Jv[n1, c] -= pslope * grad[c]
    # activation = sign · level(q, q̇) while unclamped: T and P are linear in it
    da = sign / activation
    for c in range(n1 if feedback else 0):
        gq = dlev_q[ch, c]
        gv = dlev_qt[ch, c]
        if gq == 0.0 and gv == 0.0:
            continue
        for r in range(n1):
            Jq[r, c] -= tension * da * gq * grad[r]
            Jv[r, c] -= tension * da * gv * grad[r]
        Jq[n1, c] += pda * sign * gq
        Jv[n1, c] += pda * sign * gv


@njit(cache=True)
def _energetics_arrays(floats, nmus, njoint):
    """(muscle mass kg, fast-twitch fraction) per muscle: the floats just before the stiffnesses."""
    end = floats.shape[0] - njoint
    return floats[end - 2 * nmus:end - nmus], floats[end - nmus:end]


@njit(cache=True)
def _levels(t, q, qt, controller, ncoord):
    """(levels, feedback, ∂level/∂q, ∂level/∂q̇): the six channel levels from the controller's
    feedback law; the derivative rows (of each channel while unclamped) only with feedback."""
    levels = np.empty(6)
    feedback = has_feedback_compiled(controller)
    nfb = 6 if feedback else 1
    dlev_q = np.zeros((nfb, ncoord))
    dlev_qt = np.zeros((nfb, ncoord))
    feedback_levels(t, q, qt, controller, levels, dlev_q, dlev_qt)
    return levels, feedback, dlev_q, dlev_qt


@njit(cache=True)
def _scratch(ncoord, nseg, want_jac):
    """Scratch arrays of one force call: a point Jacobian (2, ncoord), a path gradient,
    path points (32, 2), a chain, and for the Jacobian each path point's Jacobian, the path's
    Hessian, H q̇, and the contact derivatives (placeholders of the right types without it)."""
    jac = np.empty((2, ncoord))
    grad = np.empty(ncoord)
    pts = np.empty((32, 2))
    chain = np.empty(nseg, dtype=np.int64)
    if want_jac:
        return (jac, grad, pts, chain, np.empty((32, 2, ncoord)), np.empty((ncoord, ncoord)), np.empty(ncoord),
                np.empty((2, ncoord)), np.empty(ncoord), np.empty(ncoord))
    return jac, grad, pts, chain, np.empty((1, 2, 1)), jac, grad, jac, grad, grad


@njit(cache=True)
def _body_forces(t, q, qt, ints, floats, controller, out, detail, Jq, Jv, want_jac):
    """Muscle, joint-limit and contact generalised forces (``out``, overwritten), diagnostics
    (``detail``, if it has rows) and, if ``want_jac``, their derivatives ∂out/∂q and ∂out/∂q̇
    ADDED to ``Jq`` and ``Jv``. The muscles' levels come from the controller's feedback law
    (`pipeline.controller_layout.feedback_levels`). Returns the total metabolic power (W)."""
    (nseg, ncoord, nmus, npath, ncon, njoint, seg_parent, seg_coord, path_seg, muscle_start,
     muscle_channel, contact_seg, joint_coord, seg_offset, seg_chain, path_local, muscle_sign,
     muscle_T0, muscle_vmax, contact_local, joint_lower, joint_upper) = _unpack(ints, floats)
    umberger = floats[9] == 1.0  # the energetics model (ModelSettings.energetics; 0 Minetti-Alexander)
    muscle_mass, fast_twitch = _energetics_arrays(floats, nmus, njoint)
    for i in range(ncoord):
        out[i] = 0.0
    origin = np.empty((nseg, 2))
    angle = np.empty(nseg)
    segment_frames(q, seg_parent, seg_coord, seg_offset, origin, angle)
    levels, feedback, dlev_q, dlev_qt = _levels(t, q, qt, controller, ncoord)
    jac, grad, pts, chain, pj, hess, hqt, dv, dn_q, dfr_q = _scratch(ncoord, nseg, want_jac)
    # --- muscles: path length L, gradient G = ∂L/∂q, shortening velocity v = −G·q̇, force −T G
    k_fv = floats[7]
    n1 = ncoord - 1  # the mechanical coordinates (the last one is the energy)
    want_detail = detail.shape[0] > 0
    total_power = 0.0
    for m in range(nmus):
        a0 = muscle_start[m]
        a1 = muscle_start[m + 1]
        level = levels[muscle_channel[m]] * muscle_sign[m]
        activation = level if level > 0.0 else 0.0
        if activation == 0.0 and not want_detail:
            continue
        length = _muscle_path(a0, a1, path_seg, path_local, origin, angle, seg_parent, seg_coord, n1, pts, grad,
                              jac, pj, want_jac)
        velocity = 0.0
        for c in range(n1):
            velocity -= grad[c] * qt[c]
        tension = tension_scalar(activation, muscle_T0[m], muscle_vmax[m], velocity, k_fv)
        pslope = 0.0
        pda = 0.0
        if umberger:
            power, pslope, pda = umberger_power_gradient_scalar(activation, muscle_T0[m], muscle_vmax[m], velocity,
                                                                k_fv, muscle_mass[m], fast_twitch[m])
        else:
            power = metabolic_power_scalar(activation, muscle_T0[m], muscle_vmax[m], velocity)
        total_power += power
        for c in range(n1):
            out[c] -= tension * grad[c]
        if want_detail:
            detail[0, m] = activation
            detail[1, m] = tension
            detail[2, m] = power
            detail[3, m] = length
            detail[4, m] = velocity
        if want_jac and activation > 0.0:
            _path_hessian(a0, a1, path_seg, origin, seg_parent, seg_coord, n1, pts, pj, hess)
            _muscle_jacobian(activation, muscle_sign[m], muscle_T0[m], muscle_vmax[m], k_fv, velocity, tension, power,
                             pslope, pda, umberger, qt, n1, grad, hess, hqt, muscle_channel[m], dlev_q, dlev_qt,
                             feedback, Jq, Jv)

    _limit_forces(q, qt, floats, njoint, joint_coord, joint_lower, joint_upper, out, Jq, Jv, want_jac)
    _contact_forces(q, qt, floats, origin, angle, ncoord, ncon, seg_parent, seg_coord, contact_seg, contact_local,
                    jac, chain, dv, dn_q, dfr_q, out, detail, Jq, Jv, want_jac)
    # muscle-tendon units (ModelSettings.muscle_model "muscle_tendon"): their block follows the
    # controller array; tendon forces at the fibre lengths held over the step, the step's power
    if controller.shape[0] > CONTROLLER_LENGTH:
        total_power += mtm.mtu_forces(controller[CONTROLLER_LENGTH:], q, out, Jq, want_jac)
    # the energy coordinate: its generalised force is the metabolic power
    out[ncoord - 1] = total_power
    return total_power


@njit(cache=True)
def evaluate_body(t, q, qt, ints, floats, controller, out, detail):
    """Generalised forces on every coordinate (written to ``out``) and, if ``detail`` has
    rows, per-muscle and per-contact diagnostics.

    ``controller`` = [5 durations (s), 30 signed levels, trunk reflex gains]; ``detail`` rows: 0 activation,
    1 tension N, 2 power W, 3 length m, 4 shortening velocity m/s (per muscle, first nmus
    columns); 5 normal force N, 6 friction force N, 7 x m, 8 y m (per contact). Returns the
    total metabolic power (W).
    """
    none = np.empty((1, 1))
    return _body_forces(t, q, qt, ints, floats, controller, out, detail, none, none, False)


@njit(cache=True)
def contact_detail(q, qt, ints, floats, detail):
    """Each contact point's normal and friction force (N) and position (m) into ``detail`` rows
    5–8 (as `evaluate_body`'s), without the muscles: the reflexes' load sensors."""
    (nseg, ncoord, nmus, npath, ncon, njoint, seg_parent, seg_coord, path_seg, muscle_start,
     muscle_channel, contact_seg, joint_coord, seg_offset, seg_chain, path_local, muscle_sign,
     muscle_T0, muscle_vmax, contact_local, joint_lower, joint_upper) = _unpack(ints, floats)
    origin = np.empty((nseg, 2))
    angle = np.empty(nseg)
    segment_frames(q, seg_parent, seg_coord, seg_offset, origin, angle)
    jac, grad, pts, chain, pj, hess, hqt, dv, dn_q, dfr_q = _scratch(ncoord, nseg, False)
    out = np.zeros(ncoord)
    none = np.empty((1, 1))
    _contact_forces(q, qt, floats, origin, angle, ncoord, ncon, seg_parent, seg_coord, contact_seg, contact_local,
                    jac, chain, dv, dn_q, dfr_q, out, detail, none, none, False)


@njit(cache=True)
def point_positions(q, ints, floats, segs, locals_, out):
    """Model-frame positions (n, 2) of points ``locals_`` fixed on segments ``segs``."""
    (nseg, ncoord, nmus, npath, ncon, njoint, seg_parent, seg_coord, path_seg, muscle_start,
     muscle_channel, contact_seg, joint_coord, seg_offset, seg_chain, path_local, muscle_sign,
     muscle_T0, muscle_vmax, contact_local, joint_lower, joint_upper) = _unpack(ints, floats)
    origin = np.empty((nseg, 2))
    angle = np.empty(nseg)
    segment_frames(q, seg_parent, seg_coord, seg_offset, origin, angle)
    for i in range(segs.shape[0]):
        s = segs[i]
        c = math.cos(angle[s])
        sn = math.sin(angle[s])
        out[i, 0] = origin[s, 0] + c * locals_[i, 0] - sn * locals_[i, 1]
        out[i, 1] = origin[s, 1] + sn * locals_[i, 0] + c * locals_[i, 1]


# ---------------------------------------------------------------------------------------
# The "generic_ode2" formulation: the tree's own dynamics in compiled code. ``dyn`` =
# [gravity m/s², energy mass kg, then per segment: mass kg, CM x, CM y (segment frame, m),
# inertia about the CM kg m²]. The user functions get one packed parameter array
# ``params`` = [floats, dyn, controller] (ints[_I_NFLOAT], ints[_I_NDYN] give the splits):
# fewer arguments, cheaper numba dispatch.

_D_SCALARS = 2


def pack_dynamics(body: BodyArrays, settings: ModelSettings) -> np.ndarray:
    per_segment = np.column_stack([body.seg_mass, body.seg_com, body.seg_inertia_com])
    return np.ascontiguousarray(np.concatenate([[settings.gravity_m_per_s2, settings.energy_mass],
                                                per_segment.ravel()]))


@njit(cache=True, inline="always")
def _tree_frames(q, qt, seg_parent, seg_coord, seg_offset, dyn, origin, angle, omega, com):
    """Each segment's origin, absolute angle (rad), angular velocity ω (rad/s) and centre of
    mass (model frame, m) into ``origin``, ``angle``, ``omega``, ``com``."""
    segment_frames(q, seg_parent, seg_coord, seg_offset, origin, angle)
    for s in range(seg_parent.shape[0]):
        p = seg_parent[s]
        omega[s] = qt[seg_coord[s]] + (omega[p] if p >= 0 else 0.0)
        b = _D_SCALARS + 4 * s
        c = math.cos(angle[s])
        sn = math.sin(angle[s])
        com[s, 0] = origin[s, 0] + c * dyn[b + 1] - sn * dyn[b + 2]
        com[s, 1] = origin[s, 1] + sn * dyn[b + 1] + c * dyn[b + 2]


@njit(cache=True, inline="always")
def _add_segment_mass(s, m, inertia, jac, n1, seg_parent, seg_coord, M):
    """M += m J_cmᵀ J_cm + I_cm j_ωᵀ j_ω for segment s (mass m kg, inertia about its CM
    kg m², CM Jacobian ``jac``)."""
    for i in range(n1):
        ax = m * jac[0, i]
        ay = m * jac[1, i]
        if ax == 0.0 and ay == 0.0:
            continue
        for j in range(n1):
            M[i, j] += ax * jac[0, j] + ay * jac[1, j]
    # the rotation coordinates on the segment's chain: j_ω = 1
    k = s
    while k >= 0:
        ck = seg_coord[k]
        kk = s
        while kk >= 0:
            M[ck, seg_coord[kk]] += inertia
            kk = seg_parent[kk]
        k = seg_parent[k]


@njit(cache=True, inline="always")
def _add_segment_tree_force(s, m, g, jac, com, origin, omega, seg_parent, seg_coord, n1, f, db_q, db_v, Jq, Jv,
                            want_jac):
    """f −= J_cmᵀ m (g e_y + J̇_cm q̇) for segment s (mass m kg, CM Jacobian ``jac``) and, with
    ``want_jac``, its derivatives added to ``Jq``, ``Jv`` (``db_q``, ``db_v``: scratch (2, n))."""
    # CM acceleration at q̈ = 0: b = −Σ_k ω_k² r_k along the chain to the root, r_k
    # from segment k's joint to the next point down the chain (fixed in k's frame)
    bx = 0.0
    by = 0.0
    ex = com[s, 0]
    ey = com[s, 1]
    if want_jac:
        db_q[:, :] = 0.0
        db_v[:, :] = 0.0
    k = s
    while k >= 0:
        w2 = omega[k] * omega[k]
        rx = ex - origin[k, 0]
        ry = ey - origin[k, 1]
        bx -= w2 * rx
        by -= w2 * ry
        if want_jac:
            # ω_k and r_k's direction depend on the coordinates of k and its ancestors
            kk = k
            while kk >= 0:
                ck = seg_coord[kk]
                db_v[0, ck] -= 2.0 * omega[k] * rx
                db_v[1, ck] -= 2.0 * omega[k] * ry
                db_q[0, ck] += w2 * ry
                db_q[1, ck] -= w2 * rx
                kk = seg_parent[kk]
        ex = origin[k, 0]
        ey = origin[k, 1]
        k = seg_parent[k]
    fx = m * bx
    fy = m * (by + g)
    for i in range(n1):
        f[i] -= jac[0, i] * fx + jac[1, i] * fy
    if want_jac:
        _add_point_hessian(com[s, 0], com[s, 1], s, fx, fy, -1.0, origin, seg_parent, seg_coord, Jq)
        for i in range(n1):
            jx = m * jac[0, i]
            jy = m * jac[1, i]
            if jx == 0.0 and jy == 0.0:
                continue
            for j in range(n1):
                Jq[i, j] -= jx * db_q[0, j] + jy * db_q[1, j]
                Jv[i, j] -= jx * db_v[0, j] + jy * db_v[1, j]


@njit(cache=True)
def _tree_core(q, qt, ints, floats, dyn, M, f, Jq, Jv, want_mass, want_force, want_jac):
    """The planar tree's mass matrix M(q) = Σ m J_cmᵀ J_cm + I_cm j_ωᵀ j_ω (written to ``M``
    if ``want_mass``; the energy coordinate has the constant mass dyn[1]) and its generalised
    gravity and quadratic-velocity forces f_tree = −Σ m J_cmᵀ (g e_y + J̇_cm q̇) (ADDED to ``f``
    if ``want_force``; with ``want_jac`` also ∂f_tree/∂q, ∂f_tree/∂q̇ added to Jq, Jv)."""
    nseg = ints[_I_NSEG]
    ncoord = ints[_I_NCOORD]
    n1 = ncoord - 1
    seg_parent = ints[_I_HEADER:_I_HEADER + nseg]
    seg_coord = ints[_I_HEADER + nseg:_I_HEADER + 2 * nseg]
    seg_offset = floats[_F_SCALARS:_F_SCALARS + 2 * nseg].reshape((nseg, 2))
    g = dyn[0]
    origin = np.empty((nseg, 2))
    angle = np.empty(nseg)
    omega = np.empty(nseg)
    com = np.empty((nseg, 2))
    _tree_frames(q, qt, seg_parent, seg_coord, seg_offset, dyn, origin, angle, omega, com)
    jac = np.empty((2, ncoord))
    if want_jac:
        db_q = np.empty((2, ncoord))
        db_v = np.empty((2, ncoord))
    else:  # placeholders of the right type, never written
        db_q = jac
        db_v = jac
    if want_mass:
        M[:, :] = 0.0
        M[n1, n1] = dyn[1]
    for s in range(nseg):
        b = _D_SCALARS + 4 * s
        m = dyn[b]
        _point_jacobian(com[s, 0], com[s, 1], s, origin, seg_parent, seg_coord, jac)
        if want_mass:
            _add_segment_mass(s, m, dyn[b + 3], jac, n1, seg_parent, seg_coord, M)
        if want_force:
            _add_segment_tree_force(s, m, g, jac, com, origin, omega, seg_parent, seg_coord, n1, f, db_q, db_v,
                                    Jq, Jv, want_jac)


@njit(cache=True)
def tree_dynamics(q, qt, ints, floats, dyn, M, f, want_mass, want_force):
    """`_tree_core` without derivatives: M(q) into ``M``, gravity + quadratic-velocity forces
    added to ``f``."""
    none = np.empty((1, 1))
    _tree_core(q, qt, ints, floats, dyn, M, f, none, none, want_mass, want_force, False)


@njit(cache=True)
def ode2_rhs(t, q, qt, ints, floats, dyn, controller, f, detail):
    """Every generalised force of the generic-ODE2 formulation (right-hand side of
    M q̈ = f): `evaluate_body` plus the tree's gravity and quadratic-velocity forces. Returns
    the metabolic power (W)."""
    none = np.empty((1, 1))
    power = _body_forces(t, q, qt, ints, floats, controller, f, detail, none, none, False)
    _tree_core(q, qt, ints, floats, dyn, none, f, none, none, False, True, False)
    return power


@njit(cache=True)
def ode2_derivatives(t, q, qt, ints, floats, dyn, controller, f, Jq, Jv):
    """f = `ode2_rhs` and its analytic derivatives Jq = ∂f/∂q, Jv = ∂f/∂q̇ (the variation of
    M(q) is not part of them: Exudyn leaves ∂(M q̈)/∂q out of its Newton matrix)."""
    Jq[:, :] = 0.0
    Jv[:, :] = 0.0
    power = _body_forces(t, q, qt, ints, floats, controller, f, np.empty((0, 1)), Jq, Jv, True)
    _tree_core(q, qt, ints, floats, dyn, Jq, f, Jq, Jv, False, True, True)
    return power


@njit(cache=True)
def ode2_jacobian(t, q, qt, ints, floats, dyn, controller, factor_q, factor_qt, J):
    """Exudyn's jacobianUserFunction for M q̈ = f(q, q̇): J = −factor_q ∂f/∂q − factor_qt ∂f/∂q̇
    (the derivative of the left-hand side −f), analytic."""
    n = q.shape[0]
    f = np.empty(n)
    Jv = np.empty((n, n))
    ode2_derivatives(t, q, qt, ints, floats, dyn, controller, f, J, Jv)
    for r in range(n):
        for c in range(n):
            J[r, c] = -factor_q * J[r, c] - factor_qt * Jv[r, c]


@njit(cache=True)
def ode2_jacobian_fd(t, q, qt, ints, floats, dyn, controller, factor_q, factor_qt, J):
    """`ode2_jacobian` by forward differences of `ode2_rhs` (steps as Exudyn's numerical
    Jacobian: 1e-7 · max(0.01, |x|)); for tests and as a reference."""
    n = q.shape[0]
    f0 = np.empty(n)
    f1 = np.empty(n)
    nodetail = np.zeros((0, 1))
    ode2_rhs(t, q, qt, ints, floats, dyn, controller, f0, nodetail)
    J[:, :] = 0.0
    xq = q.copy()
    xv = qt.copy()
    for c in range(n - 1):
        if factor_q != 0.0:
            h = 1e-7 * max(1e-2, abs(q[c]))
            xq[c] = q[c] + h
            ode2_rhs(t, xq, qt, ints, floats, dyn, controller, f1, nodetail)
            xq[c] = q[c]
            w = -factor_q / h
            for r in range(n):
                J[r, c] += w * (f1[r] - f0[r])
        if factor_qt != 0.0:
            h = 1e-7 * max(1e-2, abs(qt[c]))
            xv[c] = qt[c] + h
            ode2_rhs(t, q, xv, ints, floats, dyn, controller, f1, nodetail)
            xv[c] = qt[c]
            w = -factor_qt / h
            for r in range(n):
                J[r, c] += w * (f1[r] - f0[r])


@njit(cache=True)
def _split(ints, params):
    nf = ints[_I_NFLOAT]
    nd = ints[_I_NDYN]
    return params[0:nf], params[nf:nf + nd], params[nf + nd:]


# The user-function kernels take the state as one flat array x = [q, q̇] (2n): Exudyn passes
# q and q̇ as lists, and one ``np.array(q + q_t)`` is the cheapest way in (1.6 µs, against
# 2.2 µs for a (2, n) array).

@njit(cache=True)
def uf_mass_force(t, x, ints, params, mf):
    """One user-function call: M(q) into mf[:n] and f(t, q, q̇) into mf[n] at x = [q, q̇]."""
    floats, dyn, controller = _split(ints, params)
    n = x.shape[0] // 2
    q = x[:n]
    qt = x[n:]
    M = mf[0:n]
    f = mf[n]
    none = np.empty((1, 1))
    _body_forces(t, q, qt, ints, floats, controller, f, np.empty((0, 1)), none, none, False)
    _tree_core(q, qt, ints, floats, dyn, M, f, none, none, True, True, False)


@njit(cache=True)
def uf_force(t, x, ints, params, f):
    floats, dyn, controller = _split(ints, params)
    n = x.shape[0] // 2
    ode2_rhs(t, x[:n], x[n:], ints, floats, dyn, controller, f, np.empty((0, 1)))


@njit(cache=True)
def uf_jacobian(t, x, ints, params, factor_q, factor_qt, J):
    floats, dyn, controller = _split(ints, params)
    n = x.shape[0] // 2
    ode2_jacobian(t, x[:n], x[n:], ints, floats, dyn, controller, factor_q, factor_qt, J)


@njit(cache=True)
def uf_jacobian_fd(t, x, ints, params, factor_q, factor_qt, J):
    floats, dyn, controller = _split(ints, params)
    n = x.shape[0] // 2
    ode2_jacobian_fd(t, x[:n].copy(), x[n:].copy(), ints, floats, dyn, controller, factor_q, factor_qt, J)


class BodyModel:
    """An assembled Exudyn system for one morphology; reset and re-run for every genome.

    Attributes: ``mbs`` (exudyn MainSystem), ``node`` (its NodeGenericODE2), ``tree`` (the
    object: ObjectKinematicTree or ObjectGenericODE2 per ``settings.formulation``), ``body``
    (`BodyArrays`), ``standing_q`` (the initial coordinates), ``controller`` (the float array
    the compiled code reads; write a genome's schedule into it, in place, with
    `set_controller`). ``ode2_jacobian`` (generic_ode2 only): "analytic", "fd" (compiled
    finite differences) or "exudyn" (no Jacobian function: Exudyn's numerical one).
    """

    def __init__(self, morphology: Morphology, settings: ModelSettings = ModelSettings(),
                 ode2_jacobian: str = "analytic"):
        import exudyn as exu

        self.exu = exu
        self.morphology = morphology
        self.settings = settings
        self.body = body_arrays(morphology, settings)
        ints, floats = pack(self.body, settings)
        dynamics = pack_dynamics(self.body, settings)
        nseg, ncoord = self.body.seg_chain.shape
        self.ncoord = ncoord
        # one parameter array [floats, dynamics, controller]; the named arrays are views of it
        nf, nd = len(floats), len(dynamics)
        block = self._muscle_tendon_block(morphology, settings)
        self.params = np.concatenate([floats, dynamics, np.zeros(CONTROLLER_LENGTH), block])
        self.ints = ints
        self.floats = self.params[:nf]
        self.dynamics = self.params[nf:nf + nd]
        # the controller array (pipeline.controller_layout); components write it in place
        self.controller = self.params[nf + nd:nf + nd + CONTROLLER_LENGTH]
        # what the compiled force function reads: the controller, then the muscle-tendon block
        # (`pipeline.muscle_tendon_model`; empty for the 2003 rigid muscles)
        self.tail = self.params[nf + nd:]
        self.mtu = self.params[nf + nd + CONTROLLER_LENGTH:]
        joint_of = {name: j for j, name in enumerate(self.body.joint_names)}
        self._channel_joint = np.array([joint_of[name] for name in CHANNELS], dtype=np.int64)
        self.controller[:] = layout.new_controller(self.body.joint_coord[self._channel_joint],
                                                   self.body.joint_flexion_sign[self._channel_joint])
        self._out = np.zeros(ncoord)
        self._no_detail = np.zeros((0, 1))
        self.standing_q = self.standing_pose()

        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        if settings.formulation == "kinematic_tree":
            self._build_kinematic_tree(exu)
        elif settings.formulation == "generic_ode2":
            self._build_generic_ode2(exu, ode2_jacobian)
        else:
            raise ValueError(f"unknown model formulation {settings.formulation!r}; "
                             f"expected one of {FORMULATIONS}")
        self.mbs.Assemble()

    def _muscle_tendon_block(self, morphology: Morphology, settings: ModelSettings) -> np.ndarray:
        """The MTU block for ``muscle_model: muscle_tendon`` (else empty); needs the
        morphology's muscle-tendon tables and the generic_ode2 formulation."""
        if settings.muscle_model != "muscle_tendon":
            return np.zeros(0)
        from pipeline.errors import UserError

        if not morphology.muscle_tendon_units:
            raise UserError(f"model.muscle_model: 'muscle_tendon' needs muscle_tendon_units.csv and "
                            f"muscle_tendon_spans.csv in the morphology folder; {morphology.species!r} has none")
        if settings.formulation != "generic_ode2":
            raise UserError("model.muscle_model: 'muscle_tendon' needs formulation 'generic_ode2', "
                            f"found {settings.formulation!r}")
        body = self.body
        coord = {name: int(body.joint_coord[j]) for j, name in enumerate(body.joint_names)}
        sign = {name: float(body.joint_flexion_sign[j]) for j, name in enumerate(body.joint_names)}
        return mtm.pack_block(morphology, coord, sign, settings.energetics, settings.minimum_activation,
                              settings.muscle_mass_basis)

    def _build_kinematic_tree(self, exu) -> None:
        from exudyn.itemInterface import NodeGenericODE2, ObjectKinematicTree

        settings = self.settings
        nseg, ncoord = self.body.seg_chain.shape
        zero = [0.0, 0.0, 0.0]
        joint_types = [exu.JointType.PrismaticX, exu.JointType.PrismaticY]
        parents = [-1, 0]
        offsets = [zero, zero]
        masses = [0.0, 0.0]
        coms = [zero, zero]
        inertias = [np.zeros((3, 3)), np.zeros((3, 3))]
        link_of_segment = {}
        for s in range(nseg):
            joint_types.append(exu.JointType.RevoluteZ)
            if self.body.seg_parent[s] < 0:
                parents.append(1)
                offsets.append(zero)
            else:
                parents.append(link_of_segment[self.body.seg_parent[s]])
                offsets.append([self.body.seg_offset[s, 0], self.body.seg_offset[s, 1], 0.0])
            link_of_segment[s] = len(joint_types) - 1
            masses.append(float(self.body.seg_mass[s]))
            coms.append([self.body.seg_com[s, 0], self.body.seg_com[s, 1], 0.0])
            inertias.append(np.eye(3) * float(self.body.seg_inertia_com[s]))
        # the energy coordinate: a prismatic-z link on its own branch (gravity acts along y)
        joint_types.append(exu.JointType.PrismaticZ)
        parents.append(-1)
        offsets.append(zero)
        masses.append(settings.energy_mass)
        coms.append(zero)
        inertias.append(np.eye(3) * 1e-6)
        # link index i of the tree is coordinate i: PrismaticX, PrismaticY, then one per segment
        assert [link_of_segment[s] for s in range(nseg)] == list(self.body.seg_coord)

        self.node = self._add_node()
        ints, floats, controller, out, nodetail = self.ints, self.floats, self.controller, self._out, self._no_detail

        asarray = np.array

        def force_user_function(mbs, t, item, q, q_t):
            # Exudyn passes plain lists: convert once here (numba's list reflection is ~100 µs)
            evaluate_body(t, asarray(q), asarray(q_t), ints, floats, controller, out, nodetail)
            return out

        self._force_user_function = force_user_function
        self.tree = self.mbs.AddObject(ObjectKinematicTree(
            nodeNumber=self.node, jointTypes=joint_types, linkParents=parents,
            jointTransformations=exu.Matrix3DList([np.eye(3)] * ncoord),
            jointOffsets=exu.Vector3DList(offsets), linkInertiasCOM=exu.Matrix3DList(inertias),
            linkCOMs=exu.Vector3DList(coms), linkMasses=masses,
            gravity=[0.0, -settings.gravity_m_per_s2, 0.0],
            forceUserFunction=force_user_function,
            visualization={'show': False, 'showLinks': False, 'showJoints': False, 'color': [-1.0] * 4,
                           'graphicsDataList': []}))

    def _build_generic_ode2(self, exu, jacobian: str = "analytic") -> None:
        """One ObjectGenericODE2: M(q) q̈ = f(t, q, q̇) with M, f and the Jacobian compiled
        (`uf_mass_force`, `uf_force`, `uf_jacobian`). Exudyn asks for M then f at the same
        state in every Newton residual: the mass call computes both in one compiled call and
        the force call that follows returns that f (one-shot, same t, q, q̇ checked).
        ``jacobian``: "analytic", "fd" (compiled forward differences) or "exudyn" (none given:
        Exudyn differentiates the force function numerically)."""
        from exudyn.itemInterface import ObjectGenericODE2, VObjectGenericODE2

        ncoord = self.ncoord
        self.node = self._add_node()
        ints, params = self.ints, self.params
        mass_force = np.zeros((ncoord + 1, ncoord))  # M(q) rows, then f
        mass = mass_force[:ncoord]
        out = mass_force[ncoord]
        jac = np.zeros((ncoord, ncoord))
        asarray = np.array
        # t, q, q_t, x of the last mass call; cache[0] (its f is in `out`) is cleared once used.
        # Exudyn asks for the Jacobian at the state of the mass call before it: x is reused.
        cache = [None, None, None, None]

        def mass_user_function(mbs, t, item, q, q_t):
            x = asarray(q + q_t)
            uf_mass_force(t, x, ints, params, mass_force)
            cache[0] = t
            cache[1] = q
            cache[2] = q_t
            cache[3] = x
            return mass

        def force_user_function(mbs, t, item, q, q_t):
            if cache[0] == t and cache[1] == q and cache[2] == q_t:
                cache[0] = None
                return out
            uf_force(t, asarray(q + q_t), ints, params, out)
            return out

        jacobian_kernel = uf_jacobian if jacobian == "analytic" else uf_jacobian_fd

        def jacobian_user_function(mbs, t, item, q, q_t, f_q, f_qt):
            x = cache[3] if cache[1] == q and cache[2] == q_t else asarray(q + q_t)
            jacobian_kernel(t, x, ints, params, f_q, f_qt, jac)
            return jac

        self._force_user_function = force_user_function
        self._mass_user_function = mass_user_function
        self._jacobian_user_function = jacobian_user_function
        # compile / load every path now, not inside Exudyn's first step
        z = [0.0] * ncoord
        mass_user_function(None, 0.0, 0, list(self.standing_q), z)
        force_user_function(None, 0.0, 0, list(self.standing_q), z)
        force_user_function(None, 0.0, 0, list(self.standing_q), z)
        jacobian_user_function(None, 0.0, 0, list(self.standing_q), z, 1.0, 1.0)
        kwargs = dict(nodeNumbers=[self.node], massMatrix=mass.copy(),
                      forceUserFunction=force_user_function, massMatrixUserFunction=mass_user_function,
                      visualization=VObjectGenericODE2(show=False))
        if jacobian != "exudyn":
            kwargs["jacobianUserFunction"] = jacobian_user_function
        self.tree = self.mbs.AddObject(ObjectGenericODE2(**kwargs))

    def _add_node(self):
        from exudyn.itemInterface import NodeGenericODE2

        n = self.ncoord
        return self.mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * n,
                                                initialCoordinates=list(self.standing_q),
                                                initialCoordinates_t=[0.0] * n,
                                                numberOfODE2Coordinates=n))

    def mass_matrix(self, q) -> np.ndarray:
        """The compiled tree mass matrix M(q) (ncoord × ncoord), energy coordinate included."""
        M = np.zeros((self.ncoord, self.ncoord))
        tree_dynamics(np.asarray(q, float), np.zeros(self.ncoord), self.ints, self.floats, self.dynamics, M,
                      np.zeros(self.ncoord), True, False)
        return M

    def derivatives(self, t, q, qt):
        """(f, ∂f/∂q, ∂f/∂q̇) of the generic-ODE2 right-hand side M(q) q̈ = f, analytic."""
        n = self.ncoord
        f, Jq, Jv = np.zeros(n), np.zeros((n, n)), np.zeros((n, n))
        ode2_derivatives(float(t), np.asarray(q, float), np.asarray(qt, float), self.ints, self.floats,
                         self.dynamics, self.tail, f, Jq, Jv)
        return f, Jq, Jv

    def tree_forces(self, q, qt) -> np.ndarray:
        """The tree's generalised gravity and quadratic-velocity forces at (q, q̇)."""
        f = np.zeros(self.ncoord)
        tree_dynamics(np.asarray(q, float), np.asarray(qt, float), self.ints, self.floats, self.dynamics,
                      np.zeros((1, 1)), f, False, True)
        return f

    # --- geometry helpers (pure numpy/numba, no solver)

    def standing_pose(self) -> np.ndarray:
        """Coordinates of the standing pose: each joint at the morphology's standing flexion
        (`Morphology.standing_flexion_rad`, metadata ``standing_posture``; straight if absent,
        as the 2003 human), the HAT pitched so that the feet are flat as in the tables' frame,
        the lowest contact point on the floor less the static penetration under body weight
        shared by all contact points."""
        q = np.zeros(self.ncoord)
        posture = getattr(self.morphology, "standing_flexion_rad", None) or {}
        for j, kind in enumerate(self.body.joint_kind):
            q[self.body.joint_coord[j]] = self.body.joint_flexion_sign[j] * float(posture.get(kind, 0.0))
        # feet flat: the foot's world angle (HAT angle + hip + knee + ankle) is the tables' 0
        right = [j for j, name in enumerate(self.body.joint_names) if name.startswith("right_")]
        q[2] = -sum(q[self.body.joint_coord[j]] for j in right)
        return self._on_floor(q)

    def _on_floor(self, q: np.ndarray) -> np.ndarray:
        """``q`` with the HAT's height set so that the lowest contact point is on the floor
        less the static penetration under body weight shared by all contact points."""
        points = self.contact_positions(q)
        weight = float(self.body.seg_mass.sum()) * self.settings.gravity_m_per_s2
        sink = weight / (len(points) * self.settings.contact_stiffness_N_per_m)
        q[1] = -points[:, 1].min() - sink
        return q

    def pose_on_floor(self, flexion_rad: dict, trunk_lean_rad: float) -> np.ndarray:
        """Coordinates with each named joint at its flexion (rad; others 0), the HAT leaning
        forward by ``trunk_lean_rad`` and the lowest contact point on the floor less the static
        penetration (as `standing_pose`)."""
        q = np.zeros(self.ncoord)
        for j, name in enumerate(self.body.joint_names):
            q[self.body.joint_coord[j]] = self.body.joint_flexion_sign[j] * float(flexion_rad.get(name, 0.0))
        q[2] = -trunk_lean_rad  # counter-clockwise = leaning back
        return self._on_floor(q)

    def positions(self, q, segments, local_points) -> np.ndarray:
        out = np.zeros((len(segments), 2))
        point_positions(np.asarray(q, dtype=float), self.ints, self.floats, np.asarray(segments, dtype=np.int64),
                        np.asarray(local_points, dtype=float).reshape(-1, 2), out)
        return out

    def contact_positions(self, q) -> np.ndarray:
        return self.positions(q, self.body.contact_seg, self.body.contact_local)

    def forces(self, t, q, qt, detail=True):
        """(generalised forces, detail array (9, max(nmus, ncontact)), total power W) at a state."""
        out = np.zeros(self.ncoord)
        n = max(len(self.body.muscle_names), len(self.body.contact_names))
        det = np.zeros((9, n)) if detail else np.zeros((0, 1))
        power = evaluate_body(float(t), np.asarray(q, float), np.asarray(qt, float), self.ints, self.floats,
                              self.tail, out, det)
        return out, det, power

    def muscle_lengths(self, q) -> np.ndarray:
        _, det, _ = self.forces(0.0, q, np.zeros(self.ncoord))
        return det[3, :len(self.body.muscle_names)].copy()

    def set_controller(self, durations_s, levels, trunk_reflex=(0.0, 0.0), servo=(0.0, 0.0),
                       swing_hip_servo=(False, 0.0), servo_hips_only=False) -> None:
        """Write a schedule directly in kernel units (for tests and probes; runs use
        `pipeline.components.pack_controller`): 5 durations (s), (5, 6) signed levels (servo
        targets, rad, with a servo gain), the trunk reflex (gain per rad, per rad/s[, set
        point rad]) at both hips, servo gains (per rad, per rad/s) on every channel (hips
        only with ``servo_hips_only``), ``swing_hip_servo`` = (on, foot placement rad per m/s)."""
        c = self.controller
        layout.clear(c)
        layout.view(c, "durations_s")[:] = durations_s
        layout.view(c, "levels")[:] = np.asarray(levels, dtype=float).ravel()
        layout.view(c, "trunk_gain")[:] = trunk_reflex[0]
        layout.view(c, "trunk_rate_gain")[:] = trunk_reflex[1]
        c[layout.TRUNK_TARGET] = trunk_reflex[2] if len(trunk_reflex) > 2 else 0.0
        if any(servo):
            mask = np.array([1.0 if not servo_hips_only or ch in layout.HIP_CHANNELS else 0.0 for ch in range(6)])
            layout.view(c, "servo_mask")[:] = mask
            layout.view(c, "servo_gain")[:] = mask * servo[0]
            layout.view(c, "servo_rate_gain")[:] = mask * servo[1]
        c[layout.SWING_WORLD] = 1.0 if swing_hip_servo[0] else 0.0
        c[layout.FOOT_PLACEMENT] = swing_hip_servo[1]
        c[layout.FEEDBACK_ON] = 1.0 if any(servo) or trunk_reflex[0] != 0.0 or trunk_reflex[1] != 0.0 else 0.0

    def body_scale(self):
        """`pipeline.components.BodyScale` of this body (mass, leg length, gravity, maximal
        joint torque and range per controller channel), computed once: the body is fixed."""
        from pipeline.components import BodyScale

        if getattr(self, "_body_scale", None) is not None:
            return self._body_scale
        j = self._channel_joint
        self._body_scale = BodyScale(float(self.body.seg_mass.sum()), self.leg_length_m(), self.settings.gravity_m_per_s2,
                                     self.max_joint_torque_N_m()[j], self.body.joint_lower[j],
                                     self.body.joint_upper[j], self.body.joint_flexion_sign[j])
        return self._body_scale

    def max_joint_torque_N_m(self) -> np.ndarray:
        """(njoint,) maximal isometric joint torque in the standing pose (N m): the mean over
        the joint's flexor and extensor groups of T0 × |moment arm|, the moment arm |∂L/∂θ|
        from the muscle paths."""
        nmus = len(self.body.muscle_names)
        torque = np.zeros(len(self.body.joint_names))
        for j, coord in enumerate(self.body.joint_coord):
            qt = np.zeros(self.ncoord)
            qt[coord] = 1.0  # unit joint rate: each muscle's shortening velocity is its moment arm
            _, det, _ = self.forces(0.0, self.standing_q, qt)
            arms = np.abs(det[4, :nmus])
            own = np.array([ch == self._channel_of_joint(j) for ch in self.body.muscle_channel])
            capacity = {}
            for m in np.flatnonzero(own):
                capacity.setdefault(self.body.muscle_sign[m], []).append(self.body.muscle_T0[m] * arms[m])
            torque[j] = np.mean([np.mean(v) for v in capacity.values()]) if capacity else 0.0
        return torque

    def _channel_of_joint(self, j: int) -> int:
        return int(np.flatnonzero(self._channel_joint == j)[0])

    def servo_targets(self, genes, hips_only: bool = False) -> np.ndarray:
        """Genes (…, 6) in [−1, 1] → target joint angles (rad, coordinate sense) per channel
        (`pipeline.components.servo_targets`: the reference range, clipped to this body's).
        With ``hips_only`` the knee and ankle genes are returned unchanged (activations)."""
        from pipeline.components import servo_targets

        genes = np.asarray(genes, dtype=float)
        targets = servo_targets(genes, self.body_scale())
        if hips_only:
            keep = np.array([c not in layout.HIP_CHANNELS for c in range(6)])
            targets[..., keep] = genes[..., keep]
        return targets

    def centre_of_mass(self, q) -> np.ndarray:
        coms = self.positions(q, np.arange(len(self.body.seg_mass)), self.body.seg_com)
        return (coms * self.body.seg_mass[:, None]).sum(axis=0) / self.body.seg_mass.sum()

    def leg_length_m(self) -> float:
        """Leg length L (m) for Froude numbers and body scaling: the hip's height above the
        floor with every joint straight (the tables' frame), whatever the standing posture."""
        q = np.zeros(self.ncoord)
        return float(-self.contact_positions(q)[:, 1].min())
