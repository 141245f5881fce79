"""International Standard Atmosphere up to 20 km, with a temperature deviation, and the
airspeed conversions.

TAS <-> Mach is the paper's Eq. (19); TAS <-> CAS its Eq. (20) and the inverse. The
``*_jit`` functions are scalar, compiled with numba and callable from compiled kernels;
the public names without suffix take floats or arrays.

The non-standard atmosphere is BADA 3's (User Manual, Sec. 3.1; pyBADA implements the
same) with the sea-level pressure standard: at pressure altitude Hp the temperature is
T = T_ISA(Hp) + dT, the pressure is ISA's p(Hp) (so the tropopause is at the ISA pressure
of 11,000 m, Hp = 11,000 m, where T = 216.65 K + dT), the density p / (R T), the speed of
sound sqrt(kappa R T). The geometric (geopotential) altitude z follows from the
hydrostatic equation, dHp/dz = T_ISA(Hp) / T: ``geometric_altitude`` and its inverse
``pressure_altitude``.

So every ``h_m`` below is a pressure altitude [m] (at dT = 0 it is also the geometric
one), ``dt_k`` the deviation dT [K] (default 0: ISA, and the original arithmetic bit for
bit). The speed laws' derivatives dV/dz are with respect to the geometric altitude, as the
equations of motion need. Conversions between Mach and CAS, and the crossover altitude,
depend on the pressure only: they take no deviation. Speeds [m/s]; temperature [K];
pressure [Pa].
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
from numba import vectorize

from ._numba_cache import kernel, shared_kernel
from .constants import (
    G0,
    H_TROP_M,
    KAPPA,
    LAPSE_K_PER_M,
    P0_PA,
    P_TROP_PA,
    R_AIR,
    RHO0,
    T0_K,
    T_TROP_K,
)

_MU = (KAPPA - 1.0) / KAPPA  # the paper's k in Eq. (20)
_EXP_TROP = -G0 / (LAPSE_K_PER_M * R_AIR)  # p/p0 = (T/T0)^_EXP_TROP in the troposphere


@shared_kernel
def temperature_jit(h_m: float, dt_k: float = 0.0) -> float:
    """Temperature [K] at pressure altitude h [m]: T_ISA(h) + dT."""
    if h_m < H_TROP_M:
        return T0_K + LAPSE_K_PER_M * h_m + dt_k
    return T_TROP_K + dt_k


@shared_kernel
def dtemperature_dh_jit(h_m: float) -> float:
    """dT/dHp [K/m] (ISA's lapse rate, whatever the deviation)."""
    if h_m < H_TROP_M:
        return LAPSE_K_PER_M
    return 0.0


@shared_kernel
def pressure_jit(h_m: float) -> float:
    """Pressure [Pa] at pressure altitude h [m] (ISA's, by definition of Hp)."""
    if h_m < H_TROP_M:
        return P0_PA * ((T0_K + LAPSE_K_PER_M * h_m) / T0_K) ** _EXP_TROP
    return P_TROP_PA * math.exp(-G0 * (h_m - H_TROP_M) / (R_AIR * T_TROP_K))


@shared_kernel
def density_jit(h_m: float, dt_k: float = 0.0) -> float:
    """Density [kg/m^3]: p / (R T)."""
    return pressure_jit(h_m) / (R_AIR * temperature_jit(h_m, dt_k))


@shared_kernel
def sound_speed_jit(h_m: float, dt_k: float = 0.0) -> float:
    """Speed of sound [m/s]."""
    return math.sqrt(KAPPA * R_AIR * temperature_jit(h_m, dt_k))


@kernel
def mach_to_tas_jit(mach: float, h_m: float, dt_k: float = 0.0) -> float:
    """TAS [m/s] of a Mach number at altitude h: Eq. (19)."""
    return mach * math.sqrt(KAPPA * R_AIR * temperature_jit(h_m, dt_k))


@shared_kernel
def tas_to_mach_jit(tas_mps: float, h_m: float, dt_k: float = 0.0) -> float:
    """Mach number of a TAS [m/s] at altitude h."""
    return tas_mps / math.sqrt(KAPPA * R_AIR * temperature_jit(h_m, dt_k))


@kernel
def _impact_ratio(cas_mps: float) -> float:
    """(1 + k/2 rho0/p0 CAS^2)^(1/k) - 1: the impact pressure over p0 of a CAS."""
    return (1.0 + 0.5 * _MU * RHO0 / P0_PA * cas_mps * cas_mps) ** (1.0 / _MU) - 1.0


@kernel
def cas_to_tas_jit(cas_mps: float, h_m: float, dt_k: float = 0.0) -> float:
    """TAS [m/s] of a CAS [m/s] at altitude h: Eq. (20)."""
    theta = temperature_jit(h_m, dt_k)
    p = pressure_jit(h_m)
    x = 1.0 + P0_PA / p * _impact_ratio(cas_mps)
    return math.sqrt(2.0 / _MU * R_AIR * theta * (x ** _MU - 1.0))


@shared_kernel
def tas_to_cas_jit(tas_mps: float, h_m: float, dt_k: float = 0.0) -> float:
    """CAS [m/s] of a TAS [m/s] at altitude h: the inverse of Eq. (20)."""
    theta = temperature_jit(h_m, dt_k)
    p = pressure_jit(h_m)
    qc = (1.0 + 0.5 * _MU / (R_AIR * theta) * tas_mps * tas_mps) ** (1.0 / _MU) - 1.0
    x = 1.0 + p / P0_PA * qc
    return math.sqrt(2.0 / _MU * P0_PA / RHO0 * (x ** _MU - 1.0))


@shared_kernel
def mach_to_cas_jit(mach: float, h_m: float) -> float:
    """CAS [m/s] of a Mach number at pressure altitude h (both are functions of the
    impact pressure over p: no temperature; evaluated through ISA's TAS)."""
    return tas_to_cas_jit(mach_to_tas_jit(mach, h_m, 0.0), h_m, 0.0)


@shared_kernel
def cas_to_mach_jit(cas_mps: float, h_m: float) -> float:
    """Mach number of a CAS [m/s] at pressure altitude h (no temperature, as above)."""
    return tas_to_mach_jit(cas_to_tas_jit(cas_mps, h_m, 0.0), h_m, 0.0)


@shared_kernel
def isa_jit(h_m: float, dt_k: float) -> tuple[float, float, float]:
    """(T [K], dT/dHp [K/m], p [Pa]) at pressure altitude h, with a single power or exp."""
    return isa_branch_jit(h_m, h_m, dt_k)


@shared_kernel
def isa_branch_jit(h_m: float, h_branch: float, dt_k: float) -> tuple[float, float, float]:
    """isa_jit with the layer (troposphere or stratosphere) chosen at h_branch: the
    integrator holds the layer over a step, so that no step straddles the tropopause's
    jump in dT/dh (each layer's formula is smooth a little beyond it)."""
    if h_branch < H_TROP_M:
        theta = T0_K + LAPSE_K_PER_M * h_m
        return theta + dt_k, LAPSE_K_PER_M, P0_PA * (theta / T0_K) ** _EXP_TROP
    return (T_TROP_K + dt_k, 0.0,
            P_TROP_PA * math.exp(-G0 * (h_m - H_TROP_M) / (R_AIR * T_TROP_K)))


@shared_kernel
def altitude_ratio_jit(theta: float, dt_k: float) -> float:
    """dHp/dz = T_ISA / T at temperature theta [K] (1.0 exactly at dT = 0): the pressure
    altitude rate over the geometric one."""
    return (theta - dt_k) / theta


@shared_kernel
def geometric_altitude_jit(h_m: float, dt_k: float) -> float:
    """Geometric (geopotential) altitude z [m] of pressure altitude h, sea-level pressure
    standard: z = Hp + dT/L ln(T_ISA(Hp)/T0) in the troposphere (the integral of
    dz/dHp = 1 + dT/T_ISA), + dT (Hp - 11 km)/T_trop above. h itself at dT = 0."""
    if dt_k == 0.0:
        return h_m
    if h_m < H_TROP_M:
        return h_m + dt_k / LAPSE_K_PER_M * math.log((T0_K + LAPSE_K_PER_M * h_m) / T0_K)
    z_trop = H_TROP_M + dt_k / LAPSE_K_PER_M * math.log(T_TROP_K / T0_K)
    return z_trop + (1.0 + dt_k / T_TROP_K) * (h_m - H_TROP_M)


@kernel
def pressure_altitude_jit(z_m: float, dt_k: float) -> float:
    """Pressure altitude [m] of a geometric altitude z (the inverse of
    geometric_altitude_jit, by Newton's method on dz/dHp = T / T_ISA)."""
    if dt_k == 0.0:
        return z_m
    hp = z_m
    for _ in range(20):
        t_isa = T0_K + LAPSE_K_PER_M * hp if hp < H_TROP_M else T_TROP_K
        step = (geometric_altitude_jit(hp, dt_k) - z_m) * t_isa / (t_isa + dt_k)
        hp -= step
        if abs(step) < 1e-9:
            break
    return hp


@kernel
def impact_ratio_jit(cas_mps: float) -> float:
    """Impact pressure over p0 of a CAS: constant along a constant-CAS law."""
    return _impact_ratio(cas_mps)


@shared_kernel
def cas_law_jit(cas_mps: float, h_m: float, dt_k: float = 0.0) -> tuple[float, float]:
    """(V, dV/dz) of the constant-CAS speed law V_C(h) of Eq. (20) [m/s, 1/s] at pressure
    altitude h, the derivative over the geometric altitude z.

    The derivative is analytic so that the descent equations (A8), (A10) stay smooth.
    """
    theta, dtheta, p = isa_jit(h_m, dt_k)
    dtheta = dtheta * altitude_ratio_jit(theta, dt_k)
    return cas_law_isa_jit(_impact_ratio(cas_mps), theta, dtheta, p)


@shared_kernel
def cas_law_isa_jit(q: float, theta: float, dtheta: float, p: float) -> tuple[float, float]:
    """(V, dV/dz) of the constant-CAS law from its impact ratio q, the temperature theta,
    its gradient dtheta = dT/dz over the geometric altitude and the pressure p."""
    x = 1.0 + P0_PA / p * q
    xk = x ** _MU
    v2 = 2.0 / _MU * R_AIR * theta * (xk - 1.0)
    # hydrostatic: dp/dz = -p g / (R theta), so d(P0/p)/dz = (P0/p) g / (R theta)
    dx = P0_PA / p * q * G0 / (R_AIR * theta)
    dv2 = 2.0 / _MU * R_AIR * (dtheta * (xk - 1.0) + theta * _MU * xk / x * dx)
    v = math.sqrt(v2)
    return v, 0.5 * dv2 / v


@shared_kernel
def mach_law_jit(mach: float, h_m: float, dt_k: float = 0.0) -> tuple[float, float]:
    """(V, dV/dz) of the constant-Mach speed law V_M(h) of Eq. (19) [m/s, 1/s] at pressure
    altitude h, the derivative over the geometric altitude (dT/dz = L T_ISA / T)."""
    theta = temperature_jit(h_m, dt_k)
    a = math.sqrt(KAPPA * R_AIR * theta)
    dtheta = dtemperature_dh_jit(h_m) * altitude_ratio_jit(theta, dt_k)
    return mach * a, mach * a * 0.5 * dtheta / theta


@kernel
def pressure_to_altitude_jit(p_pa: float) -> float:
    """Pressure altitude [m] of a pressure p [Pa] (the ISA altitude with that pressure)."""
    if p_pa > P_TROP_PA:
        return (T0_K * (p_pa / P0_PA) ** (1.0 / _EXP_TROP) - T0_K) / LAPSE_K_PER_M
    return H_TROP_M - R_AIR * T_TROP_K / G0 * math.log(p_pa / P_TROP_PA)


@shared_kernel
def crossover_altitude_jit(cas_mps: float, mach: float) -> float:
    """Transition altitude h_TR [m] where the CAS and the Mach give the same TAS (Eqs. 4,
    9): a pressure altitude, the same at every temperature deviation (both speeds are
    functions of the impact pressure over p)."""
    qc_over_p = (1.0 + 0.5 * (KAPPA - 1.0) * mach * mach) ** (1.0 / _MU) - 1.0
    p_tr = P0_PA * _impact_ratio(cas_mps) / qc_over_p
    return pressure_to_altitude_jit(p_tr)


class _Ufunc:
    """A float64 ufunc of an njit kernel, built (and compiled, or loaded from numba's
    cache) at its first call instead of at import: importing tmacdr compiled all 14 of
    them, about a fifth of a fresh installation's first run, though a run uses a few.
    The ufunc itself is the eager (signature) kind as before: the lazy, signature-less
    kind shared cache entries with the njit functions of the same name and crashed on
    loading."""

    def __init__(self, signatures: list[str], kernel: Any):
        self._signatures = signatures
        self._kernel = kernel
        self._ufunc: Any = None
        self.__doc__ = kernel.__doc__
        self.__name__ = kernel.__name__.removesuffix("_jit")

    def __call__(self, *args: Any) -> Any:
        if self._ufunc is None:
            self._ufunc = vectorize(self._signatures, cache=True)(self._kernel.py_func)
        return self._ufunc(*args)


_F1 = ["float64(float64)"]
_F2 = ["float64(float64,float64)"]
_F3 = ["float64(float64,float64,float64)"]
_temperature = _Ufunc(_F2, temperature_jit)
pressure = _Ufunc(_F1, pressure_jit)
_density = _Ufunc(_F2, density_jit)
_sound_speed = _Ufunc(_F2, sound_speed_jit)
_cas_to_tas = _Ufunc(_F3, cas_to_tas_jit)
_tas_to_cas = _Ufunc(_F3, tas_to_cas_jit)
_mach_to_tas = _Ufunc(_F3, mach_to_tas_jit)
_tas_to_mach = _Ufunc(_F3, tas_to_mach_jit)
mach_to_cas = _Ufunc(_F2, mach_to_cas_jit)
cas_to_mach = _Ufunc(_F2, cas_to_mach_jit)
crossover_altitude = _Ufunc(_F2, crossover_altitude_jit)
pressure_to_altitude = _Ufunc(_F1, pressure_to_altitude_jit)
_geometric_altitude = _Ufunc(_F2, geometric_altitude_jit)
_pressure_altitude = _Ufunc(_F2, pressure_altitude_jit)
for _f, _doc in [
    (pressure, "Pressure [Pa] at pressure altitude h [m] (ufunc)."),
    (mach_to_cas, "mach_to_cas(mach, h_m): CAS [m/s] at pressure altitude h (ufunc; no "
                  "temperature dependence)."),
    (cas_to_mach, "cas_to_mach(cas_mps, h_m): Mach number at pressure altitude h (ufunc; no "
                  "temperature dependence)."),
    (crossover_altitude, "crossover_altitude(cas_mps, mach): h_TR [m], a pressure altitude "
                         "independent of the temperature deviation (ufunc)."),
    (pressure_to_altitude, "pressure_to_altitude(p_pa): pressure altitude [m] (ufunc)."),
]:
    _f.__doc__ = _doc


def temperature(h_m: npt.ArrayLike, dt_k: npt.ArrayLike = 0.0) -> Any:
    """Temperature [K] at pressure altitude h [m] under the deviation dT [K]."""
    return _temperature(h_m, dt_k)


def density(h_m: npt.ArrayLike, dt_k: npt.ArrayLike = 0.0) -> Any:
    """Density [kg/m^3] at pressure altitude h [m] under the deviation dT [K]."""
    return _density(h_m, dt_k)


def sound_speed(h_m: npt.ArrayLike, dt_k: npt.ArrayLike = 0.0) -> Any:
    """Speed of sound [m/s] at pressure altitude h [m] under the deviation dT [K]."""
    return _sound_speed(h_m, dt_k)


def cas_to_tas(cas_mps: npt.ArrayLike, h_m: npt.ArrayLike,
               dt_k: npt.ArrayLike = 0.0) -> Any:
    """TAS [m/s] of a CAS at pressure altitude h [m] under the deviation dT [K]: Eq. (20)."""
    return _cas_to_tas(cas_mps, h_m, dt_k)


def tas_to_cas(tas_mps: npt.ArrayLike, h_m: npt.ArrayLike,
               dt_k: npt.ArrayLike = 0.0) -> Any:
    """CAS [m/s] of a TAS at pressure altitude h [m] under dT [K]: inverse of Eq. (20)."""
    return _tas_to_cas(tas_mps, h_m, dt_k)


def mach_to_tas(mach: npt.ArrayLike, h_m: npt.ArrayLike,
                dt_k: npt.ArrayLike = 0.0) -> Any:
    """TAS [m/s] of a Mach number at pressure altitude h [m] under dT [K]: Eq. (19)."""
    return _mach_to_tas(mach, h_m, dt_k)


def tas_to_mach(tas_mps: npt.ArrayLike, h_m: npt.ArrayLike,
                dt_k: npt.ArrayLike = 0.0) -> Any:
    """Mach number of a TAS at pressure altitude h [m] under the deviation dT [K]."""
    return _tas_to_mach(tas_mps, h_m, dt_k)


def geometric_altitude(h_m: npt.ArrayLike, dt_k: npt.ArrayLike = 0.0) -> Any:
    """Geometric altitude [m] of pressure altitude h [m] under dT [K] (sea-level pressure
    standard; dz/dHp = T / T_ISA)."""
    return _geometric_altitude(h_m, dt_k)


def pressure_altitude(z_m: npt.ArrayLike, dt_k: npt.ArrayLike = 0.0) -> Any:
    """Pressure altitude [m] of a geometric altitude z [m] under dT [K]."""
    return _pressure_altitude(z_m, dt_k)


def isa(h_m: npt.ArrayLike, dt_k: npt.ArrayLike = 0.0) -> tuple[Any, Any, Any]:
    """Atmosphere at pressure altitude h [m], 0-20 km, under the deviation dT [K]:
    (T [K], p [Pa], rho [kg/m^3])."""
    h = np.asarray(h_m, dtype=float)
    if np.any(h > 20000.0 + 1e-9) or np.any(h < -1000.0):
        raise ValueError("ISA altitude outside -1000..20000 m")
    return temperature(h, dt_k), pressure(h), density(h, dt_k)
