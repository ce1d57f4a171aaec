#!/usr/bin/env bash
# Rebuilds docs/results.md and docs/benchmarks.md from the per-module fragments that each
# module's reproduction and benchmark write (docs/results/*.md, docs/bench/*.md).
#   scripts/assemble_docs.sh
set -euo pipefail
cd "$(dirname "$0")/.."
order=(terrain planning registration localization guidance rover_server db ui io sim)

assemble() {  # $1 = fragment folder, $2 = output, $3 = title, $4 = intro
  local dir=$1 outfile=$2
  {
    echo "# $3"
    echo
    echo "$4"
    echo
    echo "_Assembled by \`scripts/assemble_docs.sh\` from \`$dir/*.md\`; edit the fragments._"
    echo
    local seen=()
    for m in "${order[@]}"; do
      [[ -f $dir/$m.md ]] || continue
      seen+=("$m")
      # Demote the fragment's headings one level and fix relative image paths (fragments live one
      # folder down).
      sed -e 's/^#/##/' -e 's#](\.\./#](#g' "$dir/$m.md"
      echo
    done
    for f in "$dir"/*.md; do
      m=$(basename "$f" .md)
      [[ " ${seen[*]} " == *" $m "* ]] && continue
      sed -e 's/^#/##/' -e 's#](\.\./#](#g' "$f"
      echo
    done
  } > "$outfile"
  echo "assemble_docs: wrote $outfile"
}

assemble docs/results docs/results.md "Results: the paper's figures beside ours" \
  "Each section reproduces an experiment of the seed paper (Dupuis et al., CSA) in simulation, with the command that produced it. Paper figures are quoted from the seed text."
assemble docs/bench docs/benchmarks.md "Benchmarks" \
  "Google Benchmarks run by \`make bench\` (binaries in \`build-bench/bench/\`, JSON in \`build-bench/bench-results/\`). Machine: 2 cores, 24 GB, Debian 12, GCC 12, Release. Figures are medians; comparisons are ratios against the strongest baseline measured in the same run, because these machines are shared and noisy."
