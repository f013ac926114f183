"""Muscle–tendon units (MTUs) in the compiled model: the packed block, their geometry, their
generalised forces and the per-step fibre update (issue 22; physics in `pipeline.muscle_tendon`).

Selected with ``ModelSettings.muscle_model = "muscle_tendon"``; the 2003 rigid muscles
(``"rigid_2003"``) stay the default and are untouched by this module.

**Geometry** (Geyer & Herr 2010, as `pipeline.morphology.mtu_length_m`): each MTU crosses one
or two joints (a *span* each). With the joint's flexion angle θ (0 standing; ankle flexion =
plantarflexion) a span adds s ρ r0 [sin(θ − θ_max) − sin(θ_ref − θ_max)] (cosine moment arm
r = r0 cos(θ − θ_max)) or s ρ r0 (θ − θ_ref) (constant arm) to the MTU length
l_MTU = l_opt cos α + l_slack + Σ spans, s = +1 for an extensor, −1 for a flexor.

**Forces** in the step: the fibre length l_CE is a state held over each solver step, so the
MTU pulls with its tendon force F = F_max f_SE((l_MTU(q) − l_CE cos α)/l_slack − 1), a stiff
spring in q that the implicit solver integrates (analytic Jacobian below). Between steps (the
pre-step) the fibre moves by one implicit Euler step against that force
(`pipeline.muscle_tendon.fibre_step`, at the MTU length predicted for the step's end), the
activation follows its excitation, and the metabolic power of the step is fixed from the
contractile element's state: operator splitting, first order in the step, stable.

**The block** (one float array, after the controller array in ``BodyModel.params``):
header, then per unit `UNIT_FIELDS`, per span `SPAN_FIELDS`, per unit `STATE_FIELDS`, the saved
state of the last step start (to redo a step the solver retries), and `GLOBAL_FIELDS`.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from pipeline import muscle_tendon as mt
from pipeline.settings import MUSCLE_MASS_BASES

# header: number of units, number of spans, energetics model (0 Minetti-Alexander, 1 Umberger),
# the lowest excitation and activation of every unit
H_UNITS, H_SPANS, H_ENERGETICS, H_MIN_ACTIVATION = range(4)
HEADER = 4
# per unit, static
(U_FMAX, U_LOPT, U_LSLACK, U_COSPEN, U_VMAX, U_LREF, U_MASS, U_FAST, U_SIDE, U_GROUP) = range(10)
UNIT_FIELDS = 10
# per span, static
(S_UNIT, S_COORD, S_FLEXSIGN, S_ACTION, S_R0, S_COSINE, S_THMAX, S_THREF, S_RHO) = range(9)
SPAN_FIELDS = 9
# per unit, the state (the fibre's over the coming step)
(X_LCE, X_ACT, X_EXC, X_FORCE, X_VCE, X_FACT, X_POWER, X_LMTU, X_POWER_OTHER) = range(9)
STATE_FIELDS = 9
SAVED_FIELDS = 2  # l_CE, activation at the last step start
# global: the step the state belongs to, the total power (W) of the chosen and the other
# energetics, energy (J) by part: activation-maintenance, shortening, work, other model's total
# and the last step's power by part (W), to take back a retried step
(G_T_START, G_T_END, G_POWER, G_POWER_OTHER, G_E_MAINTENANCE, G_E_SHORTENING, G_E_WORK, G_E_OTHER,
 G_E_TOTAL, G_P_MAINTENANCE, G_P_SHORTENING, G_P_WORK) = range(12)
GLOBAL_FIELDS = 12

GROUPS = ("hip_flexor", "gluteus", "hamstrings", "vasti", "gastrocnemius", "soleus", "tibialis_anterior")
SIDES = ("right", "left")


def block_length(n_units: int, n_spans: int) -> int:
    return HEADER + n_units * (UNIT_FIELDS + STATE_FIELDS + SAVED_FIELDS) + n_spans * SPAN_FIELDS + GLOBAL_FIELDS


def unit_muscle_mass_kg(unit, basis: str = "fibre_force") -> float:
    """The muscle mass (kg) Umberger's heat rates scale with: `pipeline.muscle_tendon.muscle_mass_kg`
    of a force and l_opt. ``"fibre_force"``: the fibre's F_max (the table's). ``"muscle_force"``: the
    force of the muscle whose joint strength the unit has at moment arm r0, F_max × ρ (ρ the mean of
    its spans' length factors): the table's F_max is GH's ÷ ρ (this model moves the fibre by ρ r0
    and so pulls with ρ r0 too), so this is GH2010's own F_max, the mass SCONE's EffortMeasure
    gives GH's muscles (docs/muscle_tendon.md, "Muscle mass")."""
    if basis == "fibre_force":
        force = unit.max_isometric_force_N
    elif basis == "muscle_force":
        rho = sum(s.length_factor for s in unit.spans) / len(unit.spans)
        force = unit.max_isometric_force_N * rho
    else:
        raise ValueError(f"muscle mass basis: expected one of {MUSCLE_MASS_BASES}, found {basis!r}")
    return float(mt.muscle_mass_kg(force, unit.optimal_fibre_length_m))


