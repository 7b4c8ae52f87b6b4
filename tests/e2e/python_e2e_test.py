#!/usr/bin/python3
"""End-to-end: a whole search driven from Python against a real radsearch-planner.

Stubs are generated from proto/ at test time (Debian's protoc and grpc_python_plugin);
the planner runs as a child process on 127.0.0.1 with a port it picks itself.

usage: python_e2e_test.py PLANNER_BINARY PROTO_DIR
"""
import atexit
import math
import os
import queue
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest

PLANNER, PROTO_DIR = sys.argv[1], sys.argv[2]
HEALTH_ROOT = "/usr/share/grpc-proto"

GEN = tempfile.mkdtemp(prefix="radsearch_e2e_")
atexit.register(shutil.rmtree, GEN, ignore_errors=True)
# The health proto goes into a module of its own name: "grpc" is the installed package.
os.makedirs(os.path.join(GEN, "healthcheck"))
shutil.copy(os.path.join(HEALTH_ROOT, "grpc/health/v1/health.proto"),
            os.path.join(GEN, "healthcheck"))
subprocess.run(
    ["protoc", f"-I{PROTO_DIR}", f"-I{GEN}", f"--python_out={GEN}",
     f"--grpc_python_out={GEN}", "--plugin=protoc-gen-grpc_python=/usr/bin/grpc_python_plugin",
     "radsearch/v1/radsearch.proto", "healthcheck/health.proto"],
    check=True)
sys.path.insert(0, GEN)

import grpc  # noqa: E402
from healthcheck import health_pb2, health_pb2_grpc  # noqa: E402
from radsearch.v1 import radsearch_pb2 as pb  # noqa: E402
from radsearch.v1 import radsearch_pb2_grpc as rpc  # noqa: E402

BACKGROUND = 25.0


def counts(rng, detector, source, intensity):
    """A 1 s dwell on an area without walls: Poisson(b + I / d^2), d^2 floored at 0.01."""
    d2 = max((detector[0] - source[0]) ** 2 + (detector[1] - source[1]) ** 2, 0.01)
    lam = BACKGROUND + intensity / d2
    if lam > 500:
        return max(0.0, round(rng.gauss(lam, math.sqrt(lam))))
    limit, k, p = math.exp(-lam), 0, 1.0
    while True:
        p *= rng.random()
        if p <= limit:
            return float(k)
        k += 1


STEP = {pb.MOVE_UP: (0, 1), pb.MOVE_DOWN: (0, -1), pb.MOVE_LEFT: (-1, 0), pb.MOVE_RIGHT: (1, 0)}


