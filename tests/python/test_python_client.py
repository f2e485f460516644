"""A client in another language: Debian's python3-grpcio with stubs generated from proto/ at test
time submits a case to a real sabodem-server and streams its loads to the end."""
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import sabodem_testlib as lib  # noqa: E402


class PythonClient(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stubs = tempfile.mkdtemp(prefix="sabodem-stubs-")
        lib.generate_stubs(cls.stubs)

    def test_submit_and_stream_loads(self):
        import grpc
        from sabodem.v1 import service_pb2, service_pb2_grpc
        with lib.Server() as srv:
            channel = grpc.insecure_channel(srv.address)
            stub = service_pb2_grpc.SimulationStub(channel)
            spec = service_pb2.CaseSpec(case_json=json.dumps(lib.small_case(0.2)).encode())
            job = stub.SubmitCase(service_pb2.SubmitCaseRequest(request_id="py-1", spec=spec),
                                  timeout=60)
            self.assertTrue(job.id.startswith("job-"))
            seqs, last = [], None
            for batch in stub.StreamLoads(service_pb2.StreamLoadsRequest(id=job.id), timeout=120):
                seqs += [s.seq for s in batch.samples]
                last = batch
                if batch.end_of_stream:
                    break
            self.assertTrue(last.end_of_stream)
            self.assertEqual(last.state, service_pb2.SUCCEEDED)
            self.assertEqual(seqs, list(range(len(seqs))))
            done = stub.GetJob(service_pb2.GetJobRequest(id=job.id), timeout=30)
            self.assertEqual(done.progress.load_samples, len(seqs))
            self.assertGreater(done.summary.peak_load_n, 0.0)
            # a bad case answers INVALID_ARGUMENT naming the field, in any language
            bad = service_pb2.CaseSpec(case_json=json.dumps({"flow": {"depth_m": -0.1}}).encode())
            with self.assertRaises(grpc.RpcError) as err:
                stub.SubmitCase(service_pb2.SubmitCaseRequest(spec=bad), timeout=30)
            self.assertEqual(err.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
            self.assertIn("flow.depth_m", err.exception.details())


if __name__ == "__main__":
    unittest.main()
