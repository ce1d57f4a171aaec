#!/usr/bin/env bash
# The console's screenshots for docs/operator-guide.md ("The console") and the README: a real
# rover_server (seed 7, lockstep clock), a mission archive made by `ground_app mission run`, and the
# console under Xvfb driven by xdotool (the same clicks as tests/ui/window_test.cpp).
#   tests/ui/make_screenshots.sh BUILD_DIR OUT_DIR      (e.g. build-ui docs/img)
set -euo pipefail
build=${1:?build dir}
out=${2:?output dir}
bin=$build/bin
work=$(mktemp -d)
trap 'kill ${app_pid:-} ${server_pid:-} 2>/dev/null || true; [ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT

"$bin/rover_server" --listen 127.0.0.1:0 --seed 7 --start-pose 15,15,69 \
  >"$work/server.out" 2>"$work/server.err" &
server_pid=$!
for _ in $(seq 100); do grep -q listening "$work/server.out" && break; sleep 0.2; done
addr=$(sed -n 's/rover_server listening on //p' "$work/server.out")
"$bin/ground_app" mission run docs/missions/demo.yaml --server "$addr" --archive "$work/demo.db" \
  --picture - >"$work/mission.out"

# A fresh rover for the console (the mission moved the first one).
kill $server_pid; wait $server_pid || true
"$bin/rover_server" --listen 127.0.0.1:0 --seed 7 --start-pose 15,15,69 \
  >"$work/server.out" 2>"$work/server.err" &
server_pid=$!
for _ in $(seq 100); do grep -q listening "$work/server.out" && break; sleep 0.2; done
addr=$(sed -n 's/rover_server listening on //p' "$work/server.out")

mkdir -p "$work/shots"
xvfb-run -a -s "-screen 0 1600x900x24 -ac" sh -c 'echo "display $DISPLAY"; echo "pid $$"; exec "$0" "$@"' \
  "$bin/ground_app" --server "$addr" --archive "$work/demo.db" --layout-json "$work/layout.json" \
  --shot-dir "$work/shots" --operator docs >"$work/console.out" 2>"$work/console.err" &
for _ in $(seq 100); do grep -q '^pid' "$work/console.out" && break; sleep 0.2; done
export DISPLAY=$(sed -n 's/^display //p' "$work/console.out")
app_pid=$(sed -n 's/^pid //p' "$work/console.out")
win=$(xdotool search --sync --name "Terramesh console" | head -1)

layout() { python3 -c "import json,sys; print(eval(sys.argv[1], {'l': json.load(open('$work/layout.json'))}))" "$1"; }
wait_for() {  # a Python expression over the layout `l`
  for _ in $(seq 300); do
    [ "$(layout "$1" 2>/dev/null || echo False)" = True ] && return 0
    sleep 0.1
  done
  echo "timed out waiting for $1" >&2
  return 1
}
click_widget() {
  wait_for "'$1' in l['widgets']"
  read -r x y < <(layout "' '.join(str(int((l['widgets']['$1'][i] + l['widgets']['$1'][i+2]) / 2)) for i in (0, 1))")
  # Hover first: some ImGui items (tabs) need the mouse over them the frame before the press.
  xdotool mousemove --window "$win" "$x" "$y"
  sleep 0.3
  xdotool click 1
  sleep 0.5
}
shot() {  # F12 -> shot-N.png, copied as $out/console-$1.png (resized to keep it small)
  local n
  n=$(ls "$work/shots" | wc -l)
  xdotool windowfocus "$win"
  xdotool mousemove --window "$win" 1000 300 key F12
  for _ in $(seq 100); do [ "$(ls "$work/shots" | wc -l)" -gt "$n" ] && break; sleep 0.1; done
  convert "$work/shots/shot-$((n + 1)).png" -resize 1280x -colors 128 "PNG8:$out/console-$1.png"
}
project() {  # x y -> pixel of the map point (x, y, the camera target's z), as the console projects
  python3 - "$work/layout.json" "$1" "$2" <<'PY'
import json, math, sys
l = json.load(open(sys.argv[1])); c = l['camera']; v = l['view']
t = c['target_m']; y, p, d = c['yaw_rad'], c['pitch_rad'], c['distance_m']
eye = [t[0] + d*math.cos(p)*math.cos(y), t[1] + d*math.cos(p)*math.sin(y), t[2] + d*math.sin(p)]
P = [float(sys.argv[2]), float(sys.argv[3]), t[2]]
f = [t[i] - eye[i] for i in range(3)]; n = math.sqrt(sum(a*a for a in f)); f = [a/n for a in f]
s = [f[1], -f[0], 0.0]; n = math.sqrt(sum(a*a for a in s)); s = [a/n for a in s]
u = [s[1]*f[2] - s[2]*f[1], s[2]*f[0] - s[0]*f[2], s[0]*f[1] - s[1]*f[0]]
q = [P[i] - eye[i] for i in range(3)]
xc, yc, zc = sum(s[i]*q[i] for i in range(3)), sum(u[i]*q[i] for i in range(3)), -sum(f[i]*q[i] for i in range(3))
k = 1.0 / math.tan(c['fov_y_rad'] / 2); aspect = v[2] / v[3]
nx, ny = k / aspect * xc / -zc, k * yc / -zc
print(int(v[0] + (nx + 1) / 2 * v[2]), int(v[1] + (1 - ny) / 2 * v[3]))
PY
}

wait_for "l['map_generation'] >= 1"
sleep 1
click_widget lease
read -r gx gy < <(project 50 108)
xdotool mousemove --window "$win" "$gx" "$gy" click 1
click_widget set_goal
click_widget plan
click_widget approve_0
sleep 1
shot plan
click_widget execute_0
sleep 8
shot drive
xdotool mousemove --window "$win" 1000 300 key space
sleep 2
shot estop
click_widget acknowledge
click_widget tab_archive
wait_for "any(k.startswith('mission_') for k in l['widgets'])"
click_widget "$(layout "sorted(k for k in l['widgets'] if k.startswith('mission_'))[-1]")"
wait_for "any(k.startswith('load_mesh_') for k in l['widgets'])"
click_widget "$(layout "sorted(k for k in l['widgets'] if k.startswith('load_mesh_'))[-1]")"
sleep 2
shot archive
ls -la "$out"/console-*.png