def pack_block(morphology, joint_coord: dict, joint_flexion_sign: dict, energetics: str,
               minimum_activation: float = mt.MIN_ACTIVATION,
               muscle_mass_basis: str = "fibre_force") -> np.ndarray:
    """The MTU block of ``morphology.muscle_tendon_units``: ``joint_coord`` / ``joint_flexion_sign``
    map a joint name to its coordinate index and flexion sign (+1: flexion turns it positive);
    ``minimum_activation`` the lowest excitation and activation of every unit; ``muscle_mass_basis``
    the force each unit's muscle mass comes from (`unit_muscle_mass_kg`)."""
    units = list(morphology.muscle_tendon_units)
    spans = [(i, s) for i, u in enumerate(units) for s in u.spans]
    block = np.zeros(block_length(len(units), len(spans)))
    block[H_UNITS] = len(units)
    block[H_SPANS] = len(spans)
    block[H_ENERGETICS] = 1.0 if energetics == "umberger2003" else 0.0
    block[H_MIN_ACTIVATION] = minimum_activation
    for i, u in enumerate(units):
        row = block[HEADER + i * UNIT_FIELDS:HEADER + (i + 1) * UNIT_FIELDS]
        row[U_FMAX] = u.max_isometric_force_N
        row[U_LOPT] = u.optimal_fibre_length_m
        row[U_LSLACK] = u.tendon_slack_length_m
        row[U_COSPEN] = u.cos_pennation
        row[U_VMAX] = u.vmax_lengths_per_s
        row[U_LREF] = u.reference_length_m
        row[U_MASS] = unit_muscle_mass_kg(u, muscle_mass_basis)
        row[U_FAST] = u.fast_twitch_fraction
        row[U_SIDE] = SIDES.index(u.side)
        row[U_GROUP] = GROUPS.index(u.group)
    at = HEADER + len(units) * UNIT_FIELDS
    for k, (i, s) in enumerate(spans):
        row = block[at + k * SPAN_FIELDS:at + (k + 1) * SPAN_FIELDS]
        row[S_UNIT] = i
        row[S_COORD] = joint_coord[s.joint]
        row[S_FLEXSIGN] = joint_flexion_sign[s.joint]
        row[S_ACTION] = 1.0 if s.action == "extensor" else -1.0
        row[S_R0] = s.moment_arm_m
        row[S_COSINE] = 1.0 if s.arm_model == "cosine" else 0.0
        row[S_THMAX] = s.max_arm_flexion_rad if s.max_arm_flexion_rad is not None else 0.0
        row[S_THREF] = s.reference_flexion_rad
        row[S_RHO] = s.length_factor
    return block


@njit(cache=True, inline="always")
def _offsets(block):
    n = int(block[H_UNITS])
    ns = int(block[H_SPANS])
    units = HEADER
    spans = units + n * UNIT_FIELDS
    state = spans + ns * SPAN_FIELDS
    saved = state + n * STATE_FIELDS
    glob = saved + n * SAVED_FIELDS
    return n, ns, units, spans, state, saved, glob


def minimum_activation(block) -> float:
    """The lowest excitation and activation of the block's units."""
    return float(block[H_MIN_ACTIVATION])


@njit(cache=True)
def unit_count(block) -> int:
    return int(block[H_UNITS]) if block.shape[0] > 0 else 0


@njit(cache=True, inline="always")
def _span_terms(block, at, q):
    """(length contribution m, dl/dq m/rad, d²l/dq² m/rad²) of the span at offset ``at``."""
    c = int(block[at + S_COORD])
    sign = block[at + S_FLEXSIGN]
    theta = sign * q[c]
    k = block[at + S_ACTION] * block[at + S_RHO] * block[at + S_R0]
    if block[at + S_COSINE] == 1.0:
        th_max = block[at + S_THMAX]
        dl = k * (math.sin(theta - th_max) - math.sin(block[at + S_THREF] - th_max))
        g = k * math.cos(theta - th_max) * sign
        h = -k * math.sin(theta - th_max)
    else:
        dl = k * (theta - block[at + S_THREF])
        g = k * sign
        h = 0.0
    return dl, g, h


