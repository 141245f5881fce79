"""Fuel flow [kg/s], compiled.

- the paper's Eqs. (B3)-(B4): dm/dt = -c T with c = c_SL sqrt(theta) (1 + 1.2 M); at idle
  (FUEL_IDLE) not less than the engine's idle flow at constant corrected fuel flow,
  W_f = W_f,idle,SL delta sqrt(theta), when the aircraft has one (open aircraft: the ICAO
  idle point; docs/aircraft-data.md);
- BADA 3 (Sec. 3.9): nominal flow eta T with eta = C_f1 (1 + V/C_f2) (jets), minimum flow
  C_f3 (1 - Hp/C_f4) in idle descent, cruise flow C_fcr eta T, and max(nominal, minimum)
  in the approach and landing configurations (jets and turboprops; pistons: C_f1 nominal,
  C_f3 minimum, and the minimum at idle in every configuration).
``mode`` says which BADA law applies: FUEL_CRUISE (level flight, thrust = drag),
FUEL_NOMINAL (any other thrust), FUEL_IDLE (idle rating).
"""

from __future__ import annotations

import math

import numpy as np

from .._numba_cache import shared_hot_kernel

from ..atmosphere import pressure_jit, temperature_jit
from ..constants import P0_PA, T0_K
from ..units import FT_M, KT_MPS
from .model import P_CF, P_CFCR, P_ENGINE_TYPE, P_FF_IDLE_SL, P_SFC_SL, P_THRUST_LAW

FUEL_CRUISE = 0
FUEL_NOMINAL = 1
FUEL_IDLE = 2

_FT = FT_M    # BADA 3's coefficients are in ft and kt
_KT = KT_MPS


@shared_hot_kernel
def paper_sfc_jit(p: np.ndarray, mach: float, h_m: float, dt_k: float = 0.0) -> float:
    """Specific fuel consumption c [kg/(N s)] of Eqs. (B3)-(B4), theta the actual
    temperature ratio (T_ISA + dT) / T0."""
    return p[P_SFC_SL] * math.sqrt(temperature_jit(h_m, dt_k) / T0_K) * (1.0 + 1.2 * mach)


@shared_hot_kernel
def fuel_flow_jit(p: np.ndarray, mode: int, thrust_n: float, mach: float, tas_mps: float,
                  h_m: float, config: int, dt_k: float = 0.0) -> float:
    """Fuel flow [kg/s] for a thrust [N] in a flight mode and configuration, at pressure
    altitude h under the ISA deviation dT (BADA's laws see it through the thrust and the
    TAS; the paper's through theta)."""
    if int(p[P_THRUST_LAW]) == 0:
        flow = paper_sfc_jit(p, mach, h_m, dt_k) * max(thrust_n, 0.0)
        if mode == FUEL_IDLE and p[P_FF_IDLE_SL] > 0.0:
            # flight idle holds the engine near a fixed corrected operating point: the fuel
            # flow scales as delta sqrt(theta) while the net thrust nearly vanishes
            idle = p[P_FF_IDLE_SL] * pressure_jit(h_m) / P0_PA * math.sqrt(
                temperature_jit(h_m, dt_k) / T0_K)
            flow = max(flow, idle)
        return flow
    hp = h_m / _FT
    v_kt = tas_mps / _KT
    et = int(p[P_ENGINE_TYPE])
    cf1 = p[P_CF]
    cf2 = p[P_CF + 1]
    if et == 0:
        nominal = cf1 * (1.0 + v_kt / cf2) * max(thrust_n, 0.0) / 1000.0  # kg/min
    elif et == 1:
        nominal = cf1 * (1.0 - v_kt / cf2) * (v_kt / 1000.0) * max(thrust_n, 0.0) / 1000.0
    else:
        nominal = cf1
    if et == 2:
        minimum = p[P_CF + 2]
    else:
        minimum = p[P_CF + 2] * (1.0 - hp / p[P_CF + 3])
    # BADA's approach/landing rule max(nominal, minimum) is for jets and turboprops; a
    # piston at idle burns its minimum flow in every configuration (as BADA's GA PTD shows)
    flaps = config > 0 and et != 2
    if mode == FUEL_CRUISE:
        flow = nominal * p[P_CFCR]
    elif mode == FUEL_IDLE:
        flow = max(nominal, minimum) if flaps else minimum
    else:
        flow = max(nominal, minimum) if flaps else nominal
    return flow / 60.0
