#!/usr/bin/python3
"""The replay rig of docs/examples, except that on Stop it exits with status 0 at once, without sending
Stopped: the end of a node whose last frame is lost with it (or seen after its exit)."""
import os
import sys

import hil.node as node

_send = node.Link.send


def send_or_exit(self, frame, timeout_ms=10_000):
    if frame.HasField("stopped"):
        os._exit(0)
    return _send(self, frame, timeout_ms)


node.Link.send = send_or_exit

if __name__ == "__main__":
    capture = sys.argv[1]
    del sys.argv[1]
    sys.exit(node.run_node(lambda context: node.ReplayRig(capture, context)))
