#!/usr/bin/python3
"""Design-office example: how does the column gap change the load on the dam?

Submits one case per clear gap to a sabodem-server, streams the load histories of all of them at
once, and plots them live side by side against the design load (matplotlib). It talks to the
server through the Python package sabodem_client (client/python): run from a checkout, it builds
the package from client/python into a temporary directory first (its gRPC stubs from proto/, with
Debian's protoc and grpc_python_plugin: no installation needed); elsewhere it uses the installed
package. Debian's packages: python3-grpcio, python3-protobuf, python3-matplotlib, and to build the
package protobuf-compiler, protobuf-compiler-grpc and golang-github-gogo-googleapis-dev.

    sabodem-server --listen 127.0.0.1:50051 --data-dir /tmp/sabodem &
    client/examples/column_gap_study.py --server 127.0.0.1:50051 --gaps 0.05 0.07 0.09 \
        --png gap-study.png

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
    ap.add_argument("--case", default=os.path.join(REPO, "cases", "flume-1-40.json"))
    ap.add_argument("--gaps", type=float, nargs="+", default=[0.05, 0.07, 0.09],
                    help="clear gaps between columns [m]")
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
    client = sabodem_client.Client(args.server)

    jobs = []
    for gap in args.gaps:
        case = json.loads(json.dumps(base))
        dam = case.setdefault("dam", {})
        # the gap alone: the server puts as many columns as fit the dam's width at this gap
        # (and says so in the estimate's notes)
        dam["clear_gap_m"] = gap
        dam.pop("columns_per_face", None)

        case["name"] = f"{case.get('name', 'case')}-gap-{gap * 1000:.0f}mm"
        job = client.submit(case, request_id=case["name"])
        jobs.append((gap, job))
        print(f"gap {gap * 1000:.0f} mm: job {job.id}, design load {job.estimate['design_load_n']:.1f} N")
        for note in job.estimate["notes"]:
            print(f"  {note}")

    series = {job.id: ([], []) for _, job in jobs}
    done = {job.id: False for _, job in jobs}

    def follow(job):
        # live samples; a dropped connection is resumed where it broke off
        t, y = series[job.id]
        try:
            for s in job.watch():
                t.append(s.t_s)
                y.append(s.load_cell_n)
        finally:
            done[job.id] = True

    threads = [threading.Thread(target=follow, args=(j,), daemon=True) for _, j in jobs]
    for th in threads:
        th.start()

    fig, axes = plt.subplots(1, len(jobs), sharey=True, figsize=(4.5 * len(jobs), 4))
    axes = axes if len(jobs) > 1 else [axes]
    lines = []
    for ax, (gap, job) in zip(axes, jobs):
        (line,) = ax.plot([], [], lw=1.2, label="load cell")
        ax.axhline(job.estimate["design_load_n"], color="saddlebrown", ls="--", label="design load (Eq. 24)")
        ax.set_title(f"clear gap {gap * 1000:.0f} mm")

        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
        lines.append((line, job.id, ax))
    axes[0].set_ylabel("load [N]")
    axes[0].legend(loc="upper left")
    while not all(done.values()):
        for line, jid, ax in lines:
            t, y = series[jid]
            line.set_data(t, y)
            ax.relim()
            ax.autoscale_view()
        if args.png:
            for th in threads:
                th.join(timeout=0.5)
        else:
            plt.pause(0.5)
    for line, jid, ax in lines:
        line.set_data(*series[jid])
        ax.relim()
        ax.autoscale_view()
    failed = False
    for gap, job in jobs:
        try:
            s = job.wait().summary()
        except sabodem_client.SabodemError as e:  # JobFailed, or a job that did not succeed
            print(f"gap {gap * 1000:.0f} mm: {e}")
            failed = True
            continue
        # a figure the run did not reach is absent from the summary, with the reason in "absent"
        why = {a["figure"]: a["reason"] for a in s.get("absent", [])}
        plateau = (f"{s['plateau_load_n']:.1f} N" if "plateau_load_n" in s
                   else f"absent ({why.get('plateau_load_n', 'not computed')})")
        print(f"gap {gap * 1000:.0f} mm: peak {s['peak_load_n']:.1f} N, plateau {plateau}, "
              f"passed {s['passed_boulders']}, trapped {s['trapped_boulders']}")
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
