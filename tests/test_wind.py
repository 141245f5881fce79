"""Wind in the predictor (issue 13.1): closed forms in a constant wind, the crab angle on
a leg, fly-by turns and the closure in wind, and still air exactly as before."""

from __future__ import annotations

import math

import numpy as np
import pytest

from _arrivals import RUNWAY, arrival
from tmacdr.constants import R_EARTH_M
from tmacdr.geodesy import distance, rhumb_destination, rhumb_offsets_jit
from tmacdr.intent import Phase
from tmacdr.dynamics.program import build_route
from tmacdr.predictor import predict
from tmacdr.weather import ConstantWind, Weather, WindGrid, WindProfile

W = 15.0   # m/s


def _straight_in():
    """A CAS-descent arrival 100 NM out on the extended centreline: one leg."""
    la, lo = rhumb_destination(RUNWAY.threshold_lat, RUNWAY.threshold_lon,
                               math.radians(359.76), 100 * 1852.0)
    return arrival(route=[(math.degrees(la), math.degrees(lo))], fl=240,
                   phase=Phase.CAS_DESCENT)


def _level(traj):
    s = {x["name"]: x for x in traj.segments()}["0.5 NM level"]
    return s["i_start"], s["i_end"]


@pytest.mark.parametrize("weather", [Weather(), Weather(ConstantWind(0.0, 0.0)),
                                     Weather(WindProfile((0.0, 9000.0), (0.0, 0.0), (0.0, 0.0)))])
