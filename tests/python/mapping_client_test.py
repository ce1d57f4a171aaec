#!/usr/bin/python3
"""Python as an outside gRPC client of rover_server.

Generates stubs from proto/ (and a local copy of the health schema) into a temporary folder,
starts a real rover_server on a free loopback port, and checks:
  - grpc.health.v1.Health/Check: "" and "terramesh.v1.Mapping" are SERVING, an unknown
    service is NOT_FOUND;
  - server reflection lists terramesh.v1.Mapping and serves the file that defines it (what
    grpcurl-like tools need);
  - Mapping/AcquireScan streams progress then the scan's id and stats;
  - Mapping/GetScan in chunks reassembles to the announced point count and CRC-32, computed
    here independently from the documented byte layout (mapping.proto, ScanChunk);
  - Mapping/ListScans lists the scan; a bad chunk size is INVALID_ARGUMENT, an unknown id
    NOT_FOUND;
  - SIGTERM stops the server with exit code 0.
Exit code 0 when every check passes.
"""
import argparse
import os
import signal
import struct
import subprocess
import sys
import tempfile
import zlib

FAILURES = []
PASSED = []


def check(condition, what):
    (PASSED if condition else FAILURES).append(what)
    print(("ok    " if condition else "FAIL  ") + what, flush=True)


def generate_stubs(proto_dir, health_dir, out_dir):
    from grpc_tools import protoc

    args = [
        "grpc_tools.protoc",
        "-I" + proto_dir,
        "-I" + health_dir,
        "--python_out=" + out_dir,
        "--grpc_python_out=" + out_dir,
        "terramesh/v1/common.proto",
        "terramesh/v1/mapping.proto",
        "terramesh/v1/rover.proto",
        "tm_health/health.proto",
        "tm_reflection/reflection.proto",
    ]
    if protoc.main(args) != 0:
        raise SystemExit("grpc_tools.protoc failed: " + " ".join(args))


