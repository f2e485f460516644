"""sabodem_client: a Python client of the sabodem simulation service (sabodem.v1.Simulation).

    from sabodem_client import Client

    with Client("127.0.0.1:50051") as c:
        job = c.submit("cases/demo-dam.json")
        for s in job.watch():                  # live load samples
            print(s.seq, s.t_s, s.load_cell_n)
        job.wait()
        df = job.loads()                       # pandas DataFrame
        print(job.summary()["peak_load_n"])
        job.fetch("results/demo")              # loads.csv, summary.json, vtk/, ...

client/python/README.md has the API and the errors; docs/api.md the service itself.
"""
try:
    from ._proto.sabodem.v1 import case_pb2, service_pb2, service_pb2_grpc  # noqa: F401
except ImportError as e:  # imported from the source tree, where the stubs are never built
    raise ImportError(
        "sabodem_client's gRPC stubs are not built (they are made from proto/ at build time): "
        "install the package (pip install --no-build-isolation ./client/python) or build it "
        "with `python3 client/python/build_stubs.py --out DIR` and put DIR on sys.path") from e

from .client import (LOAD_COLUMNS, Client, Job, JobState, LoadSample, MemberSample,  # noqa: E402
                     Sweep, Validation, to_dict)
from .errors import (Busy, Conflict, InvalidCase, JobFailed, NotFound, SabodemError,  # noqa: E402
                     Unauthenticated, Unreachable, Violation, WaitTimeout)

__version__ = "0.1.0"

__all__ = [
    "Client", "Job", "JobState", "LoadSample", "MemberSample", "Sweep", "Validation", "Violation",
    "LOAD_COLUMNS", "to_dict",
    "SabodemError", "InvalidCase", "NotFound", "Busy", "Unauthenticated", "Unreachable",
    "Conflict", "JobFailed", "WaitTimeout",
    "case_pb2", "service_pb2", "service_pb2_grpc",
]
