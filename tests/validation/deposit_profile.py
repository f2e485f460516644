#!/usr/bin/python3
r"""Side view of the deposit at the end of a run: where the boulders came to rest along the flume.

  /usr/bin/python3 tests/validation/deposit_profile.py results/flume-1-40 [more results ...] \
      --png deposit.png [--time 7.9]

Reads each results folder's boulder and dam snapshots (vtk/*.vtp, Debian's python3-vtk9) at the
last snapshot, or the first at or after --time, turns them into the bed's frame (the files are in
the world frame unless output.vtk_frame says BED; case.json gives the slope), prints the deposit's
extent and height normal to the bed per 0.25 m of flume and its height at the dam's face (the
experiment fills the dam's 0.26 m), and draws x along the bed against z normal to it with the
dam's elements, one panel per folder. Needs python3-vtk9 and python3-matplotlib.
"""
import argparse
import glob
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
import numpy as np  # noqa: E402
import vtk  # noqa: E402
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def read(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def snapshot(paths, time):
    """The last snapshot, or the first one at or after `time` (snapshots.pvd gives the times)."""
    if time is None or not paths:
        return paths[-1] if paths else None
    folder = paths[0].rsplit("/vtk/", 1)[0]
    try:
        import xml.etree.ElementTree as ET
        sets = ET.parse(f"{folder}/snapshots.pvd").getroot().iter("DataSet")
        times = {d.get("file").rsplit("/", 1)[-1]: float(d.get("timestep")) for d in sets}
    except (OSError, ValueError):
        return paths[-1]
    later = [p for p in paths if times.get(p.rsplit("/", 1)[-1], -1.0) >= time]
    return later[0] if later else paths[-1]


def to_bed(points, case):
    """World-frame points back to the bed's frame: x along the bed, z normal to it."""
    if case.get("output", {}).get("vtk_frame", "WORLD") == "BED":
        return points
    th = np.radians(case.get("flume", {}).get("slope_deg", 0.0))
    c, s = np.cos(th), np.sin(th)
    out = points.copy()
    out[:, 0] = c * points[:, 0] - s * points[:, 2]
    out[:, 2] = s * points[:, 0] + c * points[:, 2]
    return out


def profile(folder, time, ax, after_front=None):
    boulders = sorted(glob.glob(f"{folder}/vtk/boulders_*.vtp"))
    dams = sorted(glob.glob(f"{folder}/vtk/dam_*.vtp"))
    if not boulders:
        print(f"deposit_profile: no vtk/boulders_*.vtp in {folder}", file=sys.stderr)
        return False
    try:
        case = json.loads(open(f"{folder}/case.json").read())
    except (OSError, ValueError):
        case = {}
    if after_front is not None:  # t0 + after_front, t0 the front's arrival (summary.json)
        try:
            time = json.loads(open(f"{folder}/summary.json").read())["front_arrival_s"] + after_front
        except (OSError, ValueError, KeyError):
            print(f"deposit_profile: no front arrival in {folder}/summary.json", file=sys.stderr)
            return False
    path = snapshot(boulders, time)
    b = read(path)
    p = to_bed(vtk_to_numpy(b.GetPoints().GetData()).astype(float), case)
    r = vtk_to_numpy(b.GetPointData().GetArray("radius"))
    v = vtk_to_numpy(b.GetPointData().GetArray("velocity"))
    speed = np.linalg.norm(v, axis=1)
    face = case.get("dam", {}).get("upstream_face_x_m")
    print(f"{path}: {len(p)} boulders, mean speed {speed.mean():.3f} m/s, "
          f"{(speed < 0.05).sum()} slower than 0.05 m/s")
    print("x from [m]  count  top of deposit, normal to the bed [m]")
    for x0 in np.arange(0.0, p[:, 0].max() + 0.25, 0.25):
        sel = (p[:, 0] >= x0) & (p[:, 0] < x0 + 0.25)
        if sel.any():
            print(f"{x0:9.2f}  {sel.sum():5d}  {(p[sel, 2] + r[sel]).max():.3f}")
    if face is not None:
        sel = (p[:, 0] >= face - 0.1) & (p[:, 0] < face)
        top = (p[sel, 2] + r[sel]).max() if sel.any() else 0.0
        # the deposit's upstream end: the first 0.1 m bin, going upstream from the dam, with
        # fewer than 5 boulders at rest
        rest = speed < 0.05
        tail = face
        while ((p[:, 0] >= tail - 0.1) & (p[:, 0] < tail) & rest).sum() >= 5:
            tail -= 0.1
        print(f"at the dam's face (the last 0.1 m before x = {face} m): top {top:.3f} m; "
              f"deposit from x = {tail:.2f} m ({face - tail:.1f} m long)")
    # true-size discs (a side view: boulders across the width overlap)
    discs = PatchCollection([plt.Circle((x, z), rad) for x, z, rad in zip(p[:, 0], p[:, 2], r)],
                            cmap="viridis", alpha=0.6)
    discs.set_array(speed)
    discs.set_clim(0, 1)
    ax.add_collection(discs)
    ax.set_xlim(min(p[:, 0].min() - 0.1, 1.4), max(p[:, 0].max(), 4.3) + 0.05)
    ax.set_ylim(0, 0.3)
    if dams:
        d = read(snapshot(dams, time))
        q = to_bed(vtk_to_numpy(d.GetPoints().GetData()).astype(float), case)
        for i in range(d.GetNumberOfCells()):
            ids = d.GetCell(i).GetPointIds()
            if ids.GetNumberOfIds() == 2:
                a, c = q[ids.GetId(0)], q[ids.GetId(1)]
                ax.plot([a[0], c[0]], [a[2], c[2]], color="0.3", lw=1)
    ax.set_ylabel("z normal to the bed [m]")
    ax.set_aspect("equal")
    ax.set_title(f"{folder.rstrip('/').rsplit('/', 1)[-1]}: {path.rsplit('/', 1)[-1]} "
                 "(colour: speed, 0-1 m/s)", fontsize=9)
    return True


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="+")
    ap.add_argument("--png", default=None)
    ap.add_argument("--time", type=float, default=None, help="the first snapshot at or after it")
    ap.add_argument("--after-front", type=float, default=None,
                    help="the snapshot this long after the front's arrival (6: the paper's t0 + 6 s)")
    args = ap.parse_args()
    fig, axes = plt.subplots(len(args.results), 1, figsize=(12, 2.6 * len(args.results)),
                             dpi=100, squeeze=False)
    ok = all([profile(f, args.time, ax, args.after_front)
              for f, ax in zip(args.results, axes[:, 0])])
    axes[-1, 0].set_xlabel("x along the bed [m]")
    fig.tight_layout()
    if args.png:
        fig.savefig(args.png)
        print(f"wrote {args.png}")
    return 0 if ok else 2


if __name__ == "__main__":
    sys.exit(main())
