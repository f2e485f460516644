#!/usr/bin/python3
"""Design-office example: how does the column gap change the load on the dam?

Submits one case per clear gap to a sabodem-server, streams the load histories of all of them at
once, and plots them live side by side against the design load (matplotlib). Uses only Debian's
packages: python3-grpcio, python3-protobuf, python3-matplotlib, and protoc with grpc_python_plugin
(protobuf-compiler-grpc) to make the stubs from proto/ the first time it runs.

    sabodem-server --listen 127.0.0.1:50051 --data-dir /tmp/sabodem &
    client/examples/column_gap_study.py --server 127.0.0.1:50051 --gaps 0.05 0.07 0.09 \
        --png gap-study.png

--quick runs a small, fast variant of the case (a few dozen boulders, 1 s) to try it out.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))


def stubs():
    out = os.path.join(tempfile.gettempdir(), "sabodem-py-stubs")
    if not os.path.exists(os.path.join(out, "sabodem", "v1", "service_pb2_grpc.py")):
        os.makedirs(out, exist_ok=True)
        subprocess.run(["protoc", f"--proto_path={REPO}/proto", f"--python_out={out}",
                        f"--grpc_out={out}", "--plugin=protoc-gen-grpc=/usr/bin/grpc_python_plugin",
                        "sabodem/v1/case.proto", "sabodem/v1/service.proto"], check=True)
        for d in ("sabodem", os.path.join("sabodem", "v1")):
            open(os.path.join(out, d, "__init__.py"), "a").close()
    sys.path.insert(0, out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--server", default=os.environ.get("SABODEM_SERVER", "127.0.0.1:50051"))
    ap.add_argument("--case", default=os.path.join(REPO, "cases", "flume-1-40.json"))
    ap.add_argument("--gaps", type=float, nargs="+", default=[0.05, 0.07, 0.09],
                    help="clear gaps between columns [m]")
    ap.add_argument("--png", help="save the final figure here (no window)")
    ap.add_argument("--quick", action="store_true", help="a small, fast variant of the case")
    args = ap.parse_args()

    stubs()
    import grpc
    from sabodem.v1 import service_pb2, service_pb2_grpc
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
    stub = service_pb2_grpc.SimulationStub(grpc.insecure_channel(args.server))

    jobs = []
    for gap in args.gaps:
        case = json.loads(json.dumps(base))
        dam = case.setdefault("dam", {})
        # the gap alone: the server puts as many columns as fit the dam's width at this gap
        # (and says so in the estimate's notes)
        dam["clear_gap_m"] = gap
        dam.pop("columns_per_face", None)

        case["name"] = f"{case.get('name', 'case')}-gap-{gap * 1000:.0f}mm"
        spec = service_pb2.CaseSpec(case_json=json.dumps(case).encode())
        job = stub.SubmitCase(service_pb2.SubmitCaseRequest(request_id=case["name"], spec=spec))
        jobs.append((gap, job))
        print(f"gap {gap * 1000:.0f} mm: job {job.id}, design load {job.estimate.design_load_n:.1f} N")
        for note in job.estimate.notes:
            print(f"  {note}")

    series = {job.id: ([], []) for _, job in jobs}
    done = {job.id: False for _, job in jobs}

    def follow(job_id):
        for batch in stub.StreamLoads(service_pb2.StreamLoadsRequest(id=job_id)):
            t, y = series[job_id]
            for s in batch.samples:
                t.append(s.t_s)
                y.append(s.load_cell_n)
            if batch.end_of_stream:
                break
        done[job_id] = True

    threads = [threading.Thread(target=follow, args=(j.id,), daemon=True) for _, j in jobs]
    for th in threads:
        th.start()

    fig, axes = plt.subplots(1, len(jobs), sharey=True, figsize=(4.5 * len(jobs), 4))
    axes = axes if len(jobs) > 1 else [axes]
    lines = []
    for ax, (gap, job) in zip(axes, jobs):
        (line,) = ax.plot([], [], lw=1.2, label="load cell")
        ax.axhline(job.estimate.design_load_n, color="saddlebrown", ls="--", label="design load (Eq. 24)")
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
    for gap, job in jobs:
        s = stub.GetJob(service_pb2.GetJobRequest(id=job.id)).summary
        print(f"gap {gap * 1000:.0f} mm: peak {s.peak_load_n:.1f} N, plateau {s.plateau_load_n:.1f} N, "
              f"passed {s.passed_boulders}, trapped {s.trapped_boulders}")
    fig.tight_layout()
    if args.png:
        fig.savefig(args.png, dpi=100)
        print("figure:", args.png)
    else:
        plt.show()


if __name__ == "__main__":
    main()
