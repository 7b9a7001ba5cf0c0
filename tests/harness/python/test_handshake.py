"""The node side of the handshake (docs/protocol.md), with this test as the harness over a real ipc link:
each node program answers Stop at once after HelloAck with Stopped and exits 0, and refuses a HelloAck
of another protocol version, saying so on stderr and exiting with a non-zero status, without another
frame."""
import os
import subprocess
import tempfile
import unittest
from pathlib import Path

import zmq

from hil_v1 import frames_pb2 as pb

BIN = Path(os.environ.get("HIL", "build/bin/hil")).parent
NODES = {"rig": pb.NODE_KIND_RIG, "device": pb.NODE_KIND_DEVICE, "firmware": pb.NODE_KIND_FIRMWARE}
TIMEOUT_MS = 10_000


class Harness:
    """One bound DEALER and the node process connected to it."""

    def __init__(self, name, folder):
        self.context = zmq.Context()
        self.socket = self.context.socket(zmq.DEALER)
        self.socket.setsockopt(zmq.LINGER, 0)
        endpoint = f"ipc://{folder}/{name}"
        self.socket.bind(endpoint)
        self.node = subprocess.Popen([str(BIN / f"hil-{name}"), "--connect", endpoint, "--name", name,
                                      "--parent-pid", str(os.getpid())], stderr=subprocess.PIPE)

    def receive(self):
        if not self.socket.poll(TIMEOUT_MS):
            return None
        frame = pb.Frame()
        frame.ParseFromString(self.socket.recv())
        return frame

    def send(self, frame):
        self.socket.send(frame.SerializeToString())

    def close(self):
        if self.node.poll() is None:
            self.node.kill()
        self.node.wait(timeout=10)
        self.socket.close()
        self.context.term()


def hello_ack(version):
    frame = pb.Frame()
    frame.hello_ack.protocol_version = version
    frame.hello_ack.accepted = True
    return frame


class Handshake(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def test_a_stop_right_after_the_handshake_is_answered_by_every_node(self):
        for name, kind in NODES.items():
            with self.subTest(node=name):
                h = Harness(name, self.tmp.name)
                try:
                    hello = h.receive()
                    self.assertIsNotNone(hello)
                    self.assertEqual(hello.hello.kind, kind)
                    self.assertEqual(hello.hello.pid, h.node.pid)
                    h.send(hello_ack(pb.PROTOCOL_VERSION_CURRENT))
                    stop = pb.Frame()
                    stop.stop.reason = "before Configure"
                    h.send(stop)
                    stopped = h.receive()
                    self.assertIsNotNone(stopped)
                    self.assertEqual(stopped.WhichOneof("body"), "stopped")
                    self.assertEqual(stopped.stopped.t_ns, 0)
                    self.assertEqual(h.node.wait(timeout=10), 0)
                finally:
                    h.close()

    def test_a_harness_of_another_protocol_version_is_refused(self):
        for name in NODES:
            with self.subTest(node=name):
                h = Harness(name, self.tmp.name)
                try:
                    self.assertIsNotNone(h.receive())
                    h.send(hello_ack(pb.PROTOCOL_VERSION_CURRENT + 1))
                    # The firmware's exit status is its HAL's HAL_ERR_IO (-4), as for any failed hal_init.
                    self.assertEqual(h.node.wait(timeout=10), 252 if name == "firmware" else 1)
                    self.assertIn(b"the harness speaks protocol version 2", h.node.stderr.read())
                    self.assertFalse(h.socket.poll(100), "no frame after a refused handshake")
                finally:
                    h.close()


if __name__ == "__main__":
    unittest.main()
