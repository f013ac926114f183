"""Experimental human walking cost, for the paper's Fig. 14 (sources in shared/REFERENCE.md).

All costs here are **gross** (resting metabolism included), as measured; the 2003 model has no
resting rate, so its cost is muscle-only gross and, like for like, compares with the *net* cost
(gross minus standing, 1.61 W kg⁻¹ ÷ speed; `pipeline.metabolism`) at its own speed. Figures must
say which is which.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

JOULES_PER_CALORIE = 4.184  # thermochemical calorie
REFERENCE_BODY_MASS_KG = 68.04  # the 2003 model (SPEC §1)

RALSTON_1958 = ("Ralston HJ (1958) Energy-speed relation and optimal speed during level walking. "
                "Int Z Angew Physiol 17:277-283 (equation as commonly quoted)")
ALEXANDER_1992 = "Alexander RMcN (1992b), as cited by Sellers et al. (2003), Fig. 14"
SELLERS_2003 = "Sellers WI, Dennis LA, Crompton RH (2003) J Exp Biol 206:1127-1136"
JEB_2019_MIN_COT = "J Exp Biol 222: jeb185447 (2019)"

# Ralston: E = a + b v² (cal kg⁻¹ min⁻¹, v in m min⁻¹)
RALSTON_A_CAL_PER_KG_MIN = 29.0
RALSTON_B_CAL_MIN_PER_KG_M2 = 0.0053


@dataclass(frozen=True)
class CostPoint:
    """One cost-of-transport measurement or prediction (gross unless ``basis`` says otherwise)."""

    label: str
    speed_m_per_s: float
    cost_J_per_kg_m: float
    source: str
    basis: str = "gross"
    speed_sd_m_per_s: float | None = None
    body_mass_kg: float | None = None   # whose cost it is (kg); the J/m a figure gives is at this mass


def ralston_power_W_per_kg(speed_m_per_s):
    """Gross metabolic power (W kg⁻¹) of level walking at ``speed_m_per_s`` (Ralston 1958)."""
    v = np.asarray(speed_m_per_s, float) * 60.0
    return (RALSTON_A_CAL_PER_KG_MIN + RALSTON_B_CAL_MIN_PER_KG_M2 * v ** 2) * JOULES_PER_CALORIE / 60.0


def ralston_cost_J_per_kg_m(speed_m_per_s):
    """Gross cost of transport (J kg⁻¹ m⁻¹) = power ÷ speed (Ralston 1958)."""
    return ralston_power_W_per_kg(speed_m_per_s) / np.asarray(speed_m_per_s, float)


def ralston_optimum() -> tuple[float, float]:
    """(speed m s⁻¹, cost J kg⁻¹ m⁻¹) at the minimum of Ralston's cost: v = √(a / b)."""
    v_m_per_min = math.sqrt(RALSTON_A_CAL_PER_KG_MIN / RALSTON_B_CAL_MIN_PER_KG_M2)
    speed = v_m_per_min / 60.0
    return speed, float(ralston_cost_J_per_kg_m(speed))


ALEXANDER_1992_POINT = CostPoint("human minimum (Alexander 1992)", 1.3, 230.0 / REFERENCE_BODY_MASS_KG,
                                 ALEXANDER_1992)
SELLERS_2003_PREDICTION = CostPoint("2003 model prediction", 0.72, 200.0 / REFERENCE_BODY_MASS_KG, SELLERS_2003,
                                    basis="gross muscle cost, no basal rate")
SPEED_AT_MIN_COT = CostPoint("speed at minimum cost", 1.34, float("nan"), JEB_2019_MIN_COT, speed_sd_m_per_s=0.03)
