#!/usr/bin/python3
"""Design-office example: how does the column gap change the load on the dam?

Submits one design sweep to a sabodem-server (the case with dam.clear_gap_m varied, and seeds
when asked: every gap an ensemble of seeds), streams every point's load history live through
the one WatchSweep stream, and plots them side by side against the design load (matplotlib),
then the trapped fraction and plateau against the relative gap b/d. The same sweep from the
command line: `sabodem sweep cases/flume-1-40-gap-40mm.json --vary dam.clear_gap_m=0.05,0.07,0.09
--vary seed=1..3`, or `sabodem sweep --file cases/gap-sweep.json`. It talks to the
server through the Python package sabodem_client (client/python): run from a checkout, it builds
the package from client/python into a temporary directory first (its gRPC stubs from proto/, with
Debian's protoc and grpc_python_plugin: no installation needed); elsewhere it uses the installed
package. Debian's packages: python3-grpcio, python3-protobuf, python3-matplotlib, and to build the
package protobuf-compiler, protobuf-compiler-grpc and golang-github-gogo-googleapis-dev.

    sabodem-server --listen 127.0.0.1:50051 --data-dir /tmp/sabodem &
    client/examples/column_gap_study.py --server 127.0.0.1:50051 --gaps 0.05 0.07 0.09 \
        --seeds 1 2 3 --png gap-study.png

--quick runs a small, fast variant of the case (a few dozen boulders, 1 s) to try it out.
"""
import argparse
import atexit
import importlib.util
import json
import os
import shutil
import sys
import tempfile
import threading

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))


def load_sabodem_client():
    """sabodem_client built from the checkout's client/python into a temporary directory (its own
    build helper, build_stubs.py), or the installed package when this file is not in a checkout."""
    helper = os.path.join(REPO, "client", "python", "build_stubs.py")
    if os.path.exists(helper):
        sys.dont_write_bytecode = True  # nothing written into the source tree
        spec = importlib.util.spec_from_file_location("sabodem_build_stubs", helper)
        build_stubs = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(build_stubs)
        out = tempfile.mkdtemp(prefix="sabodem-client-")
        atexit.register(shutil.rmtree, out, True)
        build_stubs.build(out)
        sys.path.insert(0, out)
    import sabodem_client
    return sabodem_client


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--server", default=os.environ.get("SABODEM_SERVER", "127.0.0.1:50051"))
    ap.add_argument("--case", default=os.path.join(REPO, "cases", "flume-1-40-gap-40mm.json"))
    ap.add_argument("--gaps", type=float, nargs="+", default=[0.05, 0.07, 0.09],
                    help="clear gaps between columns [m]")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1], help="seeds at every gap")
    ap.add_argument("--png", help="save the final figure here (no window)")
    ap.add_argument("--quick", action="store_true", help="a small, fast variant of the case")
    args = ap.parse_args()

    sabodem_client = load_sabodem_client()
    import matplotlib
    if args.png:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = json.load(open(args.case))
    if args.quick:
        base.update({"flume": {"length_m": 1.4, "wall_height_m": 0.4},
                     "boulders": {"count": 40, "release_distance_m": 0.45, "initial_velocity_mps": 2.0},
                     "flow": {"enabled": False},
                     "output": {"end_time_s": 1.0, "sample_interval_s": 0.005, "snapshot_interval_s": 0}})
        base["dam"] = {"upstream_face_x_m": 1.0, "column_elements": 4, "beam_elements": 1}
    # the gap alone: the server puts as many columns as fit the dam's width at each gap (and
    # says so in the estimate's notes)
    base.setdefault("dam", {}).pop("columns_per_face", None)
    client = sabodem_client.Client(args.server)
    sweep = client.submit_sweep(base, {"dam.clear_gap_m": args.gaps, "seed": args.seeds},
                                name=f"{base.get('name', 'case')} gap study")
    d_max = base.get("boulders", {}).get("diameter_max_m", 0.04)
    def name(p):
        return (f"gap {float(p['labels']['dam.clear_gap_m']) * 1000:.0f} mm, "
                f"seed {p['labels']['seed']}")

    print(f"sweep {sweep.id}: {len(sweep.points)} points")
    for p in sweep.points:
        print(f"{name(p)}: design load {p['estimate']['design_load_n']:.1f} N")
        for note in p["estimate"].get("notes", []):
            if "columns_per_face" in note:
                print(f"  {note}")

    gaps = sorted({float(p["labels"]["dam.clear_gap_m"]) for p in sweep.points})
    series = {p["index"]: ([], []) for p in sweep.points}
    finished = threading.Event()

    def follow():
        # every point's live samples through one stream; a dropped connection resumes each point
        # where it broke off
        try:
            for point, labels, s in sweep.watch():
                t, y = series[point]
                t.append(s.t_s)
                y.append(s.load_cell_n)
        finally:
            finished.set()

    threading.Thread(target=follow, daemon=True).start()
    fig, axes = plt.subplots(1, len(gaps), sharey=True, figsize=(4.5 * len(gaps), 4))
    axes = list(axes) if len(gaps) > 1 else [axes]
    lines = []
    for p in sweep.points:
        gap = float(p["labels"]["dam.clear_gap_m"])
        ax = axes[gaps.index(gap)]
        (line,) = ax.plot([], [], lw=1.0, label=f"seed {p['labels']['seed']}")
        lines.append((line, p["index"], ax))
    for gap, ax in zip(gaps, axes):
        design = next(p["estimate"]["design_load_n"] for p in sweep.points
                      if float(p["labels"]["dam.clear_gap_m"]) == gap)
        ax.axhline(design, color="saddlebrown", ls="--", label="design load (Eq. 24)")
        ax.set_title(f"clear gap {gap * 1000:.0f} mm (b/d {gap / d_max:.2f})")
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("load [N]")
    axes[0].legend(loc="upper left")

    def redraw():
        for line, k, ax in lines:
            line.set_data(*series[k])
            ax.relim()
            ax.autoscale_view()

    while not finished.is_set():
        redraw()
        if args.png:
            finished.wait(0.5)
        else:
            plt.pause(0.5)
    redraw()
    sweep.wait()
    failed = False
    for p in sweep.points:
        s = p.get("summary", {})
        if p["state"] != "SUCCEEDED":
            print(f"{name(p)}: {p['state']} {p.get('error', '')}")
            failed = True
            continue
        # a figure the run did not reach is absent from the summary, with the reason in "absent"
        why = {a["figure"]: a["reason"] for a in s.get("absent", [])}
        plateau = (f"{s['plateau_load_n']:.1f} N" if "plateau_load_n" in s
                   else f"absent ({why.get('plateau_load_n', 'not computed')})")
        trapped = (f"{100 * s['trapped_fraction']:.0f} %" if "trapped_fraction" in s
                   else f"absent ({why.get('trapped_fraction', 'not computed')})")
        print(f"{name(p)}: peak {s['peak_load_n']:.1f} N, plateau {plateau}, "
              f"trapped {trapped} ({s['trapped_boulders']} held, {s['passed_boulders']} passed)")
    fig.tight_layout()
    if args.png:
        fig.savefig(args.png, dpi=100)
        print("figure:", args.png)
    else:
        plt.show()
    client.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
