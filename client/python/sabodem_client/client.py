"""Client, Job and Validation: the sabodem.v1.Simulation service (docs/api.md) for Python."""
from __future__ import annotations

import datetime
import enum
import json
import os
import time
import uuid
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import grpc

from ._proto.sabodem.v1 import case_pb2, service_pb2 as pb, service_pb2_grpc as rpc
from .errors import (Conflict, InvalidCase, JobFailed, SabodemError, Unreachable, Violation,
                     WaitTimeout, from_rpc_error)

if TYPE_CHECKING:  # pandas is imported when loads() is called
    import pandas

DEFAULT_SERVER = "127.0.0.1:50051"

#: What a case may be: a dict (the case file's JSON object), JSON text, a path to a case file
#: (str or os.PathLike), the file's bytes, or a ``sabodem.v1.Case`` message.
CaseLike = Union[Dict[str, Any], str, bytes, "os.PathLike[str]", case_pb2.Case]

_RETRY_STREAM = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.CANCELLED)


class JobState(str, enum.Enum):
    """A job's state (the proto's JobState). A str: ``job.state == "SUCCEEDED"`` holds."""

    UNSPECIFIED = "JOB_STATE_UNSPECIFIED"
    QUEUED = "QUEUED"
    RUNNING = "RUNNING"
    SUCCEEDED = "SUCCEEDED"
    FAILED = "FAILED"
    CANCELLED = "CANCELLED"
    INTERRUPTED = "INTERRUPTED"
    DAMAGED = "DAMAGED"

    def __str__(self) -> str:
        return self.value

    @property
    def final(self) -> bool:
        """True for a state the job stays in by itself (as the CLI's `watch` ends on)."""
        return self in (JobState.SUCCEEDED, JobState.FAILED, JobState.CANCELLED,
                        JobState.INTERRUPTED, JobState.DAMAGED)

    @classmethod
    def from_pb(cls, value: int) -> "JobState":
        return cls(pb.JobState.Name(value))


def to_dict(msg) -> Dict[str, Any]:
    """A message as a dict with the proto's field names and Python values: integers stay ints
    (proto3 JSON would make int64 strings), enums are their names, Timestamps timezone-aware
    datetimes; a field with presence that is absent is left out."""
    out: Dict[str, Any] = {}
    for f in msg.DESCRIPTOR.fields:
        v = getattr(msg, f.name)
        if f.label == f.LABEL_REPEATED:
            out[f.name] = [_value(f, x) for x in v]
        elif not f.has_presence or msg.HasField(f.name):
            out[f.name] = _value(f, v)
    return out


def _value(f, v):
    if f.message_type is not None:
        if f.message_type.full_name == "google.protobuf.Timestamp":
            return v.ToDatetime(tzinfo=datetime.timezone.utc)
        return to_dict(v)
    if f.enum_type is not None:
        ev = f.enum_type.values_by_number.get(v)
        return ev.name if ev is not None else v
    if f.type == f.TYPE_BYTES:
        return bytes(v)
    return v


def _spec(case: CaseLike) -> pb.CaseSpec:
    if isinstance(case, case_pb2.Case):
        return pb.CaseSpec(case=case)
    if isinstance(case, dict):
        return pb.CaseSpec(case_json=json.dumps(case).encode())
    if isinstance(case, (bytes, bytearray)):
        return pb.CaseSpec(case_json=bytes(case))
    if isinstance(case, str) and case.lstrip()[:1] in ("{", "["):
        return pb.CaseSpec(case_json=case.encode())
    if isinstance(case, (str, os.PathLike)):
        with open(case, "rb") as f:  # FileNotFoundError for a path that is not there
            return pb.CaseSpec(case_json=f.read())
    raise TypeError(f"a case is a dict, JSON text, a path, bytes or a sabodem.v1.Case, not "
                    f"{type(case).__name__}")


