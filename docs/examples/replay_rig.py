#!/usr/bin/python3
"""A rig node that replays a run's rig_frames.bin (scenario `output: {rig_frames: on}`), so that the C++
device and firmware run on exactly the motion of the recorded run:

    build/bin/hil run SCENARIO --node "rig=docs/examples/replay_rig.py runs/x/rig_frames.bin" --out runs/y

Needs PYTHONPATH=harness/python:build/python (docs/python.md).
"""
import sys

from hil.node import ReplayRig, run_node

if __name__ == "__main__":
    capture = sys.argv[1]
    del sys.argv[1]  # the rest is the node command line hil run appends
    sys.exit(run_node(lambda context: ReplayRig(capture, context)))
