"""A temperature-deviation field in the predictor (issue 13.1): a profile by altitude or a
gridded field in time, altitude, latitude and longitude, added to the constant deviation.

The oracles: the speed laws' own definitions (a constant-CAS or constant-Mach segment
flown through a field keeps its CAS or Mach at every sample, computed from the field's
value there by ``atmosphere``); a constant field is the constant deviation to the bit;
SciPy's DOP853 flying the same equations; the glide's end at the threshold's pressure
altitude; BADA's barometric vertical rate.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from _arrivals import arrival
from tmacdr import atmosphere as atm
from tmacdr.dynamics.reference import replay
from tmacdr.dynamics import segments as sg
from tmacdr.intent import Phase
from tmacdr.predictor import predict
from tmacdr.weather import ConstantWind, TemperatureGrid, TemperatureProfile, Weather

FIELDS = ("t", "lat", "lon", "h", "tas", "cas", "mach", "gamma", "chi", "mass", "r")
LAW_SEGMENTS = {"Mach descent": "mach", "CAS descent": "cas", "250 kt descent": "cas",
                "glide path": "cas", "cruise": "mach", "0.5 NM level": "cas"}


@pytest.fixture(scope="module")
def intent():
    return arrival(phase=Phase.CRUISE, fl=300)


def _law_spread(traj):
    """Per constant-speed segment, the spread of its Mach or CAS over its inner samples,
    each converted at the sample's own deviation."""
    dev = traj.deviation_k()
    out = {}
    for s in traj.segments():
        what = LAW_SEGMENTS.get(s["name"])
        if what is None:
            continue
        sl = slice(s["i_start"] + 1, s["i_end"])
        conv = atm.tas_to_mach if what == "mach" else atm.tas_to_cas
        out[s["name"]] = float(np.ptp(conv(traj.tas[sl], traj.h[sl], dev[sl])))
    return out


def _grid(intent, seed=3):
    """A 4-D field about the route: an hour, three levels, random deviations of +-12 K."""
    lat0, lon0 = intent.route_lat[0], intent.route_lon[0]
    rng = np.random.default_rng(seed)
    return TemperatureGrid(np.array([0.0, 3600.0]), np.array([0.0, 5000.0, 12000.0]),
                           np.array([lat0 - 0.05, lat0 + 0.05]),
                           np.array([lon0 - 0.1, lon0 + 0.1]),
                           rng.uniform(-12.0, 12.0, size=(2, 3, 2, 2)))


def test_a_constant_field_is_the_constant_deviation_bit_for_bit(intent):
    """A one-node field of 10 K flies the arithmetic of the constant 10 K (both in wind,
    the kernels' path for a field)."""
    wind = ConstantWind(3.0, -2.0)
    a = predict(intent, weather=Weather(wind, isa_deviation_k=10.0))
    b = predict(intent, weather=Weather(wind, temperature=TemperatureProfile((0.0,), (10.0,))))
    for name in FIELDS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(b.deviation_k(), np.full(len(b), 10.0))


def test_a_uniform_profile_matches_the_constant_deviation(intent):
    """Two levels of equal deviation: the same air, only the nodes are extra stop
    altitudes (the steps change, not the equations)."""
    a = predict(intent, weather=Weather(isa_deviation_k=-8.0))
    b = predict(intent, weather=Weather(
        temperature=TemperatureProfile((2000.0, 7000.0), (-8.0, -8.0))))
    assert b.t[-1] == pytest.approx(a.t[-1], abs=1e-3)
    assert b.mass[-1] == pytest.approx(a.mass[-1], abs=1e-3)
    assert b.r[-1] == pytest.approx(a.r[-1], abs=0.05)


def test_speed_laws_hold_through_a_temperature_profile(intent):
    """+20 K at sea level to -10 K at 12 km: every constant-CAS and constant-Mach segment
    keeps its speed at the local deviation (without the field's dT/dh in the laws' dV/dz
    the CAS descent drifts by 4.6 m/s)."""
    w = Weather(temperature=TemperatureProfile((0.0, 12000.0), (20.0, -10.0)))
    traj = predict(intent, weather=w)
    spread = _law_spread(traj)
    assert set(spread) == set(LAW_SEGMENTS)
    for name, s in spread.items():
        assert s < (1e-9 if LAW_SEGMENTS[name] == "mach" else 1e-5), name
    dev = traj.deviation_k()
    assert dev[0] == pytest.approx(20.0 - 30.0 * traj.h[0] / 12000.0, abs=1e-9)
    assert np.ptp(dev) > 10.0


def test_a_profile_node_is_a_stop_altitude_of_the_descent(intent):
    """A kink of the profile inside the CAS descent: a sample on it, the law held across."""
    w = Weather(temperature=TemperatureProfile((0.0, 4500.0, 12000.0), (5.0, -8.0, 3.0)))
    traj = predict(intent, weather=w)
    assert np.min(np.abs(traj.h - 4500.0)) < 2e-9
    assert _law_spread(traj)["CAS descent"] < 1e-5


