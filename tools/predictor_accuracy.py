"""The predictor against its DOP853 oracle: ``python tools/predictor_accuracy.py``.

Prints, for the J2M test arrivals and every distinct Madrid flight, the end-point
differences (position, time, fuel) between ``predict`` and the solve_ivp DOP853 (rtol
1e-10) replay of the same segment equations (docs/validation.md's table), with the
right-hand-side evaluations and closure passes (fine + coarse) of each prediction. Keyword
arguments
``name=value`` override ``PredictorSettings`` fields (e.g. ``dt_descent_s=4``).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from _accuracy_cases import accuracy_cases  # noqa: E402
from tmacdr.dynamics import segments as sg  # noqa: E402
from tmacdr.dynamics.reference import replay  # noqa: E402
from tmacdr.geodesy import distance  # noqa: E402
from tmacdr.predictor import PredictorSettings, predict  # noqa: E402


def main(argv: list[str]) -> int:
    kw = dict(a.split("=", 1) for a in argv)
    settings = PredictorSettings(**{k: float(v) for k, v in kw.items()})
    print(f"{'flight':40s} {'position m':>10s} {'time s':>9s} {'fuel kg':>9s} "
          f"{'rhs':>6s} {'passes':>8s}")
    for name, intent in accuracy_cases():
        tr = predict(intent, settings)
        ref = replay(tr, intent)
        y, ref_t = ref.y[-1], ref.t[-1]
        e = (float(distance(y[sg.ILAT], y[sg.ILON], tr.lat[-1], tr.lon[-1])),
             abs(ref_t - tr.t[-1]), abs(y[sg.IM] - tr.mass[-1]))
        print(f"{name:40s} {e[0]:10.4f} {e[1]:9.5f} {e[2]:9.5f} "
              f"{tr.info['rhs_evaluations']:6d} {tr.info['passes']:4d}+{tr.info['coarse_passes']}c")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
