#!/usr/bin/python3
"""The calibration scan behind docs/validation.md.

Runs cases/flume-1-40.json with the two calibration parameters it names changed, one run per
(deposit_drag_factor, rolling_friction) pair (a factor other than 1 turns the case's voidage drag
off: the factor is the model it replaced), through the `sabodem` binary (in-process server,
so exactly the code path of the README's first command), and prints a Markdown table of the
summary figures. Everything else in the case is left as shipped.

  /usr/bin/python3 tests/validation/calibration_scan.py --sabodem build/client/sabodem \
      --out /tmp/scan --threads 1 --seed 2 0.1:0 0.1:0.2 0.1:0.25 0.1:0.3

--supply-duration S feeds the boulders over S seconds instead of the case's 6 s (0: the pile,
released at once, at rest: the model before the fed supply). --set PATH=VALUE sets any field of
the case (a dotted path, VALUE as JSON), e.g. --set numerics.multi_rate=false for the one-rate
scheme, --set numerics.time_step_s=1e-5; repeatable. --seeds 1..5 runs each point once per seed.

Each run takes as long as the shipped case (minutes); runs go one after the other. Standard
library only, so Debian's /usr/bin/python3 runs it without extra packages.
"""
import argparse
import copy
import json
import pathlib
import subprocess
import sys


def main() -> int:
    here = pathlib.Path(__file__).resolve().parents[2]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("points", nargs="+", help="deposit_drag_factor:rolling_friction pairs")
    ap.add_argument("--sabodem", default=str(here / "build/client/sabodem"))
    ap.add_argument("--case", default=str(here / "cases/flume-1-40.json"))
    ap.add_argument("--out", default="/tmp/sabodem-calibration")
    ap.add_argument("--end-time", type=float, default=None, help="override output.end_time_s")
    ap.add_argument("--seed", type=int, default=None, help="override seed (one realisation each)")
    ap.add_argument("--supply-duration", type=float, default=None,
                    help="boulders.supply_duration_s (0: a pile released at once, at rest)")
    ap.add_argument("--threads", type=int, default=None,
                    help="numerics.threads (1 lets two scans share a 2-core machine)")
    ap.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                    help="set a case field, VALUE as JSON (repeatable)")
    ap.add_argument("--seeds", default=None, help="A..B: one run per seed in the range")

    args = ap.parse_args()

    base = json.loads(pathlib.Path(args.case).read_text())
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    overrides = []
    for item in args.set:
        path, _, value = item.partition("=")
        try:
            overrides.append((path.split("."), json.loads(value)))
        except json.JSONDecodeError:
            print(f"calibration_scan: --set {item}: the value is not JSON", file=sys.stderr)
            return 2
    seeds = [args.seed]
    if args.seeds:
        lo, _, hi = args.seeds.partition("..")
        seeds = list(range(int(lo), int(hi) + 1))
    rows = []
    for point, seed in [(p, s) for p in args.points for s in seeds]:
        try:
            f_text, mu_text = point.split(":")
            f, mu = float(f_text), float(mu_text)
        except ValueError:
            print(f"calibration_scan: point '{point}' is not F:MU (e.g. 0.1:0.5)", file=sys.stderr)
            return 2
        case = copy.deepcopy(base)
        case["name"] = f"calibration-f{f:g}-mur{mu:g}"
        if seed is not None:
            case["seed"] = seed
            case["name"] += f"-seed{seed}"
        for path, value in overrides:
            node = case
            for key in path[:-1]:
                node = node.setdefault(key, {})
            node[path[-1]] = value
            case["name"] += f"-{path[-1]}{value}"
        case["flow"]["deposit_drag_factor"] = f
        if f != 1.0:  # a drag factor is the model the voidage drag replaced: not both at once
            case["flow"]["voidage_drag"] = False
        for params in case["contact"].values():
            params["rolling_friction"] = mu
        if args.supply_duration is not None:
            case["boulders"]["supply_duration_s"] = args.supply_duration
            case["name"] += f"-supply{args.supply_duration:g}"
            if args.supply_duration == 0:
                case["boulders"]["initial_velocity_mps"] = 0.0
        if args.threads is not None:
            case.setdefault("numerics", {})["threads"] = args.threads
        if args.end_time is not None:

            case["output"]["end_time_s"] = args.end_time
        case_path = out / f"{case['name']}.json"
        case_path.write_text(json.dumps(case, indent=1))
        result = out / case["name"]
        run = subprocess.run(
            [args.sabodem, "--plain", "--data-dir", str(out / "store"), "run", str(case_path),
             "--out", str(result)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if run.returncode != 0:
            rows.append((f, mu, None, run.stderr.strip().splitlines()[-1:]))
            continue
        summary = json.loads((result / "summary.json").read_text())
        rows.append((f, mu, summary, None))
        print(f"{case['name']}: plateau {summary['plateau_load_n']:.1f} N", file=sys.stderr,
              flush=True)

    print("| deposit drag factor | rolling friction | seed | front (s) | front + 1 s (N) | peak (N) "
          "| peak, 10 Hz (N) | plateau (N) | Eq. 20 | Eq. 21 | Eq. 23 | plateau / design | trapped "
          "| passed | engine (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (f, mu, s, err), (_, seed) in zip(rows, [(p, q) for p in args.points for q in seeds]):
        if s is None:
            print(f"| {f:g} | {mu:g} | {seed} | failed: {' '.join(err)} ||||||||||||")
            continue
        m = s["plateau_by_method_n"]
        print(f"| {f:g} | {mu:g} | {seed} | {s['front_arrival_s']:.2f} "
              f"| {s['load_after_front_n']:.1f} | {s['peak_load_n']:.1f} "
              f"| {s.get('peak_load_cell_filtered_n', float('nan')):.1f} "
              f"| {s['plateau_load_n']:.1f} | {m['eq20']:.1f} | {m['eq21']:.1f} | {m['eq23']:.1f} "
              f"| {s['design_ratio']:.2f} | {s.get('trapped_boulders', '')} "
              f"| {s.get('passed_boulders', '')} | {s.get('wall_s', 0):.0f} |")
    return 0 if all(s is not None for _, _, s, _ in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
