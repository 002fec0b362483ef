#!/bin/sh
# Run every benchmark and print its table; copy the tables into bench/RESULTS.md with the
# date and machine.  usage: bench/run.sh BUILD_DIR
set -eu
B=${1:-build}
echo "# granwave benchmarks, $(date -u +%Y-%m-%d), $(nproc) cores, $(uname -m)"
grep -m1 'model name' /proc/cpuinfo 2>/dev/null || true
for b in "$B"/bench/bench_*; do
  [ -x "$b" ] || continue
  echo
  echo "## $(basename "$b")"
  "$b"
done
# whole processes against the peers (issue 15): dense Voronoi beds, cold rendering
D=$(dirname "$0")
echo
echo "## voronoi_dense.sh"
sh "$D/voronoi_dense.sh" "$B"
echo
echo "## render_cold.sh"
sh "$D/render_cold.sh" "$B"
