"""The least free segment L_min of the closure constraint: whether a plan can meet it, and
what each answer keeps.

The closure of a trajectory (Sec. III.C.4) is its free level segment (cruise to CSR*,
level to TOD* or to MF*), whose length the predictor solves for so that the flight ends
on the threshold. The paper asks only that it exists (length >= 0), so its answers
shorten a route until the segment is nearly gone, and a warmer, heavier or tailwind
flight then cannot close at all. ``ProblemSettings.min_free_length_m`` asks for
length >= L_min instead; ``check_reachable`` refuses an L_min that some aircraft cannot
keep anywhere in its parameter box before the search spends its iterations on it.
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from ..units import m_to_nm, nm_to_m
from .problem import ResolutionProblem
from .values import Failed

ROBUST_MIN_FREE_M = float(nm_to_m(2.0))
"""The least free segment [m], 2 NM, of the robust modes (``solve --buffer``/``--target-plos``,
a sweep's points with a buffer) when none is given (docs/robustness.md, "A least free
segment")."""
PROBE_DRAWS = 64
"""Random parameter vectors tried per aircraft whose nominal is short of L_min."""


def free_length_m(tr: object) -> float | None:
    """The free segment's length of a trajectory [m]; None when it does not close."""
    if tr is None or isinstance(tr, Failed):
        return None
    info = getattr(tr, "info", {})
    value = info.get("free_length_m")
    return None if value is None else float(value)


def longest_free_m(problem: ResolutionProblem, i: int, rng: np.random.Generator,
                   draws: int = PROBE_DRAWS) -> float:
    """The longest free segment [m] of unlocked aircraft i over its nominal, the centre
    and the corners reachable in one coordinate of its box, and ``draws`` uniform draws
    over its individual constraints (``PatternSpace.sample``); -inf when none closes."""
    sp = problem.spaces[i]
    points = [sp.x0]
    for q in range(sp.dim):
        for bound in (sp.lower[q], sp.upper[q]):
            x = sp.x0.copy()
            x[q] = bound
            points.append(sp.project(x))
    points += [sp.sample(rng) for _ in range(draws)]
    best = -np.inf
    for x in points:
        length = free_length_m(problem.trajectory(i, x))
        if length is not None:
            best = max(best, length)
    return float(best)


def check_reachable(problem: ResolutionProblem, seed: int = 0,
                    draws: int = PROBE_DRAWS) -> None:
    """Raise a ``UserError`` (``--min-free-nm``, with the longest segment found) when an
    unlocked aircraft whose nominal trajectory keeps less than L_min finds no parameter
    vector that keeps L_min (``longest_free_m``). The draws come from their own stream
    (``seed``), apart from phase 1's."""
    need = problem.settings.min_free_length_m
    if need <= 0.0:
        return
    rng = np.random.default_rng([int(seed), 0x5AC])
    short = []
    for i in problem.unlocked:
        nominal = free_length_m(problem.nominal[i])
        if nominal is not None and nominal >= need:
            continue
        best = longest_free_m(problem, i, rng, draws)
        if best < need:
            short.append((problem.ids[i], best))
    if not short:
        return
    worst = min(b for _, b in short)
    said = ", ".join(f"{fid} {float(m_to_nm(max(b, 0.0))):.2f} NM" for fid, b in short)
    hint = (f"give --min-free-nm {np.floor(100 * float(m_to_nm(worst))) / 100:.2f} or less"
            if worst > 0.0 else "give --min-free-nm 0 (the paper's closure)")
    raise UserError(f"--min-free-nm {float(m_to_nm(need)):g}: no plan keeps that free "
                    f"segment; the longest found (nominal, box corners and {draws} draws) "
                    f"is {said}; {hint}, or widen settings.waypoint_box_deg")


__all__ = ["PROBE_DRAWS", "check_reachable", "free_length_m", "longest_free_m"]
