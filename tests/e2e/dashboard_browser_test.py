#!/usr/bin/python3
"""The live dashboard in a real browser (issue 15): a sabodem-server with a token and
--http-listen, one job that runs for a while (made long by its size, not by sleeping), and
Debian's headless Chromium loading the page twice a few seconds apart. The page writes what it
drew onto the chart (data-points, data-job, data-state): the curve must have points the first
time and more the second, and the job list must show the job.

  dashboard_browser_test.py                        the test (ctest e2e.dashboard_in_a_browser)
  dashboard_browser_test.py --screenshot FILE.png  also a 1200x800 picture of the page mid-run
                                                   (docs/img/dashboard.png is made this way)

Exit 77 (ctest: skipped) when no Chromium is installed; deploy/install-deps.sh installs it.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import sabodem_testlib as lib  # noqa: E402

SKIP = 77
TOKEN = "browser-test-token-0123456789"


def chromium():
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def browser(exe, profile, url, extra, budget_ms):
    """Chromium headless on url; returns its stdout (the DOM with --dump-dom)."""
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
           "--no-first-run", "--no-default-browser-check", "--hide-scrollbars",
           f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}"] + extra + [url]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        raise AssertionError(f"chromium exited {p.returncode}: {p.stderr[-2000:]}")
    return p.stdout


def chart_attributes(dom):
    """The chart canvas's data-* attributes, as the page left them."""
    m = re.search(r'<canvas[^>]*id="chart"[^>]*>', dom)
    if not m:
        raise AssertionError("no chart canvas in the page:\n" + dom[:3000])
    return dict(re.findall(r'data-([a-z]+)="([^"]*)"', m.group(0)))


def api(port, path):
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}",
                                 headers={"Authorization": "Bearer " + TOKEN})
    with urllib.request.urlopen(req, timeout=10) as r:
        return json.load(r)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--screenshot", help="write a picture of the page mid-run here")
    args = ap.parse_args()
    exe = chromium()
    if not exe:
        print("SKIP: no chromium on PATH (Debian: apt-get install chromium, or "
              "deploy/install-deps.sh)")
        return SKIP

    work = tempfile.mkdtemp(prefix="sabodem-browser-")
    token = os.path.join(work, "token")
    with open(token, "w") as f:
        f.write(TOKEN + "\n")
    os.chmod(token, 0o600)
    data = os.path.join(work, "data")
    os.makedirs(data)
    server = lib.Server(data_dir=data,
                        extra=["--token-file", token, "--http-listen", "127.0.0.1:0"]).start()
    try:
        # the port the server chose, from its log
        port = 0
        for _ in range(200):
            with open(os.path.join(data, "server.log")) as f:
                m = re.search(r"dashboard on http://127\.0\.0\.1:0/ \(port (\d+)\)", f.read())
            if m:
                port = int(m.group(1))
                break
            time.sleep(0.05)
        assert port, "no 'dashboard on' line in " + data + "/server.log"

        # a job that runs for a while on this machine: a crowded flume, a few seconds of flow
        stubs = os.path.join(work, "stubs")
        os.makedirs(stubs)
        lib.generate_stubs(stubs)
        import grpc
        from sabodem.v1 import service_pb2, service_pb2_grpc
        stub = service_pb2_grpc.SimulationStub(grpc.insecure_channel(server.address))
        case = lib.small_case(end_time_s=3.0, boulders=150, name="browser test")
        req = service_pb2.SubmitCaseRequest(request_id="browser-test")
        req.spec.case_json = json.dumps(case).encode()
        job = stub.SubmitCase(req, metadata=[("authorization", "Bearer " + TOKEN)], timeout=30)
        deadline = time.time() + 60
        while True:
            j = next(x for x in api(port, "/api/jobs")["jobs"] if x["id"] == job.id)
            if j["state"] == "RUNNING" and j["load_samples"] > 0:
                break
            assert j["state"] in ("QUEUED", "RUNNING"), j
            assert time.time() < deadline, "the job did not start: " + str(j)
            time.sleep(0.1)

        url = f"http://127.0.0.1:{port}/#token={TOKEN}"
        profile = os.path.join(work, "profile")
        started = time.time()
        first_dom = browser(exe, profile + "1", url, ["--dump-dom"], 3000)
        first = chart_attributes(first_dom)
        time.sleep(3)
        second_dom = browser(exe, profile + "2", url, ["--dump-dom"], 3000)
        second = chart_attributes(second_dom)
        print(f"first load: {first}\nsecond load ({time.time() - started:.1f} s later): {second}")
        still = next(x for x in api(port, "/api/jobs")["jobs"] if x["id"] == job.id)
        print(f"job after the second load: {still['state']}, {still['load_samples']} samples")

        assert first.get("job") == job.id, first
        n1, n2 = int(first.get("points", 0)), int(second.get("points", 0))
        assert n1 > 0, f"the first load drew no points: {first}"
        assert n2 > n1, f"the curve did not grow between the loads: {n1} then {n2}"
        assert still["state"] == "RUNNING", "the job ended before the second load: make it larger"
        # the job list shows the job, with its state
        for dom in (first_dom, second_dom):
            row = re.search(r'<tr[^>]*data-id="' + re.escape(job.id) + r'"[^>]*>(.*?)</tr>', dom,
                            re.S)
            assert row, "the job list has no row for " + job.id
            assert "RUNNING" in row.group(1), row.group(1)
            assert "browser test" in row.group(1), row.group(1)
        # the token left the address bar (the page keeps it in sessionStorage)
        assert TOKEN not in second_dom, "the token is in the page"

        if args.screenshot:
            shot = os.path.abspath(args.screenshot)
            browser(exe, profile + "3", url,
                    [f"--screenshot={shot}", "--window-size=1200,800"], 4000)
            assert os.path.getsize(shot) > 10000, "an empty screenshot"
            print("screenshot:", shot)

        stub.CancelJob(service_pb2.CancelJobRequest(id=job.id),
                       metadata=[("authorization", "Bearer " + TOKEN)], timeout=30)
        print("ok")
        return 0
    finally:
        server.stop()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
