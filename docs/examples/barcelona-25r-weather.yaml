# barcelona-25r-weather: docs/examples/barcelona-25r.yaml flown in a wind profile and a
# temperature profile (docs/scenario-format.md, "Wind" and "Temperature"). Made-up numbers,
# not a forecast: a westerly growing with height, and air 12 K warmer than ISA near the
# ground, 8 K at 10,000 ft, 3 K at FL200 (pressure altitudes). To fly the gridded field of
# `python docs/examples/make_weather_file.py docs/examples/lebl-era5-like.nc` instead, replace
# the two profiles with `wind: {file: lebl-era5-like.nc}` and
# `temperature: {file: lebl-era5-like.nc}`.
name: barcelona-25r-weather
description: Barcelona-El Prat RWY 25R, two arrivals from the north-east in wind and warm air
airspace:
  airport: LEBL
  runway: {navdb: LEBL/25R}
  h_ils_ft: 3000
  fixes:
    GIR: {navdb: GIR}
    SEA: {lat_deg: 41.62, lon_deg: 3.15}
    MID: {lat_deg: 41.80, lon_deg: 2.80}
    FINAL: {final_nm: 14}
  routes:
    NORTH:
      waypoints: [GIR, {fix: MID, modifiable: true}, SEA, FINAL]
      iaf: SEA
traffic:
  - id: A1
    type: A320
    performance: openap:A320
    route: NORTH
    entry: {t_s: 0, phase: cas-descent, altitude_ft: 15000, mass_kg: 60000}
  - id: A2
    type: B734
    performance: openap:B734
    route: NORTH
    entry: {t_s: 90, phase: cas-descent, altitude_ft: 14000, mass_kg: 50000}
settings:
  seed: 1
  wind:
    profile:
      - {altitude_ft: 0, from_deg: 270, speed_kt: 10}
      - {altitude_ft: 10000, from_deg: 280, speed_kt: 30}
      - {altitude_ft: 20000, from_deg: 280, speed_kt: 50}
  temperature:
    profile:
      - {altitude_ft: 0, isa_deviation_k: 12}
      - {altitude_ft: 10000, isa_deviation_k: 8}
      - {altitude_ft: 20000, isa_deviation_k: 3}
