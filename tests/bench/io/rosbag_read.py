"""Reads every message of a ROS 1 bag with the rosbag Python module (Debian's python3-rosbag),
deserialising each one, `repetitions` times; prints the seconds spent per pass (the import
benchmark's baseline, tests/bench/io/bag_import_bench.cpp). Run with /usr/bin/python3.

    rosbag_read.py BAG REPETITIONS
"""
import sys
import time

import rosbag


def main():
    path, reps = sys.argv[1], int(sys.argv[2])
    best = None
    for _ in range(reps):
        t0 = time.perf_counter()
        n = 0
        with rosbag.Bag(path) as bag:
            for _topic, msg, _t in bag.read_messages():
                n += 1
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
        print(f"{dt:.6f} {n}", flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
