"""Typed errors: one class per kind of failure a caller handles differently.

Every error of a call to the server is a :class:`SabodemError`; the subclass says which gRPC
status it came from. The server's machine-readable details (the ``grpc-status-details-bin``
trailer: a ``google.rpc.Status`` with ``BadRequest``, ``QuotaFailure`` or ``ResourceInfo``
details, docs/api.md "Errors") are unpacked into attributes.
"""
from __future__ import annotations

from typing import List, NamedTuple, Optional

import grpc


class Violation(NamedTuple):
    """One problem of a case: ``field`` is the path in the case file's spelling
    (``"flow.depth_m"``, ``"dam.beam_levels[1]"``, ``"case_json"``), ``description`` what is
    wrong (``"must be in (0, 100], got -0.1"``)."""

    field: str
    description: str


class SabodemError(Exception):
    """Base class of every error this package raises for a failed call.

    Attributes:
        message: the server's (or gRPC's) message for people.
        code: the gRPC status code name (``"INVALID_ARGUMENT"``, ...), or None when the error
            did not come from a gRPC status (:class:`JobFailed`, :class:`WaitTimeout`).
        violations: the details' field violations (``BadRequest``, ``QuotaFailure``), as
            :class:`Violation` tuples; empty when the status carried none.
    """

    def __init__(self, message: str, code: Optional[str] = None,
                 violations: Optional[List[Violation]] = None):
        super().__init__(message)
        self.message = message
        self.code = code
        self.violations: List[Violation] = list(violations or [])


class InvalidCase(SabodemError):
    """INVALID_ARGUMENT: a case with problems (every one in :attr:`violations`, each with its
    field path), or a bad id, page size or stream argument."""


class NotFound(SabodemError):
    """NOT_FOUND: no such job or result file."""


class Busy(SabodemError):
    """RESOURCE_EXHAUSTED: the queue is full, the case is too big for this server (the field
    that asks for it in :attr:`violations`), or the stream budget is used up. Try later, or a
    smaller case."""


class Unauthenticated(SabodemError):
    """UNAUTHENTICATED: a missing or wrong token (give ``token=``/``token_file=`` or set
    SABODEM_TOKEN)."""


class Unreachable(SabodemError):
    """UNAVAILABLE or DEADLINE_EXCEEDED: no server answers at the address (or it kept going
    away for longer than the client's ``retry_s``), or a call took longer than its deadline."""


class Conflict(SabodemError):
    """ALREADY_EXISTS or FAILED_PRECONDITION: a request id used before for a different case
    (:attr:`existing_job` names the job that holds it), or an operation the job's state does not
    allow (results of a job that did not succeed, deleting a running job, ...)."""

    def __init__(self, message: str, code: Optional[str] = None,
                 violations: Optional[List[Violation]] = None,
                 existing_job: Optional[str] = None):
        super().__init__(message, code, violations)
        self.existing_job = existing_job


class JobFailed(SabodemError):
    """Raised by :meth:`Job.wait` when the job ended FAILED: :attr:`error` is the engine's
    message (``"energy runaway at step 13 (t = 7.626e-05 s): ..."``), :attr:`job` the job."""

    def __init__(self, job, error: str):
        super().__init__(f"job {job.id} failed: {error}")
        self.job = job
        self.error = error


class WaitTimeout(SabodemError, TimeoutError):
    """Raised by :meth:`Job.wait` when the job has not ended within the timeout (the job keeps
    running)."""


_BY_CODE = {
    grpc.StatusCode.INVALID_ARGUMENT: InvalidCase,
    grpc.StatusCode.NOT_FOUND: NotFound,
    grpc.StatusCode.RESOURCE_EXHAUSTED: Busy,
    grpc.StatusCode.UNAUTHENTICATED: Unauthenticated,
    grpc.StatusCode.UNAVAILABLE: Unreachable,
    grpc.StatusCode.DEADLINE_EXCEEDED: Unreachable,
    grpc.StatusCode.ALREADY_EXISTS: Conflict,
    grpc.StatusCode.FAILED_PRECONDITION: Conflict,
}


def _rpc_detail_modules():
    # googleapis-common-protos' google.rpc when it is installed (loading our own copy of the same
    # .proto files next to it would clash in protobuf's default pool), else the copy built with
    # this package
    try:
        from google.rpc import error_details_pb2, status_pb2
    except ImportError:
        from ._proto.google.rpc import error_details_pb2, status_pb2
    return status_pb2, error_details_pb2


def _details(err: grpc.RpcError):
    """(violations, existing job) from the google.rpc.Status in the trailers."""
    violations: List[Violation] = []
    existing = None
    try:
        trailers = err.trailing_metadata() or ()
    except Exception:
        trailers = ()
    for key, value in trailers:
        if key != "grpc-status-details-bin":
            continue
        status_pb2, details_pb2 = _rpc_detail_modules()
        status = status_pb2.Status.FromString(value)
        for any_ in status.details:
            if any_.Is(details_pb2.BadRequest.DESCRIPTOR):
                br = details_pb2.BadRequest()
                any_.Unpack(br)
                violations += [Violation(v.field, v.description) for v in br.field_violations]
            elif any_.Is(details_pb2.QuotaFailure.DESCRIPTOR):
                q = details_pb2.QuotaFailure()
                any_.Unpack(q)
                violations += [Violation(v.subject, v.description) for v in q.violations]
            elif any_.Is(details_pb2.ResourceInfo.DESCRIPTOR):
                r = details_pb2.ResourceInfo()
                any_.Unpack(r)
                existing = r.resource_name or None
    return violations, existing


def from_rpc_error(err: grpc.RpcError, where: str = "") -> SabodemError:
    """The typed error for a failed gRPC call (any status code: unknown ones are
    :class:`SabodemError` itself)."""
    code = err.code() if hasattr(err, "code") else None
    message = (err.details() if hasattr(err, "details") else None) or str(err)
    cls = _BY_CODE.get(code, SabodemError)
    if cls is Unreachable and code == grpc.StatusCode.UNAVAILABLE and where:
        message = f"no sabodem-server answers at {where} ({message}; check server= / SABODEM_SERVER)"
    elif cls is Unauthenticated:
        message += " (give token= or token_file=, or set SABODEM_TOKEN)"
    try:
        violations, existing = _details(err)
    except Exception:  # details that do not parse must not hide the error itself
        violations, existing = [], None
    name = code.name if code is not None else None
    if cls is Conflict:
        return Conflict(message, name, violations, existing)
    return cls(message, name, violations)
