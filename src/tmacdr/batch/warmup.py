"""Load the compiled kernels in a worker process once, before any task runs.

The numba kernels are compiled with ``cache=True``: the first process after an install
compiles them and writes the cache, every later one loads them from it (about a second).
A batch worker runs ``warm()`` once at start (``engine.WarmKernels``, a Dask worker
plugin), so that no task pays for the loading and the tasks' timings are comparable.
"""

from __future__ import annotations


def _dispatchers() -> list:
    """The kernels the predictor and the exact detector call from Python (the others are
    compiled into these)."""
    from ..detection import exact
    from ..dynamics import integrate

    return [integrate.fly, exact._exact_kernel]


def kernels_loaded() -> bool:
    """Whether this process already holds the predictor's compiled kernels, in both of
    their specialisations (still air, and a weather grid: the Monte Carlo's samples fly
    in wind errors, the resolution's predictions mostly in still air)."""
    from numba.core import types

    fly, exact_kernel = _dispatchers()
    airs = {isinstance(sig[-1], types.NoneType) for sig in fly.signatures}
    return airs == {True, False} and bool(exact_kernel.signatures)


def warm() -> float:
    """Predict and detect one short shipped encounter (madrid-1's first two flights), and
    predict its first flight again in a wind, which loads (or compiles) every kernel the
    Monte Carlo and the resolution use. Returns the time it took [s]."""
    import time
    from dataclasses import replace

    from .. import detection as det
    from ..predictor import predict
    from ..scenario import load_scenario
    from ..weather import ConstantWind, Weather

    t0 = time.perf_counter()
    sc = load_scenario("madrid-1")
    trs = [predict(f) for f in sc.flights[:2]]
    predict(sc.flights[0], weather=Weather(ConstantWind(5.0, 0.0)))
    for mode in ("exact", "sampled"):
        det.detect(trs, replace(sc.settings.detection(), mode=mode), tma=sc.tma)
    det.pair_margin_smooth(trs[0], trs[1], sc.settings.detection(), tma=sc.tma)
    return time.perf_counter() - t0
