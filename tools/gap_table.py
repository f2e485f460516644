#!/usr/bin/python3
"""The gap study's table (docs/validation.md, "Second validation: trapping against the gap"):
reads a sweep's sweep.csv (sabodem sweep --file cases/gap-sweep.json --out DIR) and prints, for
each clear gap b, the relative gap b/d (d the case's largest boulder), the trapped fraction and
the plateau load over the seeds (mean and sample sd), and the front + 1 s load.

    /usr/bin/python3 tools/gap_table.py DIR/sweep.csv [--d-max 0.04]
"""
import argparse
import csv
import statistics
import sys


def mean_sd(values):
    values = [v for v in values if v is not None]
    if not values:
        return None, None
    return statistics.mean(values), (statistics.stdev(values) if len(values) > 1 else None)


def cell(row, key):
    v = row.get(key, "")
    return float(v) if v not in ("", None) else None


def text(m, sd, fmt):
    if m is None:
        return "absent"
    return (fmt % m) + ("" if sd is None else " +- " + (fmt % sd))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--d-max", type=float, default=0.04, help="the largest boulder's diameter [m]")
    args = ap.parse_args()
    by_gap = {}
    with open(args.csv) as f:
        for row in csv.DictReader(f):
            if row["state"] != "SUCCEEDED":
                print(f"point {row['point']}: {row['state']} {row['error']}", file=sys.stderr)
                continue
            by_gap.setdefault(float(row["dam.clear_gap_m"]), []).append(row)
    print("| b [mm] | b/d | runs | trapped fraction | trapped / passed boulders | plateau [N] | front + 1 s [N] |")
    print("|---|---|---|---|---|---|---|")
    for gap in sorted(by_gap):
        rows = by_gap[gap]
        tf = mean_sd([cell(r, "trapped_fraction") for r in rows])
        pl = mean_sd([cell(r, "plateau_load_n") for r in rows])
        f1 = mean_sd([cell(r, "load_after_front_n") for r in rows])
        held = statistics.mean(int(r["trapped_boulders"]) for r in rows)
        passed = statistics.mean(int(r["passed_boulders"]) for r in rows)
        print(f"| {gap * 1000:.0f} | {gap / args.d_max:.2f} | {len(rows)} | {text(*tf, '%.2f')} | "
              f"{held:.0f} / {passed:.0f} | {text(*pl, '%.1f')} | {text(*f1, '%.1f')} |")


if __name__ == "__main__":
    main()
