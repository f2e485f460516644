"""The results' VTK files read back with Debian's python3-vtk9 on a real short job: appended,
zlib-compressed binary; boulders where the snapshot stream puts them with diameter = 2 radius;
the dam's element data (member, contact force, stresses, utilisation) from the engine; the flume
surface at the flume's dimensions; the world frame (gravity -z: the bed falls by tan(slope) along
x); and `sabodem view` writing a pvpython script that renders a screenshot headless."""
import json
import math
import os
import py_compile
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "python"))
import sabodem_testlib as lib  # noqa: E402
from sabodem_testlib import cli  # noqa: E402

SLOPE_DEG = 11.4  # the default flume.slope_deg
YIELD_PA = 50e6   # the default dam.material.yield_stress_pa


def read_vtp(path):
    import vtk
    errors = []
    r = vtk.vtkXMLPolyDataReader()
    r.AddObserver("ErrorEvent", lambda *a: errors.append(a))
    r.SetFileName(path)
    r.Update()
    if errors or r.GetErrorCode():
        raise AssertionError(f"{path}: VTK could not read it")
    return r.GetOutput()


def array(data, name):
    from vtk.util.numpy_support import vtk_to_numpy
    a = data.GetArray(name)
    if a is None:
        raise AssertionError(f"no array {name}")
    return vtk_to_numpy(a)


def to_world(x, y, z, theta):
    return (math.cos(theta) * x + math.sin(theta) * z, y, -math.sin(theta) * x + math.cos(theta) * z)