class PlannerE2E(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.proc = subprocess.Popen(
            [PLANNER, "--listen", "127.0.0.1:0", "--log-level", "info"],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        port = None
        for line in cls.proc.stdout:
            m = re.search(r"planner listening on port (\d+)", line)
            if m:
                port = int(m.group(1))
                break
        assert port, "the planner did not report its port"
        cls.channel = grpc.insecure_channel(f"127.0.0.1:{port}")
        grpc.channel_ready_future(cls.channel).result(timeout=10)
        cls.planner = rpc.SearchPlannerStub(cls.channel)
        cls.registry = rpc.ModelRegistryStub(cls.channel)

    @classmethod
    def tearDownClass(cls):
        cls.channel.close()
        cls.proc.send_signal(signal.SIGTERM)
        cls.proc.stdout.read()
        assert cls.proc.wait(timeout=10) == 0, "the planner did not stop cleanly"

    def start(self, **kw):
        req = pb.StartSearchRequest(area=pb.Area(width=10, height=10), start=pb.Cell(x=0, y=0), **kw)
        return self.planner.StartSearch(req, timeout=5)

    def test_health_and_registry(self):
        health = health_pb2_grpc.HealthStub(self.channel)
        status = health.Check(health_pb2.HealthCheckRequest(service="radsearch.v1.SearchPlanner"))
        self.assertEqual(status.status, health_pb2.HealthCheckResponse.SERVING)
        models = self.registry.ListModels(pb.ListModelsRequest()).models
        # The shipped store: dqn-10x10 and dqn-sites, the newest dqn-sites the default.
        self.assertTrue(models)
        self.assertEqual({m.name for m in models}, {"dqn-10x10", "dqn-sites"})
        sites = [m for m in models if m.name == "dqn-sites"]
        self.assertEqual([m.is_default for m in models if m.name == "dqn-10x10"],
                         [False] * (len(models) - len(sites)))
        self.assertEqual([m.is_default for m in sites], [False] * (len(sites) - 1) + [True])

    def test_a_whole_search(self):
        rng = random.Random(7)
        source, intensity = (6.3, 7.1), 1000.0
        started = self.start()
        self.assertEqual(started.model, "dqn-sites")
        pos = (0, 0)
        guidance = None
        for _ in range(100):
            m = pb.Measurement(position=pb.Cell(x=pos[0], y=pos[1]),
                               counts=counts(rng, pos, source, intensity), dwell_seconds=1.0)
            guidance = self.planner.Observe(
                pb.ObserveRequest(session_id=started.session_id, measurement=m), timeout=5)
            if guidance.search_ended:
                break
            dx, dy = STEP[guidance.next_move]
            nxt = (pos[0] + dx, pos[1] + dy)
            if 0 <= nxt[0] < 10 and 0 <= nxt[1] < 10:
                pos = nxt
        self.assertTrue(guidance.source_reached)
        self.assertEqual(pos, (6, 7))
        end = self.planner.EndSearch(
            pb.EndSearchRequest(session_id=started.session_id, refine_estimate=True))
        self.assertTrue(end.refined)
        self.assertAlmostEqual(end.final_estimate.x, source[0], delta=0.3)
        self.assertAlmostEqual(end.final_estimate.y, source[1], delta=0.3)
        self.assertAlmostEqual(end.final_estimate.intensity, intensity, delta=300)
        with self.assertRaises(grpc.RpcError) as e:
            self.planner.Observe(pb.ObserveRequest(
                session_id=started.session_id,
                measurement=pb.Measurement(position=pb.Cell(x=6, y=7), counts=1, dwell_seconds=1)))
        self.assertEqual(e.exception.code(), grpc.StatusCode.NOT_FOUND)

    def test_errors(self):
        with self.assertRaises(grpc.RpcError) as e:
            self.planner.StartSearch(pb.StartSearchRequest(area=pb.Area(width=1, height=10)))
        self.assertEqual(e.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        with self.assertRaises(grpc.RpcError) as e:
            self.start(policy="teleport")
        self.assertEqual(e.exception.code(), grpc.StatusCode.NOT_FOUND)
        started = self.start()
        with self.assertRaises(grpc.RpcError) as e:
            self.planner.Observe(pb.ObserveRequest(
                session_id=started.session_id,
                measurement=pb.Measurement(position=pb.Cell(x=0, y=0), counts=float("nan"),
                                           dwell_seconds=1)))
        self.assertEqual(e.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.planner.EndSearch(pb.EndSearchRequest(session_id=started.session_id))

    def test_survey_stream(self):
        rng = random.Random(3)
        source = (2.0, 8.0)
        pos = [0, 0]
        outbox = queue.Queue()

        def requests():
            while True:
                req = outbox.get()
                if req is None:
                    return
                yield req

        def measure():
            outbox.put(pb.SurveyRequest(measurement=pb.Measurement(
                position=pb.Cell(x=pos[0], y=pos[1]), counts=counts(rng, pos, source, 2000.0),
                dwell_seconds=1.0)))

        outbox.put(pb.SurveyRequest(start=pb.StartSearchRequest(
            area=pb.Area(width=10, height=10), start=pb.Cell(x=0, y=0), policy="bayes")))
        replies = []
        for reply in self.planner.Survey(requests(), timeout=30):
            replies.append(reply)
            if reply.HasField("guidance"):
                if reply.guidance.search_ended:
                    break
                dx, dy = STEP[reply.guidance.next_move]
                pos[0], pos[1] = pos[0] + dx, pos[1] + dy
            measure()
        outbox.put(None)
        self.assertTrue(replies[0].HasField("started"))
        self.assertEqual(replies[0].started.policy, "bayes")
        self.assertTrue(replies[-1].guidance.source_reached)
        self.assertEqual(tuple(pos), (2, 8))


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]], verbosity=2)