@dataclass(frozen=True)
class MemberSample:
    """One dam member's loads in a sample (``Job.watch(with_members=True)``)."""

    member: int
    contact_n: float      #: Eq. 20, along the flow
    shear_n: float        #: Eq. 21, along the flow
    axial_n: float        #: Eq. 22, along the flow
    max_moment_nm: float
    max_stress_pa: float
    utilisation: float


@dataclass(frozen=True)
class LoadSample:
    """One load sample of a job (proto ``LoadSample``), numbered from 0 by ``seq``."""

    seq: int
    t_s: float
    load_total_n: float       #: Eq. 23 (base shear / whole-structure load)
    load_contact_n: float     #: Eq. 20 summed
    load_shear_n: float       #: Eq. 21 summed
    load_cell_n: float        #: what the experiment's load cell measures
    structure_contacts: int
    boulders: int
    passed_boulders: int
    kinetic_energy_j: float
    ensemble_member: int
    members: Tuple[MemberSample, ...] = ()
    load_cell_filtered_n: Optional[float] = None  #: the load cell through the logger's low-pass

    @classmethod
    def from_pb(cls, s) -> "LoadSample":
        return cls(s.seq, s.t_s, s.load_total_n, s.load_contact_n, s.load_shear_n, s.load_cell_n,
                   s.structure_contacts, s.boulders, s.passed_boulders, s.kinetic_energy_j,
                   s.ensemble_member,
                   tuple(MemberSample(m.member, m.contact_n, m.shear_n, m.axial_n, m.max_moment_nm,
                                      m.max_stress_pa, m.utilisation) for m in s.members),
                   s.load_cell_filtered_n if s.HasField("load_cell_filtered_n") else None)


#: The columns of :meth:`Job.loads`: every scalar field of LoadSample, in the proto's order.
LOAD_COLUMNS: Tuple[str, ...] = tuple(
    f.name for f in pb.LoadSample.DESCRIPTOR.fields if f.label != f.LABEL_REPEATED)


@dataclass
class Validation:
    """The answer of :meth:`Client.validate` (a dry run; problems are not an exception).

    Attributes:
        valid: the case can run on this server.
        violations: every problem, as ``(field, description)`` tuples (:class:`Violation`).
        estimate: the run it would be (RunEstimate as a dict: ``steps``, ``time_step_s``,
            ``limited_by``, ``memory_bytes``, ``design_load_n``, ...); empty when invalid.
        notes: what the server decided for the case (``"dam.columns_per_face = 4: as many as
            fit ..."``), from the estimate.
        normalized: the case with every default filled in (a dict in the case file's form).
    """

    valid: bool
    violations: List[Violation] = field(default_factory=list)
    estimate: Dict[str, Any] = field(default_factory=dict)
    notes: List[str] = field(default_factory=list)
    normalized: Dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.valid

    def raise_for_violations(self) -> "Validation":
        """Raises :class:`InvalidCase` with the violations when the case is not valid."""
        if not self.valid:
            lines = "".join(f"\n  {v.field}: {v.description}" for v in self.violations)
            raise InvalidCase(f"invalid case ({len(self.violations)} problems):{lines}",
                              "INVALID_ARGUMENT", self.violations)
        return self