def points_crc32(chunks, has_intensity, has_time):
    crc = 0
    for c in chunks:
        buf = bytearray()
        for i in range(len(c.x_m)):
            buf += struct.pack("<dddii", c.x_m[i], c.y_m[i], c.z_m[i], c.row[i], c.col[i])
            if has_intensity:
                buf += struct.pack("<f", c.intensity[i])
            if has_time:
                buf += struct.pack("<d", c.time_offset_s[i])
        crc = zlib.crc32(bytes(buf), crc)
    return crc & 0xFFFFFFFF


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--proto-dir", required=True)
    parser.add_argument("--health-proto-dir", required=True)
    parser.add_argument("--rover-server", required=True)
    args = parser.parse_args()

    out_dir = tempfile.mkdtemp(prefix="terramesh_py_")
    generate_stubs(args.proto_dir, args.health_proto_dir, out_dir)
    sys.path.insert(0, out_dir)
    import grpc
    from terramesh.v1 import mapping_pb2, mapping_pb2_grpc, rover_pb2, rover_pb2_grpc
    from tm_health import health_pb2, health_pb2_grpc
    from tm_reflection import reflection_pb2, reflection_pb2_grpc
    from google.protobuf import descriptor_pb2

    server = subprocess.Popen(
        [args.rover_server, "--listen", "127.0.0.1:0", "--seed", "5", "--start-pose", "60,60,90"],
        stdout=subprocess.PIPE, stderr=open(os.path.join(out_dir, "server.err"), "w"),
        text=True)
    try:
        line = server.stdout.readline().strip()
        prefix = "rover_server listening on "
        check(line.startswith(prefix), "rover_server prints its address: %r" % line)
        if not line.startswith(prefix):
            return 1
        address = line[len(prefix):]
        channel = grpc.insecure_channel(address)
        grpc.channel_ready_future(channel).result(timeout=30)

        health = health_pb2_grpc.HealthStub(channel)
        serving = health_pb2.HealthCheckResponse.SERVING
        for service in ("", "terramesh.v1.Mapping"):
            r = health.Check(health_pb2.HealthCheckRequest(service=service), timeout=10)
            check(r.status == serving, "health %r is SERVING" % service)
        try:
            health.Check(health_pb2.HealthCheckRequest(service="no.such.Service"), timeout=10)
            check(False, "health of an unknown service is NOT_FOUND")
        except grpc.RpcError as e:
            check(e.code() == grpc.StatusCode.NOT_FOUND, "health of an unknown service is NOT_FOUND")

        reflection = reflection_pb2_grpc.ServerReflectionStub(channel)
        requests = [reflection_pb2.ServerReflectionRequest(list_services=""),
                    reflection_pb2.ServerReflectionRequest(
                        file_containing_symbol="terramesh.v1.Mapping")]
        answers = list(reflection.ServerReflectionInfo(iter(requests), timeout=10))
        names = [s.name for s in answers[0].list_services_response.service]
        check("terramesh.v1.Mapping" in names and "grpc.health.v1.Health" in names,
              "reflection lists the services: %s" % names)
        files = [descriptor_pb2.FileDescriptorProto.FromString(b)
                 for b in answers[1].file_descriptor_response.file_descriptor_proto]
        methods = [m.name for f in files if f.name == "terramesh/v1/mapping.proto"
                   for svc in f.service for m in svc.method]
        check(methods == ["AcquireScan", "GetScan", "ListScans", "BuildMesh", "GetMesh", "GetMap"],
              "reflection serves mapping.proto with its methods: %s" % methods)

        mapping = mapping_pb2_grpc.MappingStub(channel)
        rover = rover_pb2_grpc.RoverStub(channel)
        # Without TLS (loopback) every caller is the insecure principal; scanning needs the lease.
        lease = rover.AcquireLease(rover_pb2.AcquireLeaseRequest(request_id="py-map-lease"),
                                   timeout=10)
        check(lease.holder == "local", "without TLS the lease goes to 'local': %r" % lease.holder)
        progress = []
        done = None
        for msg in mapping.AcquireScan(mapping_pb2.AcquireScanRequest(lease=lease.lease),
                                       timeout=120):
            kind = msg.WhichOneof("event")
            if kind == "progress":
                progress.append(msg.progress.fraction)
            elif kind == "done":
                done = msg.done
        check(len(progress) >= 20, "AcquireScan streamed %d progress messages" % len(progress))
        check(progress == sorted(progress) and progress[-1] == 1.0,
              "progress is non-decreasing and ends at 1")
        check(done is not None, "AcquireScan ended with the scan's id and stats")
        if done is None:
            return 1
        stats = done.stats
        check(stats.scan_id == 1 and stats.points > 1000,
              "scan %d has %d points" % (stats.scan_id, stats.points))
        check(stats.grid.rows == 154 and stats.grid.cols == 154, "154 x 154 grid at 0.26 deg")
        check(stats.has_true_pose and abs(done.t_map_base_true.translation_m.x - 60.0) < 1e-9,
              "true poses reported")

        chunks = list(mapping.GetScan(
            mapping_pb2.GetScanRequest(scan_id=stats.scan_id, max_points_per_chunk=5000),
            timeout=60))
        expected_chunks = (stats.points + 4999) // 5000
        check(len(chunks) == expected_chunks and chunks[0].chunk_count == expected_chunks,
              "GetScan sent %d chunks" % len(chunks))
        check(chunks[0].HasField("stats") and chunks[0].stats.points_crc32 == stats.points_crc32,
              "the first chunk carries the stats")
        n = sum(len(c.x_m) for c in chunks)
        check(n == stats.points, "chunks hold %d of %d points" % (n, stats.points))
        check(all(c.first_point == i * 5000 for i, c in enumerate(chunks)), "chunks in order")
        crc = points_crc32(chunks, stats.has_intensity, stats.has_time)
        check(crc == stats.points_crc32,
              "CRC-32 computed in Python %d == announced %d" % (crc, stats.points_crc32))
        check(max(c.ByteSize() for c in chunks) < 4 * 1024 * 1024, "every chunk under 4 MiB")

        listed = mapping.ListScans(mapping_pb2.ListScansRequest(), timeout=10)
        check([s.scan_id for s in listed.scans] == [1], "ListScans lists scan 1")

        for request, code, what in (
                (mapping_pb2.GetScanRequest(scan_id=1, max_points_per_chunk=-4),
                 grpc.StatusCode.INVALID_ARGUMENT, "a bad chunk size"),
                (mapping_pb2.GetScanRequest(scan_id=42), grpc.StatusCode.NOT_FOUND,
                 "an unknown scan id")):
            try:
                list(mapping.GetScan(request, timeout=10))
                check(False, "%s is %s" % (what, code.name))
            except grpc.RpcError as e:
                check(e.code() == code, "%s is %s: %s" % (what, code.name, e.details()))
        channel.close()
    finally:
        if server.poll() is None:
            server.send_signal(signal.SIGTERM)
            try:
                rc = server.wait(timeout=20)
            except subprocess.TimeoutExpired:
                server.kill()
                rc = None
            check(rc == 0, "rover_server exits 0 on SIGTERM (got %r)" % rc)
    print("%d passed, %d failed" % (len(PASSED), len(FAILURES)))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
