#!/usr/bin/env bash
# Runs every Google Benchmark binary in BUILD/bench, writing JSON next to a console summary.
#   scripts/bench.sh build-bench [FILTER]
# Comparison libraries run on as many threads as ours: OMP_NUM_THREADS (Open3D's OpenMP) is pinned
# to 1 for every binary, and registration_bench runs once per thread count N in BENCH_THREADS
# (default "1 2") with OMP_NUM_THREADS=N and only its /threads:N benchmarks (the binary refuses
# an Open3D benchmark whose thread count is not OMP_NUM_THREADS). Each run prints its pinning.
set -euo pipefail
build=${1:-build-bench}
filter=${2:-.}
threads_list=${BENCH_THREADS:-1 2}
out=$build/bench-results
mkdir -p "$out"
echo "bench: $(nproc) cores, $(uname -m), $(date -u +%Y-%m-%dT%H:%MZ), load $(cut -d' ' -f1-3 /proc/loadavg)"
shopt -s nullglob
run() {  # name json threads binary args... (later flags override earlier ones)
  local name=$1 json=$2 threads=$3 bin=$4
  shift 4
  echo "== $name: threads $threads (ours: IcpConfig::threads = $threads; comparison libraries: OMP_NUM_THREADS=$threads)"
  OMP_NUM_THREADS=$threads "$bin" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_enable_random_interleaving=true \
    --benchmark_out="$json" --benchmark_out_format=json "$@"
}
for b in "$build"/bench/*; do
  [ -x "$b" ] || continue
  name=$(basename "$b")
  if [[ $name == ui_frame_bench ]]; then
    # A measured run of the real console window, not a Google Benchmark: it needs a display.
    echo "== $name"
    xvfb-run -a -s "-screen 0 1600x900x24" "$b" 600 | tee "$out/$name.txt"
    continue
  fi
  if [[ $name == registration_bench ]]; then
    for t in $threads_list; do
      # This thread count's ICP benchmarks (ours and Open3D's); on one thread also the 1-NN ones
      # and ours on 2 threads, interleaved with ours on 1 (our speed-up, measured in one process).
      f="/threads:$t/"
      [[ $t == 1 ]] && f="$f|BM_Icp.*/threads:2/|1NN"
      run "$name" "$out/$name.threads$t.json" "$t" "$b" --benchmark_filter="($f)" \
        --benchmark_report_aggregates_only=false
      /usr/bin/python3 "$(dirname "$0")/bench_ratios.py" "$out/$name.threads$t.json" || true
    done
    continue
  fi
  run "$name" "$out/$name.json" 1 "$b" --benchmark_filter="$filter"
done
echo "bench: JSON results in $out/"
