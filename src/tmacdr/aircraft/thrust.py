"""Thrust for the max-cruise and idle ratings, compiled.

Two families, chosen by the aircraft's ``thrust_law``:
- the paper's Eqs. (B1)-(B2): T = T_SL,RATE delta/theta (1 + (k-1)/2 M^2)^(k/(k-1)) (1 - 0.49 sqrt M);
  under an ISA deviation dT, theta is the actual temperature ratio (T_ISA + dT) / T0, so
  the thrust at a pressure altitude and Mach falls as 1/theta on a warm day (-5 % at
  +15 K at sea level) and the law has no flat rating;
- BADA 3 (user manual 3.x, Sec. 3.7): max climb thrust by engine type, corrected for the
  temperature deviation by (1 - C_Tc5 dT_eff), dT_eff = dT - C_Tc4, with
  0 <= C_Tc5 dT_eff <= 0.4 and C_Tc5 >= 0 (so an engine is flat rated up to ISA + C_Tc4,
  and a cold day never adds thrust); max cruise C_Tcr T_maxclimb, and descent thrust
  C_Tdes,high above Hp_des, C_Tdes,low (clean), C_Tdes,app and C_Tdes,ld (approach and
  landing configurations) below it, all proportional to the corrected max climb thrust.
Thrust in N; altitude in m, a pressure altitude (BADA's laws are evaluated in ft and kt,
inside); the deviation dt_k in K.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba_cache import shared_hot_kernel, shared_kernel

from ..atmosphere import pressure_jit, temperature_jit
from ..constants import KAPPA, P0_PA, T0_K
from ..units import FT_M, KT_MPS
from .model import (
    P_CTC,
    P_CTCR,
    P_CTDES_APP,
    P_CTDES_HIGH,
    P_CTDES_LD,
    P_CTDES_LOW,
    P_ENGINE_TYPE,
    P_HP_DES_M,
    P_THRUST_LAW,
    P_TSL_IDLE,
    P_TSL_MCRZ,
)

RATING_MCRZ = 0
RATING_IDLE = 1

_FT = FT_M    # BADA 3's coefficients are in ft and kt
_KT = KT_MPS


@shared_kernel
def paper_lapse_jit(mach: float, h_m: float, dt_k: float = 0.0) -> float:
    """T / T_SL,RATE of Eqs. (B1)-(B2) at a Mach number and altitude, deviation dT."""
    return paper_lapse_isa_jit(mach, pressure_jit(h_m) / P0_PA,
                               temperature_jit(h_m, dt_k) / T0_K)


@shared_kernel
def paper_lapse_isa_jit(mach: float, delta: float, theta: float) -> float:
    """T / T_SL,RATE of Eqs. (B1)-(B2) from the pressure and temperature ratios."""
    ram = (1.0 + 0.5 * (KAPPA - 1.0) * mach * mach) ** (KAPPA / (KAPPA - 1.0))
    return delta / theta * ram * (1.0 - 0.49 * math.sqrt(mach))


@shared_hot_kernel
def bada_temperature_factor_jit(p: np.ndarray, dt_k: float) -> float:
    """BADA 3's max climb thrust correction 1 - C_Tc5 dT_eff, dT_eff = dT - C_Tc4, with
    C_Tc5 dT_eff limited to [0, 0.4] and C_Tc5 >= 0 (user manual, Sec. 3.7.1)."""
    ctc5 = max(p[P_CTC + 4], 0.0)
    x = min(max(ctc5 * (dt_k - p[P_CTC + 3]), 0.0), 0.4)
    return 1.0 - x


@shared_hot_kernel
def bada_max_climb_isa_jit(p: np.ndarray, tas_mps: float, h_m: float) -> float:
    """BADA 3 maximum climb thrust [N] in ISA (engine type from the packed array)."""
    hp = h_m / _FT
    c1 = p[P_CTC]
    c2 = p[P_CTC + 1]
    c3 = p[P_CTC + 2]
    et = int(p[P_ENGINE_TYPE])
    if et == 0:  # jet
        return c1 * (1.0 - hp / c2 + c3 * hp * hp)
    v_kt = max(tas_mps / _KT, 1.0)
    if et == 1:  # turboprop
        return c1 / v_kt * (1.0 - hp / c2) + c3
    return c1 * (1.0 - hp / c2) + c3 / v_kt  # piston


@shared_hot_kernel
def bada_max_climb_jit(p: np.ndarray, tas_mps: float, h_m: float, dt_k: float) -> float:
    """BADA 3 maximum climb thrust [N] at pressure altitude h under the deviation dT."""
    return bada_max_climb_isa_jit(p, tas_mps, h_m) * bada_temperature_factor_jit(p, dt_k)


@shared_hot_kernel
def thrust_jit(p: np.ndarray, rating: int, mach: float, tas_mps: float, h_m: float, config: int,
               dt_k: float = 0.0) -> float:
    """Thrust [N] of a rating (RATING_MCRZ or RATING_IDLE) in a configuration at pressure
    altitude h under the ISA deviation dT."""
    return thrust_isa_jit(p, rating, mach, tas_mps, h_m, pressure_jit(h_m) / P0_PA,
                          temperature_jit(h_m, dt_k) / T0_K, config, h_m, dt_k)


@shared_hot_kernel
def thrust_isa_jit(p: np.ndarray, rating: int, mach: float, tas_mps: float, h_m: float, delta: float,
                   theta: float, config: int, h_branch: float, dt_k: float) -> float:
    """thrust_jit with the pressure and (actual) temperature ratios already known; BADA's
    descent coefficient (high or low) is the one of the altitude h_branch [m] (the
    integrator holds it over a step, see dynamics.integrate)."""
    if int(p[P_THRUST_LAW]) == 0:
        tsl = p[P_TSL_MCRZ] if rating == RATING_MCRZ else p[P_TSL_IDLE]
        return tsl * paper_lapse_isa_jit(mach, delta, theta)
    tmc = bada_max_climb_jit(p, tas_mps, h_m, dt_k)
    if rating == RATING_MCRZ:
        return p[P_CTCR] * tmc
    if h_branch > p[P_HP_DES_M]:
        return p[P_CTDES_HIGH] * tmc
    if config == 0:
        return p[P_CTDES_LOW] * tmc
    if config == 1:
        return p[P_CTDES_APP] * tmc
    return p[P_CTDES_LD] * tmc