@njit(cache=True)
def mtu_lengths(block, q, qt, lengths, velocities):
    """Each unit's MTU length (m) and lengthening velocity (m/s) at (q, q̇) into the arrays."""
    n, ns, units, spans, state, saved, glob = _offsets(block)
    for i in range(n):
        lengths[i] = block[units + i * UNIT_FIELDS + U_LREF]
        velocities[i] = 0.0
    for k in range(ns):
        at = spans + k * SPAN_FIELDS
        i = int(block[at + S_UNIT])
        dl, g, h = _span_terms(block, at, q)
        lengths[i] += dl
        velocities[i] += g * qt[int(block[at + S_COORD])]


@njit(cache=True)
def mtu_forces(block, q, out, Jq, want_jac):
    """Tendon forces of every unit with the fibre lengths held (the module docstring): the
    generalised forces −F ∂l/∂q ADDED to ``out`` and, with ``want_jac``, ∂/∂q to ``Jq``.
    Returns the metabolic power (W) fixed for the step."""
    n, ns, units, spans, state, saved, glob = _offsets(block)
    if n == 0:
        return 0.0
    # each span's terms once: its unit, coordinate, dl/dq and d²l/dq²; the units' lengths
    unit = np.empty(ns, dtype=np.int64)
    coord = np.empty(ns, dtype=np.int64)
    grad = np.empty(ns)
    curv = np.empty(ns)
    lengths = np.empty(n)
    for i in range(n):
        lengths[i] = block[units + i * UNIT_FIELDS + U_LREF]
    for k in range(ns):
        at = spans + k * SPAN_FIELDS
        dl, grad[k], curv[k] = _span_terms(block, at, q)
        unit[k] = int(block[at + S_UNIT])
        coord[k] = int(block[at + S_COORD])
        lengths[unit[k]] += dl
    force = np.empty(n)
    stiffness = np.empty(n)  # dF/dl_MTU (N/m)
    for i in range(n):
        u = units + i * UNIT_FIELDS
        lslack = block[u + U_LSLACK]
        strain = (lengths[i] - block[state + i * STATE_FIELDS + X_LCE] * block[u + U_COSPEN]) / lslack - 1.0
        force[i] = block[u + U_FMAX] * mt.tendon_force(strain)
        stiffness[i] = block[u + U_FMAX] * mt.tendon_stiffness(strain) / lslack
    for k in range(ns):
        i = unit[k]
        out[coord[k]] -= force[i] * grad[k]
        if want_jac:
            Jq[coord[k], coord[k]] -= force[i] * curv[k]
            for k2 in range(ns):  # the spans of the same unit couple through its force
                if unit[k2] == i:
                    Jq[coord[k], coord[k2]] -= stiffness[i] * grad[k] * grad[k2]
    return block[glob + G_POWER]


@njit(cache=True)
def initialise_fibres(block, q, activation):
    """Every fibre at its static equilibrium in pose ``q`` at ``activation``, zero energy."""
    n, ns, units, spans, state, saved, glob = _offsets(block)
    lengths = np.empty(n)
    velocities = np.empty(n)
    mtu_lengths(block, q, np.zeros(q.shape[0]), lengths, velocities)
    for i in range(n):
        u = units + i * UNIT_FIELDS
        x = state + i * STATE_FIELDS
        lce = mt.equilibrium_fibre_length(lengths[i], activation, block[u + U_FMAX], block[u + U_LOPT],
                                          block[u + U_LSLACK], block[u + U_COSPEN])
        for f in range(STATE_FIELDS):
            block[x + f] = 0.0
        block[x + X_LCE] = lce
        block[x + X_ACT] = activation
        block[x + X_EXC] = activation
        block[x + X_LMTU] = lengths[i]
        block[saved + i * SAVED_FIELDS] = lce
        block[saved + i * SAVED_FIELDS + 1] = activation
    for f in range(GLOBAL_FIELDS):
        block[glob + f] = 0.0
    block[glob + G_T_START] = -1.0
    block[glob + G_T_END] = -1.0


@njit(cache=True)
def begin_step(block, t_start, t_end) -> bool:
    """Save (a new step) or restore (a retried one: same start) the fibre states; True if the
    step is new. A retried step's energy is taken back too."""
    n, ns, units, spans, state, saved, glob = _offsets(block)
    new = t_start != block[glob + G_T_START]
    if not new:
        dt_old = block[glob + G_T_END] - t_start
        block[glob + G_E_TOTAL] -= block[glob + G_POWER] * dt_old
        block[glob + G_E_OTHER] -= block[glob + G_POWER_OTHER] * dt_old
        block[glob + G_E_MAINTENANCE] -= block[glob + G_P_MAINTENANCE] * dt_old
        block[glob + G_E_SHORTENING] -= block[glob + G_P_SHORTENING] * dt_old
        block[glob + G_E_WORK] -= block[glob + G_P_WORK] * dt_old
    for i in range(n):
        x = state + i * STATE_FIELDS
        s = saved + i * SAVED_FIELDS
        if new:
            block[s] = block[x + X_LCE]
            block[s + 1] = block[x + X_ACT]
        else:
            block[x + X_LCE] = block[s]
            block[x + X_ACT] = block[s + 1]
    block[glob + G_T_START] = t_start
    block[glob + G_T_END] = t_end
    return new


