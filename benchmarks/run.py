"""tmacdr's performance table: ``python benchmarks/run.py [--json] [--repeat N]``.

Every ratio is measured in the same run, against a baseline run on the same machine:
the compiled predictor against the solve_ivp (DOP853, rtol 1e-10) replay of the same
flight. Later parts (detection, resolution) add their keys when their modules exist.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _table import print_result  # noqa: E402 - benchmarks/ is on the path only from here

# TERSA -> W1 -> W2 -> TAGOM -> glide-path intercept at 5000 ft -> LEMD 18R: 4 turns
BENCH_ROUTE = [(40.725021, -2.137827), (40.85, -2.55), (41.10, -2.95),
               (40.983612, -3.432222), (40.676873, -3.575627)]
BENCH_TYPE = "bada3:demo:J2M"


def bench_intent():
    """The benchmark arrival: BADA 3 demo J2M (an A320-class twin) in cruise at FL300."""
    from tmacdr.aircraft.sources import load_aircraft
    from tmacdr.intent import EntryState, FlightIntent, Phase, Runway, SpeedSchedule
    from tmacdr.units import fl_to_m, ft_to_m

    r = math.radians
    ac = load_aircraft(BENCH_TYPE)
    rw = Runway("18R", r(40.522107), r(-3.574772), float(ft_to_m(1991.0)), r(179.76))
    return FlightIntent("BENCH", ac, tuple(r(a) for a, _ in BENCH_ROUTE),
                        tuple(r(b) for _, b in BENCH_ROUTE), rw,
                        EntryState(0.0, Phase.CRUISE, float(fl_to_m(300)), 50631.0),
                        SpeedSchedule.of(ac), float(ft_to_m(5000.0)))


def _median_ms(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


_COMPILE_SNIPPET = (
    "import time, sys; sys.path.insert(0, {here!r}); t0 = time.perf_counter();"
    "import run; from tmacdr.predictor import predict; predict(run.bench_intent());"
    "print(time.perf_counter() - t0)")


def compile_times() -> tuple[float, float]:
    """First-call seconds in a fresh process with an empty numba cache, then with it warm."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        code = _COMPILE_SNIPPET.format(here=str(HERE))
        out = []
        for _ in range(2):
            res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                 text=True, check=True)
            out.append(float(res.stdout.strip().splitlines()[-1]))
        return out[0], out[1]


def bench_predictor(repeat: int) -> dict:
    """Per-arrival timings of the compiled predictor and of the solve_ivp reference."""
    from tmacdr.dynamics.reference import replay
    from tmacdr.predictor import PredictorSettings, _Run, predict

    intent = bench_intent()
    traj = predict(intent)
    warm = traj.info["warm"]
    lat = list(intent.route_lat)
    lat[1] += math.radians(1e-4)
    nearby = intent.with_waypoints(tuple(lat), intent.route_lon)
    predict(nearby, warm=warm)

    run = _Run(intent, PredictorSettings())

    def one_pass():
        run.TURN_D[:] = warm.turn_d
        run.TURN_SLOPE[:] = warm.turn_slope
        run.fly(warm.free_length_m, None)

    one_pass()
    stats0 = run.stats.copy()
    one_pass()
    pass_stats = run.stats - stats0
    res = {
        "arrival_ms": _median_ms(lambda: predict(intent), repeat),
        "arrival_warm_ms": _median_ms(lambda: predict(nearby, warm=warm), repeat),
        "pass_ms": _median_ms(one_pass, repeat),
        "reference_ms": _median_ms(lambda: replay(traj, intent), max(3, repeat // 5)),
        "passes_per_arrival": traj.info["passes"],
        "coarse_passes_per_arrival": traj.info["coarse_passes"],
        "steps_per_arrival": traj.info["steps"],
        "rhs_per_arrival": traj.info["rhs_evaluations"],
        "steps_per_pass": int(pass_stats[0]),
        "rhs_per_pass": int(pass_stats[1]),
        "reference_rhs_per_pass": replay(traj, intent).n_rhs,
        "samples": len(traj),
        "arrival_distance_nm": traj.distance_m / 1852.0,
    }
    res["speedup"] = res["reference_ms"] / res["pass_ms"]
    return res


def bench_optional() -> dict:
    """Keys of the later parts, when their benchmark modules and scenarios exist."""
    out: dict = {}
    try:
        from detect_bench import bench_detect
        from tmacdr.scenario import load_scenario
    except ImportError:
        return out
    try:
        sc = load_scenario("madrid-2")
        from tmacdr.detection import DetectionSettings

        trajs = sc.nominal_trajectories()
        locked = [f.flight_id for f in sc.flights if f.locked]
        out.update(bench_detect(trajs, DetectionSettings(), locked=locked, tma=sc.tma)
                   if _takes_locked(bench_detect) else bench_detect(trajs, DetectionSettings()))
    except Exception as exc:  # a benchmark reports what failed and goes on
        out["detect_error"] = repr(exc)
    try:
        from solve_bench import bench_solve
    except ImportError:
        return out
    for name, key in (("madrid-1", "solve_madrid1"), ("madrid-2", "solve_madrid2")):
        try:
            r = bench_solve(name)
            out[f"{key}_s"] = r.get("wall_s", r.get(f"{key}_s"))
            for k, v in r.items():
                if k != "wall_s":
                    out[f"{key}_{k}"] = v
        except Exception as exc:
            out[f"{key}_error"] = repr(exc)
    return out


def bench_banks() -> dict:
    """The bank keys (issue 15): bank40_s, bank100_s, bank100_per_aircraft_s,
    bank100_rss_mb, bank100_conflicts and more (benchmarks/bank_bench.py)."""
    try:
        from bank_bench import bank_keys

        return bank_keys()
    except Exception as exc:  # a benchmark reports what failed and goes on
        return {"bank_error": repr(exc)}


def _takes_locked(fn) -> bool:
    import inspect

    return "locked" in inspect.signature(fn).parameters


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeat", type=int, default=20, help="repetitions per timing (median)")
    ap.add_argument("--no-compile", action="store_true", help="skip the fresh-process compile timing")
    ap.add_argument("--only", choices=("predictor", "solve", "bank", "robust"), default=None,
                    help="one part: predictor keys, detection and solve keys (madrid-1/2), "
                         "the bank keys with solve_madrid1_s/solve_madrid2_s (bank100 "
                         "takes minutes), or the Monte Carlo and sweep keys "
                         "(robust_bench.py, minutes); default every part")
    ap.add_argument("--robust-samples", type=int, default=1000, metavar="N",
                    help="Monte Carlo samples of the robust keys (default 1000, the key "
                         "names' count; fewer for a quick run, assess_samples says which)")
    ap.add_argument("--robust-seeds", type=int, default=4, metavar="K",
                    help="sweep points (phase-1 seeds of madrid-1) of the robust keys")
    args = ap.parse_args(argv)
    res: dict = {}
    if args.only in (None, "predictor"):
        res.update(bench_predictor(args.repeat))
        if not args.no_compile:
            res["compile_s"], res["warm_start_process_s"] = compile_times()
    if args.only in (None, "solve", "bank"):
        res.update(bench_optional())
    if args.only in (None, "bank"):
        res.update(bench_banks())
    if args.only in (None, "robust"):
        try:
            from robust_bench import bench_robust

            res.update(bench_robust(args.robust_samples, args.robust_seeds))
        except Exception as exc:  # a benchmark reports what failed and goes on
            res["robust_error"] = repr(exc)
    print_result(res, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
