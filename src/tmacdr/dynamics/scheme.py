"""The integration scheme: Runge-Kutta steps with an exponential treatment of the fast
flight-path-angle mode, and the cubic Hermite interpolant of a step (Sec. III.C.2-3).

In a speed-law descent the flight-path angle relaxes to its quasi-steady value at a rate
of 1-3 /s (the mode of Eqs. A6-A8), far faster than anything else in the flight; an
explicit method would need steps near 0.5 s for that mode alone. Each step therefore
splits the right-hand side as f(y) = a gamma + N(y), with a = d(dgamma/dt)/dgamma at the
step's start (analytic, segments._forces_jit), and integrates the gamma component by
Krogstad's exponential Runge-Kutta method of order 4 (the linear part exactly, with the
phi functions of a h) and every other component by the classical RK4, which is what the
same scheme reduces to where a = 0. The mode is then resolved at any step: the step
lengths are the flight loop's (integrate.py), set by the slow dynamics.
"""

from __future__ import annotations

import math

import numpy as np

from ..constants import G0
from .._numba_cache import inner_kernel, shared_hot_kernel, shared_kernel
from .bundles import Forces
from .segments import (
    ICHI,
    IGAM,
    IH,
    ILAT,
    ILON,
    IR,
    IV,
    N_STATE,
    rhs_trig_jit,
    rhs_wind_jit,
)


@shared_kernel
def phi1234_jit(z: float) -> tuple[float, float, float, float]:
    """(phi1, phi2, phi3, phi4)(z), phi_k(z) = (e^z - sum_{j<k} z^j / j!) / z^k, by their
    Taylor series near 0 (where the closed forms cancel) and the recurrence
    phi_{k+1} = (phi_k - 1/k!) / z elsewhere."""
    if abs(z) < 1.0:
        # phi_k(z) = sum_j z^j / (j + k)!, 18 terms: truncation below 1e-17 for |z| < 1
        # Horner form of phi_k = (1/k!) (1 + z/(k+1) (1 + z/(k+2) (...)))
        t1 = 0.0
        t2 = 0.0
        t3 = 0.0
        t4 = 0.0
        for j in range(17, -1, -1):
            t1 = t1 * z / (j + 2) + 1.0
            t2 = t2 * z / (j + 3) + 1.0
            t3 = t3 * z / (j + 4) + 1.0
            t4 = t4 * z / (j + 5) + 1.0
        return t1, t2 / 2.0, t3 / 6.0, t4 / 24.0
    p1 = (math.exp(z) - 1.0) / z
    p2 = (p1 - 1.0) / z
    p3 = (p2 - 0.5) / z
    p4 = (p3 - 1.0 / 6.0) / z
    return p1, p2, p3, p4


@inner_kernel
def _rhs(fc, y, dy, hb, t, wind) -> float:
    """The right-hand side for the forces ``fc`` (bundles.Forces) in still air (``wind``
    None: the original equations, bit for bit) or in the wind of ``wind`` = (axes, values)
    (segments.rhs_wind_jit). None is a type of its own to numba: the still-air kernels are
    compiled without the wind code."""
    if wind is not None:
        return rhs_wind_jit(fc.p, fc.phase, fc.rating, fc.cmu, fc.smu, y, dy, hb, t, wind[0],
                            wind[1], fc.crs)
    return rhs_trig_jit(fc.p, fc.phase, fc.rating, fc.cmu, fc.smu, y, dy, hb)


@shared_hot_kernel
def gamma_coupling_jit(y: np.ndarray, f0: np.ndarray, a0: float, cmu: float, smu: float,
                       c: np.ndarray) -> None:
    """c = df/dgamma at y (f0 = f(y), a0 = d(dgamma/dt)/dgamma): the column of the
    Jacobian that carries the flight-path-angle mode into the other states, from f0 and
    the kinematics (h, r, lat, lon and V move with sin/cos gamma; the turn rate with the
    lift, whose gamma derivative a0 gives). In wind it is an approximation, which costs
    accuracy only at higher order: any fixed c keeps the scheme of order 4."""
    for i in range(N_STATE):
        c[i] = 0.0
    c[IGAM] = a0
    g = y[IGAM]
    if g == 0.0:
        return
    tg = math.tan(g)
    c[IH] = f0[IH] / tg          # dh/dt = V sin(gamma) T_ISA/T
    c[IV] = f0[IV] / tg          # dV/dt = dV/dz V sin(gamma) along a speed law
    c[IR] = -tg * f0[IR]         # the horizontal speed V cos(gamma)
    c[ILAT] = -tg * f0[ILAT]
    c[ILON] = -tg * f0[ILON]
    if smu != 0.0:
        # dchi/dt = L sin(mu) / (m V cos(gamma)), dL/dgamma from a0 (segments._forces_jit)
        v = y[IV]
        c[ICHI] = (smu / cmu * (a0 - G0 * math.sin(g) / v) / math.cos(g) + tg * f0[ICHI])


