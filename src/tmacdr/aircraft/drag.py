"""Drag polar C_D = C_D0 + C_D2 C_L^2 per configuration (Appendix B.II), compiled."""

from __future__ import annotations

import math

import numpy as np

from .._numba_cache import shared_hot_kernel

from .model import P_CD0, P_CD2


@shared_hot_kernel
def drag_coefficient_jit(p: np.ndarray, cl: float, config: int) -> float:
    """C_D of a lift coefficient in a configuration (0 clean .. 3 landing with gear)."""
    return p[P_CD0 + config] + p[P_CD2 + config] * cl * cl


@shared_hot_kernel
def lift_coefficient_for_drag_jit(p: np.ndarray, cd: float, config: int) -> float:
    """The C_L >= 0 at which the polar gives a C_D: the root used by Eq. (A8).

    Below the polar's minimum (C_D < C_D0) there is no real root: C_L = 0 is returned, the
    least drag the aircraft can have, and the flight-path equation then pulls gamma back.
    """
    excess = cd - p[P_CD0 + config]
    if excess <= 0.0:
        return 0.0
    return math.sqrt(excess / p[P_CD2 + config])
