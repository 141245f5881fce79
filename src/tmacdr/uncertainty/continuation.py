"""A resolution carried to a larger separation buffer from the answer of a smaller one.

The target-P(LoS) search solves the same scenario at a ladder of buffers. A full solve
(phase 1's random search, then phase 2) at each step is slow and, on a tight scenario,
can fail where a nearby answer exists: phase 1 may never draw a valid combination of
the larger buffer. Continuation starts where the previous step ended: phase 2 from the
previous answer x_b on the problem with the larger buffer, first SciPy's SLSQP to reach
the valid set (the answer of a buffer b is infeasible for b' > b only by the margin
b' - b), then the scenario's phase-2 method to lower the cost: the fallback that
``resolution.engine.run_phases`` takes when phase 1 finds no valid point, the same
function (``resolution.engine.reach_valid_then_polish``). The answer is verified like
any other (``resolution.engine.verify``: closure, Eqs. 1-9, both detectors, least
margin >= 1 + b').
"""

from __future__ import annotations

import time
from dataclasses import replace

from ..resolution import (
    Flights,
    Phase2Settings,
    ProblemSettings,
    Resolution,
    ResolutionProblem,
)
from ..resolution.engine import reach_valid_then_polish, verify

SLSQP_ITERATIONS = 50
"""SLSQP iterations to reach the valid set of the larger buffer."""


def continue_resolution(prev: Resolution, buffer: float,
                        settings: Phase2Settings | None = None) -> Resolution | None:
    """``prev``'s answer carried to separation buffer ``buffer`` (> its own) by phase 2
    (module docstring); None when phase 2 cannot reach a verified valid point. The
    Resolution returned keeps ``prev``'s phase-1 record (its starting point came from
    there) and says so in its message."""
    t0 = time.perf_counter()
    old = prev.problem
    ps: ProblemSettings = replace(old.settings, separation_buffer=float(buffer))
    pb = ResolutionProblem(old.flights, ps, tma=old.tma, nominal_trajectories=prev.nominal)
    s2 = settings or Phase2Settings()
    rescue = reach_valid_then_polish(pb, prev.x_final, s2, SLSQP_ITERATIONS)
    if rescue.interrupted:
        raise KeyboardInterrupt       # the search stops; it has no partial answer to keep
    if not rescue.reach.feasible:
        return None
    p2 = rescue.polish if rescue.polish is not None and rescue.polish.feasible \
        else rescue.reach
    x = p2.x
    ok, exact, sampled, _ = verify(pb, x, pb.settings.detection)
    if not ok:
        return None
    before = old.settings.separation_buffer
    return replace(prev, problem=pb, resolved=Flights(pb.trajectories(x)), x_final=x,
                   phase2=p2, final_report=exact,
                   final_sampled=sampled, feasible=True, unfitted=(), stopped="",
                   message=f"conflict free (phase 2 from the answer at buffer {before:g})",
                   wall_s=time.perf_counter() - t0)