class Client:
    """A connection to a sabodem-server.

    Args:
        server: ``HOST:PORT``; default ``$SABODEM_SERVER``, else ``127.0.0.1:50051``.
        token: bearer token; default read from ``token_file``, else ``$SABODEM_TOKEN``.
        token_file: a file holding the token (trailing whitespace ignored), as the CLI's
            ``--token-file``.
        tls_ca: PEM file of the CA that signed the server's certificate: talk TLS.
        timeout: deadline of each unary call, in seconds.
        connect_s: how long a unary call retries a server that does not answer (UNAVAILABLE)
            before it raises :class:`Unreachable` (the CLI waits 5 s too).
        retry_s: how long :meth:`Job.watch` and :meth:`Job.wait` keep reconnecting to a server
            that went away (a restart) before they raise :class:`Unreachable`.

    A context manager: ``with Client() as c: ...`` closes the channel at the end.
    """

    def __init__(self, server: Optional[str] = None, token: Optional[str] = None,
                 token_file: Optional[Union[str, "os.PathLike[str]"]] = None,
                 tls_ca: Optional[Union[str, "os.PathLike[str]"]] = None, *,
                 timeout: float = 60.0, connect_s: float = 5.0, retry_s: float = 60.0):
        self.server = server or os.environ.get("SABODEM_SERVER") or DEFAULT_SERVER
        if token is None and token_file is not None:
            with open(token_file) as f:
                token = f.read().rstrip("\r\n ")
        if token is None:
            token = os.environ.get("SABODEM_TOKEN") or None
        self._metadata: Tuple[Tuple[str, str], ...] = (
            (("authorization", f"Bearer {token}"),) if token else ())
        self.timeout = timeout
        self.connect_s = connect_s
        self.retry_s = retry_s
        options = [
            ("grpc.max_receive_message_length", 16 << 20),
            # after a server restart, reconnect instead of reusing a pooled dead connection, and
            # soon (gRPC's default backoff grows to two minutes)
            ("grpc.use_local_subchannel_pool", 1),
            ("grpc.initial_reconnect_backoff_ms", 200),
            ("grpc.min_reconnect_backoff_ms", 200),
            ("grpc.max_reconnect_backoff_ms", 2000),
        ]
        if tls_ca is not None:
            with open(tls_ca, "rb") as f:
                creds = grpc.ssl_channel_credentials(root_certificates=f.read())
            self._channel = grpc.secure_channel(self.server, creds, options)
        else:
            self._channel = grpc.insecure_channel(self.server, options)
        self._stub = rpc.SimulationStub(self._channel)

    # --- plumbing -----------------------------------------------------------------------------

    def _unary(self, method: str, request):
        fn = getattr(self._stub, method)
        give_up = time.monotonic() + self.connect_s
        delay = 0.1
        while True:
            try:
                return fn(request, timeout=self.timeout, metadata=self._metadata)
            except grpc.RpcError as e:
                if e.code() == grpc.StatusCode.UNAVAILABLE and time.monotonic() + delay < give_up:
                    time.sleep(delay)
                    delay = min(2 * delay, 1.0)
                    continue
                raise from_rpc_error(e, self.server) from None

    def _retry_or_raise(self, lost_since: Optional[float], err: Optional[grpc.RpcError],
                        what: str) -> float:
        """After a broken stream: when it has been broken for more than retry_s, raise (the last
        error, or Unreachable); otherwise wait half a second. Returns when the break began."""
        now = time.monotonic()
        lost_since = lost_since or now
        if now - lost_since > self.retry_s:
            if err is not None:
                raise from_rpc_error(err, self.server) from None
            raise Unreachable(f"lost {what} at {self.server} for more than {self.retry_s:g} s",
                              "UNAVAILABLE")
        time.sleep(0.5)
        return lost_since

    def _load_batches(self, job_id: str, from_seq: int, with_members: bool, follow: bool,
                      max_batch: int = 0) -> Iterator[Any]:
        """LoadBatch messages from from_seq on; with follow, reconnects after a break (from the
        next sequence number) until end_of_stream or retry_s without an answer."""
        seq = from_seq
        lost_since: Optional[float] = None
        while True:
            call = self._stub.StreamLoads(
                pb.StreamLoadsRequest(id=job_id, from_seq=seq, with_members=with_members,
                                      max_batch=max_batch, no_follow=not follow),
                metadata=self._metadata)
            try:
                for batch in call:
                    lost_since = None
                    if batch.samples:
                        seq = batch.samples[-1].seq + 1
                    yield batch
                    if batch.end_of_stream:
                        return
                if not follow:
                    return
                err: Optional[grpc.RpcError] = None  # ended without end_of_stream: server stopping
            except grpc.RpcError as e:
                if not follow or e.code() not in _RETRY_STREAM:
                    raise from_rpc_error(e, self.server) from None
                err = e
            finally:
                call.cancel()
            lost_since = self._retry_or_raise(lost_since, err, f"the stream of {job_id}")

    # --- the API ------------------------------------------------------------------------------

    def validate(self, case: CaseLike) -> Validation:
        """Dry run of a case (a dict, JSON text or a path): every problem with its field path,
        and what the run would be. A case with problems is answered, not raised (see
        :meth:`Validation.raise_for_violations`)."""
        r = self._unary("ValidateCase", pb.ValidateCaseRequest(spec=_spec(case)))
        return Validation(
            valid=r.valid,
            violations=[Violation(v.field, v.description) for v in r.violations],
            estimate=to_dict(r.estimate) if r.HasField("estimate") else {},
            notes=list(r.estimate.notes),
            normalized=to_dict(r.normalized) if r.HasField("normalized") else {})

    def submit(self, case: CaseLike, request_id: Optional[str] = None) -> "Job":
        """Submits a case; returns its job (QUEUED or later). Idempotent on request_id: the same
        id with the same case returns the same job; with another case it is :class:`Conflict`
        naming that job. Without a request_id one is made up (so a retried call cannot queue
        the case twice). Raises :class:`InvalidCase` (with every violation) or :class:`Busy`."""
        rid = request_id or f"py-{uuid.uuid4()}"
        return Job(self, self._unary("SubmitCase", pb.SubmitCaseRequest(request_id=rid,
                                                                         spec=_spec(case))))

    def job(self, job_id: str) -> "Job":
        """The job with this id (:class:`NotFound` when there is none)."""
        return Job(self, self._unary("GetJob", pb.GetJobRequest(id=job_id)))

    def jobs(self) -> List["Job"]:
        """Every job the server has, oldest first (all pages)."""
        out: List[Job] = []
        token = ""
        while True:
            r = self._unary("ListJobs", pb.ListJobsRequest(page_size=500, page_token=token))
            out += [Job(self, j) for j in r.jobs]
            token = r.next_page_token
            if not token:
                return out

    def submit_sweep(self, base: CaseLike, vary: Dict[str, Any], *, zip: bool = False,
                     name: str = "", request_id: Optional[str] = None,
                     validate_only: bool = False) -> "Sweep":
        """Submits a design sweep: the base case with each field of ``vary`` taking its values,
        every combination (or, with ``zip``, the i-th values together). A field's values are a
        list (``[0.04, 0.06]``, ``["HUNG", "FIXED_BASE"]``) or a range ``(first, last, step)``
        as a tuple. Every point is validated first: :class:`InvalidCase` names the point and
        the field. ``validate_only`` returns the points with their estimates and runs nothing."""
        spec = pb.SweepSpec(name=name, base=_spec(base),
                            combine=pb.ZIP if zip else pb.FACTORIAL)
        for f, values in vary.items():
            v = spec.vary.add(field=f)
            if isinstance(values, tuple):
                first, last, step = values
                v.range.first, v.range.last, v.range.step = first, last, step
            else:
                v.values.extend(json.dumps(x) if not isinstance(x, str) else x for x in values)
        rid = "" if validate_only else (request_id or f"py-{uuid.uuid4()}")
        return Sweep(self, self._unary("SubmitSweep", pb.SubmitSweepRequest(
            request_id=rid, sweep=spec, validate_only=validate_only)))

    def sweep(self, sweep_id: str) -> "Sweep":
        """The sweep with this id (:class:`NotFound` when there is none)."""
        return Sweep(self, self._unary("GetSweep", pb.GetSweepRequest(id=sweep_id)))

    def server_info(self) -> Dict[str, Any]:
        """The server's version, git revision, executor, workers and limits (ServerInfo)."""
        return to_dict(self._unary("GetServerInfo", pb.GetServerInfoRequest()))

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Client({self.server!r})"


