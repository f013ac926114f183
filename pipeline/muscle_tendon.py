"""Hill-type muscle–tendon unit (MTU) of Geyer & Herr (2010): contractile element (CE), series
elastic tendon (SE), parallel elastic (PE) and buffer (BE) elements, fibre dynamics and the
fibre's metabolic power.

Sources: Geyer & Herr 2010, IEEE Trans Neural Syst Rehabil Eng 18:263 ("GH"), its equations
and constants as transcribed in /work/shared/REFLEX.md ("GH muscles"; the paper's tables were
not read directly); Umberger, Gerritsen & Martin 2003, Comput Methods Biomech Biomed Engin
6:99, as Uchida et al. 2016, PLoS ONE 11:e0150378, state it; Minetti & Alexander 1997 through
`pipeline.muscle`.

Units are SI (m, s, N, W, kg). Conventions:

- l_norm = l_CE / l_opt, the fibre length over its optimal length;
- v_bar = fibre SHORTENING velocity / (vmax_lengths_per_s × l_opt), positive when shortening;
- tendon strain ε = l_SE / l_slack − 1, l_SE = l_MTU − l_CE cos(pennation);
- forces f_* are normalised by F_max (dimensionless); the *_N values are in newtons.

Equations (W = 0.56, C = ln 0.05, N = 1.5, K = 5, ε_ref = 0.04):

    force–length      f_l = exp(C |(l_norm − 1)/W|³)
    force–velocity    f_v = (1 − v_bar)/(1 + K v_bar)                     v_bar ≥ 0
                      f_v = N + (N − 1)(1 + v_bar)/(7.56 K v_bar − 1)      v_bar < 0
                      (v_bar clipped to [−1, 1]: f_v(−1) = N, f_v(0) = 1, f_v(1) = 0)
    tendon            f_SE = (ε/ε_ref)² for ε > 0, else 0
    parallel elastic  f_PE = ((l_norm − 1)/W)² for l_norm > 1, else 0
    buffer            f_BE = ((1 − W − l_norm)/(W/2))² for l_norm < 1 − W, else 0
    balance           F_max f_SE = cos(pennation) F_max (A f_l f_v + f_PE − f_BE)
    activation        dA/dt = (u − A)/τ, τ = 0.01 s, u in [0.01, 1]

The balance is solved for the fibre length by one implicit (backward) Euler step per call
(`fibre_step`); the static balance (f_v = 1) gives `equilibrium_fibre_length`. The PE and BE
forms (Geyer, Seyfarth & Blickhan 2003, Proc R Soc B 270:2173, as GH use them) are marked
unverified [U] in REFLEX.md: they are only in GH's Simulink files.

Muscle mass (SCONE's EffortMeasure): m = F_max / σ × ρ × l_opt, σ = 0.25 MPa, ρ = 1059.7 kg/m³.

The scalar kernels are numba ``@njit`` functions callable from compiled code; the ``*_array``
functions are numpy references for arrays.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from pipeline.muscle import (
    AEROBIC_FACTOR,
    MIN_HEAT_RATE_W_PER_KG,
    MUSCLE_DENSITY_KG_PER_M3,
    SLOW_TWITCH_SHORTENING_CAP_W_PER_KG,
    metabolic_power_scalar,
)

# Geyer & Herr 2010 constants (REFLEX.md "GH muscles")
W = 0.56                            # force–length width (l_opt)
C = math.log(0.05)                  # force–length: f_l = 0.05 at l_norm = 1 ± W
N = 1.5                             # eccentric force enhancement (f_v at v_bar = −1)
K = 5.0                             # force–velocity curvature
EPS_REF = 0.04                      # tendon strain at F_max
ACTIVATION_TIME_CONSTANT_S = 0.01   # excitation–activation time constant (s)
MIN_ACTIVATION = 0.01               # pre-activation: the lowest excitation and activation

SPECIFIC_TENSION_PA = 0.25e6        # σ for muscle mass (SCONE EffortMeasure)
MIN_FIBRE_FRACTION = 0.05           # the shortest fibre the solvers allow (× l_opt)
FIBRE_LENGTH_TOLERANCE_M = 1e-12    # root-finder bracket width (m)
MAX_ITERATIONS = 60


# ---------------------------------------------------------------------------------------
# numpy references


def force_length_array(l_norm):
    """Force–length factor f_l (dimensionless) of l_norm = l_CE / l_opt."""
    x = (np.asarray(l_norm, dtype=float) - 1.0) / W
    return np.exp(C * np.abs(x) ** 3)


def force_velocity_array(v_bar):
    """Force–velocity factor f_v (dimensionless) of the normalised shortening velocity v_bar."""
    v = np.clip(np.asarray(v_bar, dtype=float), -1.0, 1.0)
    concentric = (1.0 - v) / (1.0 + K * v)
    eccentric = N + (N - 1.0) * (1.0 + v) / (7.56 * K * v - 1.0)
    return np.where(v >= 0.0, concentric, eccentric)


def tendon_force_array(strain):
    """Tendon force over F_max (dimensionless) of the tendon strain (dimensionless)."""
    s = np.maximum(np.asarray(strain, dtype=float), 0.0)
    return (s / EPS_REF) ** 2


# ---------------------------------------------------------------------------------------
# scalar kernels: element forces


@njit(cache=True, fastmath=False)
def force_length(l_norm):
    """Force–length factor f_l = exp(C |(l_norm − 1)/W|³) (dimensionless)."""
    x = abs((l_norm - 1.0) / W)
    return math.exp(C * x * x * x)


@njit(cache=True, fastmath=False)
def force_velocity(v_bar):
    """Force–velocity factor f_v (dimensionless); v_bar > 0 shortening, clipped to [−1, 1]."""
    if v_bar > 1.0:
        v_bar = 1.0
    elif v_bar < -1.0:
        v_bar = -1.0
    if v_bar >= 0.0:
        return (1.0 - v_bar) / (1.0 + K * v_bar)
    return N + (N - 1.0) * (1.0 + v_bar) / (7.56 * K * v_bar - 1.0)


@njit(cache=True, fastmath=False)
def force_velocity_inverse(f_v):
    """The v_bar at which `force_velocity` gives f_v: 1 for f_v ≤ 0, −1 for f_v ≥ N.

    Concentric (0 < f_v ≤ 1): v_bar = (1 − f_v)/(1 + K f_v); eccentric (1 < f_v < N):
    v_bar = (f_v − 1)/(7.56 K (f_v − N) − (N − 1)).
    """
    if f_v <= 0.0:
        return 1.0
    if f_v >= N:
        return -1.0
    if f_v <= 1.0:
        return (1.0 - f_v) / (1.0 + K * f_v)
    return (f_v - 1.0) / (7.56 * K * (f_v - N) - (N - 1.0))


@njit(cache=True, fastmath=False)
def tendon_force(strain):
    """Tendon force over F_max: (strain/EPS_REF)² for strain > 0, else 0 (dimensionless)."""
    if strain <= 0.0:
        return 0.0
    x = strain / EPS_REF
    return x * x


@njit(cache=True, fastmath=False)
def tendon_stiffness(strain):
    """d `tendon_force` / d strain = 2 strain / EPS_REF² for strain > 0, else 0 (dimensionless)."""
    if strain <= 0.0:
        return 0.0
    return 2.0 * strain / (EPS_REF * EPS_REF)


@njit(cache=True, fastmath=False)
def parallel_force(l_norm):
    """Parallel elastic force over F_max: ((l_norm − 1)/W)² for l_norm > 1, else 0.

    Geyer, Seyfarth & Blickhan 2003 (Proc R Soc B 270:2173) as GH use it; REFLEX.md marks this
    element unverified [U] (only in GH's Simulink files).
    """
    if l_norm <= 1.0:
        return 0.0
    x = (l_norm - 1.0) / W
    return x * x


@njit(cache=True, fastmath=False)
def buffer_force(l_norm):
    """Buffer element force over F_max: ((1 − W − l_norm)/(W/2))² for l_norm < 1 − W, else 0.

    It pushes the fibre apart so that it cannot collapse (subtracted from the CE force);
    REFLEX.md marks it unverified [U], as `parallel_force`.
    """
    if l_norm >= 1.0 - W:
        return 0.0
    x = (1.0 - W - l_norm) / (0.5 * W)
    return x * x


# ---------------------------------------------------------------------------------------
# fibre dynamics


@njit(cache=True, fastmath=False)
def _balance_residual(l_ce, l_ce_old, l_mtu, activation, speed_dt, l_opt, l_slack, cos_pennation,
                      static):
    """Tendon force minus the fibre's force along the tendon, over F_max (dimensionless).

    ``speed_dt`` = vmax_lengths_per_s × l_opt × dt (m); ``static`` takes f_v = 1 (v = 0).
    Positive: the tendon pulls harder than the fibre resists, so the fibre is longer at balance.
    """
    l_norm = l_ce / l_opt
    strain = (l_mtu - l_ce * cos_pennation) / l_slack - 1.0
    if static:
        f_v = 1.0
    else:
        f_v = force_velocity((l_ce_old - l_ce) / speed_dt)
    fibre = activation * force_length(l_norm) * f_v + parallel_force(l_norm) - buffer_force(l_norm)
    return tendon_force(strain) - cos_pennation * fibre


@njit(cache=True, fastmath=False)
def _solve_balance(lo, hi, l_ce_old, l_mtu, activation, speed_dt, l_opt, l_slack, cos_pennation,
                   static):
    """Fibre length (m) in [lo, hi] that zeroes `_balance_residual`: Illinois (regula falsi,
    halving the retained end's residual), a bisection step if the secant point leaves the
    bracket; at most MAX_ITERATIONS, stops at a bracket of FIBRE_LENGTH_TOLERANCE_M.
    Without a sign change, the end the balance lies beyond: hi if the residual is positive at
    both ends, lo if negative."""
    if hi <= lo:
        return lo
    r_lo = _balance_residual(lo, l_ce_old, l_mtu, activation, speed_dt, l_opt, l_slack,
                             cos_pennation, static)
    r_hi = _balance_residual(hi, l_ce_old, l_mtu, activation, speed_dt, l_opt, l_slack,
                             cos_pennation, static)
    if r_lo == 0.0:
        return lo
    if r_hi == 0.0:
        return hi
    if (r_lo > 0.0) == (r_hi > 0.0):
        return hi if r_lo > 0.0 else lo
    a, fa, b, fb = lo, r_lo, hi, r_hi
    best, best_r = lo, abs(r_lo)
    if abs(r_hi) < best_r:
        best, best_r = hi, abs(r_hi)
    for _ in range(MAX_ITERATIONS):
        c = (a * fb - b * fa) / (fb - fa)
        if not (min(a, b) < c < max(a, b)):
            c = 0.5 * (a + b)
        fc = _balance_residual(c, l_ce_old, l_mtu, activation, speed_dt, l_opt, l_slack,
                               cos_pennation, static)
        if abs(fc) < best_r:
            best, best_r = c, abs(fc)
        if fc == 0.0:
            return c
        if (fc > 0.0) == (fb > 0.0):
            fa *= 0.5                # a retained again: Illinois halving
        else:
            a, fa = b, fb            # the root lies between c and the old b
        b, fb = c, fc
        if abs(b - a) <= FIBRE_LENGTH_TOLERANCE_M:
            break
    return best


@njit(cache=True, fastmath=False)
def fibre_step(l_ce_old, l_mtu, activation, dt, f_max, l_opt, l_slack, cos_pennation,
               vmax_lengths_per_s):
    """One implicit (backward) Euler step of the fibre length.

    l_ce_old, l_mtu (m; l_mtu at the step's end), activation in [0.01, 1], dt (s), f_max (N),
    l_opt, l_slack (m), cos_pennation in (0, 1], vmax_lengths_per_s (l_opt/s). Solves the
    force balance at the step's end for l_ce_new within |v_bar| ≤ 1 and (0.05 l_opt,
    l_mtu / cos_pennation]; where the balance has no root there the fibre moves towards it at
    its maximal speed (or to the end of that range; an empty range gives its lower end).
    Returns (l_ce_new m, shortening velocity m/s, tendon force N, active CE force N along the
    fibre = activation F_max f_l f_v).
    """
    speed_dt = vmax_lengths_per_s * l_opt * dt
    lo = max(l_ce_old - speed_dt, MIN_FIBRE_FRACTION * l_opt)
    hi = min(l_ce_old + speed_dt, l_mtu / cos_pennation)
    l_new = _solve_balance(lo, hi, l_ce_old, l_mtu, activation, speed_dt, l_opt, l_slack,
                           cos_pennation, False)
    velocity = (l_ce_old - l_new) / dt
    strain = (l_mtu - l_new * cos_pennation) / l_slack - 1.0
    f_v = force_velocity(velocity / (vmax_lengths_per_s * l_opt))
    active = activation * f_max * force_length(l_new / l_opt) * f_v
    return l_new, velocity, f_max * tendon_force(strain), active


@njit(cache=True, fastmath=False)
def equilibrium_fibre_length(l_mtu, activation, f_max, l_opt, l_slack, cos_pennation):
    """Static (v = 0) fibre length (m) balancing the tendon for MTU length l_mtu (m).

    Searched in (0.05 l_opt, l_mtu / cos_pennation]. A taut-tendon balance is the usual root;
    an MTU too short for one gives the slack-tendon balance (zero fibre force, the buffer
    element holding the active fibre near 1 − W); if neither exists (l_mtu / cos_pennation
    within the buffer's range), l_mtu / cos_pennation, where the buffer pushes the fibre. So
    `fibre_step` from the result at the same l_mtu and activation keeps it. f_max (N) cancels
    from the balance; it is kept for a uniform signature.
    """
    return _solve_balance(MIN_FIBRE_FRACTION * l_opt, l_mtu / cos_pennation, 0.0, l_mtu,
                          activation, 1.0, l_opt, l_slack, cos_pennation, True)


@njit(cache=True, fastmath=False)
def clipped_excitation(excitation, minimum_activation):
    """The excitation a unit follows: clipped to [minimum_activation, 1]."""
    return min(max(excitation, minimum_activation), 1.0)


@njit(cache=True, fastmath=False)
def activation_step(activation, excitation, dt, minimum_activation):
    """Activation after dt (s): exact solution of dA/dt = (u − A)/τ, u the excitation clipped to
    [minimum_activation, 1] (`clipped_excitation`)."""
    u = clipped_excitation(excitation, minimum_activation)
    return u + (activation - u) * math.exp(-dt / ACTIVATION_TIME_CONSTANT_S)


# ---------------------------------------------------------------------------------------
# mass and energetics


@njit(cache=True, fastmath=False)
def muscle_mass_kg(f_max, l_opt):
    """Muscle mass (kg) = F_max (N) / σ (0.25 MPa) × 1059.7 kg/m³ × l_opt (m) (SCONE)."""
    return f_max / SPECIFIC_TENSION_PA * MUSCLE_DENSITY_KG_PER_M3 * l_opt


@njit(cache=True, fastmath=False)
def _umberger_heat_W_per_kg(excitation, activation, l_norm, v_lengths_per_s,
                            fast_twitch_fraction, vmax_lengths_per_s):
    """(h_AM, h_S) in W/kg before the 1 W/kg floor; v_lengths_per_s > 0 shortening."""
    a = excitation if excitation > activation else 0.5 * (excitation + activation)
    f = fast_twitch_fraction
    s = AEROBIC_FACTOR
    alpha_st = 100.0 / (vmax_lengths_per_s / 2.5)
    alpha_ft = 153.0 / vmax_lengths_per_s
    h_am = (128.0 * f + 25.0) * a ** 0.6 * s
    if v_lengths_per_s >= 0.0:
        slow = min(alpha_st * v_lengths_per_s, SLOW_TWITCH_SHORTENING_CAP_W_PER_KG)
        h_s = (slow * (1.0 - f) + alpha_ft * v_lengths_per_s * f) * a * a * s
    else:
        h_s = 4.0 * alpha_st * -v_lengths_per_s * a * s
    if l_norm > 1.0:
        f_l = force_length(l_norm)
        h_am *= 0.4 + 0.6 * f_l
        h_s *= f_l
    return h_am, h_s


@njit(cache=True, fastmath=False)
def umberger_fibre_power(excitation, activation, l_norm, shortening_velocity_m_per_s,
                         active_force_N, muscle_mass, fast_twitch_fraction, vmax_lengths_per_s,
                         l_opt):
    """Umberger 2003 metabolic power of the contractile element (Uchida 2016; OpenSim's
    Umberger2010MuscleMetabolicsProbe): (total W, activation–maintenance W, shortening W, work W).

    Excitation and activation in [0, 1]; l_norm = l_CE / l_opt; shortening velocity (m/s, > 0
    shortening; not clipped); active_force_N the CE's active force along the fibre; muscle_mass
    (kg); fast_twitch_fraction in [0, 1]; vmax_lengths_per_s the fast fibres' maximum (l_opt/s);
    l_opt (m). Heat h_AM + h_S below 1.0 W/kg is raised to 1.0 W/kg by scaling both by the same
    factor (all to h_AM if both are 0); work = active force × shortening velocity; total =
    max(m (h_AM + h_S) + work, 0), so total = AM + S + work whenever total > 0.
    """
    h_am, h_s = _umberger_heat_W_per_kg(excitation, activation, l_norm,
                                        shortening_velocity_m_per_s / l_opt,
                                        fast_twitch_fraction, vmax_lengths_per_s)
    heat = h_am + h_s
    if heat <= 0.0:
        h_am, h_s = MIN_HEAT_RATE_W_PER_KG, 0.0
    elif heat < MIN_HEAT_RATE_W_PER_KG:
        scale = MIN_HEAT_RATE_W_PER_KG / heat
        h_am *= scale
        h_s *= scale
    maintenance = muscle_mass * h_am
    shortening = muscle_mass * h_s
    work = active_force_N * shortening_velocity_m_per_s
    total = max(maintenance + shortening + work, 0.0)
    return total, maintenance, shortening, work


@njit(cache=True, fastmath=False)
def minetti_alexander_fibre_power(activation, shortening_velocity_m_per_s, f_max, vmax_m_per_s):
    """Minetti & Alexander 1997 metabolic power (W) on the fibre basis: T0 = the fibre's F_max
    (N), vmax = the fibre's vmax_lengths_per_s × l_opt (m/s), v the fibre's shortening velocity
    (m/s); `pipeline.muscle.metabolic_power_scalar`, α T0 vmax φ(v / vmax)."""
    return metabolic_power_scalar(activation, f_max, vmax_m_per_s, shortening_velocity_m_per_s)
