"""End-to-end tests of the sabodem command line with the real binaries: local and remote runs
agree byte for byte, every exit code is reached, watch survives a server restart, the results
folder opens in the tools it is meant for (VTK read back with Debian's python3-vtk9, the plot a
valid image), and the live view renders in a pseudo-terminal and stays plain when piped."""
import csv
import json
import os
import pty
import select
import signal
import struct
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "python"))
import sabodem_testlib as lib  # noqa: E402
from sabodem_testlib import cli  # noqa: E402


def wait_state(server, job, states, timeout=120):
    end = time.time() + timeout
    while time.time() < end:
        rc, out, _ = cli("--output", "json", "status", job, server=server)
        if rc == 0 and json.loads(out).get("state") in states:
            return json.loads(out)
        time.sleep(0.1)
    raise AssertionError(f"{job} never reached {states}")


def wait_samples(server, job, n, timeout=120):
    end = time.time() + timeout
    while time.time() < end:
        rc, out, _ = cli("--output", "json", "status", job, server=server)
        if rc == 0 and int(json.loads(out).get("progress", {}).get("load_samples", 0)) >= n:
            return
        time.sleep(0.1)
    raise AssertionError(f"{job} stored fewer than {n} samples")


class Cli(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="sabodem-e2e-")
        self.case = lib.write_case(self.tmp, lib.small_case(0.3))
        self.long_case = lib.write_case(self.tmp, lib.small_case(30.0), "long.json")

    def test_local_and_remote_runs_give_identical_loads_csv(self):
        rc, out, err = cli("run", self.case, "--out", f"{self.tmp}/local",
                           data_dir=f"{self.tmp}/local-data")
        self.assertEqual(rc, 0, err)
        with lib.Server() as srv:
            rc, out, err = cli("run", self.case, "--out", f"{self.tmp}/remote", server=srv.address)
            self.assertEqual(rc, 0, err)
        for f in ("loads.csv", "members.csv", "summary.json"):
            a = open(f"{self.tmp}/local/{f}", "rb").read()
            b = open(f"{self.tmp}/remote/{f}", "rb").read()
            self.assertEqual(a, b, f)  # summary.json too: it holds no wall time
        self.assertIn("plot loads.png", out)

    def test_every_exit_code(self):
        bad = lib.write_case(self.tmp, {"flow": {"depth_m": -0.1}}, "bad.json")
        self.assertEqual(cli("frobnicate")[0], 2)                                 # usage
        self.assertEqual(cli("validate", self.case, data_dir=f"{self.tmp}/d")[0], 0)
        rc, _, err = cli("validate", bad, data_dir=f"{self.tmp}/d")
        self.assertEqual(rc, 3)                                                   # invalid case
        self.assertIn("flow.depth_m", err)
        self.assertEqual(cli("--server", "127.0.0.1:1", "list")[0], 7)            # unreachable
        self.assertEqual(cli("--server", "127.0.0.1:1", "health")[0], 7)
        # one rate: the dam's frame takes the 2e-4 s step too, 60 times its limit
        unstable = lib.write_case(self.tmp, lib.small_case(
            0.2, numerics={"time_step_s": 2e-4, "allow_above_critical": True,
                           "multi_rate": False}), "unstable.json")
        with lib.Server(extra=["--workers", "1", "--max-queue", "1"]) as srv:
            rc, _, err = cli("run", unstable, "--out", f"{self.tmp}/u", server=srv.address)
            self.assertEqual(rc, 4, err)                                          # job failed
            self.assertIn("at step", err)
            self.assertEqual(cli("status", "job-nope", server=srv.address)[0], 8)  # not found
            rc, running, _ = cli("submit", self.long_case, server=srv.address)
            running = running.strip()
            wait_state(srv.address, running, {"RUNNING"})
            rc, queued, _ = cli("submit", self.long_case, server=srv.address)
            self.assertEqual(rc, 0)
            queued = queued.strip()
            self.assertEqual(cli("submit", self.long_case, server=srv.address)[0], 9)  # busy
            self.assertEqual(cli("cancel", queued, server=srv.address)[0], 0)
            self.assertEqual(cli("watch", queued, server=srv.address)[0], 5)       # cancelled
            # detach: Ctrl-C during watch leaves the job running
            p = subprocess.Popen([lib.SABODEM, "--server", srv.address, "--plain", "watch", running],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            time.sleep(1.5)
            p.send_signal(signal.SIGINT)
            p.wait(timeout=30)
            self.assertEqual(p.returncode, 11)                                     # detached
            self.assertEqual(wait_state(srv.address, running, {"RUNNING"})["state"], "RUNNING")
            cli("cancel", running, server=srv.address)
        token = os.path.join(self.tmp, "token")
        open(token, "w").write("s3cret\n")
        os.chmod(token, 0o600)
        with lib.Server(extra=["--token-file", token]) as srv:
            self.assertEqual(cli("list", server=srv.address)[0], 10)               # unauthenticated
            # the health service is open to probes, token or not
            rc, out, _ = cli("health", server=srv.address)
            self.assertEqual((rc, out.strip()), (0, "SERVING"))
            self.assertEqual(cli("--token-file", token, "list", server=srv.address)[0], 0)

    def test_watch_resumes_after_the_server_restarts(self):
        # 8 s simulated (about 10 s of wall time alone): running well past the kill and restart
        # (~3 s in), short enough that a loaded machine still finishes within the wait
        case = lib.write_case(self.tmp, lib.small_case(8.0), "restart.json")
        srv = lib.Server().start()
        rc, job, _ = cli("submit", case, server=srv.address)
        job = job.strip()
        wait_samples(srv.address, job, 20)
        watch = subprocess.Popen([lib.SABODEM, "--server", srv.address, "--plain", "watch", job],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(1.0)
        srv.stop(signal.SIGKILL)   # the server dies under the watcher ...
        time.sleep(1.0)
        srv.start()                # ... and comes back on the same data
        out, err = watch.communicate(timeout=300)  # slow machines under load: 124 s seen
        # it reconnected, and the job went on from its checkpoint to the end
        self.assertEqual(watch.returncode, 0, err)
        self.assertIn("SUCCEEDED", err)
        rc, status, _ = cli("status", job, server=srv.address)
        self.assertIn("resumed 1 time (1 after a crash)", status)
        srv.stop()

    def test_results_open_in_paraview_and_the_plot_is_an_image(self):
        rc, out, err = cli("run", self.case, "--out", f"{self.tmp}/r", data_dir=f"{self.tmp}/d")
        self.assertEqual(rc, 0, err)
        r = f"{self.tmp}/r"
        with open(f"{r}/loads.png", "rb") as f:
            head = f.read(24)
        self.assertEqual(head[:8], b"\x89PNG\r\n\x1a\n")
        width, height = struct.unpack(">II", head[16:24])
        self.assertEqual((width, height), (1000, 560))
        self.assertIn('width="1000pt" height="560pt"', open(f"{r}/loads.svg").read()[:400])
        probe = subprocess.run(["/usr/bin/python3", "-c", VTK_PROBE, r], capture_output=True,
                               text=True, timeout=120)
        self.assertEqual(probe.returncode, 0, probe.stderr)
        facts = json.loads(probe.stdout)
        self.assertGreater(facts["steps"], 3)
        self.assertEqual(facts["boulder_points"], 30)  # every boulder at t = 0
        for a in ("radius", "velocity", "id"):
            self.assertIn(a, facts["boulder_arrays"])
        self.assertEqual(facts["dam_lines"], 8 * 4 + 2 * 10 * 1)  # cylinders: columns, beams, struts
        self.assertEqual(facts["dam_verts"], 8)  # the joint spheres on the column tops

    def test_live_view_in_a_terminal_and_plain_when_piped(self):
        with lib.Server() as srv:
            rc, job, _ = cli("submit", lib.write_case(self.tmp, lib.small_case(0.6), "mid.json"),
                             server=srv.address)
            job = job.strip()
            pid, fd = pty.fork()
            if pid == 0:
                os.environ["TERM"] = "xterm"
                os.execv(lib.SABODEM, [lib.SABODEM, "--server", srv.address, "watch", job])
            fcntl_winsize(fd, 30, 110)
            data = b""
            # read until the watcher closes the terminal; stopping early would leave it blocked
            # writing to a full pty and waitpid would hang, so on the deadline kill it and fail
            end = time.time() + 300
            closed = False
            while not closed and time.time() < end:
                r, _, _ = select.select([fd], [], [], 0.5)
                if r:
                    try:
                        chunk = os.read(fd, 65536)
                    except OSError:  # EIO: the watcher exited and the terminal closed
                        chunk = b""
                    closed = not chunk
                    data += chunk
            if not closed:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                self.fail("watch in a terminal did not finish within 300 s; it printed:\n"
                          + data.decode("utf-8", "replace")[-2000:])
            _, status = os.waitpid(pid, 0)
            self.assertEqual(os.waitstatus_to_exitcode(status), 0)
            text = data.decode("utf-8", "replace")
            self.assertIn("steps/s", text)
            self.assertIn("SUCCEEDED", text)
            self.assertIn("design load", text)
            self.assertIn("*", text)
            # redrawn in place with only two escape sequences: cursor up n lines, clear line
            import re
            escapes = set(re.findall(r"\x1b\[[0-9;]*[A-Za-z]", text))
            self.assertTrue(escapes)
            for e in escapes:
                self.assertRegex(e, r"^\x1b\[(\d+F|2K)$")
            self.assertNotIn("\ufffd", text)  # no broken bytes
            # piped: plain lines, no escapes
            rc, out, err = cli("watch", job, server=srv.address)
            self.assertEqual(rc, 0)
            self.assertNotIn("\x1b", err + out)
            self.assertIn("SUCCEEDED", err)

    def test_sweep_runs_every_point_and_writes_sweep_csv(self):
        out = os.path.join(self.tmp, "sweep")
        small = lib.write_case(self.tmp, lib.small_case(0.25), "sweep-base.json")
        with lib.Server() as srv:
            rc, text, err = cli("sweep", small, "--vary", "dam.clear_gap_m=0.04:0.06:0.02",
                                "--vary", "seed=1..2", "--dry-run", server=srv.address)
            self.assertEqual(rc, 0, err)
            self.assertIn("4 points", text)
            # a value a field cannot take: the point and the field, exit 3 (invalid case)
            rc, text, err = cli("sweep", small, "--vary", "dam.clear_gap_m=0.05,-0.01",
                                server=srv.address)
            self.assertEqual(rc, 3, err)
            self.assertIn("points[1] (dam.clear_gap_m=-0.01): dam.clear_gap_m", err)
            rc, text, err = cli("sweep", small, "--vary", "seed=1:2", server=srv.address)
            self.assertEqual(rc, 2, err)
            self.assertIn("--vary seed=1:2", err)
            rc, text, err = cli("sweep", small, "--vary", "dam.clear_gap_m=0.04,0.06",
                                "--vary", "seed=1..2", "--out", out, server=srv.address)
            self.assertEqual(rc, 0, err)
            sweep_id = text.split()[1].rstrip(":")
            # cancel takes a sweep's id too; a finished sweep stays as it ended
            rc2, text2, err2 = cli("cancel", sweep_id, server=srv.address)
            self.assertEqual(rc2, 0, err2)
            self.assertIn("SUCCEEDED", text2)
        self.assertIn("4 of 4 points succeeded", text)
        self.assertIn("point 3 (dam.clear_gap_m=0.06 seed=2) SUCCEEDED", err)  # piped: lines
        with open(os.path.join(out, "sweep.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([(r["dam.clear_gap_m"], r["seed"]) for r in rows],
                         [("0.04", "1"), ("0.04", "2"), ("0.06", "1"), ("0.06", "2")])
        for k, r in enumerate(rows):
            self.assertEqual(r["state"], "SUCCEEDED")
            self.assertTrue(os.path.exists(os.path.join(out, "points", f"p{k:02d}", "summary.json")))
            self.assertGreater(float(r["peak_load_n"]), 0.0)

    def test_design_office_example_plots_a_gap_study(self):
        png = os.path.join(self.tmp, "gaps.png")
        with lib.Server() as srv:
            p = subprocess.run(["/usr/bin/python3", os.path.join(lib.SOURCE, "client", "examples",
                                                                 "column_gap_study.py"),
                                "--server", srv.address, "--quick", "--gaps", "0.05", "0.09",
                                "--png", png], capture_output=True, text=True, timeout=600,
                               env={**os.environ, "TMPDIR": self.tmp})
        self.assertEqual(p.returncode, 0, p.stderr)
        # one sweep: every point through its labels, the gap's figures from the sweep's record
        self.assertIn("sweep sweep-", p.stdout)
        self.assertIn("gap 50 mm, seed 1: peak", p.stdout)
        self.assertIn("gap 90 mm, seed 1: peak", p.stdout)
        # the example gives the gap alone: the server fits the columns and says how many
        self.assertIn("dam.columns_per_face = 4: as many as fit", p.stdout)   # 50 mm
        self.assertIn("dam.columns_per_face = 3: as many as fit", p.stdout)   # 90 mm
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def test_tls_and_token_and_the_listening_rule(self):
        cert, key = os.path.join(self.tmp, "cert.pem"), os.path.join(self.tmp, "key.pem")
        subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", key,
                        "-out", cert, "-days", "1", "-subj", "/CN=localhost",
                        "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"],
                       check=True, capture_output=True)
        token = os.path.join(self.tmp, "token")
        open(token, "w").write("t0ken\n")
        os.chmod(token, 0o644)
        # a token others can read is no secret: the server refuses it and says what to do
        p = subprocess.run([lib.SERVER, "--listen", f"127.0.0.1:{lib.free_port()}", "--data-dir",
                            self.tmp, "--token-file", token], capture_output=True, text=True,
                           timeout=30)
        self.assertEqual(p.returncode, 2)
        self.assertIn("chmod 600", p.stderr)
        os.chmod(token, 0o600)
        port = lib.free_port()
        # not loopback, no TLS, no token: the server refuses to start and says what to do
        p = subprocess.run([lib.SERVER, "--listen", f"0.0.0.0:{port}", "--data-dir", self.tmp],
                           capture_output=True, text=True, timeout=30)
        self.assertEqual(p.returncode, 2)
        self.assertIn("--insecure", p.stderr)
        srv = lib.Server(extra=["--tls-cert", cert, "--tls-key", key, "--token-file", token])
        srv.start()
        try:
            rc, out, err = cli("--tls-ca", cert, "--token-file", token, "list", server=f"localhost:{srv.port}")
            self.assertEqual(rc, 0, err)
            rc, _, err = cli("--tls-ca", cert, "list", server=f"localhost:{srv.port}")
            self.assertEqual(rc, 10, err)  # TLS but no token
            rc, _, err = cli("--token-file", token, "list", server=f"localhost:{srv.port}")
            self.assertEqual(rc, 7, err)   # plaintext against a TLS server: no connection
        finally:
            srv.stop()

    def test_json_output_for_scripts(self):
        rc, out, err = cli("--output", "json", "validate", self.case, data_dir=f"{self.tmp}/d")
        self.assertEqual(rc, 0, err)
        v = json.loads(out)
        self.assertTrue(v["valid"])
        self.assertGreater(float(v["estimate"]["time_step_s"]), 0)
        # global options after the subcommand too; 64-bit counts are JSON numbers, not strings
        rc, out, err = cli("validate", self.case, "--output", "json", data_dir=f"{self.tmp}/d")
        self.assertEqual(rc, 0, err)
        v = json.loads(out)
        for key in ("steps", "samples", "boulders", "memory_bytes", "stored_bytes"):
            self.assertIsInstance(v["estimate"][key], int, key)
        self.assertIsInstance(v["normalized"]["seed"], int)
        rc, _, err = cli("run", self.case, "--out", f"{self.tmp}/r", "--plain", data_dir=f"{self.tmp}/d")
        self.assertEqual(rc, 0, err)
        summary = json.load(open(f"{self.tmp}/r/summary.json"))
        for key in ("steps", "inner_steps", "trapped_boulders", "passed_boulders"):
            self.assertIsInstance(summary[key], int, key)
        rc, out, _ = cli("list", "--output", "json", data_dir=f"{self.tmp}/d")
        job = json.loads(out.splitlines()[0])
        self.assertIsInstance(job["progress"]["steps"], int)
        self.assertIsInstance(job["progress"]["load_samples"], int)

    def test_case_schema_accepts_every_shipped_case_and_refuses_broken_ones(self):
        import glob
        import jsonschema
        rc, out, err = cli("schema")
        self.assertEqual(rc, 0, err)
        schema = json.loads(out)
        jsonschema.Draft202012Validator.check_schema(schema)
        validator = jsonschema.Draft202012Validator(schema)
        shipped = sorted(glob.glob(os.path.join(lib.SOURCE, "cases", "*.json")))
        self.assertGreaterEqual(len(shipped), 3)
        for path in shipped + [self.case]:
            with open(path) as f:
                case = json.load(f)
            if "vary" in case:  # a sweep file (cases/gap-sweep.json): every point validated
                rc, out, err = cli("sweep", "--file", path, "--dry-run", data_dir=f"{self.tmp}/d")
                self.assertEqual(rc, 0, path + ": " + err)
                continue
            errors = [e.message for e in validator.iter_errors(case)]
            self.assertEqual(errors, [], path)
            self.assertEqual(cli("validate", path, data_dir=f"{self.tmp}/d")[0], 0, path)
        # broken ones: the schema and the server both refuse each
        broken = {
            "unknown field deep": {"dam": {"material": {"densty_kg_m3": 450}}},
            "unknown top-level": {"boulder": {"count": 10}},
            "wrong type": {"boulders": {"count": "many"}},
            "fraction as a count": {"boulders": {"count": 10.5}},
            "out of range": {"flume": {"slope_deg": 75}},
            "zero width": {"flume": {"width_m": 0}},
            "bad enum": {"dam": {"support": "GLUED"}},
            "boolean as string": {"flow": {"enabled": "yes"}},
            "list of the wrong thing": {"dam": {"beam_levels": ["top"]}},
        }
        for what, case in broken.items():
            self.assertTrue(list(validator.iter_errors(case)), f"schema accepts {what}")
            path = lib.write_case(self.tmp, case, "broken.json")
            self.assertEqual(cli("validate", path, data_dir=f"{self.tmp}/d")[0], 3, what)

    def test_help_topics_completion_and_man_pages(self):
        rc, out, _ = cli("help")
        self.assertEqual(rc, 0)
        for topic in ("exit-codes", "environment", "results", "cases"):
            self.assertIn(topic, out)
        rc, out, _ = cli("help", "exit-codes")
        self.assertEqual(rc, 0)
        self.assertIn("13  not serving", out)
        rc, out, _ = cli("help", "run")                   # a command's own help
        self.assertEqual(rc, 0)
        self.assertIn("--on-interrupt", out)
        rc, _, err = cli("help", "nonsense")
        self.assertEqual(rc, 2)
        self.assertIn("topics: exit-codes", err)
        rc, out, _ = cli("--version")
        self.assertEqual(rc, 0)
        self.assertTrue(out.startswith("sabodem "), out)
        # bash completion: commands, options, topics, by the position on the line
        completion = os.path.join(lib.SOURCE, "client/completion/sabodem.bash")
        def complete(*words):
            script = (f"source {completion}; COMP_WORDS=({' '.join(repr(w) for w in words)}); "
                      f"COMP_CWORD={len(words) - 1}; _sabodem; echo \"${{COMPREPLY[*]}}\"")
            return subprocess.run(["bash", "-c", script], capture_output=True, text=True,
                                  timeout=30).stdout.split()
        self.assertEqual(complete("sabodem", "va"), ["validate"])
        self.assertEqual(complete("sabodem", "--output", "json", "st"), ["status"])
        self.assertEqual(complete("sabodem", "--output", "j"), ["json"])
        self.assertEqual(sorted(complete("sabodem", "help", "e")), ["environment", "exit-codes"])
        self.assertEqual(sorted(complete("sabodem", "run", "--o")),
                         ["--on-interrupt", "--out", "--output"])
        # man pages, from the programs' own help (help2man), with the topics as sections
        man = os.path.join(os.path.dirname(lib.SABODEM), "sabodem.1")
        with open(man) as f:
            page = f.read()
        for section in ('.SH "EXIT STATUS"', ".SH ENVIRONMENT", ".SH FILES"):
            self.assertIn(section, page)
        self.assertIn("validate", page)
        self.assertIn(".TH SABODEM", page)
        with open(os.path.join(os.path.dirname(lib.SABODEM), "sabodem-server.1")) as f:
            server_page = f.read()
        self.assertIn("metrics\\-listen", server_page)


def fcntl_winsize(fd, rows, cols):
    import fcntl
    import termios
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))


VTK_PROBE = r"""
import json, sys, glob, xml.etree.ElementTree as ET
import vtk
r = sys.argv[1]
steps = ET.parse(r + "/snapshots.pvd").getroot().findall(".//DataSet")
def read(path):
    x = vtk.vtkXMLPolyDataReader(); x.SetFileName(path); x.Update(); return x.GetOutput()
b = read(r + "/vtk/boulders_00000.vtp")
d = read(r + "/vtk/dam_00000.vtp")
pd = b.GetPointData()
print(json.dumps({
    "steps": len(steps) // 2,
    "boulder_points": b.GetNumberOfPoints(),
    "boulder_arrays": [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())],
    "dam_lines": d.GetNumberOfLines(),
    "dam_verts": d.GetNumberOfVerts(),
}))
"""

if __name__ == "__main__":
    unittest.main()
