"""A lockstep node in Python, speaking hil.v1 frames over ZeroMQ as the C++ nodes do (docs/protocol.md):
handshake, Configure, steps, Stop. `RigNode` is the rig's side: it publishes a motion computed in Python
(any `Motion`) or replays a recording of the C++ rig's frames, so that the C++ device and firmware run on it.

The generated module hil_v1.frames_pb2 comes from the build (protoc --python_out, build/python); put that
folder on PYTHONPATH beside harness/python. Debian's python3-zmq and python3-protobuf.
"""
import argparse
import os
import signal
import struct
import sys
from dataclasses import dataclass

import numpy as np
import zmq

from hil_v1 import frames_pb2 as pb

PROTOCOL_VERSION = pb.PROTOCOL_VERSION_CURRENT
POLL_MS = 1000               # a harness that has gone away ends the node within a few of these
HANDSHAKE_TIMEOUT_MS = 30_000


class HarnessGone(Exception):
    """The harness stopped answering or refused the node."""


class Link:
    """A DEALER socket connected to one endpoint; every message is one serialised hil.v1.Frame."""

    def __init__(self, context, endpoint):
        self.endpoint = endpoint
        self.socket = context.socket(zmq.DEALER)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.setsockopt(zmq.SNDHWM, 0)
        self.socket.setsockopt(zmq.RCVHWM, 0)
        self.socket.connect(endpoint)

    def send(self, frame, timeout_ms=10_000):
        """Sends within `timeout_ms`; raises HarnessGone when the peer does not take it."""
        if not self.socket.poll(timeout_ms, zmq.POLLOUT):
            raise HarnessGone(f"could not send on {self.endpoint} within {timeout_ms} ms")
        self.socket.send(frame.SerializeToString(), copy=False)

    def receive(self, timeout_ms):
        """The next frame, or None when none came within `timeout_ms`."""
        if not self.socket.poll(timeout_ms, zmq.POLLIN):
            return None
        frame = pb.Frame()
        frame.ParseFromString(self.socket.recv())
        return frame

    def close(self):
        self.socket.close(0)


def error_frame(name, code, what, t_ns):
    frame = pb.Frame()
    frame.error.node_name, frame.error.code, frame.error.what, frame.error.t_ns = name, code, what, t_ns
    return frame


def serve(link, kind, name, handler, parent_pid=0):
    """Runs a node until Stop: Hello/HelloAck, Configure → handler.configure, each step → handler.step.
    Returns the process exit code (0 after Stop). A handler's exception goes to the harness as an Error."""
    hello = pb.Frame()
    hello.hello.protocol_version, hello.hello.kind, hello.hello.node_name, hello.hello.pid = (
        PROTOCOL_VERSION, kind, name, os.getpid())
    link.send(hello)
    ack = link.receive(HANDSHAKE_TIMEOUT_MS)
    if ack is None or not ack.HasField("hello_ack"):
        raise HarnessGone(f"no HelloAck from the harness on {link.endpoint}")
    if not ack.hello_ack.accepted:
        raise HarnessGone(f"the harness refused node '{name}': {ack.hello_ack.reason}")
    if ack.hello_ack.protocol_version != PROTOCOL_VERSION:
        raise HarnessGone(f"the harness speaks protocol version {ack.hello_ack.protocol_version}, "
                          f"node '{name}' version {PROTOCOL_VERSION}")
    while True:
        frame = link.receive(POLL_MS)
        if frame is None:
            if parent_pid and os.getppid() != parent_pid:
                return 1  # the harness went away
            continue
        if frame.HasField("stop"):
            stopped = pb.Frame()
            stopped.stopped.t_ns = handler.time_ns
            link.send(stopped)
            return 0
        try:
            reply = handler.configure(frame.configure) if frame.HasField("configure") else handler.step(frame)
        except HarnessGone:
            raise
        except Exception as e:  # reported, with the virtual time, as the C++ nodes do
            link.send(error_frame(name, -1, f"{type(e).__name__}: {e}", handler.time_ns))
            return 1
        link.send(reply)


@dataclass
class Kinematics:
    """The rig's truth at one instant, in the units of hil.v1.RigStateBatch."""
    position_m: tuple
    orientation_wxyz: tuple      # device → world
    angular_velocity_rad_s: tuple  # device frame
    angular_acceleration_rad_s2: tuple
    specific_force_m_s2: tuple   # device frame: Rᵀ(a − g)
    temperature_c: float

    def __post_init__(self):
        for name, size in (("position_m", 3), ("orientation_wxyz", 4), ("angular_velocity_rad_s", 3),
                           ("angular_acceleration_rad_s2", 3), ("specific_force_m_s2", 3)):
            if len(getattr(self, name)) != size:
                raise ValueError(f"Kinematics.{name}: {size} numbers, got {len(getattr(self, name))}")


