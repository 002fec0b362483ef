#!/bin/sh
# Instructions executed by a fixed short anneal, counted by valgrind's callgrind: a speed
# figure that does not depend on what else the machine runs, for comparing two builds of
# the simulator (a shared VM's times vary by 10-30 %; this count by well under 0.1 %).
# It leaves caches and branch prediction out, so confirm a gain with interleaved timings.
#
# usage: bench/sim_instructions.sh GRANWAVE [BED.xyz]
#   without BED, a cooperative bed of 1300 spheres (10 x 10, seed 1) is deposited first.
set -eu
G=$1
command -v valgrind >/dev/null || { echo "sim_instructions: needs valgrind (apt-get install valgrind)" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
BED=${2:-}
if [ -z "$BED" ]; then
  BED="$T/bed.xyz"
  "$G" sim deposit --n 1300 --box 10x10 --seed 1 -o "$BED" -q
fi
# the seed's schedule squeezed into 20 shakes: A from 0.05 to 1 by 0.05
valgrind --tool=callgrind --callgrind-out-file="$T/cg" "$G" sim anneal --in "$BED" --every 0 \
  --ramp 0.05,1.0 --step 0.05 --at 0.5,1.0 -q -o "$T/run.xyz" 2>"$T/vg.txt"
grep -o 'Collected : [0-9]*' "$T/vg.txt" | awk '{printf "instructions %s (%.3f G)\n", $3, $3 / 1e9}'
cksum <"$T/run.xyz" | awk '{print "trajectory cksum " $1}'
