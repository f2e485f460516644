"""The Python package sabodem_client (client/python) as its users get it: built and installed with
pip (Debian's python3-pip, offline, --no-build-isolation) into a temporary directory, imported
from there, and run against a real sabodem-server on loopback: validate, submit, a live watch,
wait, the loads as a DataFrame, the summary, fetch, cancel, the typed errors, a token, and a
watch that outlives a kill -9 and restart of the server."""
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest
from unittest import mock

sys.path.insert(0, os.path.dirname(__file__))
import sabodem_testlib as lib  # noqa: E402

PACKAGE_SRC = os.path.join(lib.SOURCE, "client", "python")


def tree(root):
    """Every path under root (what a build must not add to the source tree)."""
    out = set()
    for d, dirs, files in os.walk(root):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(d, n), root))
    return out


def wait_for(predicate, timeout, what):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


class PythonPackage(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="sabodem-pypkg-")
        cls.site = os.path.join(cls.tmp, "site")
        before = tree(PACKAGE_SRC)
        t0 = time.time()
        # the user's build: pip with Debian's setuptools (no download), into a directory of its own
        p = subprocess.run(
            [sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps",
             "--no-index", "--no-cache-dir", "--disable-pip-version-check", "--target", cls.site,
             PACKAGE_SRC],
            capture_output=True, text=True, timeout=240)
        if p.returncode != 0:
            raise AssertionError(f"pip install of client/python failed:\n{p.stdout}\n{p.stderr}")
        cls.build_s = time.time() - t0
        cls.added_to_source = tree(PACKAGE_SRC) - before
        sys.path.insert(0, cls.site)
        import sabodem_client
        cls.sc = sabodem_client
        cls.srv = lib.Server().start()
        cls.client = sabodem_client.Client(cls.srv.address)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.srv.stop()

    def test_build_puts_the_stubs_in_the_installed_package_and_nothing_in_the_source(self):
        self.assertEqual(self.added_to_source, set(), "the build wrote into client/python")
        self.assertTrue(self.sc.__file__.startswith(self.site), self.sc.__file__)
        for f in ("sabodem/v1/service_pb2.py", "sabodem/v1/service_pb2_grpc.py",
                  "sabodem/v1/case_pb2.py", "google/rpc/error_details_pb2.py"):
            self.assertTrue(os.path.isfile(os.path.join(self.site, "sabodem_client", "_proto", f)), f)
        self.assertFalse(os.path.exists(os.path.join(PACKAGE_SRC, "sabodem_client", "_proto")))
        dist = [d for d in os.listdir(self.site) if d.endswith(".dist-info")]
        self.assertEqual(dist, ["sabodem_client-0.1.0.dist-info"])
        print(f"\n  pip install --target: {self.build_s:.1f} s", file=sys.stderr)

    def test_validate_a_good_and_a_bad_case(self):
        sc = self.sc
        case = lib.small_case(0.3)
        v = self.client.validate(case)
        self.assertTrue(v.valid, v.violations)
        self.assertTrue(v)
        self.assertEqual(v.violations, [])
        self.assertIsInstance(v.estimate["steps"], int)
        self.assertGreater(v.estimate["steps"], 0)
        self.assertGreater(v.estimate["time_step_s"], 0.0)
        self.assertEqual(v.estimate["boulders"], 30)
        self.assertEqual(v.normalized["boulders"]["count"], 30)
        self.assertIsInstance(v.notes, list)
        # the same case as JSON text and as a path: the same answer
        path = lib.write_case(self.tmp, case, "good.json")
        self.assertEqual(self.client.validate(json.dumps(case)).estimate["steps"], v.estimate["steps"])
        self.assertEqual(self.client.validate(path).estimate["steps"], v.estimate["steps"])

        bad = {"flow": {"depth_m": -0.1}}
        v = self.client.validate(bad)
        self.assertFalse(v.valid)
        self.assertEqual([f for f, _ in v.violations], ["flow.depth_m"])
        self.assertIn("-0.1", v.violations[0].description)
        with self.assertRaises(sc.InvalidCase) as err:
            v.raise_for_violations()
        self.assertEqual(err.exception.violations[0].field, "flow.depth_m")
        # submitting it: INVALID_ARGUMENT, the violations from the google.rpc.BadRequest detail
        with self.assertRaises(sc.InvalidCase) as err:
            self.client.submit(bad)
        self.assertIsInstance(err.exception, sc.SabodemError)
        self.assertEqual(err.exception.code, "INVALID_ARGUMENT")
        self.assertEqual([v.field for v in err.exception.violations], ["flow.depth_m"])
        # JSON that does not parse is a violation of case_json
        v = self.client.validate("{ not json")
        self.assertFalse(v.valid)
        self.assertEqual(v.violations[0].field, "case_json")

    def test_submit_watch_wait_loads_summary_fetch(self):
        sc = self.sc
        case = lib.small_case(0.3)  # the front reaches the dam at about 0.23 s
        job = self.client.submit(case, request_id="pkg-run-1")
        self.assertTrue(job.id.startswith("job-"))
        self.assertIn(job.state, ("QUEUED", "RUNNING"))
        samples, live = [], 0
        for s in job.watch():
            samples.append(s)
            if len(samples) % 25 == 1 and not self.client.job(job.id).state.final:
                live += 1  # this sample came while the job was still running
        n = len(samples)
        self.assertGreater(n, 100)
        self.assertGreaterEqual(live, 2, "no sample arrived before the job ended")
        self.assertEqual([s.seq for s in samples], list(range(n)))
        self.assertTrue(all(b.t_s > a.t_s for a, b in zip(samples, samples[1:])))

        self.assertIs(job.wait(timeout=120), job)
        self.assertEqual(job.state, sc.JobState.SUCCEEDED)
        self.assertEqual(job.progress["load_samples"], n)
        self.assertEqual(job.refresh().state, "SUCCEEDED")

        df = job.loads()
        self.assertEqual(len(df), n)
        self.assertEqual(list(df.columns),
                         ["seq", "t_s", "load_total_n", "load_contact_n", "load_shear_n",
                          "load_cell_n", "structure_contacts", "boulders", "passed_boulders",
                          "kinetic_energy_j", "ensemble_member", "load_cell_filtered_n"])
        self.assertEqual(df["seq"].tolist(), list(range(n)))
        self.assertEqual(df["load_cell_n"].tolist(), [s.load_cell_n for s in samples])
        self.assertEqual(df["t_s"].tolist(), [s.t_s for s in samples])

        summary = job.summary()
        self.assertTrue(summary["front_arrived"])
        self.assertEqual(summary["measured_by"], "load_cell")
        # the peak is the largest measured sample, at its time
        self.assertAlmostEqual(summary["peak_load_n"], df["load_cell_n"].max(), places=9)
        self.assertGreater(summary["peak_load_n"], 10.0)
        self.assertAlmostEqual(summary["peak_time_s"], df["t_s"][df["load_cell_n"].idxmax()], places=9)
        self.assertAlmostEqual(summary["design_load_n"], job.estimate["design_load_n"], places=9)
        self.assertIsInstance(summary["steps"], int)
        self.assertGreater(summary["steps"], 1000)
        self.assertGreater(summary["trapped_boulders"] + summary["passed_boulders"], 0)
        self.assertGreater(summary["wall_s"], 0.0)
        # a 0.3 s run ends before any plateau: the figure is left out and the reason is given
        self.assertNotIn("plateau_load_n", summary)
        why = {a["figure"]: a["reason"] for a in summary["absent"]}
        self.assertIn("before the plateau window", why["plateau_load_n"])

        out = os.path.join(self.tmp, "results")
        paths = job.fetch(out)
        self.assertEqual(sorted(os.path.relpath(p, out) for p in paths), sorted(job.result_files))
        for name in ("loads.csv", "summary.json"):
            self.assertIn(os.path.join(out, name), paths)
        with open(os.path.join(out, "loads.csv")) as f:
            lines = f.read().splitlines()
        self.assertTrue(lines[0].startswith("t_s,load_total_n"), lines[0])
        self.assertEqual(len(lines), n + 1)
        with open(os.path.join(out, "summary.json")) as f:
            stored = json.load(f)
        self.assertEqual(stored, {k: v for k, v in summary.items() if k != "wall_s"})
        self.assertFalse([p for p in os.listdir(out) if p.endswith(".part")])
        # one file by name
        only = job.fetch(os.path.join(self.tmp, "one"), files=["summary.json"])
        self.assertEqual([os.path.basename(p) for p in only], ["summary.json"])

        # idempotent submission, and a request id reused for another case
        self.assertEqual(self.client.submit(case, request_id="pkg-run-1").id, job.id)
        with self.assertRaises(sc.Conflict) as err:
            self.client.submit(lib.small_case(0.25), request_id="pkg-run-1")
        self.assertEqual(err.exception.code, "ALREADY_EXISTS")
        self.assertEqual(err.exception.existing_job, job.id)
        self.assertIn(job.id, [j.id for j in self.client.jobs()])

    def test_a_sweep_streams_every_point_and_names_a_bad_one(self):
        sc = self.sc
        with self.assertRaises(sc.InvalidCase) as err:
            self.client.submit_sweep(lib.small_case(0.2), {"dam.clear_gap_m": [0.05, -0.01]})
        self.assertTrue(any(v.field.startswith("points[1] (dam.clear_gap_m=-0.01)")
                            for v in err.exception.violations), err.exception.violations)
        dry = self.client.submit_sweep(lib.small_case(0.2), {"seed": (1, 3, 1)}, validate_only=True)
        self.assertEqual([p["labels"] for p in dry.points], [{"seed": "1"}, {"seed": "2"}, {"seed": "3"}])
        sweep = self.client.submit_sweep(lib.small_case(0.2), {"seed": [1, 2]}, name="py sweep")
        got = {}
        for point, labels, sample in sweep.watch():
            got.setdefault(point, []).append(sample.seq)
            self.assertEqual(labels, {"seed": str(point + 1)})
        self.assertEqual(sweep.state, sc.JobState.SUCCEEDED)
        for p in sweep.wait().points:
            self.assertEqual(got[p["index"]], list(range(sweep.job(p["index"]).progress["load_samples"])))
            self.assertIn("peak_load_n", p["summary"])

    def test_cancel_a_long_job(self):
        sc = self.sc
        job = self.client.submit(lib.small_case(30.0))
        wait_for(lambda: job.refresh().progress.get("load_samples", 0) >= 5, 120, "samples")
        self.assertEqual(job.state, "RUNNING")
        job.cancel()
        t0 = time.time()
        job.wait(timeout=60)
        self.assertEqual(job.state, sc.JobState.CANCELLED)
        self.assertLess(time.time() - t0, 30)
        stored = job.progress["load_samples"]
        self.assertGreaterEqual(stored, 5)
        self.assertLess(job.progress["sim_time_s"], 30.0)
        # a watch of an ended job gives what it stored and ends
        self.assertEqual([s.seq for s in job.watch()], list(range(stored)))
        self.assertEqual(len(job.loads()), stored)
        with self.assertRaises(sc.Conflict):
            job.summary()
        with self.assertRaises(sc.Conflict) as err:
            job.fetch(os.path.join(self.tmp, "cancelled"))
        self.assertEqual(err.exception.code, "FAILED_PRECONDITION")

    def test_unknown_job_is_not_found_and_a_dead_address_unreachable(self):
        sc = self.sc
        with self.assertRaises(sc.NotFound) as err:
            self.client.job("job-0-none")
        self.assertEqual(err.exception.code, "NOT_FOUND")
        with sc.Client(f"127.0.0.1:{lib.free_port()}", connect_s=1.0) as dead:
            t0 = time.time()
            with self.assertRaises(sc.Unreachable):
                dead.validate(lib.small_case())
            self.assertLess(time.time() - t0, 15)

    def test_token(self):
        sc = self.sc
        token = os.path.join(self.tmp, "token")
        with open(token, "w") as f:
            f.write("s3cret-t0ken\n")
        os.chmod(token, 0o600)
        with lib.Server(extra=["--token-file", token]) as srv:
            env = {k: v for k, v in os.environ.items() if k != "SABODEM_TOKEN"}
            with mock.patch.dict(os.environ, env, clear=True):
                for kw in ({}, {"token": "wrong"}):
                    with sc.Client(srv.address, **kw) as c:
                        with self.assertRaises(sc.Unauthenticated) as err:
                            c.validate(lib.small_case())
                        self.assertEqual(err.exception.code, "UNAUTHENTICATED")
                with sc.Client(srv.address, token_file=token) as c:
                    self.assertTrue(c.validate(lib.small_case()).valid)
                    job = c.submit(lib.small_case(0.05))
                    n = sum(1 for _ in job.watch())  # the streams carry the token too
                    self.assertEqual(job.wait(timeout=120).state, "SUCCEEDED")
                    self.assertEqual(n, job.progress["load_samples"])
                    self.assertGreater(n, 10)
                with sc.Client(srv.address) as c:  # a stream without it
                    with self.assertRaises(sc.Unauthenticated):
                        list(c._load_batches(job.id, 0, False, follow=True))
            with mock.patch.dict(os.environ, {"SABODEM_TOKEN": "s3cret-t0ken",
                                              "SABODEM_SERVER": srv.address}):
                with sc.Client() as c:  # both from the environment, as the CLI reads them
                    self.assertEqual(c.server, srv.address)
                    self.assertEqual(c.job(job.id).state, "SUCCEEDED")

    def test_watch_resumes_after_the_server_is_killed_and_restarted(self):
        srv = lib.Server().start()
        try:
            client = self.sc.Client(srv.address)
            # 0.6 s of simulated time (several seconds of wall time): running well past the kill (after
            # 20 samples, ~0.05 s) and the restart; there is no checkpoint yet (every 1 s), so
            # the job runs again from its start (service.proto, ResumeJob)
            job = client.submit(lib.small_case(0.6))
            seqs, errors = [], []

            def follow():
                try:
                    for s in job.watch():
                        seqs.append(s.seq)
                except Exception as e:  # noqa: BLE001 (reported below)
                    errors.append(e)

            th = threading.Thread(target=follow, daemon=True)
            th.start()
            wait_for(lambda: len(seqs) >= 20, 120, "20 samples")
            srv.stop(signal.SIGKILL)  # the server dies under the watcher ...
            at_kill = len(seqs)
            time.sleep(1.0)
            srv.start()               # ... and comes back on the same data
            th.join(timeout=150)
            self.assertFalse(th.is_alive(), "watch did not end")
            self.assertEqual(errors, [])
            done = job.wait(timeout=60)
            self.assertEqual(done.state, "SUCCEEDED")
            self.assertGreaterEqual(done.record.crashes, 1)
            # every sample exactly once, in order, across the break
            self.assertGreater(len(seqs), at_kill)
            self.assertEqual(seqs, list(range(done.progress["load_samples"])))
            client.close()
        finally:
            srv.stop()


if __name__ == "__main__":
    unittest.main(verbosity=2)
