#!/usr/bin/env python3
"""Fails when a source file breaks the dependency rules of docs/architecture.md.

Usage: check_layers.py ROOT          check the tree at ROOT (exit 1 and list every violation)
       check_layers.py --self-test   prove the checker catches a violation in fixtures/
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)

GRPC = r'^(grpc|grpcpp|grpc\+\+)/|\.grpc\.pb\.h$'
PROTOBUF = r'^google/protobuf/|\.pb\.h$|^proto/'
IMGUI = r'^imgui|^backends/imgui|/imgui'
GLFW = r'^GLFW/'
SQLITE = r'^sqlite3|^db/'
ASIO = r'^boost/asio|^asio'
# ROS 1 / ROS 2 headers (message packages, rosbag, roscpp_core, pluginlib, CDR).
ROS = (r'^(rosbag|ros|rosbag2\w*|rclcpp|rcutils|rcpputils|pluginlib|class_loader|console_bridge'
       r'|fastcdr|std_msgs|sensor_msgs|nav_msgs|geometry_msgs|tf2_msgs|tf|tf2|builtin_interfaces)/')
# Only the bag importer's sources may include them; its headers expose plain types.
ROS_ALLOWED = 'ground_app/importer/'

# (folder prefix, forbidden include patterns, why)
RULES = [
    ('common/', [GRPC, PROTOBUF, IMGUI, GLFW, SQLITE, ASIO, r'^rover_server/', r'^ground_app/'],
     'common/ is the pure algorithm core: no gRPC, protobuf, ImGui, GLFW, SQLite or Asio'),
    ('db/', [GRPC, PROTOBUF, r'^rover_server/', r'^ground_app/', IMGUI],
     'db/ stores core types and knows no proto or gRPC'),
    ('rover_server/', [r'^ground_app/', IMGUI, GLFW],
     'rover_server and ground_app share only proto/ and common/'),
    ('ground_app/', [r'^rover_server/'],
     'rover_server and ground_app share only proto/ and common/'),
    ('ground_app/model/', [GRPC, PROTOBUF, IMGUI, GLFW, ASIO],
     'ground_app/model has no UI or transport code'),
    ('ground_app/console/', [GRPC, PROTOBUF, IMGUI, GLFW, ASIO, r'^sqlite3'],
     'the console model is plain C++ over the RoverLink interface: no UI or transport code'),
    ('ground_app/ui/', [GRPC, PROTOBUF, r'^sqlite3', r'^db/', r'^ground_app/link/', r'^common/(terrain|registration|localization|planning|estimation|guidance|sim)/'],
     'ground_app/ui draws a snapshot of the model and emits commands'),
    ('proto/convert/', [r'^db/', IMGUI, r'^rover_server/', r'^ground_app/'],
     'proto/convert maps core types to messages only'),
]

SOURCES = ('.hpp', '.cpp', '.h', '.cc')


def violations(root: pathlib.Path):
    found = []
    for path in sorted(root.rglob('*')):
        if path.suffix not in SOURCES or not path.is_file():
            continue
        rel = path.relative_to(root).as_posix()
        if rel.startswith(('build', 'tests/')):
            continue
        text = path.read_text(errors='replace')
        for inc in INCLUDE.findall(text):
            ros_ok = rel.startswith(ROS_ALLOWED) and not rel.endswith(('.hpp', '.h'))
            if re.search(ROS, inc) and not ros_ok:
                found.append(f'{rel}: includes <{inc}>: only the bag importer\'s sources '
                             f'({ROS_ALLOWED}*.cpp) include ROS headers')
            for prefix, patterns, why in RULES:
                if rel.startswith(prefix) and any(re.search(p, inc) for p in patterns):
                    found.append(f'{rel}: includes <{inc}>: {why}')
    return found


def main():
    here = pathlib.Path(__file__).resolve().parent
    if len(sys.argv) == 2 and sys.argv[1] == '--self-test':
        bad = violations(here / 'fixtures')
        expected = {'common/bad/uses_grpc.cpp', 'common/bad/uses_sqlite.hpp',
                    'common/bad/uses_ros.cpp', 'ground_app/importer/leaks_ros.hpp'}
        hit = {v.split(':')[0] for v in bad}
        if hit != expected:
            print(f'self-test FAILED: flagged {sorted(hit)}, expected {sorted(expected)}')
            return 1
        print(f'self-test ok: {len(bad)} planted violations caught')
        return 0
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else '.').resolve()
    bad = violations(root)
    for v in bad:
        print(v)
    checked = sum(1 for p in root.rglob('*') if p.suffix in SOURCES and 'build' not in p.parts)
    print(f'layer check: {len(bad)} violations in {checked} files')
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
