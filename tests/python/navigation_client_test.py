#!/usr/bin/python3
"""Python as an outside gRPC client that plans and executes a segment (issue 7, "Done when").

Generates stubs from proto/ (and a local copy of the health schema), starts a real rover_server
on a free loopback port with its simulated clock accelerated, and checks, using nothing but
grpcio and the .proto files:
  - health per service: Rover, Mapping, Localization, Planning, Guidance SERVING; Guidance
    NOT_SERVING while E-stopped;
  - the lease; AcquireScan retried with the same request_id runs once (same scan id);
  - BuildMesh, then GetMesh in chunks, reassembled and checked against the CRC-32 computed here
    from the documented byte layout (mapping.proto, MeshChunk);
  - Localize; ListCostFunctions; PlanPath with a chosen cost function;
  - each segment's hash recomputed here from the documented FNV-1a layout (planning.proto,
    Segment.hash; docs/api.md "Approvals");
  - ApproveSegment, ExecuteSegment streaming progress to REACHED, on the simulator's truth;
  - a client process killed with SIGKILL while driving: the rover stops by itself;
  - E-stop latches (Guidance NOT_SERVING), ClearEmergencyStop by the lease holder clears it;
  - all of it over mTLS with certificates made by `ground_app certs init`: the lease, the
    approval and the E-stop carry the certificate's name, an observer's certificate is refused
    the lease (PERMISSION_DENIED), a client without a certificate is refused (UNAUTHENTICATED).
Exit code 0 when every check passes.
"""
import argparse
import math
import os
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib

FAILURES = []
PASSED = []


def check(condition, what):
    (PASSED if condition else FAILURES).append(what)
    print(("ok    " if condition else "FAIL  ") + what, flush=True)


def generate_stubs(proto_dir, health_dir, out_dir):
    from grpc_tools import protoc

    files = ["terramesh/v1/%s.proto" % n
             for n in ("common", "mapping", "rover", "localization", "planning", "guidance")]
    args = ["grpc_tools.protoc", "-I" + proto_dir, "-I" + health_dir,
            "--python_out=" + out_dir, "--grpc_python_out=" + out_dir,
            "tm_health/health.proto"] + files
    if protoc.main(args) != 0:
        raise SystemExit("grpc_tools.protoc failed: " + " ".join(args))


def fnv1a64(data, h=0xcbf29ce484222325):
    for b in data:
        h ^= b
        h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def segment_hash(map_version, cost_profile, segment):
    """docs/api.md, "Approvals": FNV-1a 64 of the little-endian layout."""
    profile = cost_profile.encode()
    data = struct.pack("<qQ", map_version, len(profile)) + profile
    data += struct.pack("<Q", len(segment.waypoints))
    for w in segment.waypoints:
        data += struct.pack("<ddd", w.x, w.y, w.z)
    s = segment.start_pose
    data += struct.pack("<ddd", s.x_m, s.y_m, s.yaw_rad)
    return fnv1a64(data)


def mesh_crc32(chunks):
    crc = 0
    for c in chunks:  # vertices
        if len(c.x_m):
            crc = zlib.crc32(b"".join(struct.pack("<ddd", c.x_m[i], c.y_m[i], c.z_m[i])
                                      for i in range(len(c.x_m))), crc)
    for c in chunks:  # face indices
        if len(c.face_vertices):
            crc = zlib.crc32(struct.pack("<%di" % len(c.face_vertices), *c.face_vertices), crc)
    for c in chunks:  # face sources
        if len(c.face_source):
            crc = zlib.crc32(struct.pack("<%di" % len(c.face_source), *c.face_source), crc)
    return crc & 0xFFFFFFFF


