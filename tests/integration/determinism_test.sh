#!/usr/bin/env bash
# The lockstep clock's promise, checked end to end: the demo mission (scripts/demo.sh: a real
# rover_server over mTLS, `ground_app mission run`, a real SQLite archive) run twice on the same
# seed, once beside CPU hogs that load every core, gives the same archive content (the SHA-256 of
# `ground_app archive digest`: every scan's points, mesh, map, plan, approval, execution outcome,
# telemetry sample and rover event) and the same mission summary to the millimetre.
#   determinism_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
SRC=${1:?usage: determinism_test.sh SOURCE_DIR BUILD_DIR}
BUILD=$(cd "${2:?usage: determinism_test.sh SOURCE_DIR BUILD_DIR}" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/terramesh_determinism.XXXXXX")
HOGS=()
cleanup() {
  for pid in "${HOGS[@]}"; do kill "$pid" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT

run_demo() {  # run_demo NAME
  if ! (cd "$SRC" && DEMO_OUT="$WORK/$1" scripts/demo.sh "$BUILD" >"$WORK/$1.out" 2>&1); then
    echo "FAIL: the demo run '$1' failed:" >&2
    cat "$WORK/$1.out" >&2
    exit 1
  fi
  "$BUILD/bin/ground_app" archive digest --archive "$WORK/$1/demo.db" 1 >"$WORK/$1.digest"
  # The summary's figures (not its wall-clock stage times).
  grep -E '^  (goals reached|distance driven|final position|estimate error|to the last goal)' \
    "$WORK/$1.out" >"$WORK/$1.summary"
}

run_demo quiet
for _ in $(seq 1 "$(nproc)"); do
  (while :; do :; done) &
  HOGS+=($!)
done
run_demo loaded
for pid in "${HOGS[@]}"; do kill "$pid" 2>/dev/null || true; done
HOGS=()

status=0
if ! diff -u "$WORK/quiet.digest" "$WORK/loaded.digest"; then
  echo "FAIL: the archive's content differs between the quiet and the loaded run" >&2
  status=1
fi
if ! diff -u "$WORK/quiet.summary" "$WORK/loaded.summary"; then
  echo "FAIL: the mission summary differs between the quiet and the loaded run" >&2
  status=1
fi
[[ -s $WORK/quiet.summary ]] || { echo "FAIL: no mission summary in the demo's output" >&2; status=1; }
if [[ $status -eq 0 ]]; then
  echo "same archive digest in both runs: $(head -n 1 "$WORK/quiet.digest")"
  cat "$WORK/quiet.summary"
fi
exit $status
