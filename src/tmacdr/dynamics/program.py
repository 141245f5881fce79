"""The longitudinal program and the route of an intent, and its state at the entry point.

The predictor (`tmacdr.predictor`) flies these with the compiled integrator; the solve_ivp
reference (`dynamics.reference`) flies the same ones, so neither depends on the other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import atmosphere as atm
from ..aircraft.fuel import FUEL_CRUISE, FUEL_NOMINAL
from ..aircraft.model import Configuration
from ..aircraft.thrust import RATING_IDLE
from ..constants import R_EARTH_M
from ..errors import UserError
from ..geodesy import rhumb_course_jit, rhumb_distance_jit
from ..intent import FlightIntent, Phase
from ..units import NM_M
from . import segments as sg

HALF_NM_M = 0.5 * NM_M


@dataclass(frozen=True)
class Program:
    """The phases (rows of ``segments.new_phase``), their names and the free phase."""

    rows: np.ndarray
    names: tuple[str, ...]
    closure_phase: int


def build_program(intent: FlightIntent, isa_deviation_k: float = 0.0,
                  threshold_deviation_k: float | None = None) -> Program:
    """The longitudinal phases of the intent's pattern, from its entry phase on, flown in
    an atmosphere ISA + ``isa_deviation_k`` (the rows' constant, to which a temperature
    field adds in the kernels); ``threshold_deviation_k`` is the deviation at the runway
    threshold, where the glide ends (default: the constant).

    Under a deviation the altitudes of the intent (entry, 10,000 ft, h_ILS) are pressure
    altitudes, as the state's h is (BADA 3: flight levels are pressure altitudes). The
    runway elevation and the threshold crossing height are geometric (surveyed): the glide
    path ends at the pressure altitude of that geometric height (sea-level pressure
    standard, ``atmosphere.pressure_altitude``), about 100 ft below it at Madrid in ISA + 15.
    """
    sp = intent.speeds
    rw = intent.runway
    entry = intent.entry
    rows: list[np.ndarray] = []
    names: list[str] = []
    closure = -1

    def add(name: str, row: np.ndarray) -> None:
        names.append(name)
        row[sg.F_DT] = isa_deviation_k
        rows.append(row)

    if sp.mach_descent > sp.mach_cruise + 1e-12 and entry.phase == Phase.CRUISE:
        raise UserError(f"{intent.flight_id}: the descent Mach {sp.mach_descent:.3f} exceeds the "
                        f"cruise Mach {sp.mach_cruise:.3f} (Eq. 2): lower Md or raise Mc")
    if entry.phase == Phase.CRUISE:
        m_entry = sp.mach_cruise if entry.mach is None else entry.mach
        if abs(m_entry - sp.mach_cruise) > 1e-12:
            add("cruise Mach change", sg.new_phase(
                sg.LEVEL_ACCEL, law=sg.LAW_MACH, speed=sp.mach_cruise, rating=sg.RATING_AUTO,
                stop=sg.STOP_MACH, stop_value=sp.mach_cruise, fuel=FUEL_NOMINAL))
        closure = len(rows)
        add("cruise", sg.new_phase(sg.LEVEL_CONST, law=sg.LAW_MACH, speed=sp.mach_cruise,
                                   stop=sg.STOP_DIST, stop_value=0.0, fuel=FUEL_CRUISE))
        add("CSR-TOD deceleration", sg.new_phase(
            sg.LEVEL_ACCEL, law=sg.LAW_MACH, speed=sp.mach_descent, rating=RATING_IDLE,
            stop=sg.STOP_MACH, stop_value=sp.mach_descent))
    elif entry.phase == Phase.DECELERATION:
        add("CSR-TOD deceleration", sg.new_phase(
            sg.LEVEL_ACCEL, law=sg.LAW_MACH, speed=sp.mach_descent, rating=RATING_IDLE,
            stop=sg.STOP_MACH, stop_value=sp.mach_descent))
        closure = len(rows)
        add("level to TOD*", sg.new_phase(sg.LEVEL_CONST, law=sg.LAW_MACH, speed=sp.mach_descent,
                                          stop=sg.STOP_DIST, stop_value=0.0, fuel=FUEL_CRUISE))
    if entry.phase != Phase.CAS_DESCENT:
        add("Mach descent", sg.new_phase(sg.SPEED_DESCENT, law=sg.LAW_MACH, speed=sp.mach_descent,
                                         stop=sg.STOP_CAS, stop_value=sp.cas_descent_mps))
    add("CAS descent", sg.new_phase(sg.SPEED_DESCENT, law=sg.LAW_CAS, speed=sp.cas_descent_mps,
                                    stop=sg.STOP_ALT, stop_value=sp.h_limit_m))
    add("deceleration at 10,000 ft", sg.new_phase(
        sg.LEVEL_ACCEL, law=sg.LAW_CAS, speed=sp.cas_limit_mps, rating=RATING_IDLE,
        stop=sg.STOP_CAS, stop_value=sp.cas_limit_mps))
    if closure < 0:
        closure = len(rows)
        add("level to MF*", sg.new_phase(sg.LEVEL_CONST, law=sg.LAW_CAS, speed=sp.cas_limit_mps,
                                         stop=sg.STOP_DIST, stop_value=0.0, fuel=FUEL_CRUISE))
    add("250 kt descent", sg.new_phase(sg.SPEED_DESCENT, law=sg.LAW_CAS, speed=sp.cas_limit_mps,
                                       stop=sg.STOP_ALT, stop_value=intent.h_ils_m))
    add("deceleration at h_ILS", sg.new_phase(
        sg.LEVEL_ACCEL, law=sg.LAW_CAS, speed=sp.cas_approach_mps, rating=RATING_IDLE,
        config=int(Configuration.APPROACH), stop=sg.STOP_CAS, stop_value=sp.cas_approach_mps))
    add("0.5 NM level", sg.new_phase(
        sg.LEVEL_CONST, law=sg.LAW_CAS, speed=sp.cas_approach_mps,
        config=int(Configuration.LANDING_GEAR), stop=sg.STOP_DIST, stop_value=HALF_NM_M,
        fuel=FUEL_NOMINAL))
    add("glide path", sg.new_phase(
        sg.GLIDE, law=sg.LAW_CAS, speed=sp.cas_approach_mps, config=int(Configuration.LANDING_GEAR),
        stop=sg.STOP_ALT, stop_value=float(atm.pressure_altitude_jit(
            rw.elevation_m + rw.crossing_height_m,
            isa_deviation_k if threshold_deviation_k is None else threshold_deviation_k)),
        gamma=-rw.glide_path_rad))
    return Program(np.array(rows), tuple(names), closure)


@dataclass(frozen=True)
class Route:
    """Waypoints [rad] from the entry point to the threshold, leg courses and turn angles."""

    lat: np.ndarray
    lon: np.ndarray
    course: np.ndarray
    turn: np.ndarray
    leg_length_m: np.ndarray


def build_route(intent: FlightIntent) -> Route:
    """Rhumb-line legs of the intent's route, closed on the runway threshold."""
    lat = np.array(list(intent.route_lat) + [intent.runway.threshold_lat], dtype=float)
    lon = np.array(list(intent.route_lon) + [intent.runway.threshold_lon], dtype=float)
    n = len(lat) - 1
    if n < 1:
        raise UserError(f"{intent.flight_id}: route: needs at least the entry point")
    course = np.array([rhumb_course_jit(lat[k], lon[k], lat[k + 1], lon[k + 1]) for k in range(n)])
    length = np.array([rhumb_distance_jit(lat[k], lon[k], lat[k + 1], lon[k + 1], R_EARTH_M)
                       for k in range(n)])
    if np.any(length < 1.0):
        k = int(np.argmin(length))
        raise UserError(f"{intent.flight_id}: route: waypoints {k} and {k + 1} coincide")
    turn = np.zeros(n)
    for k in range(n - 1):
        turn[k] = math.remainder(course[k + 1] - course[k], 2.0 * math.pi)
    return Route(lat, lon, course, turn, length)


def entry_state(intent: FlightIntent, route: Route, isa_deviation_k: float = 0.0) -> np.ndarray:
    """The state vector y at the TMA entry point (h: its pressure altitude)."""
    e = intent.entry
    sp = intent.speeds
    h = e.h_m
    dt = isa_deviation_k
    if e.phase in (Phase.CRUISE, Phase.DECELERATION):
        mach = e.mach if e.mach is not None else sp.mach_cruise
        v = atm.mach_to_tas_jit(mach, h, dt)
    elif e.phase == Phase.MACH_DESCENT:
        v = atm.mach_to_tas_jit(sp.mach_descent, h, dt)
    else:
        v = atm.cas_to_tas_jit(sp.cas_descent_mps, h, dt)
    y = np.zeros(sg.N_STATE)
    y[sg.IV] = v
    y[sg.ICHI] = route.course[0]
    y[sg.IM] = e.mass_kg
    y[sg.ILAT] = route.lat[0]
    y[sg.ILON] = route.lon[0]
    y[sg.IH] = h
    return y