class Job:
    """A job on the server. Its record is the one last fetched (:meth:`refresh` fetches it
    again; :meth:`wait` and :meth:`cancel` update it); ``record`` is the raw ``sabodem.v1.Job``
    message."""

    def __init__(self, client: Client, record):
        self._client = client
        self.record = record

    # --- the record ---------------------------------------------------------------------------

    @property
    def id(self) -> str:
        return self.record.id

    @property
    def name(self) -> str:
        return self.record.name

    @property
    def state(self) -> JobState:
        return JobState.from_pb(self.record.state)

    @property
    def error(self) -> str:
        """Why it failed, was interrupted or is damaged (empty otherwise)."""
        return self.record.error

    @property
    def progress(self) -> Dict[str, Any]:
        """sim_time_s, end_time_s, fraction, steps, steps_per_s, eta_s, load_samples, ..."""
        return to_dict(self.record.progress)

    @property
    def estimate(self) -> Dict[str, Any]:
        """The RunEstimate the server made at submission (design_load_n, steps, notes, ...)."""
        return to_dict(self.record.estimate)

    @property
    def result_files(self) -> List[str]:
        """The results folder's files (when it has succeeded)."""
        return list(self.record.result_files)

    def refresh(self) -> "Job":
        """Fetches the record again; returns self."""
        self.record = self._client._unary("GetJob", pb.GetJobRequest(id=self.id))
        return self

    def cancel(self) -> "Job":
        """Asks the server to cancel: a queued job is CANCELLED at once, a running one at its
        next step (``wait()`` then returns it CANCELLED). Returns self."""
        self.record = self._client._unary("CancelJob", pb.CancelJobRequest(id=self.id))
        return self

    # --- following it -------------------------------------------------------------------------

    def watch(self, from_seq: int = 0, with_members: bool = False) -> Iterator[LoadSample]:
        """The job's load samples as they are made (StreamLoads), from sample ``from_seq`` on,
        until the job has ended and every sample was sent. A dropped connection (a server
        restart) is resumed from the next sequence number, so nothing is lost or repeated; after
        ``retry_s`` without an answer it raises :class:`Unreachable`. Breaking out of the loop
        closes the stream."""
        seq = from_seq
        for batch in self._client._load_batches(self.id, from_seq, with_members, follow=True):
            for s in batch.samples:
                if s.seq < seq:  # never hand out a sample twice
                    continue
                seq = s.seq + 1
                yield LoadSample.from_pb(s)

    def wait(self, timeout: Optional[float] = None) -> "Job":
        """Blocks until the job has ended (WatchJob; reconnects after a server restart); returns
        self with the final record. Raises :class:`JobFailed` (with the engine's error) when it
        ended FAILED, :class:`WaitTimeout` when ``timeout`` seconds passed first. A CANCELLED,
        INTERRUPTED or DAMAGED job is returned: check ``state``."""
        c = self._client
        end = None if timeout is None else time.monotonic() + timeout
        lost_since: Optional[float] = None
        while True:
            remaining = None if end is None else end - time.monotonic()
            if remaining is not None and remaining <= 0:
                raise WaitTimeout(f"job {self.id} is still {self.state} after {timeout:g} s")
            call = c._stub.WatchJob(pb.WatchJobRequest(id=self.id), timeout=remaining,
                                    metadata=c._metadata)
            err: Optional[grpc.RpcError] = None
            try:
                for ev in call:
                    lost_since = None
                    self.record = ev.job
                    if self.state.final:
                        break
            except grpc.RpcError as e:
                if e.code() == grpc.StatusCode.DEADLINE_EXCEEDED and end is not None:
                    continue  # the loop's check raises WaitTimeout
                if e.code() not in _RETRY_STREAM:
                    raise from_rpc_error(e, c.server) from None
                err = e
            finally:
                call.cancel()
            if self.state.final:
                break
            lost_since = c._retry_or_raise(lost_since, err, f"job {self.id}")
        self.refresh()  # WatchJob's events leave out the members; GetJob has everything
        if self.state == JobState.FAILED:
            raise JobFailed(self, self.error)
        return self

    # --- results ------------------------------------------------------------------------------

    def loads(self) -> "pandas.DataFrame":
        """The samples stored so far (all of them once the job has ended) as a pandas
        DataFrame, one row per sample: the columns of :data:`LOAD_COLUMNS` (``seq``, ``t_s``,
        ``load_total_n`` (Eq. 23), ``load_contact_n`` (Eq. 20), ``load_shear_n`` (Eq. 21),
        ``load_cell_n``, ``structure_contacts``, ``boulders``, ``passed_boulders``,
        ``kinetic_energy_j``, ``ensemble_member``, ``load_cell_filtered_n``: the load cell through
        the logger's low-pass, NaN without one)."""
        import numpy as np
        import pandas as pd
        fields = [pb.LoadSample.DESCRIPTOR.fields_by_name[n] for n in LOAD_COLUMNS]
        cols: Dict[str, list] = {n: [] for n in LOAD_COLUMNS}
        for batch in self._client._load_batches(self.id, 0, False, follow=False, max_batch=1000):
            for s in batch.samples:
                for n, f in zip(LOAD_COLUMNS, fields):
                    # an optional field the sample lacks (no filtered load cell) is NaN, not 0
                    absent = f.has_presence and not s.HasField(n)
                    cols[n].append(float("nan") if absent else getattr(s, n))
        dtype = {n: (np.float64 if f.cpp_type == f.CPPTYPE_DOUBLE else np.int64)
                 for n, f in zip(LOAD_COLUMNS, fields)}
        return pd.DataFrame({n: np.asarray(cols[n], dtype=dtype[n]) for n in LOAD_COLUMNS})

    def summary(self) -> Dict[str, Any]:
        """The figures of the job's summary (those of summary.json, plus wall_s): front arrival,
        peak and plateau loads, the design load and ratio, trapped and passed boulders, ...
        A figure whose window the run did not reach is not in the dict; ``absent`` lists it with
        the reason (``s.get("plateau_load_n")`` is None for a run that ended early).
        Raises :class:`Conflict` when the job has not succeeded (there is no summary)."""
        if not self.record.HasField("summary") or self.state != JobState.SUCCEEDED:
            self.refresh()
        if self.state != JobState.SUCCEEDED or not self.record.HasField("summary"):
            raise Conflict(f"job {self.id} is {self.state}: a summary exists once it has "
                           "succeeded", "FAILED_PRECONDITION")
        return to_dict(self.record.summary)

    def fetch(self, directory: Union[str, "os.PathLike[str]"],
              files: Optional[Sequence[str]] = None) -> List[str]:
        """Downloads the results folder (DownloadResult) into ``directory`` (made if needed):
        every file, or the ones named in ``files`` (names as in :attr:`result_files`, such as
        ``"loads.csv"`` or ``"vtk/dam_00000.vtp"``). Each file is written whole or not at all
        (``.part``, then renamed). Returns the paths written. :class:`Conflict` when the job has
        not succeeded, :class:`NotFound` for a file it does not have."""
        root = os.path.abspath(os.fspath(directory))
        os.makedirs(root, exist_ok=True)
        c = self._client
        paths: List[str] = []
        for name in (list(files) if files else [""]):
            call = c._stub.DownloadResult(pb.DownloadResultRequest(id=self.id, file=name),
                                          metadata=c._metadata)
            fh = None
            part = path = None
            try:
                for chunk in call:
                    if fh is None:
                        path = _inside(root, chunk.file)
                        os.makedirs(os.path.dirname(path), exist_ok=True)
                        part = path + ".part"
                        fh = open(part, "wb")
                    if chunk.offset != fh.tell():
                        raise SabodemError(f"download of {chunk.file}: a chunk at offset "
                                           f"{chunk.offset}, expected {fh.tell()}")
                    fh.write(chunk.data)
                    if chunk.last:
                        size = fh.tell()
                        fh.close()
                        fh = None
                        if chunk.size and size != chunk.size:
                            raise SabodemError(f"download of {chunk.file}: {size} bytes, the "
                                               f"server said {chunk.size}")
                        os.replace(part, path)
                        paths.append(path)
            except grpc.RpcError as e:
                raise from_rpc_error(e, c.server) from None
            finally:
                call.cancel()
                if fh is not None:
                    fh.close()
                    os.unlink(part)
        return paths

    def __repr__(self) -> str:
        return f"Job({self.id!r}, {self.state})"


