#!/usr/bin/python3
"""Rows of docs/validation.md's table of readings: one row per set of calibration_scan.py runs.

  /usr/bin/python3 tests/validation/readings_table.py base=/tmp/f3/base turb=/tmp/f3/turb_cd ...

Each NAME=DIR[,DIR...] is one or more calibration_scan.py --out directories (their runs, one per
seed, pooled); the first set is the baseline the others are compared with. Per set: the load-cell plateau (front + 3..5 s) mean
and sample sd over the seeds, its change against the baseline, the same load two seconds later
(front + 5..7 s: does it hold, or rise with the supply?), the load 1 s after the front, the
filtered (10 Hz) peak, the front's arrival and the trapped / passed boulders. The front is the
first sample with a boulder on the dam, as the engine's summary has it. Standard library only.
"""
import csv
import json
import pathlib
import statistics
import sys


def later_window(run: pathlib.Path, s: dict, a: float, b: float) -> float:
    # the channel the plateau is measured by: the load cell of a hung dam, Eq. 23 (the base
    # reaction) of a fixed one
    column = "load_cell_n" if s["measured_by"] == "load_cell" else "load_total_n"
    front = s["front_arrival_s"]
    with open(run / "loads.csv") as f:
        v = [float(r[column]) for r in csv.DictReader(f) if front + a <= float(r["t_s"]) <= front + b]
    return sum(v) / len(v) if v else float("nan")


def band(values):
    values = [v for v in values if v is not None]
    if not values:
        return float("nan"), float("nan")
    m = statistics.fmean(values)
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return m, sd


def main() -> int:
    sets = []
    for arg in sys.argv[1:]:
        name, _, dirs = arg.partition("=")
        runs = sorted(p.parent for d in dirs.split(",") for p in pathlib.Path(d).glob("*/summary.json"))
        if not runs:
            print(f"readings_table: no runs in {d}", file=sys.stderr)
            return 2
        sets.append((name, runs))
    if not sets:
        print(__doc__, file=sys.stderr)
        return 2
    print("| set | seeds | plateau (N) | change | front + 5..7 s (N) | front + 1 s (N) "
          "| peak, 10 Hz (N) | front (s) | trapped / passed |")
    print("|---|---|---|---|---|---|---|---|---|")
    base_mean = None
    for name, runs in sets:
        s = [json.loads((r / "summary.json").read_text()) for r in runs]
        plateau = band([x["plateau_load_n"] for x in s])
        later = band([later_window(r, x, 5.0, 7.0) for r, x in zip(runs, s)])
        after = band([x["load_after_front_n"] for x in s])
        peak = band([x.get("peak_load_cell_filtered_n") for x in s])  # none without a load cell
        front = band([x["front_arrival_s"] for x in s])
        trapped = statistics.fmean([x["trapped_boulders"] for x in s])
        passed = statistics.fmean([x["passed_boulders"] for x in s])
        if base_mean is None:
            base_mean = plateau[0]
        change = f"{100.0 * (plateau[0] / base_mean - 1.0):+.0f} %"
        print(f"| {name} | {len(s)} | {plateau[0]:.1f} +- {plateau[1]:.1f} | {change} "
              f"| {later[0]:.1f} +- {later[1]:.1f} | {after[0]:.1f} +- {after[1]:.1f} "
              f"| {peak[0]:.1f} | {front[0]:.2f} | {trapped:.0f} / {passed:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