class VtkResults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="sabodem-vtk-")
        cls.stubs = os.path.join(cls.tmp, "stubs")
        os.makedirs(cls.stubs)
        lib.generate_stubs(cls.stubs)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def run_job(self, case):
        """Runs the case on a server; returns (results folder, snapshots by index, job)."""
        import grpc
        from sabodem.v1 import service_pb2, service_pb2_grpc
        r = os.path.join(self.tmp, "r")
        os.makedirs(os.path.join(self.tmp, "d"), exist_ok=True)
        with lib.Server(data_dir=os.path.join(self.tmp, "d")) as srv:
            stub = service_pb2_grpc.SimulationStub(grpc.insecure_channel(srv.address))
            spec = service_pb2.CaseSpec(case_json=json.dumps(case).encode())
            job = stub.SubmitCase(service_pb2.SubmitCaseRequest(spec=spec), timeout=60)
            for batch in stub.StreamLoads(service_pb2.StreamLoadsRequest(id=job.id), timeout=120):
                if batch.end_of_stream:
                    self.assertEqual(batch.state, service_pb2.SUCCEEDED)
                    break
            snaps = {}
            for c in stub.StreamSnapshots(service_pb2.StreamSnapshotsRequest(id=job.id, no_follow=True),
                                          timeout=120):
                if c.end_of_stream:
                    break
                s = snaps.setdefault(c.index, service_pb2.SnapshotChunk())
                s.MergeFrom(c)  # chunks of one snapshot concatenate their repeated fields
            job = stub.GetJob(service_pb2.GetJobRequest(id=job.id), timeout=30)
            rc, _, err = cli("fetch", job.id, "--out", r, server=srv.address)
            self.assertEqual(rc, 0, err)
        return r, snaps, job

    def test_binary_files_read_back_with_the_engine_data_in_the_world_frame(self):
        case = lib.small_case(0.3)
        r, snaps, job = self.run_job(case)
        theta = math.radians(SLOPE_DEG)
        self.assertGreater(len(snaps), 3)
        # appended raw binary, zlib blocks, 64-bit headers
        with open(os.path.join(r, "vtk", "boulders_00000.vtp"), "rb") as f:
            data = f.read()
        head = data[:data.index(b"<AppendedData") + 40]
        for tag in (b'format="appended"', b'encoding="raw"', b'header_type="UInt64"',
                    b'compressor="vtkZLibDataCompressor"'):
            self.assertIn(tag, head)
        self.assertNotIn(b'format="ascii"', head)

        members = list(range(len(job.members)))
        hit = False
        for index, snap in sorted(snaps.items()):
            b = read_vtp(os.path.join(r, "vtk", "boulders_%05d.vtp" % index))
            d = read_vtp(os.path.join(r, "vtk", "dam_%05d.vtp" % index))
            # boulders: count, places (the stream in bed coordinates, turned), diameter
            want = [i for i in range(len(snap.ids)) if snap.kinds[i] == 0]
            self.assertEqual(b.GetNumberOfPoints(), len(want))
            pd = b.GetPointData()
            ids = list(array(pd, "id"))
            diameter, radius = array(pd, "diameter"), array(pd, "radius")
            self.assertEqual(list(diameter), [2 * x for x in radius])
            speed, velocity = array(pd, "speed"), array(pd, "velocity")
            for k, i in enumerate(want):
                self.assertEqual(ids[k], snap.ids[i])
                x = to_world(*snap.positions[3 * i:3 * i + 3], theta)
                p = b.GetPoint(k)
                for c in range(3):
                    self.assertAlmostEqual(p[c], x[c], delta=1e-5)
                self.assertAlmostEqual(radius[k], snap.radii[i], delta=1e-7)
                self.assertAlmostEqual(float(speed[k]), float(math.sqrt(sum(velocity[k] ** 2))),
                                       delta=1e-4)
            # dam: element data, by element id against the stream's element fields
            structure = [i for i in range(len(snap.ids)) if snap.kinds[i] == 1]
            self.assertEqual(len(snap.element_members), len(structure))
            self.assertEqual(d.GetNumberOfCells(), len(structure))
            cd = d.GetCellData()
            cell_id = list(array(cd, "id"))
            member, util = array(cd, "member"), array(cd, "utilisation")
            fn, fvec = array(cd, "contact_force_n"), array(cd, "contact_force")
            axial_pa, bending_pa = array(cd, "axial_stress_pa"), array(cd, "bending_stress_pa")
            for a in ("member_kind", "axial_force_n", "bending_moment_nm", "radius"):
                array(cd, a)
            for a in ("radius", "diameter"):
                array(d.GetPointData(), a)
            self.assertEqual(sorted(set(member)), members)  # every member drawn
            self.assertTrue((util >= 0).all())
            self.assertTrue((bending_pa >= 0).all())
            place = {snap.ids[i]: e for e, i in enumerate(structure)}
            for c, eid in enumerate(cell_id):
                e = place[eid]
                self.assertEqual(member[c], snap.element_members[e])
                self.assertAlmostEqual(float(util[c]), snap.element_utilisations[e], delta=1e-6)
                # utilisation = (|N|/A + M/W) / yield
                self.assertAlmostEqual(float(util[c]) * YIELD_PA,
                                       abs(float(axial_pa[c])) + float(bending_pa[c]),
                                       delta=1e-3 * YIELD_PA * max(float(util[c]), 1e-6))
                self.assertAlmostEqual(float(fn[c]), float(math.sqrt(sum(fvec[c] ** 2))),
                                       delta=1e-4 * max(1.0, float(fn[c])))
            if (fn > 0).any():
                hit = True
                self.assertTrue((util > 0).any())
        self.assertTrue(hit, "no boulder ever touched the dam")

        # the flume: bed and walls at the flume's dimensions (turned back into bed coordinates)
        f = read_vtp(os.path.join(r, "vtk", "flume.vtp"))
        self.assertEqual(f.GetNumberOfPolys(), 3)
        bed = []
        xs, ys, zs = [], [], []
        surface = array(f.GetCellData(), "surface")
        for c in range(f.GetNumberOfCells()):
            ids = f.GetCell(c).GetPointIds()
            for k in range(ids.GetNumberOfIds()):
                xw, yw, zw = f.GetPoint(ids.GetId(k))
                x = math.cos(theta) * xw - math.sin(theta) * zw
                z = math.sin(theta) * xw + math.cos(theta) * zw
                xs.append(x), ys.append(yw), zs.append(z)
                if surface[c] == 0:
                    bed.append((xw, zw))
        flume = case["flume"]
        self.assertAlmostEqual(max(xs), flume["length_m"], delta=1e-5)
        self.assertLessEqual(min(xs), 0.0)
        self.assertAlmostEqual(min(ys), -0.15, delta=1e-5)  # the default width 0.30
        self.assertAlmostEqual(max(ys), 0.15, delta=1e-5)
        self.assertAlmostEqual(min(zs), 0.0, delta=1e-5)
        self.assertAlmostEqual(max(zs), flume["wall_height_m"], delta=1e-5)
        # world frame: the bed falls by tan(slope) along x, gravity is -z
        (x0, z0), (x1, z1) = min(bed), max(bed)
        self.assertAlmostEqual((z1 - z0) / (x1 - x0), -math.tan(theta), delta=1e-5)

        # sabodem view: a pvpython script that compiles, and renders headless where ParaView is
        rc, out, err = cli("view", r)
        self.assertEqual(rc, 0, err)
        script = os.path.join(r, "view.py")
        self.assertIn(script, out)
        py_compile.compile(script, doraise=True)
        rc, _, err = cli("view", os.path.join(self.tmp, "nowhere"))
        self.assertEqual(rc, 8, err)  # kNotFound: no snapshots.pvd
        # Debian's ParaView renders through X only (no EGL/OSMesa build): a virtual X server
        pvbatch, xvfb = shutil.which("pvbatch"), shutil.which("xvfb-run")
        has_module = subprocess.run(["/usr/bin/python3", "-c", "import paraview"],
                                    capture_output=True).returncode == 0
        if pvbatch and xvfb and has_module:
            png = os.path.join(self.tmp, "view.png")
            # xvfb-run can hand pvbatch a display before its Xvfb accepts connections on a
            # loaded machine ("bad X server connection", exit 134; seen 2 in 4 runs beside a
            # sanitizer build): the virtual X server's start, not the script, so it is tried again
            for attempt in range(3):
                p = subprocess.run([xvfb, "-a", "-s", "-screen 0 1280x1024x24", pvbatch, script,
                                    "--screenshot", png, "--size", "640x360"],
                                   capture_output=True, text=True, timeout=180)
                if "bad X server connection" not in p.stdout + p.stderr:
                    break
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
            with open(png, "rb") as f:
                head = f.read(24)
            self.assertEqual(head[:8], b"\x89PNG\r\n\x1a\n")
            self.assertEqual(struct.unpack(">II", head[16:24]), (640, 360))
        else:
            print("pvbatch, xvfb-run or python3-paraview missing: view.py only compiled",
                  file=sys.stderr)


if __name__ == "__main__":
    unittest.main()
