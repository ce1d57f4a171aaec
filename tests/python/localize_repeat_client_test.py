#!/usr/bin/python3
"""The outside client's localisation case: the same scan localised on 30 fresh rover_servers.

Each run starts a real rover_server (--seed 7 --start-pose 15,15,69, the demo's world and start),
takes the lease (loopback without TLS: the insecure principal, renewed every second), waits a
different time (0.1 s more per run) so the rover's attitude estimate at scan time differs a little,
then AcquireScan with a fixed noise seed -> BuildMesh -> Localize, using nothing but grpcio and the
.proto files. Checked: the scan is byte-identical in every run (same points CRC-32), every
fix is applied (a good fit is never refused, whatever its iteration count), and every corrected
pose is within 0.3 m and 1 deg of the simulator's truth. Prints the attitude spread and, per run,
the fix gate's verdict. Exit code 0 when every check passes.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import threading
import time

FAILURES = []


def check(condition, what):
    if not condition:
        FAILURES.append(what)
    print(("ok    " if condition else "FAIL  ") + what, flush=True)


def roll_pitch(q):
    """R = Rz(yaw) Ry(pitch) Rx(roll) from a unit quaternion (docs/frames.md)."""
    w, x, y, z = q.w, q.x, q.y, q.z
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    return roll, pitch


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--proto-dir", required=True)
    parser.add_argument("--rover-server", required=True)
    parser.add_argument("--runs", type=int, default=30)
    args = parser.parse_args()

    out_dir = tempfile.mkdtemp(prefix="terramesh_repeat_py_")
    from grpc_tools import protoc

    files = ["terramesh/v1/%s.proto" % n
             for n in ("common", "mapping", "rover", "localization", "planning", "guidance")]
    if protoc.main(["grpc_tools.protoc", "-I" + args.proto_dir, "--python_out=" + out_dir,
                    "--grpc_python_out=" + out_dir] + files) != 0:
        raise SystemExit("grpc_tools.protoc failed")
    sys.path.insert(0, out_dir)
    import grpc
    from terramesh.v1 import (localization_pb2, localization_pb2_grpc, mapping_pb2,
                              mapping_pb2_grpc, rover_pb2, rover_pb2_grpc)

    crcs, applied, attitudes, errors = set(), 0, [], []
    for run in range(args.runs):
        stop = threading.Event()
        server = subprocess.Popen(
            [args.rover_server, "--listen", "127.0.0.1:0", "--seed", "7", "--start-pose",
             "15,15,69"],
            stdout=subprocess.PIPE, stderr=open(os.path.join(out_dir, "server%d.err" % run), "w"),
            text=True)
        try:
            line = server.stdout.readline().strip()
            if not line.startswith("rover_server listening on "):
                check(False, "run %d: rover_server did not start: %r" % (run, line))
                continue
            channel = grpc.insecure_channel(line.split()[-1])
            grpc.channel_ready_future(channel).result(timeout=60)
            mapping = mapping_pb2_grpc.MappingStub(channel)
            localization = localization_pb2_grpc.LocalizationStub(channel)
            rover = rover_pb2_grpc.RoverStub(channel)
            # Every mutation needs the lease; it is lost after timeout_s (10 s) without a renewal.
            token = rover.AcquireLease(
                rover_pb2.AcquireLeaseRequest(request_id="repeat-lease-%d" % run),
                timeout=10).lease

            def keep_alive():
                while not stop.wait(1.0):
                    try:
                        rover.RenewLease(rover_pb2.RenewLeaseRequest(lease=token), timeout=10)
                    except grpc.RpcError:
                        return  # the next call names the lost lease

            renewer = threading.Thread(target=keep_alive, daemon=True)
            renewer.start()
            time.sleep(0.1 * run)
            done = None
            for msg in mapping.AcquireScan(
                    mapping_pb2.AcquireScanRequest(request_id="repeat-scan", noise_seed=4242,
                                                   lease=token), timeout=300):
                if msg.WhichOneof("event") == "done":
                    done = msg.done
            crcs.add(done.stats.points_crc32)
            for _ in mapping.BuildMesh(
                    mapping_pb2.BuildMeshRequest(request_id="repeat-mesh",
                                                 scan_id=done.stats.scan_id, lease=token),
                    timeout=300):
                pass
            fix = localization.Localize(
                localization_pb2.LocalizeRequest(request_id="repeat-fix",
                                                 scan_id=done.stats.scan_id, lease=token),
                timeout=300)
            attitudes.append(roll_pitch(fix.t_map_scanner_odometry.rotation))
            errors.append((fix.position_error_m, math.degrees(abs(fix.yaw_error_rad))))
            applied += 1 if fix.applied else 0
            print("run %2d: applied=%d %d it., error %.3f m %.3f deg; %s" % (
                run, fix.applied, fix.icp.iterations, fix.position_error_m,
                math.degrees(fix.yaw_error_rad), fix.icp.health), flush=True)
        finally:
            stop.set()
            server.terminate()
            server.wait(timeout=30)

    rolls = [math.degrees(r) for r, _ in attitudes]
    pitches = [math.degrees(p) for _, p in attitudes]
    if attitudes:
        print("attitude estimate at scan time: roll %.4f .. %.4f deg, pitch %.4f .. %.4f deg" % (
            min(rolls), max(rolls), min(pitches), max(pitches)))
    check(len(crcs) == 1, "the scan is byte-identical in every run (%d distinct CRC-32)" % len(crcs))
    check(applied == args.runs, "%d/%d fixes applied" % (applied, args.runs))
    worst_m = max((e[0] for e in errors), default=float("inf"))
    worst_deg = max((e[1] for e in errors), default=float("inf"))
    check(len(errors) == args.runs and worst_m < 0.3 and worst_deg < 1.0,
          "every corrected pose within 0.3 m and 1 deg of the truth (worst %.3f m, %.3f deg)"
          % (worst_m, worst_deg))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