CHILD = r"""
import sys, grpc
sys.path.insert(0, sys.argv[1])
from terramesh.v1 import guidance_pb2, guidance_pb2_grpc, common_pb2
certs = sys.argv[7]
read = lambda name: open(certs + "/" + name, "rb").read()
ch = grpc.secure_channel(sys.argv[2], grpc.ssl_channel_credentials(
    read("ca.pem"), read("python.key"), read("python.pem")))
g = guidance_pb2_grpc.GuidanceStub(ch)
req = guidance_pb2.ExecuteSegmentRequest(
    lease=common_pb2.LeaseToken(lease_id=sys.argv[3], epoch=int(sys.argv[4])),
    plan_id=int(sys.argv[5]), segment_index=0, segment_hash=int(sys.argv[6]))
for msg in g.ExecuteSegment(req, timeout=600):
    print(msg.WhichOneof("event"), flush=True)
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--proto-dir", required=True)
    parser.add_argument("--health-proto-dir", required=True)
    parser.add_argument("--rover-server", required=True)
    parser.add_argument("--ground-app", required=True)
    args = parser.parse_args()

    out_dir = tempfile.mkdtemp(prefix="terramesh_nav_py_")
    generate_stubs(args.proto_dir, args.health_proto_dir, out_dir)
    sys.path.insert(0, out_dir)
    import grpc
    from terramesh.v1 import (common_pb2, guidance_pb2, guidance_pb2_grpc, localization_pb2,
                              localization_pb2_grpc, mapping_pb2, mapping_pb2_grpc, planning_pb2,
                              planning_pb2_grpc, rover_pb2, rover_pb2_grpc)
    from tm_health import health_pb2, health_pb2_grpc

    certs = os.path.join(out_dir, "certs")
    made = subprocess.run([args.ground_app, "certs", "init", certs, "--operators", "python",
                           "--observers", "watcher"], capture_output=True, text=True)
    check(made.returncode == 0, "ground_app certs init: %s" % made.stderr.strip())

    def credentials(name):
        def read(f):
            with open(os.path.join(certs, f), "rb") as h:
                return h.read()
        if name is None:
            return grpc.ssl_channel_credentials(read("ca.pem"))
        return grpc.ssl_channel_credentials(read("ca.pem"), read(name + ".key"),
                                            read(name + ".pem"))

    server = subprocess.Popen(
        [args.rover_server, "--listen", "127.0.0.1:0", "--time-scale", "50", "--tls-dir", certs],
        stdout=subprocess.PIPE, stderr=open(os.path.join(out_dir, "server.err"), "w"),
        text=True)
    child = None
    try:
        line = server.stdout.readline().strip()
        prefix = "rover_server listening on "
        check(line.startswith(prefix), "rover_server prints its address: %r" % line)
        if not line.startswith(prefix):
            return 1
        address = line[len(prefix):]
        channel = grpc.secure_channel(address, credentials("python"))
        grpc.channel_ready_future(channel).result(timeout=30)
        health = health_pb2_grpc.HealthStub(channel)
        rover = rover_pb2_grpc.RoverStub(channel)
        mapping = mapping_pb2_grpc.MappingStub(channel)
        localization = localization_pb2_grpc.LocalizationStub(channel)
        planning = planning_pb2_grpc.PlanningStub(channel)
        guidance = guidance_pb2_grpc.GuidanceStub(channel)
        serving = health_pb2.HealthCheckResponse.SERVING

        def health_of(service):
            return health.Check(health_pb2.HealthCheckRequest(service=service), timeout=10).status

        for service in ("Rover", "Mapping", "Localization", "Planning", "Guidance"):
            check(health_of("terramesh.v1." + service) == serving, "%s is SERVING" % service)

        # An observer's certificate is refused the lease; no certificate is refused outright.
        watcher = rover_pb2_grpc.RoverStub(grpc.secure_channel(address, credentials("watcher")))
        try:
            watcher.AcquireLease(rover_pb2.AcquireLeaseRequest(request_id="w"), timeout=10)
            check(False, "an observer is refused the lease")
        except grpc.RpcError as e:
            check(e.code() == grpc.StatusCode.PERMISSION_DENIED,
                  "an observer is refused the lease: %s" % e.details())
        seen = watcher.GetStatus(rover_pb2.GetStatusRequest(), timeout=10)
        check(seen.caller.name == "watcher" and seen.caller.role == common_pb2.ROLE_OBSERVER,
              "the observer reads the status as watcher (observer)")
        anonymous = rover_pb2_grpc.RoverStub(grpc.secure_channel(address, credentials(None)))
        try:
            anonymous.GetStatus(rover_pb2.GetStatusRequest(), timeout=10)
            check(False, "a client without a certificate is refused")
        except grpc.RpcError as e:
            check(e.code() == grpc.StatusCode.UNAUTHENTICATED,
                  "a client without a certificate is refused: %s" % e.details())

        lease = rover.AcquireLease(rover_pb2.AcquireLeaseRequest(request_id="py-lease",
                                                                 holder="ignored"), timeout=10)
        token = lease.lease
        check(token.epoch == 1 and len(token.lease_id) == 32, "lease epoch 1 granted")
        check(lease.holder == "python", "the lease is held under the certificate's name: %r"
              % lease.holder)
        again = rover.AcquireLease(rover_pb2.AcquireLeaseRequest(request_id="py-lease",
                                                                 holder="python"), timeout=10)
        check(again.lease.lease_id == token.lease_id, "AcquireLease retried: the same lease")

        def renew():
            rover.RenewLease(rover_pb2.RenewLeaseRequest(lease=token), timeout=10)

        def scan(request_id):
            done = None
            for msg in mapping.AcquireScan(
                    mapping_pb2.AcquireScanRequest(request_id=request_id, lease=token),
                    timeout=120):
                if msg.WhichOneof("event") == "done":
                    done = msg.done
            return done

        def survey(tag):
            s = scan("py-scan-" + tag)
            built = None
            for msg in mapping.BuildMesh(mapping_pb2.BuildMeshRequest(
                    request_id="py-mesh-" + tag, scan_id=s.stats.scan_id, lease=token),
                    timeout=120):
                if msg.WhichOneof("event") == "done":
                    built = msg.done
            fix = localization.Localize(localization_pb2.LocalizeRequest(
                request_id="py-fix-" + tag, scan_id=s.stats.scan_id, lease=token), timeout=120)
            renew()
            return s, built, fix

        first, built, fix = survey("a")
        retried = scan("py-scan-a")
        check(retried.stats.scan_id == first.stats.scan_id,
              "AcquireScan retried with the same request_id runs once (scan %d)"
              % retried.stats.scan_id)
        listed = mapping.ListScans(mapping_pb2.ListScansRequest(), timeout=10)
        check(len(listed.scans) == 1, "one scan kept after the retry")
        check(built is not None and built.stats.faces > 1000,
              "BuildMesh: %d faces" % (built.stats.faces if built else 0))
        chunks = list(mapping.GetMesh(mapping_pb2.GetMeshRequest(
            scan_id=first.stats.scan_id, max_elements_per_chunk=2000), timeout=60))
        stats = chunks[0].stats
        check(sum(len(c.x_m) for c in chunks) == stats.vertices and
              sum(len(c.face_source) for c in chunks) == stats.faces,
              "GetMesh chunks hold %d vertices, %d faces" % (stats.vertices, stats.faces))
        crc = mesh_crc32(chunks)
        check(crc == stats.crc32, "mesh CRC-32 computed in Python %d == announced %d"
              % (crc, stats.crc32))
        check(fix.map_updated and fix.map_version == 2,
              "Localize updated the map to version %d (%s)" % (fix.map_version, fix.icp.health))

        functions = planning.ListCostFunctions(planning_pb2.ListCostFunctionsRequest(), timeout=10)
        names = [f.name for f in functions.functions]
        check("distance_slope" in names, "cost functions: %s" % names)

        status = rover.GetStatus(rover_pb2.GetStatusRequest(), timeout=10)
        here = status.t_map_base_estimated.translation_m

        def plan_ahead(dx, tag):
            for dy in (0.0, 1.0, -1.0, 2.0, -2.0):
                try:
                    return planning.PlanPath(planning_pb2.PlanPathRequest(
                        request_id="py-plan-%s-%g" % (tag, dy), goal_x_m=here.x + dx,
                        goal_y_m=here.y + dy, cost_function="distance_slope",
                        parameters={"slope_weight": 2.0}, lease=token), timeout=120)
                except grpc.RpcError as e:
                    last = e
            raise last

        plan = plan_ahead(15.0, "a")
        check(len(plan.segments) >= 1 and plan.length_m > 10.0,
              "PlanPath: %.1f m in %d segments (%s)"
              % (plan.length_m, len(plan.segments), plan.cost_profile))
        check(all(segment_hash(plan.map_version, plan.cost_profile, s) == s.hash
                  for s in plan.segments),
              "every segment's hash recomputed in Python from the documented layout")
        segment = plan.segments[0]
        approval = guidance.ApproveSegment(guidance_pb2.ApproveSegmentRequest(
            request_id="py-approve-a", lease=token, plan_id=plan.plan_id, segment_index=0,
            segment_hash=segment.hash, operator_name="python", valid_for_s=300), timeout=10)
        check(approval.approval.segment_hash == segment.hash, "ApproveSegment pinned to the hash")
        check(approval.approval.operator_name == "python",
              "the approval is the certificate's: %r" % approval.approval.operator_name)

        progress, done = 0, None
        last_renew = time.monotonic()
        for msg in guidance.ExecuteSegment(guidance_pb2.ExecuteSegmentRequest(
                request_id="py-exec-a", lease=token, plan_id=plan.plan_id, segment_index=0,
                segment_hash=segment.hash, progress_rate_hz=10), timeout=300):
            if msg.WhichOneof("event") == "progress":
                progress += 1
            else:
                done = msg.done
            if time.monotonic() - last_renew > 1.0:
                renew()
                last_renew = time.monotonic()
        check(progress > 5, "ExecuteSegment streamed %d progress messages" % progress)
        check(done is not None and done.outcome == guidance_pb2.EXECUTION_OUTCOME_REACHED,
              "the segment was driven to its end: %s" % (done.message if done else None))
        end = segment.waypoints[-1]
        true_xy = done.t_map_base_true.translation_m
        err = math.hypot(true_xy.x - end.x, true_xy.y - end.y)
        check(err < 1.0, "the rover stopped %.2f m from the segment's end (truth)" % err)

        # A client killed while driving: its connection drops, the rover stops by itself.
        second, _, _ = survey("b")
        status = rover.GetStatus(rover_pb2.GetStatusRequest(), timeout=10)
        here = status.t_map_base_estimated.translation_m
        plan = plan_ahead(15.0, "b")
        segment = plan.segments[0]
        guidance.ApproveSegment(guidance_pb2.ApproveSegmentRequest(
            request_id="py-approve-b", lease=token, plan_id=plan.plan_id, segment_index=0,
            segment_hash=segment.hash, operator_name="python", valid_for_s=300), timeout=10)
        child = subprocess.Popen(
            [sys.executable, "-c", CHILD, out_dir, address, token.lease_id, str(token.epoch),
             str(plan.plan_id), str(segment.hash), certs], stdout=subprocess.PIPE, text=True)
        child.stdout.readline()  # the first progress message: driving
        status = rover.GetStatus(rover_pb2.GetStatusRequest(), timeout=10)
        check(status.state == common_pb2.ROVER_STATE_DRIVING, "the child client is driving")
        child.kill()
        child.wait()
        stopped = False
        for _ in range(100):
            status = rover.GetStatus(rover_pb2.GetStatusRequest(), timeout=10)
            if status.state != common_pb2.ROVER_STATE_DRIVING:
                stopped = True
                break
            time.sleep(0.05)
        check(stopped, "the rover stopped after its client was killed (state %s)"
              % common_pb2.RoverState.Name(status.state))
        kept = planning.GetPlan(planning_pb2.GetPlanRequest(plan_id=plan.plan_id), timeout=10)
        check(kept.segments[0].status == planning_pb2.SEGMENT_STATUS_STOPPED,
              "the segment is STOPPED: %s" % kept.segments[0].outcome)

        # E-stop: latched, Guidance not serving, cleared by the lease holder only.
        renew()
        stop = rover.EmergencyStop(rover_pb2.EmergencyStopRequest(by="python", reason="test"),
                                   timeout=10)
        check(stop.estop.latched, "EmergencyStop latched")
        check(stop.estop.by == "python", "pressed by the certificate's name: %r" % stop.estop.by)
        check(health_of("terramesh.v1.Guidance") == health_pb2.HealthCheckResponse.NOT_SERVING,
              "Guidance is NOT_SERVING while E-stopped")
        try:
            rover.ClearEmergencyStop(rover_pb2.ClearEmergencyStopRequest(), timeout=10)
            check(False, "ClearEmergencyStop without the lease is refused")
        except grpc.RpcError as e:
            check(e.code() == grpc.StatusCode.FAILED_PRECONDITION,
                  "ClearEmergencyStop without the lease is refused: %s" % e.details())
        rover.ClearEmergencyStop(rover_pb2.ClearEmergencyStopRequest(lease=token), timeout=10)
        check(health_of("terramesh.v1.Guidance") == serving, "Guidance SERVING again after clear")
        channel.close()
    finally:
        if child is not None and child.poll() is None:
            child.kill()
        if server.poll() is None:
            server.send_signal(signal.SIGTERM)
            try:
                rc = server.wait(timeout=30)
            except subprocess.TimeoutExpired:
                server.kill()
                rc = None
            check(rc == 0, "rover_server exits 0 on SIGTERM (got %r)" % rc)
    print("%d passed, %d failed" % (len(PASSED), len(FAILURES)))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