@shared_hot_kernel
def step_jit(fc: Forces, y: np.ndarray, f0: np.ndarray, a0: float, h: float, expo: bool,
             out: np.ndarray, scratch: np.ndarray, t: float,
             wind: tuple[np.ndarray, np.ndarray] | None) -> None:
    """One step of length h from y (f0 = f(y), a0 its gamma derivative) into ``out``:
    classical RK4, or when ``expo`` Krogstad's exponential RK4 with the rank-one linear
    part L = c e_gamma^T (c = df/dgamma at y, gamma_coupling_jit). Three
    right-hand-side evaluations, all on the branches of the start's altitude.

    With L of rank one, L^n = a0^(n-1) L, so phi_k(sL) w = w / k! + s phi_{k+1}(a0 s) c
    w_gamma: the fast mode of gamma and its integral in every state it drives (h, r, the
    position, V) are exact for the linearised flow, and the step is not bound by the
    mode's transient after a jump in the forces. k2, k3 are overwritten by the
    differences N_i - N_0 of the nonlinear remainder N = f - L y. ``scratch``: work
    rows (k2, k3, k4, tmp, c), shape (>= 5, N_STATE)."""
    k2 = scratch[0]
    k3 = scratch[1]
    k4 = scratch[2]
    tmp = scratch[3]
    c = scratch[4]
    hb = y[IH]
    if expo:
        gamma_coupling_jit(y, f0, a0, fc.cmu, fc.smu, c)
        z = a0 * h
        hh = 0.5 * h
        _, q2, q3, _ = phi1234_jit(0.5 * z)
        _, e2, e3, e4 = phi1234_jit(z)
        g0 = y[IGAM]
        f0g = f0[IGAM]
        for i in range(N_STATE):
            tmp[i] = y[i] + hh * (f0[i] + c[i] * hh * q2 * f0g)
        u = tmp[IGAM] - g0
        _rhs(fc, tmp, k2, hb, t + hh, wind)
        for i in range(N_STATE):
            k2[i] = k2[i] - f0[i] - c[i] * u                  # N2 - N0
        d2g = k2[IGAM]
        for i in range(N_STATE):
            tmp[i] = (y[i] + hh * (f0[i] + c[i] * hh * q2 * f0g)
                      + h * (0.5 * k2[i] + c[i] * hh * q3 * d2g))
        u = tmp[IGAM] - g0
        _rhs(fc, tmp, k3, hb, t + hh, wind)
        for i in range(N_STATE):
            k3[i] = k3[i] - f0[i] - c[i] * u                  # N3 - N0
        d3g = k3[IGAM]
        for i in range(N_STATE):
            tmp[i] = y[i] + h * (f0[i] + c[i] * h * e2 * f0g) + h * (k3[i] + 2.0 * c[i] * h * e3 * d3g)
        u = tmp[IGAM] - g0
        _rhs(fc, tmp, k4, hb, t + h, wind)
        d4g = k4[IGAM] - f0g - a0 * u
        w23 = h * (2.0 * e3 - 4.0 * e4) * (d2g + d3g)
        w4 = h * (-e3 + 4.0 * e4) * d4g
        for i in range(N_STATE):
            d4 = k4[i] - f0[i] - c[i] * u                     # N4 - N0
            out[i] = y[i] + h * (f0[i] + (k2[i] + k3[i]) / 3.0 + d4 / 6.0
                                 + c[i] * (h * e2 * f0g + w23 + w4))
        return
    for i in range(N_STATE):
        tmp[i] = y[i] + 0.5 * h * f0[i]
    _rhs(fc, tmp, k2, hb, t + 0.5 * h, wind)
    for i in range(N_STATE):
        tmp[i] = y[i] + 0.5 * h * k2[i]
    _rhs(fc, tmp, k3, hb, t + 0.5 * h, wind)
    for i in range(N_STATE):
        tmp[i] = y[i] + h * k3[i]
    _rhs(fc, tmp, k4, hb, t + h, wind)
    for i in range(N_STATE):
        out[i] = y[i] + h / 6.0 * (f0[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@inner_kernel
def _hermite(y0, f0, y1, f1, h, theta, out) -> None:
    """The cubic Hermite interpolant of a step at the fraction theta of its length."""
    t2 = theta * theta
    t3 = t2 * theta
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = t3 - 2.0 * t2 + theta
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = t3 - t2
    for i in range(N_STATE):
        out[i] = h00 * y0[i] + h01 * y1[i] + h * (h10 * f0[i] + h11 * f1[i])
