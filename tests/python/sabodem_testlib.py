"""Shared helpers of the Python tests: paths from the environment CTest sets, a sabodem-server
process on a free loopback port, stubs generated from proto/ at test time, small cases."""
import json
import os
import socket
import subprocess
import sys
import tempfile
import time

SABODEM = os.environ.get("SABODEM_BIN", "sabodem")
SERVER = os.environ.get("SABODEM_SERVER_BIN", "sabodem-server")
SOURCE = os.environ.get("SABODEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def small_case(end_time_s=0.3, boulders=30, **extra):
    case = {
        "name": "small", "seed": 3,
        "flume": {"length_m": 1.4, "wall_height_m": 0.4},
        "dam": {"upstream_face_x_m": 1.0, "column_elements": 4, "beam_elements": 1},
        "boulders": {"count": boulders, "release_distance_m": 0.4, "initial_velocity_mps": 2.0},
        "flow": {"enabled": False},
        "output": {"end_time_s": end_time_s, "sample_interval_s": 0.002, "snapshot_interval_s": 0.05},
    }
    for k, v in extra.items():
        case.setdefault(k, {}).update(v) if isinstance(v, dict) else case.__setitem__(k, v)
    return case


def write_case(directory, case, name="case.json"):
    path = os.path.join(directory, name)
    with open(path, "w") as f:
        json.dump(case, f)
    return path


class Server:
    """A sabodem-server on loopback with its own data directory."""

    def __init__(self, data_dir=None, extra=()):
        self.data_dir = data_dir or tempfile.mkdtemp(prefix="sabodem-py-")
        self.port = free_port()
        self.extra = list(extra)
        self.proc = None

    @property
    def address(self):
        return f"127.0.0.1:{self.port}"

    def start(self):
        self.log = open(os.path.join(self.data_dir, "server.log"), "ab")
        self.proc = subprocess.Popen(
            [SERVER, "--listen", self.address, "--data-dir", self.data_dir] + self.extra,
            stdout=self.log, stderr=self.log)
        deadline = time.time() + 20
        while time.time() < deadline:
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=0.2):
                    return self
            except OSError:
                time.sleep(0.05)
        raise RuntimeError("sabodem-server did not start; see " + self.data_dir + "/server.log")

    def stop(self, sig=None):
        if self.proc and self.proc.poll() is None:
            if sig is None:
                self.proc.terminate()
            else:
                self.proc.send_signal(sig)
            self.proc.wait(timeout=30)
        self.proc = None
        if getattr(self, "log", None):
            self.log.close()
            self.log = None

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


def cli(*args, server=None, env=None, timeout=300, data_dir=None, input=None):
    """Runs sabodem; returns (exit code, stdout, stderr)."""
    cmd = [SABODEM]
    if server:
        cmd += ["--server", server]
    if data_dir:
        cmd += ["--data-dir", data_dir]
    cmd += list(args)
    e = dict(os.environ)
    e.pop("SABODEM_SERVER", None)
    e.pop("SABODEM_TOKEN", None)
    if env:
        e.update(env)
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=e, input=input)
    return p.returncode, p.stdout, p.stderr


def generate_stubs(out_dir):
    """Python stubs from proto/, with Debian's protoc and grpc_python_plugin (no pip needed)."""
    proto = os.path.join(SOURCE, "proto")
    subprocess.run(["protoc", f"--proto_path={proto}", f"--python_out={out_dir}",
                    f"--grpc_out={out_dir}", "--plugin=protoc-gen-grpc=/usr/bin/grpc_python_plugin",
                    "sabodem/v1/case.proto", "sabodem/v1/service.proto"], check=True)
    for d in (os.path.join(out_dir, "sabodem"), os.path.join(out_dir, "sabodem", "v1")):
        open(os.path.join(d, "__init__.py"), "a").close()
    if out_dir not in sys.path:
        sys.path.insert(0, out_dir)