def _inside(root: str, name: str) -> str:
    path = os.path.normpath(os.path.join(root, name))
    if os.path.isabs(name) or not name or os.path.commonpath([root, path]) != root:
        raise SabodemError(f"the server sent a file name outside the results folder: {name!r}")
    return path


class Sweep:
    """A design sweep on the server: its points (each a job) with their variation's labels.
    ``record`` is the raw ``sabodem.v1.Sweep`` last fetched."""

    def __init__(self, client: Client, record):
        self._client = client
        self.record = record

    @property
    def id(self) -> str:
        return self.record.id

    @property
    def state(self) -> JobState:
        return JobState.from_pb(self.record.state)

    @property
    def points(self) -> List[Dict[str, Any]]:
        """One dict per point: index, labels ({field: value}), job_id, state, summary, error."""
        out = []
        for p in self.record.points:
            d = to_dict(p)
            d["labels"] = {l.field: l.value for l in p.labels}
            d["state"] = JobState.from_pb(p.state)
            out.append(d)
        return out

    def refresh(self) -> "Sweep":
        self.record = self._client._unary("GetSweep", pb.GetSweepRequest(id=self.id))
        return self

    def cancel(self) -> "Sweep":
        """Cancels every point not yet done (queued points never start)."""
        self.record = self._client._unary("CancelSweep", pb.CancelSweepRequest(id=self.id))
        return self

    def job(self, index: int) -> Job:
        """The job of point ``index``."""
        return self._client.job(self.record.points[index].job_id)

    def watch(self) -> Iterator[Tuple[int, Dict[str, str], LoadSample]]:
        """Every point's load samples as they are made (WatchSweep): (point index, labels,
        sample), until the sweep has ended; ``record`` follows the sweep's state meanwhile. A
        dropped connection resumes each point from its next sample, so nothing repeats."""
        c = self._client
        next_seq: Dict[int, int] = {}
        lost_since: Optional[float] = None
        while True:
            req = pb.WatchSweepRequest(id=self.id, with_loads=True)
            n = len(self.record.points)
            req.from_seq.extend(next_seq.get(k, 0) for k in range(n))
            call = c._stub.WatchSweep(req, metadata=c._metadata)
            err: Optional[grpc.RpcError] = None
            try:
                for ev in call:
                    lost_since = None
                    if ev.HasField("sweep"):
                        self.record = ev.sweep
                    for pl in ev.loads:
                        labels = {l.field: l.value for l in pl.labels}
                        for s in pl.samples:
                            if s.seq < next_seq.get(pl.point, 0):
                                continue
                            next_seq[pl.point] = s.seq + 1
                            yield pl.point, labels, LoadSample.from_pb(s)
                if self.state.final:
                    return
            except grpc.RpcError as e:
                if e.code() not in _RETRY_STREAM:
                    raise from_rpc_error(e, c.server) from None
                err = e
            finally:
                call.cancel()
            lost_since = c._retry_or_raise(lost_since, err, f"sweep {self.id}")

    def wait(self, timeout: Optional[float] = None) -> "Sweep":
        """Polls until the sweep has ended; returns self with the final record (check
        ``state``: FAILED says some point did not succeed, each point says why)."""
        end = None if timeout is None else time.monotonic() + timeout
        while not self.refresh().state.final:
            if end is not None and time.monotonic() > end:
                raise WaitTimeout(f"sweep {self.id} is still {self.state} after {timeout:g} s")
            time.sleep(0.5)
        return self

    def __repr__(self) -> str:
        return f"Sweep({self.id!r}, {self.state}, {len(self.record.points)} points)"

