#!/usr/bin/python3
"""Side view of the deposit at the end of a run: where the boulders came to rest along the flume.

  /usr/bin/python3 tests/validation/deposit_profile.py results/flume-1-40 --png deposit.png

Reads the results folder's last boulder and dam snapshots (vtk/*.vtp, Debian's python3-vtk9),
prints the deposit's extent and height per 0.25 m of flume, and draws x (along the bed) against
z (normal to the bed) with the dam's elements. Needs python3-vtk9 and python3-matplotlib.
"""
import argparse
import glob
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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results")
    ap.add_argument("--png", default=None)
    args = ap.parse_args()
    boulders = sorted(glob.glob(f"{args.results}/vtk/boulders_*.vtp"))
    dams = sorted(glob.glob(f"{args.results}/vtk/dam_*.vtp"))
    if not boulders:
        print(f"deposit_profile: no vtk/boulders_*.vtp in {args.results}", file=sys.stderr)
        return 2
    b = read(boulders[-1])
    p = vtk_to_numpy(b.GetPoints().GetData())
    r = vtk_to_numpy(b.GetPointData().GetArray("radius"))
    v = vtk_to_numpy(b.GetPointData().GetArray("velocity"))
    speed = np.linalg.norm(v, axis=1)
    print(f"{boulders[-1]}: {len(p)} boulders, mean speed {speed.mean():.3f} m/s, "
          f"{(speed < 0.05).sum()} slower than 0.05 m/s")
    print("x from [m]  count  top of deposit z [m]")
    for x0 in np.arange(0.0, p[:, 0].max() + 0.25, 0.25):
        sel = (p[:, 0] >= x0) & (p[:, 0] < x0 + 0.25)
        if sel.any():
            print(f"{x0:9.2f}  {sel.sum():5d}  {(p[sel, 2] + r[sel]).max():.3f}")
    fig, ax = plt.subplots(figsize=(12, 3.2), dpi=100)
    # true-size discs (a side view: boulders across the width overlap)
    discs = PatchCollection([plt.Circle((x, z), rad) for x, z, rad in zip(p[:, 0], p[:, 2], r)],
                            cmap="viridis", alpha=0.6)
    discs.set_array(speed)
    discs.set_clim(0, 1)
    ax.add_collection(discs)
    ax.set_xlim(p[:, 0].min() - 0.1, max(p[:, 0].max(), 4.3) + 0.05)
    ax.set_ylim(0, 0.3)

    if dams:
        d = read(dams[-1])
        q = vtk_to_numpy(d.GetPoints().GetData())
        for i in range(d.GetNumberOfCells()):
            ids = d.GetCell(i).GetPointIds()
            if ids.GetNumberOfIds() == 2:
                a, c = q[ids.GetId(0)], q[ids.GetId(1)]
                ax.plot([a[0], c[0]], [a[2], c[2]], color="0.3", lw=1)
    ax.set_xlabel("x along the bed [m]")
    ax.set_ylabel("z normal to the bed [m]")
    ax.set_aspect("equal")
    ax.set_title(f"{args.results.rstrip('/')}: {boulders[-1].rsplit('/', 1)[-1]} "
                 "(colour: speed, 0-1 m/s)")
    fig.tight_layout()
    if args.png:
        fig.savefig(args.png)
        print(f"wrote {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