def test_mach_holds_in_a_field_changing_in_time(intent):
    """The cruise at constant Mach while the air warms by 10 K in 10 min (1.2 K over the
    cruise): the TAS follows sqrt(T) (held at constant TAS the Mach would fall by 2e-3)."""
    zero = np.zeros(1)
    w = Weather(temperature=TemperatureGrid(np.array([0.0, 600.0]), zero, zero, zero,
                                            np.array([0.0, 10.0]).reshape(2, 1, 1, 1)))
    traj = predict(intent, weather=w)
    cruise = {s["name"]: s for s in traj.segments()}["cruise"]
    i0, i1 = cruise["i_start"], cruise["i_end"]
    dev = traj.deviation_k()
    assert dev[i1] - dev[i0] > 1.0
    assert traj.tas[i1] > traj.tas[i0] + 0.5
    assert _law_spread(traj)["cruise"] < 1e-9


@pytest.mark.parametrize("wind", [ConstantWind(), ConstantWind(12.0, -8.0)],
                         ids=["still", "wind"])
def test_end_state_in_a_4d_field_agrees_with_dop853(intent, wind):
    """The predictor against SciPy's DOP853 (rtol 1e-10) flying the same equations in a
    field varying in time, altitude, latitude and longitude: the predictor's accuracy
    bounds (1 m, 0.01 s, 0.01 kg), and every speed law held."""
    w = Weather(wind, isa_deviation_k=2.0, temperature=_grid(intent))
    traj = predict(intent, weather=w)
    ref = replay(traj, intent, weather=w)
    y = ref.y[-1]
    err_m = math.hypot(y[sg.ILAT] - traj.lat[-1],
                       (y[sg.ILON] - traj.lon[-1]) * math.cos(traj.lat[-1])) * 6.371e6
    assert err_m < 1.0
    assert abs(ref.t[-1] - traj.t[-1]) < 0.01
    assert abs(y[sg.IM] - traj.mass[-1]) < 0.01
    for name, s in _law_spread(traj).items():
        assert s < (1e-8 if LAW_SEGMENTS[name] == "mach" else 1e-5), name


def test_the_glide_ends_at_the_thresholds_pressure_altitude(intent):
    """The runway is surveyed (geometric): the glide ends at the pressure altitude whose
    geometric height, under the deviation there, is the threshold crossing height."""
    w = Weather(temperature=TemperatureProfile((0.0, 3000.0), (25.0, 5.0)))
    traj = predict(intent, weather=w)
    rw = intent.runway
    dt_thr = float(traj.deviation_k()[-1])
    assert dt_thr == pytest.approx(traj.info["threshold_deviation_k"], abs=1e-9)
    z = float(atm.geometric_altitude(traj.h[-1], dt_thr))
    assert z == pytest.approx(rw.elevation_m + rw.crossing_height_m, abs=1e-6)


def test_vertical_rate_is_barometric_at_the_local_deviation(intent):
    w = Weather(temperature=TemperatureProfile((0.0, 12000.0), (20.0, -10.0)))
    traj = predict(intent, weather=w)
    df = traj.to_dataframe()
    dev = traj.deviation_k()
    expected = (traj.tas * np.sin(traj.gamma) * atm.temperature(traj.h)
                / atm.temperature(traj.h, dev))
    assert np.allclose(df["vertical_rate"].to_numpy(), expected / 0.3048 * 60.0, atol=1e-6)


def test_warmer_air_flies_the_descent_faster(intent):
    """At the same CAS the TAS grows with sqrt(T): a warm profile shortens the flight."""
    cold = predict(intent, weather=Weather(
        temperature=TemperatureProfile((0.0, 10000.0), (-15.0, -5.0))))
    warm = predict(intent, weather=Weather(
        temperature=TemperatureProfile((0.0, 10000.0), (15.0, 5.0))))
    assert warm.flight_time_s < cold.flight_time_s - 5.0


def test_a_table_round_trip_keeps_the_deviation_and_the_path_angle(intent, tmp_path):
    """The CSV carries the deviation at each sample; read back, the barometric vertical
    rate gives the geometric path angle again, and CAS/Mach rebuilt from the TAS match."""
    from tmacdr.export import read_trajectories, write_csv

    w = Weather(temperature=TemperatureProfile((0.0, 12000.0), (20.0, -10.0)))
    traj = predict(intent, weather=w)
    back, = read_trajectories(write_csv([traj], tmp_path / "t.csv"))
    assert np.allclose(back.deviation_k(), traj.deviation_k(), rtol=0, atol=1e-8)
    assert np.allclose(back.gamma, traj.gamma, rtol=0, atol=1e-8)
    isa = predict(intent)
    assert "isa_deviation" not in isa.to_dataframe().columns
