"""Which error matters (docs/robustness.md): each default error model of ``tmacdr assess``
alone, the others set to 0, on a scenario's boundary answer and on its robust answer.

    python benchmarks/error_importance.py [SCENARIO] [--samples 1000] [--target 0.01]
                                          [--min-free-nm X] [--workers 1] [--dir DIR]
                                          [--json]

solves SCENARIO (default madrid-2) twice into DIR (default a temporary directory):
``solve --out DIR/boundary`` and ``solve --target-plos TARGET --out DIR/robust`` (both
with ``--min-free-nm X`` when given; the robust one's default is 2 NM), then runs
``assess`` on each with one error model at its default and every other at 0 (and once
with all), and prints one markdown row per (plan, error): P(LoS) %, its 95 % interval, and
the least margin's 1st percentile, median and minimum over the samples.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

# each error model's flag and its default (tmacdr.uncertainty.models)
ERRORS = {"entry time": ("--entry-time-sigma", "5"), "mass": ("--mass-sigma", "0.03"),
          "speed tracking": ("--speed-sigma", "0.005"), "wind": ("--wind-sigma", "2.0"),
          "temperature": ("--temperature-sigma", "1.0")}


def _tmacdr(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "tmacdr", *args, "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)


def _assess(plan: Path, only: str | None, samples: int, workers: int, out: Path) -> dict:
    flags: list[str] = []
    for name, (flag, default) in ERRORS.items():
        flags += [flag, default if only in (None, name) else "0"]
    _tmacdr("assess", str(plan), "--samples", str(samples), "--workers", str(workers),
            *flags, "--json", str(out))
    return json.loads(out.read_text())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="madrid-2")
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--target", type=float, default=0.01)
    ap.add_argument("--min-free-nm", type=float, default=None)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--dir", type=Path, default=None)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    root = a.dir or Path(tempfile.mkdtemp(prefix="tmacdr-importance-"))
    plans = {"boundary": root / "boundary", "robust": root / "robust"}
    slack = [] if a.min_free_nm is None else ["--min-free-nm", str(a.min_free_nm)]
    if not plans["boundary"].exists():
        _tmacdr("solve", a.scenario, "--out", str(plans["boundary"]), *slack)
    if not plans["robust"].exists():
        _tmacdr("solve", a.scenario, "--target-plos", str(a.target), "--out",
                str(plans["robust"]), "--workers", str(a.workers), *slack)
    rows = []
    for plan, path in plans.items():
        for only in [*ERRORS, None]:
            d = _assess(path, only, a.samples, a.workers,
                        root / f"{plan}-{(only or 'all').replace(' ', '-')}.json")
            m = d["min_margin"]
            lo, hi = d["p_los_ci95"]

            def pct(x: float | None) -> float | None:
                return None if x is None else 100.0 * x

            rows.append({"plan": plan, "error": only or "all together",
                         "p_los_pct": pct(d["p_los"]), "ci95_pct": [pct(lo), pct(hi)],
                         "margin_p01": m["p01"], "margin_p50": m["p50"],
                         "margin_min": m["min"], "failed": d["failed"]})
    if a.json:
        print(json.dumps({"scenario": a.scenario, "samples": a.samples, "rows": rows},
                         indent=2))
        return
    print(f"{a.scenario}, {a.samples} samples per row (plans in {root})\n")
    print("| plan | error alone | P(LoS) % | 95 % interval | least margin p01 / p50 / min | "
          "not flown |")
    print("|---|---|---:|---|---|---:|")
    def num(x: float | None, fmt: str) -> str:
        # None: no sample was flown (a margin or P(LoS) over none)
        return "-" if x is None else format(x, fmt)

    for r in rows:
        lo, hi = r["ci95_pct"]
        margins = " / ".join(num(r[k], ".3f") for k in ("margin_p01", "margin_p50",
                                                         "margin_min"))
        print(f"| {r['plan']} | {r['error']} | {num(r['p_los_pct'], '.2f')} | "
              f"{num(lo, '.2f')}-{num(hi, '.2f')} | {margins} | {r['failed']} |")


if __name__ == "__main__":
    main()
