"""The integration scheme against its oracles (issue 11).

- accuracy: the end of every Madrid flight and of the BADA demo J2M with turns against
  the DOP853 (rtol 1e-10) replay of the same segment equations: < 1 m, < 0.01 s, < 0.01 kg;
- event location: every stop condition holds at its event sample to a few ulps, the
  descent thrust switch (Hp_des) is a sample exactly at Hp_des, and event times move
  smoothly with a parameter (no snapping to a step or output grid);
- the exponential step: phi functions against their closed forms, and one descent
  integrated at shrinking steps converging at fourth order to DOP853.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from _accuracy_cases import accuracy_cases
from _arrivals import arrival
from tmacdr.dynamics import scheme as sc
from tmacdr.dynamics.bundles import Forces
from tmacdr.dynamics import segments as sg
from tmacdr.dynamics.reference import replay
from tmacdr.geodesy import distance
from tmacdr.dynamics.program import build_program, build_route, entry_state
from tmacdr.predictor import predict
from tmacdr.units import ft_to_m


@pytest.mark.parametrize("name,intent", list(accuracy_cases()), ids=lambda v: v if isinstance(v, str) else "")
def test_end_state_agrees_with_dop853_replay(name, intent):
    traj = predict(intent)
    ref = replay(traj, intent)
    y = ref.y[-1]
    assert distance(y[sg.ILAT], y[sg.ILON], traj.lat[-1], traj.lon[-1]) < 1.0
    assert abs(ref.t[-1] - traj.t[-1]) < 0.01
    assert abs(y[sg.IM] - traj.mass[-1]) < 0.01


def test_every_stop_condition_holds_at_its_event():
    intent = arrival()
    traj = predict(intent)
    prog = build_program(intent)
    rows = prog.rows
    rows[prog.closure_phase, sg.F_STOP_VALUE] = traj.info["free_length_m"]
    segs = traj.segments()
    for prev, cur in itertools.pairwise(segs):
        ph = rows[prev["index"]]
        i = cur["i_start"]      # the event sample (it belongs to the new segment)
        stop = int(ph[sg.F_STOP])
        target = ph[sg.F_STOP_VALUE]
        if stop == sg.STOP_ALT:
            assert traj.h[i] == pytest.approx(target, abs=1e-9)
        elif stop == sg.STOP_CAS:
            assert traj.cas[i] == pytest.approx(target, abs=1e-9)
        elif stop == sg.STOP_MACH:
            assert traj.mach[i] == pytest.approx(target, abs=1e-12)
        else:
            r0 = traj.r[prev["i_start"]]
            assert traj.r[i] - r0 == pytest.approx(target, abs=1e-7)
    # the end of the glide path
    assert traj.h[-1] == pytest.approx(intent.runway.elevation_m, abs=1e-9)
    # every turn ends on its outbound course
    route = build_route(intent)
    turning = traj.bank != 0.0
    ends = np.flatnonzero(turning[:-1] & ~turning[1:])
    for k, i in enumerate(ends):
        assert abs(math.remainder(traj.chi[i] - route.course[k + 1], 2 * math.pi)) < 1e-12

    # from FL330 the descent passes BADA's Hp_des (FL315), where the descent thrust
    # coefficient switches: a sample sits on it, at most a nanometre below
    high = predict(arrival(fl=330))
    hp_des = float(ft_to_m(intent.aircraft.bada.hp_des_ft))
    assert np.min(np.abs(high.h - hp_des)) < 2e-9


def test_event_times_move_smoothly_with_a_waypoint():
    """Differences of the event times at two step sizes of a waypoint latitude agree: no
    event sits on a grid (it would move in jumps, or not at all)."""
    intent = arrival()
    base = predict(intent)
    warm = base.info["warm"]

    def events(eps):
        lat = list(intent.route_lat)
        lat[2] += math.radians(eps)
        tr = predict(intent.with_waypoints(tuple(lat), intent.route_lon), warm=warm)
        return np.array([t for t, _ in tr.events()])

    d = {eps: (events(eps) - events(-eps)) / (2 * eps) for eps in (1e-4, 1e-5)}
    assert d[1e-4].shape == d[1e-5].shape
    assert np.count_nonzero(np.abs(d[1e-4]) > 1.0) > 5
    assert np.allclose(d[1e-5], d[1e-4], rtol=5e-3, atol=2.0)


def test_phi_functions_match_their_closed_forms():
    for z in (-30.0, -4.0, -1.0, -0.999999, -0.3, -1e-3, 0.0, 1e-3, 0.5):
        p1, p2, p3, p4 = sc.phi1234_jit(z)
        if abs(z) > 1e-2:
            ez = math.exp(z)
            assert p1 == pytest.approx((ez - 1) / z, rel=1e-13)
            assert p2 == pytest.approx((ez - 1 - z) / z**2, rel=1e-12)
            assert p3 == pytest.approx((ez - 1 - z - z * z / 2) / z**3, rel=1e-10)
            assert p4 == pytest.approx((ez - 1 - z - z * z / 2 - z**3 / 6) / z**4, rel=1e-8)
        else:
            series = (1 + z / 2 + z * z / 6, 0.5 + z / 6 + z * z / 24,
                      1 / 6 + z / 24 + z * z / 120, 1 / 24 + z / 120 + z * z / 720)
            assert (p1, p2, p3, p4) == pytest.approx(series, rel=1e-9)


def _descent_start(fl, law_index=0, gamma_offset=0.0):
    intent = arrival(fl=fl)
    p = intent.aircraft.packed()
    rows = build_program(intent).rows
    ph = [r for r in rows if r[sg.F_MODE] == sg.SPEED_DESCENT][law_index]
    y0 = entry_state(intent, build_route(intent))
    y0[sg.IV] = sg.speed_law_jit(int(ph[sg.F_LAW]), ph[sg.F_SPEED], y0[sg.IH])[0]
    y0[sg.IGAM] = sg.initial_descent_gamma_jit(p, ph, y0[sg.IH], y0[sg.IM], 0.0, ph[sg.F_DT], 0.0) + gamma_offset
    return p, ph, y0


def _fly_steps(p, ph, y0, h, n):
    y = y0.copy()
    f0 = np.empty(sg.N_STATE)
    out = np.empty(sg.N_STATE)
    work = np.empty((5, sg.N_STATE))
    for _ in range(n):
        a0 = sg.rhs_trig_jit(p, ph, 1, 1.0, 0.0, y, f0, y[sg.IH])
        sc.step_jit(Forces(p, ph, 1, 1.0, 0.0, 0.0), y, f0, a0, h, True, out, work, 0.0, None)
        y = out.copy()
    return y


def _dop853(p, ph, y0, span):
    dy = np.empty(sg.N_STATE)

    def f(_t, y):
        sg.rhs_jit(p, ph, 1, 0.0, y, dy)
        return dy.copy()

    atol = 1e-13 * np.array([100.0, 1.0, 1.0, 1e4, 1.0, 1.0, 1e4, 1e5])
    return solve_ivp(f, (0.0, span), y0, method="DOP853", rtol=1e-13, atol=atol).y[:, -1]


def test_transient_of_the_path_angle_is_integrated_at_long_steps():
    """A CAS descent from FL150 starting 0.004 rad off its quasi-steady path angle (what a
    bank change does): 8 s steps, 6-10 times the mode's time constant, against DOP853.
    The rank-one exponential part carries the transient's integral into h and r: the
    error is centimetres (with gamma alone exponential it was half a metre)."""
    p, ph, y0 = _descent_start(150, 1, 0.004)
    ref = _dop853(p, ph, y0, 64.0)
    y = _fly_steps(p, ph, y0, 8.0, 8)
    assert abs(y[sg.IH] - ref[sg.IH]) < 0.04
    assert abs(y[sg.IR] - ref[sg.IR]) < 0.04
    assert abs(y[sg.IGAM] - ref[sg.IGAM]) < 1e-7


def test_exponential_step_converges_at_fourth_order():
    """A Mach descent from FL330 for 24 s (above Hp_des: no switch), at steps 1-8 s: the
    error against DOP853 (rtol 1e-12) falls about 2^4 per halving of the step."""
    intent = arrival(fl=330)
    p = intent.aircraft.packed()
    rows = build_program(intent).rows
    ph = rows[next(i for i, r in enumerate(rows) if r[sg.F_MODE] == sg.SPEED_DESCENT)]
    y0 = entry_state(intent, build_route(intent))
    y0[sg.IV] = sg.speed_law_jit(int(ph[sg.F_LAW]), ph[sg.F_SPEED], y0[sg.IH])[0]
    y0[sg.IGAM] = sg.initial_descent_gamma_jit(p, ph, y0[sg.IH], y0[sg.IM], 0.0, ph[sg.F_DT], 0.0)
    span = 24.0
    dy = np.empty(sg.N_STATE)

    def f(_t, y):
        sg.rhs_jit(p, ph, 1, 0.0, y, dy)
        return dy.copy()

    atol = 1e-12 * np.array([100.0, 1.0, 1.0, 1e4, 1.0, 1.0, 1e4, 1e5])
    ref = solve_ivp(f, (0.0, span), y0, method="DOP853", rtol=1e-12, atol=atol).y[:, -1]
    still = None
    errs = []
    for h in (8.0, 4.0, 2.0):
        y = y0.copy()
        f0 = np.empty(sg.N_STATE)
        out = np.empty(sg.N_STATE)
        work = np.empty((5, sg.N_STATE))
        for _ in range(int(span / h)):
            a0 = sg.rhs_trig_jit(p, ph, 1, 1.0, 0.0, y, f0, y[sg.IH])
            assert a0 < -0.5     # the stiff mode: at 8 s, a h is outside RK4's stability
            sc.step_jit(Forces(p, ph, 1, 1.0, 0.0, 0.0), y, f0, a0, h, True, out, work, 0.0, still)
            y = out.copy()
        errs.append(abs(y[sg.IH] - ref[sg.IH]))
    assert errs[0] < 0.01
    assert errs[0] / errs[1] > 6.0 and errs[1] / errs[2] > 6.0, errs
