#!/usr/bin/env bash
# Instructions per robust estimate (callgrind, repeatable on a noisy host) for the four
# benchmark configurations: inclusive count of `estimate::solve` (the loop and polish; the
# input validation and normalisation are a few % more) divided by the number of problems.
#   scripts/instr_count.sh [extra args for robust_profile, e.g. norefine]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet --profile bench -p homog-core --features synth --example robust_profile
bin=target/release/examples/robust_profile
extra=("$@")
for cfg in "200 0.3" "1000 0.5" "1000 0.8" "5000 0.5"; do
    set -- $cfg  # N, outlier ratio
    out=$(mktemp)
    valgrind --tool=callgrind --callgrind-out-file="$out" "$bin" "$1" "$2" 10 "${extra[@]}" >/dev/null 2>&1
    ir=$(callgrind_annotate --inclusive=yes "$out" 2>/dev/null | awk '/estimate::solve \[/ && !f {gsub(",","",$1); print $1; f=1}')
    awk -v n="$1" -v r="$2" -v ir="$ir" 'BEGIN { printf "N=%5s outliers=%s  %8.0f instructions per estimate\n", n, r, ir / 10 }'
    rm -f "$out"
done
