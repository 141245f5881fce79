"""The named argument bundles of the compiled flight loop (integrate.py, events.py,
scheme.py): the arrays that travel together, built once in Python and passed through the
kernels as one argument each (numba compiles a NamedTuple of arrays as a struct: no
allocation, and nothing to count under the hot kernels' ``_nrt=False``)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class RouteArrays(NamedTuple):
    """The route as the loop flies it: waypoints (lat, lon) [rad], the legs' rhumb-line
    courses [rad] and the signed turn angles at the inner waypoints [rad]."""

    lat: np.ndarray
    lon: np.ndarray
    course: np.ndarray
    turn: np.ndarray


class State(NamedTuple):
    """The loop's state: integer context ``ci``, float context ``cf`` (integrate.C_*) and
    the aircraft state ``y`` (segments.I*)."""

    ci: np.ndarray
    cf: np.ndarray
    y: np.ndarray


class Output(NamedTuple):
    """The output buffers: time, state, phase, leg and bank angle of every sample."""

    T: np.ndarray
    Y: np.ndarray
    PH: np.ndarray
    LEG: np.ndarray
    BANK: np.ndarray


class Memory(NamedTuple):
    """What a pass keeps for the next: the state at every leg start (CP_I, CP_F, CP_Y) and
    per leg the converged turn-start distance and its slope (TURN_D, TURN_SLOPE)."""

    CP_I: np.ndarray
    CP_F: np.ndarray
    CP_Y: np.ndarray
    TURN_D: np.ndarray
    TURN_SLOPE: np.ndarray


class Lateral(NamedTuple):
    """The lateral stop of a call of ``integrate._advance``: ``kind`` 0 (route distance ``target``
    [m]), 1 (heading or ground track ``target`` [rad], turning in direction ``tdir``) or
    2 (none). ``kind`` must be an int64 (numba compiles once per literal value)."""

    kind: np.int64
    target: float
    tdir: float


class Forces(NamedTuple):
    """What the right-hand side of a step depends on besides the state and the wind: the
    packed aircraft ``p``, the phase row, the thrust rating, cos and sin of the bank angle,
    and the course the ground track holds on a leg in wind (NaN in a turn)."""

    p: np.ndarray
    phase: np.ndarray
    rating: int
    cmu: float
    smu: float
    crs: float


class Event(NamedTuple):
    """A stop event of a step: ``ev`` 0 (the phase's stop, in direction ``direction`` from
    the phase start distance ``r0``), 1 (the lateral stop ``lat``) or 2 (descending through
    the switch altitude ``h_sw``)."""

    ev: int
    direction: float
    r0: float
    lat: Lateral
    h_sw: float