def test_zero_wind_is_still_air_bit_for_bit(weather):
    intent = arrival()
    a = predict(intent)
    b = predict(intent, weather=weather)
    for name in ("t", "lat", "lon", "h", "tas", "gamma", "chi", "mass", "r"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert b.wind_u is None


def test_tailwind_on_a_level_segment_changes_its_time_as_the_closed_form():
    """The 0.5 NM level segment at constant TAS V: over the ground it is flown at
    (V + W) R_E / (R_E + h), so it lasts 926 m (R_E + h) / R_E / (V + W)."""
    intent = _straight_in()
    crs = build_route(intent).course[0]
    for w in (0.0, W, -W):
        wind = ConstantWind(w * math.sin(crs), w * math.cos(crs))
        traj = predict(intent, weather=Weather(wind))
        i0, i1 = _level(traj)
        v, h = traj.tas[i0], traj.h[i0]
        expected = 926.0 * (R_EARTH_M + h) / R_EARTH_M / (v + w)
        assert traj.t[i1] - traj.t[i0] == pytest.approx(expected, rel=1e-10)
        assert distance(traj.lat[-1], traj.lon[-1], RUNWAY.threshold_lat,
                        RUNWAY.threshold_lon) < 1.0


def test_crosswind_holds_the_track_with_the_crab_angle():
    intent = _straight_in()
    route = build_route(intent)
    crs = route.course[0]
    right = ConstantWind(W * math.cos(crs), -W * math.sin(crs))   # blows to the right
    traj = predict(intent, weather=Weather(right))
    off = [rhumb_offsets_jit(a, b, route.lat[-1], route.lon[-1], crs, R_EARTH_M)[1]
           for a, b in zip(traj.lat, traj.lon)]
    assert np.max(np.abs(off)) < 1e-3
    i0, i1 = _level(traj)
    for i in range(i0 + 1, i1):
        crab = math.remainder(traj.chi[i] - crs, 2 * math.pi)
        assert crab == pytest.approx(-math.asin(W / traj.tas[i]), abs=1e-9)
    df = traj.to_dataframe()
    assert np.allclose(df["track"], math.degrees(crs) % 360.0, atol=1e-6)
    v = traj.tas[i0]
    assert df["groundspeed"][i0 + 1] * 1852 / 3600 == pytest.approx(math.sqrt(v * v - W * W),
                                                                   rel=1e-9)


def test_turns_and_closure_in_a_wind_field():
    """The six-turn arrival in a westerly growing with altitude: every turn ends on its
    outbound leg with the ground track on the course, and the flight ends over the
    threshold; against the headwind it lands later than in still air."""
    intent = arrival()
    wind = WindProfile((0.0, 3000.0, 10000.0), (5.0, 12.0, 25.0), (0.0, -2.0, -5.0))
    traj = predict(intent, weather=Weather(wind))
    still = predict(intent)
    route = build_route(intent)
    turning = traj.bank != 0.0
    ends = np.flatnonzero(turning[:-1] & ~turning[1:]) + 1    # the first sample after a turn
    assert len(ends) == len(route.course) - 1
    df = traj.to_dataframe()
    for k, i in enumerate(ends):
        _, e = rhumb_offsets_jit(traj.lat[i], traj.lon[i], route.lat[k + 1], route.lon[k + 1],
                               route.course[k + 1], R_EARTH_M)
        assert abs(e) < 1e-3
        assert math.radians(df["track"][i]) == pytest.approx(route.course[k + 1] % (2 * math.pi),
                                                             abs=1e-9)
    assert distance(traj.lat[-1], traj.lon[-1], RUNWAY.threshold_lat, RUNWAY.threshold_lon) < 1.0
    assert traj.t_end > still.t_end + 30.0       # the route runs west: a headwind


def test_time_varying_grid_is_flown_at_the_right_time():
    """A wind that switches on after the flight has landed changes nothing."""
    intent = _straight_in()
    still = predict(intent)
    t = np.array([still.t_end + 100.0, still.t_end + 200.0])
    zero = np.zeros((2, 1, 1, 1))
    late = np.zeros((2, 1, 1, 1))
    late[1] = 30.0
    grid = WindGrid(t, np.zeros(1), np.zeros(1), np.zeros(1), late, zero)
    traj = predict(intent, weather=Weather(grid))
    assert traj.t_end == pytest.approx(still.t_end, abs=1e-9)


def test_scenario_wind_section_reaches_every_flight(tmp_path):
    """settings.wind in a scenario: a constant, a profile, a NetCDF file; bad input is a
    one-line error naming the field."""
    from importlib.resources import files

    from tmacdr.errors import UserError
    from tmacdr.scenario import parse_scenario

    text = (files("tmacdr.scenarios") / "madrid-1.yaml").read_text()
    i = text.index("settings:") + len("settings:\n")

    def with_wind(block: str):
        return parse_scenario(text[:i] + block + text[i:], str(tmp_path / "s.yaml"),
                              tmp_path / "s.yaml")

    sc = with_wind("  wind: {from_deg: 270, speed_kt: 30}\n")
    u, v = sc.flights[0].weather.wind_at(0.0, 3000.0, 0.7, -0.05)
    assert u == pytest.approx(30 * 1852 / 3600) and abs(v) < 1e-9
    assert all(f.weather is sc.settings.weather for f in sc.flights)
    sc = with_wind("  wind:\n    profile:\n      - {altitude_ft: 30000, from_deg: 270, speed_kt: 60}\n"
                   "      - {altitude_ft: 0, from_deg: 180, speed_kt: 10}\n")
    assert sc.settings.weather.wind_at(0.0, 0.0, 0.7, -0.05)[1] == pytest.approx(10 * 1852 / 3600)
    xr = pytest.importorskip("xarray")
    ds = xr.Dataset({"u": (("level", "latitude", "longitude"), np.full((2, 2, 2), 7.0)),
                     "v": (("level", "latitude", "longitude"), np.full((2, 2, 2), -3.0))},
                    coords={"level": [1000.0, 500.0], "latitude": [39.0, 42.0],
                            "longitude": [-5.0, -1.0]})
    ds.to_netcdf(tmp_path / "wind.nc")
    sc = with_wind("  wind: {file: wind.nc}\n")
    assert sc.flights[2].weather.wind_at(0.0, 3000.0, 0.71, -0.06) == pytest.approx((7.0, -3.0))
    with pytest.raises(UserError, match="settings.wind"):
        with_wind("  wind: {from_deg: 270}\n")
    with pytest.raises(UserError, match="settings.wind.file"):
        with_wind("  wind: {file: missing.nc}\n")


@pytest.mark.parametrize("weather", [Weather(), Weather(ConstantWind(0.0, 0.0)),
                                     Weather(WindProfile((0.0, 9000.0), (-15.0, 25.0),
                                                         (10.0, -20.0)))],
                         ids=["still", "calm", "crosswinds"])
def test_turn_capture_reads_the_ground_track(weather):
    """The resolution's executability check (a fly-by turn must end on its next leg) holds
    in wind too: the turn ends when the ground track reaches the course, so the heading is
    off by the crab angle there. (It read the heading, and found no turn captured in any
    wind: inf for every flight, nominal included, so in wind the check never applied.)"""
    import dataclasses

    from tmacdr.resolution.trajectories import turn_capture_error

    intent = arrival()
    traj = predict(intent, weather=weather)
    assert np.any(traj.bank != 0.0)
    assert turn_capture_error(traj, intent) < 1.0
    off = dataclasses.replace(traj, chi=np.mod(traj.chi + 0.1, 2 * np.pi))
    assert turn_capture_error(off, intent) == math.inf