@njit(cache=True)
def advance_units(block, q, qt, excitation, dt):
    """One pre-step: activations toward ``excitation`` (per unit), fibres by one implicit step
    to the MTU length predicted for the step's end, the step's metabolic power (W) from the
    contractile elements (chosen energetics in G_POWER, the other in G_POWER_OTHER) and the
    energy totals by part."""
    n, ns, units, spans, state, saved, glob = _offsets(block)
    lengths = np.empty(n)
    velocities = np.empty(n)
    mtu_lengths(block, q, qt, lengths, velocities)
    umberger = block[H_ENERGETICS] == 1.0
    a_min = block[H_MIN_ACTIVATION]
    total = 0.0
    other = 0.0
    e_am = 0.0
    e_s = 0.0
    e_w = 0.0
    for i in range(n):
        u = units + i * UNIT_FIELDS
        x = state + i * STATE_FIELDS
        e = mt.clipped_excitation(excitation[i], a_min)
        a = mt.activation_step(block[x + X_ACT], e, dt, a_min)
        lopt = block[u + U_LOPT]
        fmax = block[u + U_FMAX]
        vmax = block[u + U_VMAX]
        lce, v, f_tendon, f_active = mt.fibre_step(block[x + X_LCE], lengths[i] + velocities[i] * dt, a, dt, fmax,
                                                   lopt, block[u + U_LSLACK], block[u + U_COSPEN], vmax)
        p_u, am, sh, wk = mt.umberger_fibre_power(e, a, lce / lopt, v, f_active, block[u + U_MASS],
                                                  block[u + U_FAST], vmax, lopt)
        p_ma = mt.minetti_alexander_fibre_power(a, v, fmax, vmax * lopt)
        chosen = p_u if umberger else p_ma
        block[x + X_LCE] = lce
        block[x + X_ACT] = a
        block[x + X_EXC] = e
        block[x + X_FORCE] = f_tendon
        block[x + X_VCE] = v
        block[x + X_FACT] = f_active
        block[x + X_POWER] = chosen
        block[x + X_POWER_OTHER] = p_ma if umberger else p_u
        block[x + X_LMTU] = lengths[i]
        total += chosen
        other += p_ma if umberger else p_u
        e_am += am
        e_s += sh
        e_w += wk
    block[glob + G_POWER] = total
    block[glob + G_POWER_OTHER] = other
    block[glob + G_E_TOTAL] += total * dt
    block[glob + G_E_OTHER] += other * dt
    # the parts are Umberger's (whatever model drives the energy): the report's cost split
    block[glob + G_P_MAINTENANCE] = e_am
    block[glob + G_P_SHORTENING] = e_s
    block[glob + G_P_WORK] = e_w
    block[glob + G_E_MAINTENANCE] += e_am * dt
    block[glob + G_E_SHORTENING] += e_s * dt
    block[glob + G_E_WORK] += e_w * dt


def state_view(block: np.ndarray) -> np.ndarray:
    """(n_units, STATE_FIELDS) view of the units' state."""
    n, ns = int(block[H_UNITS]), int(block[H_SPANS])
    at = HEADER + n * UNIT_FIELDS + ns * SPAN_FIELDS
    return block[at:at + n * STATE_FIELDS].reshape(n, STATE_FIELDS)


def global_view(block: np.ndarray) -> np.ndarray:
    return block[block.shape[0] - GLOBAL_FIELDS:]


def unit_field(block: np.ndarray, field: int) -> np.ndarray:
    """(n_units,) one static field of every unit."""
    n = int(block[H_UNITS])
    return block[HEADER:HEADER + n * UNIT_FIELDS].reshape(n, UNIT_FIELDS)[:, field].copy()


@njit(cache=True)
def state_view_compiled(block):
    """`state_view` for compiled callers."""
    n, ns, units, spans, state, saved, glob = _offsets(block)
    return block[state:state + n * STATE_FIELDS].reshape((n, STATE_FIELDS))


@njit(cache=True)
def unit_field_compiled(block, field):
    """`unit_field` for compiled callers (a copy)."""
    n = int(block[H_UNITS])
    out = np.empty(n)
    for i in range(n):
        out[i] = block[HEADER + i * UNIT_FIELDS + field]
    return out
