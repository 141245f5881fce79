"""Timing of conflict detection (tmacdr.detection), both modes, median of repeats.

``bench_detect(trajectories, settings)`` is what the benchmark runner calls (on the
madrid-2 nominal trajectories). Run this file directly for a synthetic case of the same
size: 6 converging arrivals over 1500 s sampled every 0.5-1 s like the predictor's output.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Collection, Sequence
from dataclasses import dataclass, replace
from statistics import median

import numpy as np

from tmacdr import detection as det
from tmacdr.geodesy import destination


def _median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * median(times)


def bench_detect(trajectories: Sequence[det.TrackLike],
                 settings: det.DetectionSettings | None = None,
                 locked: Collection[str] = (), tma=None, repeats: int = 7) -> dict:
    """Median wall time [ms] of detect() in each mode, after one warm-up call each
    (compilation or cache loading): {"detect_sampled_ms", "detect_exact_ms"}."""
    base = settings or det.DetectionSettings()
    out = {}
    for mode in det.MODES:
        s = replace(base, mode=mode)
        det.detect(trajectories, s, locked, tma)
        out[f"detect_{mode}_ms"] = _median_ms(
            lambda s=s: det.detect(trajectories, s, locked, tma), repeats)
    return out


def bench_pair_margin(a: det.TrackLike, b: det.TrackLike,
                      settings: det.DetectionSettings | None = None, tma=None,
                      repeats: int = 50) -> dict:
    """Median wall time [ms] of one pair_margin (exact, sampled) and pair_margin_smooth."""
    s = settings or det.DetectionSettings()
    calls = {"pair_margin_exact_ms": lambda: det.pair_margin(a, b, s, tma, mode="exact"),
             "pair_margin_sampled_ms": lambda: det.pair_margin(a, b, s, tma, mode="sampled"),
             "pair_margin_smooth_ms": lambda: det.pair_margin_smooth(a, b, s, tma)}
    out = {}
    for name, fn in calls.items():
        fn()
        out[name] = _median_ms(fn, repeats)
    return out


@dataclass(frozen=True)
class _Track:
    flight_id: str
    t: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    h: np.ndarray
    chi: np.ndarray


def bench_many_pairs(trajectories: Sequence[det.TrackLike],
                     settings: det.DetectionSettings | None = None, tma=None,
                     repeats: int = 5) -> dict:
    """Every pair of ``trajectories`` by the exact ``pair_margin``, as phase 1's tables
    compare candidates: each trajectory prepared in every call (``per_call``), against
    each prepared once per set with ``prepare_track`` and passed prepared (``prepared``,
    its preparations counted). The two alternate, ``repeats`` times each; keys: median
    wall and CPU [ms] of the whole set each way, their ratio, the number of pairs. The
    margins agree to the bit (asserted)."""
    from tmacdr.separation import TMA

    s = settings or det.DetectionSettings()
    poly = TMA.of(tma)
    n = len(trajectories)
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]

    def per_call() -> list[float]:
        return [det.pair_margin(trajectories[i], trajectories[j], s, poly) for i, j in pairs]

    def prepared() -> list[float]:
        ready = [det.prepare_track(t, poly) for t in trajectories]
        return [det.pair_margin(ready[i], ready[j], s, poly) for i, j in pairs]

    if per_call() != prepared():
        raise AssertionError("prepared tracks changed a margin")
    wall: dict[str, list[float]] = {"per_call": [], "prepared": []}
    cpu: dict[str, list[float]] = {"per_call": [], "prepared": []}
    for _ in range(repeats):
        for name, fn in (("per_call", per_call), ("prepared", prepared)):
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall[name].append(1e3 * (time.perf_counter() - t0))
            cpu[name].append(1e3 * (time.process_time() - c0))
    out = {"pairs": len(pairs), "trajectories": n}
    for name in ("per_call", "prepared"):
        out[f"{name}_ms"] = median(wall[name])
        out[f"{name}_cpu_ms"] = median(cpu[name])
    out["speedup"] = out["per_call_cpu_ms"] / out["prepared_cpu_ms"]
    return out


def madrid_candidates(name: str = "madrid-2", iterations: int = 10, seed: int = 2011) -> tuple:
    """The trajectories phase 1 draws on a shipped scenario in a few iterations (the
    nominal ones included), its TMA and detection settings: the realistic load of the
    resolution's pair tables."""
    from tmacdr.resolution.problem import ProblemSettings, ResolutionProblem
    from tmacdr.resolution.search import phase1
    from tmacdr.scenario import load_scenario

    sc = load_scenario(name)
    pb = ResolutionProblem(sc.flights, ProblemSettings.from_scenario(sc.settings), tma=sc.tma)
    phase1(pb, seed=seed, max_iterations=iterations)
    cands = [tr for c in pb.trajectory_cache._cache.values() for tr in c.values()
             if not hasattr(tr, "shortfall_m")]
    locked = [pb.nominal[i] for i in pb.locked]
    return locked + cands, sc.tma, pb.settings.constraint_detection


def synthetic_traffic(n: int = 6, duration_s: float = 1500.0, seed: int = 1) -> list[_Track]:
    """n arrivals converging on a fix near Madrid from spread directions, descending, at
    irregular 0.5-1 s steps (the predictor's RK4 step) over ``duration_s``."""
    rng = np.random.default_rng(seed)
    fix = (math.radians(40.47), math.radians(-3.56))
    out = []
    for i in range(n):
        steps = rng.uniform(0.5, 1.0, int(duration_s / 0.5) + 2)
        t = np.r_[0.0, np.cumsum(steps)]
        t = np.r_[t[t < duration_s], duration_s]
        inbound = 2 * math.pi * i / n + rng.uniform(-0.3, 0.3)
        v = rng.uniform(140.0, 230.0)
        t_fix = rng.uniform(700.0, 800.0)
        lat, lon = destination(fix[0], fix[1], inbound, v * (t - t_fix))
        h = 6000.0 - 4.0 * t + rng.uniform(-300, 300)
        out.append(_Track(f"A{i + 1}", t, lat, lon, h, np.full(t.shape, inbound + math.pi)))
    return out


if __name__ == "__main__":
    import sys

    if "--many-pairs" in sys.argv:
        # python benchmarks/detect_bench.py --many-pairs: madrid-2's phase-1 candidates
        trs, tma, s = madrid_candidates()
        res = bench_many_pairs(trs, s, tma)
        print(json.dumps({k: round(v, 3) if isinstance(v, float) else v for k, v in res.items()},
                         indent=1))
        sys.exit(0)
    trs = synthetic_traffic()
    res = bench_detect(trs)
    res.update(bench_pair_margin(trs[0], trs[1]))
    res["samples_per_trajectory"] = int(np.mean([tr.t.size for tr in trs]))
    print(json.dumps({k: round(v, 3) if isinstance(v, float) else v for k, v in res.items()},
                     indent=1))
