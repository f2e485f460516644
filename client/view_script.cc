#include "sabodem/client/view_script.h"

#include <filesystem>

#include "sabodem/server/store/record_log.h"

namespace sabodem::cli {

namespace {

// A Python string literal of `s` (repr-style, so any path survives).
std::string py_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"') out += '\\';
    out += c;
  }
  return out + "\"";
}

// paraview.simple as Debian 12's ParaView 5.11 (python3-paraview) has it. The series is split
// into one .pvd per part (boulders, dam), written to a temporary folder with absolute paths: a
// reader per part keeps the glyph off the dam and the tube off the boulders, where one reader of
// snapshots.pvd would hand both filters a multiblock of both.
constexpr const char* kScript = R"PY(
import argparse
import os
import sys
import tempfile
import xml.etree.ElementTree as ET

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene, GetColorTransferFunction,
                             Glyph, PVDReader, Render, SaveScreenshot, Show, Tube, XMLPolyDataReader)

here = os.path.dirname(os.path.abspath(__file__)) if "__file__" in globals() else RESULTS
args = argparse.ArgumentParser(description="the results folder's VTK series in ParaView")
args.add_argument("--screenshot", help="write this PNG (at --time) instead of leaving a window")
args.add_argument("--time", type=float, help="simulated time to show [s]; default the last")
args.add_argument("--size", default="1280x720", help="screenshot size, WIDTHxHEIGHT")
opts = args.parse_args([a for a in sys.argv[1:] if not a.startswith("--force-offscreen")])

# one series per part: 0 boulders, 1 dam
parts = {}
for ds in ET.parse(os.path.join(here, "snapshots.pvd")).getroot().iter("DataSet"):
    parts.setdefault(ds.get("part"), []).append((ds.get("timestep"), os.path.join(here, ds.get("file"))))
tmp = tempfile.mkdtemp(prefix="sabodem-view-")
def series(part, name):
    path = os.path.join(tmp, name + ".pvd")
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n')
        for t, file in parts.get(part, []):
            f.write('<DataSet timestep="%s" part="0" file="%s"/>\n' % (t, file))
        f.write("</Collection>\n</VTKFile>\n")
    return path

view = GetActiveViewOrCreate("RenderView")
view.OrientationAxesVisibility = 1

# boulders: the glyph's sphere has radius 0.5, so scaled by the diameter it is the boulder
boulders = PVDReader(registrationName="boulders", FileName=series("0", "boulders"))
spheres = Glyph(registrationName="boulder spheres", Input=boulders, GlyphType="Sphere")
spheres.ScaleArray = ["POINTS", "diameter"]
spheres.ScaleFactor = 1.0
spheres.GlyphMode = "All Points"
spheres.OrientationArray = ["POINTS", "No orientation array"]
spheres.GlyphType.ThetaResolution = 16
spheres.GlyphType.PhiResolution = 12
sd = Show(spheres, view)
ColorBy(sd, ("POINTS", "speed"))
sd.SetScalarBarVisibility(view, True)

# dam: each cylinder a tube of its own radius (By Absolute Scalar: the radius is the value),
# coloured by utilisation (stress / yield stress); joints as spheres of their diameter
dam = PVDReader(registrationName="dam", FileName=series("1", "dam"))
tubes = Tube(registrationName="dam members", Input=dam)
tubes.Scalars = ["POINTS", "radius"]
tubes.VaryRadius = "By Absolute Scalar"
tubes.NumberofSides = 16
tubes.Capping = 1
td = Show(tubes, view)
ColorBy(td, ("CELLS", "utilisation"))
lut = GetColorTransferFunction("utilisation")
lut.ApplyPreset("Cool to Warm", True)
td.SetScalarBarVisibility(view, True)
joints = Glyph(registrationName="dam joints", Input=dam, GlyphType="Sphere")
joints.ScaleArray = ["POINTS", "diameter"]
joints.ScaleFactor = 1.0
joints.GlyphMode = "All Points"
joints.OrientationArray = ["POINTS", "No orientation array"]
jd = Show(joints, view)
jd.ColorArrayName = ["POINTS", ""]
jd.DiffuseColor = [0.55, 0.55, 0.55]

# the flume: bed and walls, translucent, so the boulders show through the near wall
flume_path = os.path.join(here, "vtk", "flume.vtp")
if os.path.exists(flume_path):
    flume = XMLPolyDataReader(registrationName="flume", FileName=[flume_path])
    fd = Show(flume, view)
    fd.ColorArrayName = ["POINTS", ""]
    fd.DiffuseColor = [0.6, 0.7, 0.8]
    fd.Opacity = 0.25

scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
times = list(boulders.TimestepValues) if boulders.TimestepValues else [0.0]
scene.AnimationTime = opts.time if opts.time is not None else times[-1]
# colour ranges at the time shown: speeds from the data, utilisation from 0 (1 is yield)
sd.RescaleTransferFunctionToDataRange(False, True)
tubes.UpdatePipeline(scene.AnimationTime)
top = tubes.CellData["utilisation"].GetRange()[1] if "utilisation" in tubes.CellData.keys() else 0
lut.RescaleTransferFunction(0.0, max(top, 1e-6))

# the camera: on the dam, from upstream, above and to the side
dam.UpdatePipeline(scene.AnimationTime)
b = dam.GetDataInformation().GetBounds()
if b[0] > b[1]:  # no dam: the boulders
    boulders.UpdatePipeline(scene.AnimationTime)
    b = boulders.GetDataInformation().GetBounds()
centre = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
size = max(b[1] - b[0], b[3] - b[2], b[5] - b[4], 1e-3)
view.CameraFocalPoint = centre
view.CameraPosition = [centre[0] - 3.0 * size, centre[1] - 2.5 * size, centre[2] + 2.0 * size]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.CameraParallelProjection = 0

if opts.screenshot:
    w, h = (int(x) for x in opts.size.split("x"))
    SaveScreenshot(opts.screenshot, view, ImageResolution=[w, h])
    print("wrote " + opts.screenshot)
else:
    Render(view)
)PY";

}  // namespace

std::string paraview_view_script(const std::string& dir) {
  std::string out =
      "# ParaView script written by `sabodem view`: the results folder's boulders as true-size\n"
      "# spheres, the dam as tubes coloured by utilisation, the flume translucent.\n"
      "#   paraview --script=view.py                (interactive)\n"
      "#   pvbatch view.py --screenshot out.png     (an image, no window; --time T, --size WxH)\n"
      "# Debian: apt-get install paraview python3-paraview\n";
  out += "RESULTS = " + py_string(dir) + "\n";
  out += kScript;
  return out;
}

Result<std::string> write_view_script(const std::string& dir) {
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(dir, ec);
  if (ec) return Error::invalid("DIR", dir + ": " + ec.message());
  if (!std::filesystem::exists(abs / "snapshots.pvd", ec))
    return Error::invalid("DIR", dir +
                                     ": no snapshots.pvd (a results folder of a run with "
                                     "output.snapshot_interval_s > 0)");
  const std::string path = (abs / "view.py").string();
  if (Status st = server::write_file_atomic(path, paraview_view_script(abs.string())); !st)
    return st.error();
  return path;
}

}  // namespace sabodem::cli
