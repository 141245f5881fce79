"""Write a small ERA5-layout NetCDF for the weather example (docs/scenario-format.md,
"Temperature: a constant, a profile, a field"): wind ``u``, ``v`` [m/s] and air
temperature ``t`` [K] on six pressure levels [hPa], two times, a 5 x 5 latitude/longitude
grid about Barcelona (latitudes descending, as ERA5 writes them).

Made-up but plausible numbers, not a forecast: a westerly growing from 5 m/s near the
ground to 35 m/s at 300 hPa, and a temperature of ISA + 8 K in the lowest levels, ISA at
500 hPa and ISA - 2 K at 300 hPa, 1 K warmer six hours later and towards the south.

    python docs/examples/make_weather_file.py docs/examples/lebl-era5-like.nc
"""

from __future__ import annotations

import sys

import numpy as np
import xarray as xr

from tmacdr.atmosphere import pressure_to_altitude, temperature

LEVELS_HPA = np.array([1000.0, 925.0, 850.0, 700.0, 500.0, 300.0])
ANOMALY_K = np.array([8.0, 8.0, 6.0, 3.0, 0.0, -2.0])      # T - T_ISA at each level
WESTERLY_MPS = np.array([5.0, 8.0, 12.0, 18.0, 26.0, 35.0])
LAT_DEG = np.linspace(43.0, 40.0, 5)
LON_DEG = np.linspace(0.5, 4.5, 5)
TIMES = np.array(["2011-01-01T00:00", "2011-01-01T06:00"], dtype="datetime64[ns]")


def dataset() -> xr.Dataset:
    """The example's u, v, t on (time, level, latitude, longitude)."""
    t_isa = np.asarray(temperature(pressure_to_altitude(LEVELS_HPA * 100.0)), dtype=float)
    k = np.arange(TIMES.size)[:, None, None, None]
    south = ((LAT_DEG.max() - LAT_DEG) / np.ptp(LAT_DEG))[None, None, :, None]
    shape = (TIMES.size, LEVELS_HPA.size, LAT_DEG.size, LON_DEG.size)
    t = (t_isa + ANOMALY_K)[None, :, None, None] + 1.0 * k + 1.0 * south + np.zeros(shape)
    u = WESTERLY_MPS[None, :, None, None] + np.zeros(shape)
    v = -0.2 * u
    dims = ("time", "level", "latitude", "longitude")
    ds = xr.Dataset({"u": (dims, u), "v": (dims, v), "t": (dims, t)},
                    coords={"time": TIMES, "level": LEVELS_HPA, "latitude": LAT_DEG,
                            "longitude": LON_DEG})
    ds["t"].attrs["units"] = "K"
    ds["u"].attrs["units"] = ds["v"].attrs["units"] = "m s**-1"
    ds["level"].attrs["units"] = "millibars"
    return ds


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "lebl-era5-like.nc"
    dataset().to_netcdf(out)
    print(f"wrote {out}")
