"""The reflex model's pre-step (issue 22): once per solver step, compiled, read the body's
sensors, run the reflex laws (`pipeline.reflex`) and advance the muscle–tendon units
(`pipeline.muscle_tendon_model`) over the step. Exudyn then integrates the body with the
fibre lengths held (the tendon forces in `pipeline.model`'s force function).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from pipeline import muscle_tendon_model as mtm
from pipeline import reflex
from pipeline.controller_layout import CONTROLLER_LENGTH
from pipeline.model import contact_detail

# `gather_sensors`' constants: body weight (N), leg length (m), the knees' coordinates and flexion signs
(C_WEIGHT, C_LEG, C_KNEE_COORD, C_KNEE_SIGN) = (0, 1, 2, 4)
CONSTANTS = 6
# per muscle group (`pipeline.muscle_tendon_model.GROUPS` order), the sensor its force per F_max
# and its fibre length per l_opt feed (`pipeline.reflex.SENSORS`; -1: none)
_NONE = -1
FORCE_SENSOR = np.array([_NONE, reflex.SN_F_GLU, reflex.SN_F_HAM, reflex.SN_F_VAS, reflex.SN_F_GAS, reflex.SN_F_SOL,
                         _NONE], dtype=np.int64)
LENGTH_SENSOR = np.array([reflex.SN_L_HFL, _NONE, reflex.SN_L_HAM, _NONE, _NONE, _NONE, reflex.SN_L_TA],
                         dtype=np.int64)


@njit(cache=True)
def gather_sensors(q, qt, ints, floats, tail, detail, contact_side, constants, unit_group, unit_side, sensors):
    """Every leg's sensors (`pipeline.reflex.SENSORS`) at (q, q̇) into ``sensors`` (2, SENSORS):
    the contact forces (`pipeline.model.contact_detail`), the MTUs' forces and fibre
    lengths from the block's state (this step's start)."""
    contact_detail(q, qt, ints, floats, detail)
    sensors[:, :] = 0.0
    foot_x = np.zeros(2)
    count = np.zeros(2)
    for i in range(contact_side.shape[0]):
        leg = contact_side[i]
        sensors[leg, reflex.SN_LOAD] += detail[5, i] / constants[C_WEIGHT]
        foot_x[leg] += detail[7, i]
        count[leg] += 1.0
    block = tail[CONTROLLER_LENGTH:]
    state = mtm.state_view_compiled(block)
    fmax = mtm.unit_field_compiled(block, mtm.U_FMAX)
    lopt = mtm.unit_field_compiled(block, mtm.U_LOPT)
    for i in range(unit_group.shape[0]):
        leg = unit_side[i]
        g = unit_group[i]
        if FORCE_SENSOR[g] >= 0:
            sensors[leg, FORCE_SENSOR[g]] = state[i, mtm.X_FORCE] / fmax[i]
        if LENGTH_SENSOR[g] >= 0:
            sensors[leg, LENGTH_SENSOR[g]] = state[i, mtm.X_LCE] / lopt[i]
    for leg in range(2):
        c = int(constants[C_KNEE_COORD + leg])
        sensors[leg, reflex.SN_KNEE] = constants[C_KNEE_SIGN + leg] * q[c]
        sensors[leg, reflex.SN_KNEE_RATE] = constants[C_KNEE_SIGN + leg] * qt[c]
        sensors[leg, reflex.SN_TRUNK] = -q[2]       # forward lean (q[2] counter-clockwise = leaning back)
        sensors[leg, reflex.SN_TRUNK_RATE] = -qt[2]
        sensors[leg, reflex.SN_FOOT] = (foot_x[leg] / max(count[leg], 1.0) - q[0]) / constants[C_LEG]


@njit(cache=True)
def neuromuscular_step(t_start, t_end, q, qt, ints, floats, tail, detail, contact_side, constants, unit_group,
                       unit_side, rstate, buffer, gains, sensors, excitation):
    """The whole pre-step (module docstring); a retried step (same start) is redone from the
    states saved at its start."""
    block = tail[CONTROLLER_LENGTH:]
    first = rstate[reflex.R_T_START] < 0.0
    mtm.begin_step(block, t_start, t_end)
    reflex.begin_reflex_step(rstate, t_start)
    gather_sensors(q, qt, ints, floats, tail, detail, contact_side, constants, unit_group, unit_side, sensors)
    if first:
        reflex.fill_buffer(buffer, sensors)
    reflex.reflex_excitations(rstate, buffer, sensors, gains, unit_group, unit_side, excitation)
    mtm.advance_units(block, q, qt, excitation, t_end - t_start)
