#!/usr/bin/env bash
# The main job, called by `make demo` after the build: a team's certificates made with
# `ground_app certs init` (a CA, the rover, the operator "demo" and the observer "watcher");
# rover_server on the simulated world (seed 7, the rover at (15, 15) m heading 69 deg, its clock
# 20x the wall clock) serving mTLS in the background on a free loopback port; `ground_app mission
# run docs/missions/demo.yaml` as "demo" drives it to the goal 100 m away in 20-30 m segments,
# replanning on every scan, archiving everything (the rover's audit trail too); the summary; the
# server stopped cleanly (also on failure or Ctrl-C).
#   scripts/demo.sh BUILD_DIR
#   DEMO_OUT=folder for the archive and the picture (default out/), DEMO_SEED, DEMO_START,
#   DEMO_TIME_SCALE, DEMO_MISSION override the defaults.
set -euo pipefail

BUILD=${1:?usage: scripts/demo.sh BUILD_DIR}
BIN=$BUILD/bin
OUT=${DEMO_OUT:-out}
SEED=${DEMO_SEED:-7}
START=${DEMO_START:-15,15,69}
TIME_SCALE=${DEMO_TIME_SCALE:-20}
MISSION=${DEMO_MISSION:-docs/missions/demo.yaml}
for b in rover_server ground_app; do
  [[ -x $BIN/$b ]] || { echo "demo: $BIN/$b is not built (run make build)" >&2; exit 1; }
done
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
ARCHIVE=$OUT/demo.db
PICTURE=$OUT/demo.png
rm -f "$ARCHIVE" "$ARCHIVE-wal" "$ARCHIVE-shm" "$PICTURE"
LOG=$(mktemp -d "${TMPDIR:-/tmp}/terramesh_demo.XXXXXX")
CERTS=$OUT/certs
rm -rf "$CERTS"
"$BIN/ground_app" certs init "$CERTS" --team demo --operators demo --observers watcher >/dev/null

SERVER_PID=""
stop_server() {
  if [[ -n $SERVER_PID ]] && kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -TERM "$SERVER_PID"
    local rc=0
    wait "$SERVER_PID" || rc=$?
    SERVER_PID=""
    return $rc
  fi
  SERVER_PID=""
}
trap 'stop_server || true' EXIT
trap 'echo "demo: interrupted" >&2; exit 130' INT TERM

"$BIN/rover_server" --listen 127.0.0.1:0 --seed "$SEED" --start-pose "$START" \
  --time-scale "$TIME_SCALE" --tls-dir "$CERTS" >"$LOG/server.out" 2>"$LOG/server.err" &
SERVER_PID=$!
ADDRESS=""
for _ in $(seq 1 600); do
  if read -r line <"$LOG/server.out" 2>/dev/null && [[ $line == "rover_server listening on "* ]]; then
    ADDRESS=${line#rover_server listening on }
    break
  fi
  kill -0 "$SERVER_PID" 2>/dev/null || break
  sleep 0.1
done
if [[ -z $ADDRESS ]]; then
  echo "demo: rover_server did not start:" >&2
  cat "$LOG/server.err" >&2
  exit 1
fi

echo "Terramesh demo: world seed $SEED, rover at (x, y, yaw) = ($START) m, m, deg," \
  "rover clock ${TIME_SCALE}x; rover_server on $ADDRESS"
echo "Identities: rover_server serves mTLS with $CERTS/rover.pem (team CA $CERTS/ca.pem);" \
  "the mission runs as 'demo' (operator, $CERTS/demo.pem)"
echo "Mission $MISSION -> archive $ARCHIVE"
rc=0
"$BIN/ground_app" mission run "$MISSION" --server "$ADDRESS" --archive "$ARCHIVE" \
  --picture "$PICTURE" --tls-dir "$CERTS" --identity demo || rc=$?
stop_server || { echo "demo: rover_server did not stop cleanly (log: $LOG/server.err)" >&2; exit 1; }
echo
echo "Archive:"
"$BIN/ground_app" archive ls --archive "$ARCHIVE" | sed -n '1,3p' | sed 's/^/  /'
echo "Audit: $("$BIN/ground_app" archive show --archive "$ARCHIVE" audit | head -n 1)" \
  "(ground_app archive show --archive $ARCHIVE audit)"
echo "Picture: $PICTURE"
exit $rc