class Motion:
    """What a Python rig publishes: kinematics(t_s) for any t ≥ 0 (the device is still at t < 0)."""

    def kinematics(self, t_s: float) -> Kinematics:
        raise NotImplementedError


def rotate_into_device(q_wxyz, v):
    """Rᵀ·v for the device → world rotation q: a world vector in the device frame."""
    w, x, y, z = q_wxyz
    # q* v q, written out for a unit quaternion.
    vx, vy, vz = v
    tx, ty, tz = 2 * (-y * vz + z * vy), 2 * (-z * vx + x * vz), 2 * (-x * vy + y * vx)
    return (vx + w * tx + (-y * tz + z * ty), vy + w * ty + (-z * tx + x * tz), vz + w * tz + (-x * ty + y * tx))


class RigNode:
    """The rig's side of the lockstep protocol for a `Motion` computed in Python: answers each RigStep with
    the sensor inputs on the analog grid (sent straight to the device's input endpoint) and the truth on the
    pose grid (to the harness), exactly as motion-rig-sim does."""

    def __init__(self, motion: Motion, context):
        self.motion = motion
        self.context = context
        self.device = None
        self.time_ns = 0
        self.next_ns = 0

    def configure(self, configure):
        if not configure.HasField("rig"):
            raise ValueError("rig node: Configure carries no RigConfig")
        self.config = configure.rig
        self.period_ns = self.config.sample_period_ns
        self.pose_period_ns = self.config.pose_sample_period_ns or self.period_ns
        if self.period_ns <= 0 or self.pose_period_ns % self.period_ns:
            raise ValueError("rig: the pose period must be a multiple of a positive sample period")
        if self.config.device_input_endpoint:
            self.device = Link(self.context, self.config.device_input_endpoint)
        ready = pb.Frame()
        ready.ready.SetInParent()
        return ready

    def step(self, frame):
        if not frame.HasField("rig_step"):
            raise ValueError("rig node: expected RigStep")
        t_end = frame.rig_step.t_end_ns
        count = (t_end - self.next_ns) // self.period_ns + 1 if self.next_ns <= t_end else 0
        pose_first = -(-self.next_ns // self.pose_period_ns) * self.pose_period_ns
        inputs_frame, truth_frame = pb.Frame(), pb.Frame()
        inputs = inputs_frame.rig_state
        truth = truth_frame.rig_state if self.device else inputs
        inputs.t_first_ns, inputs.sample_period_ns, inputs.sample_count = self.next_ns, self.period_ns, count
        truth.pose_t_first_ns, truth.pose_sample_period_ns = pose_first, self.pose_period_ns
        if self.device:
            truth.t_first_ns, truth.sample_period_ns = pose_first, self.pose_period_ns
        if self.next_ns == 0 and count > 0:
            q0 = self.motion.kinematics(0.0).orientation_wxyz
            inputs.rest_specific_force_m_s2.extend(rotate_into_device(q0, (0.0, 0.0, self.config.gravity_m_s2)))
        pose_count = 0
        for i in range(count):
            t_ns = self.next_ns + i * self.period_ns
            k = self.motion.kinematics(t_ns * 1e-9)
            inputs.angular_velocity_rad_s.extend(k.angular_velocity_rad_s)
            inputs.specific_force_m_s2.extend(k.specific_force_m_s2)
            inputs.angular_acceleration_rad_s2.extend(k.angular_acceleration_rad_s2)
            inputs.temperature_c.append(k.temperature_c)
            if t_ns % self.pose_period_ns:
                continue
            pose_count += 1
            truth.position_m.extend(k.position_m)
            truth.orientation_wxyz.extend(k.orientation_wxyz)
            if self.device:
                truth.angular_velocity_rad_s.extend(k.angular_velocity_rad_s)
                truth.specific_force_m_s2.extend(k.specific_force_m_s2)
                truth.angular_acceleration_rad_s2.extend(k.angular_acceleration_rad_s2)
                truth.temperature_c.append(k.temperature_c)
        truth.pose_sample_count = pose_count
        self.next_ns += count * self.period_ns
        self.time_ns = t_end
        if not self.device:
            return inputs_frame
        truth.sample_count = pose_count
        self.device.send(inputs_frame)
        return truth_frame


def node_arguments(default_name):
    """The node command line `hil run` gives every node: --connect ENDPOINT [--name NAME] [--parent-pid PID]."""
    parser = argparse.ArgumentParser(description=f"hil node '{default_name}': started by `hil run`, not by hand")
    parser.add_argument("--connect", required=True)
    parser.add_argument("--name", default=default_name)
    parser.add_argument("--parent-pid", type=int, default=0)
    return parser.parse_args()


def run_rig(motion: Motion):
    """The main of a Python rig process serving `motion`; returns the exit code."""
    return run_node(lambda context: RigNode(motion, context))


# ---- The rig's frame capture (docs/protocol.md, "The rig's frame capture") -------------------------------

CAPTURE_TO_DEVICE, CAPTURE_TO_HARNESS = 1, 2


def read_frame_capture(path):
    """Every record of a rig_frames.bin: (destination, hil.v1.Frame), in the order the rig sent them.
    Raises ValueError naming the file and the byte offset of a truncated or unreadable record."""
    data = open(path, "rb").read()
    records, offset = [], 0
    while offset < len(data):
        if offset + 5 > len(data):
            raise ValueError(f"{path}: a record header cut short at byte {offset}")
        length, destination = struct.unpack_from("<IB", data, offset)
        if destination not in (CAPTURE_TO_DEVICE, CAPTURE_TO_HARNESS) or offset + 5 + length > len(data):
            raise ValueError(f"{path}: a bad record at byte {offset} (destination {destination}, {length} bytes)")
        frame = pb.Frame()
        frame.ParseFromString(data[offset + 5:offset + 5 + length])
        records.append((destination, frame))
        offset += 5 + length
    return records


class ReplayRig:
    """A rig node that replays a capture of another rig's frames: each RigStep sends the captured sensor
    inputs to the device and answers with the captured truth. The run must step as the recorded one did
    (same scenario, duration and quantum); a step that does not match the capture is an error."""

    def __init__(self, capture_path, context):
        self.records = read_frame_capture(capture_path)
        self.next = 0
        self.context = context
        self.device = None
        self.time_ns = 0

    def configure(self, configure):
        if configure.rig.device_input_endpoint:
            self.device = Link(self.context, configure.rig.device_input_endpoint)
        ready = pb.Frame()
        ready.ready.SetInParent()
        return ready

    def _take(self, destination, t_end_ns):
        if self.next >= len(self.records):
            raise ValueError(f"the capture ends before the step to t = {t_end_ns} ns")
        got, frame = self.records[self.next]
        if got != destination:
            raise ValueError(f"capture record {self.next} went to the {'device' if got == 1 else 'harness'}, "
                             f"expected the {'device' if destination == 1 else 'harness'}: not a run like this one")
        self.next += 1
        return frame

    def step(self, frame):
        if not frame.HasField("rig_step"):
            raise ValueError("rig node: expected RigStep")
        t_end = frame.rig_step.t_end_ns
        if self.device:
            inputs = self._take(CAPTURE_TO_DEVICE, t_end)
            last_ns = inputs.rig_state.t_first_ns + (inputs.rig_state.sample_count - 1) * inputs.rig_state.sample_period_ns
            if inputs.rig_state.sample_count and last_ns > t_end:
                raise ValueError(f"the captured inputs run to {last_ns} ns, past this step's end {t_end} ns")
            self.device.send(inputs)
        truth = self._take(CAPTURE_TO_HARNESS, t_end)
        self.time_ns = t_end
        return truth


def run_node(make_handler, kind=pb.NODE_KIND_RIG, default_name="rig"):
    """The main of a Python node process: `make_handler(context)` builds the handler, served on the link
    `hil run` names. Returns the exit code."""
    args = node_arguments(default_name)
    if args.parent_pid and os.getppid() != args.parent_pid:  # as the C++ nodes: not the harness's child
        print(f"{args.name}: the harness (pid {args.parent_pid}) is not this node's parent", file=sys.stderr)
        return 1
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the harness decides how the run ends
    context = zmq.Context()
    link = Link(context, args.connect)
    handler = None
    try:
        handler = make_handler(context)
        return serve(link, kind, args.name, handler, args.parent_pid)
    except HarnessGone as e:
        print(f"{args.name}: {e}", file=sys.stderr)
        return 1
    finally:
        link.close()
        if handler is not None and getattr(handler, "device", None):
            handler.device.close()
        context.term()
