#!/bin/sh
# bench/sim_work_precision.sh GRANWAVE [A] [T] [R] -- final central phi and its ensemble error
# against run time, for the recompression step delta and the Monte Carlo sweeps per shake.
# Each row: R realizations (independent cooperative beds and noise) shaken T times at A;
# phi is each realization's mean over its last T/5 shakes, then mean +- standard error.
# Run time is CPU time (user + system) per shake, so a busy machine does not inflate it.
set -eu
G="$1"; A="${2:-0.5}"; T="${3:-100}"; R="${4:-4}"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
"$G" sim deposit --n 1300 --box 10x10 --seed 1 --realizations "$R" --threads 1 -o "$W/beds.xyz" -q
printf '| delta | sweeps | phi (mean +- SE) | Z (mean) | CPU s per shake |\n|---|---|---|---|---|\n'
row() {
  d=$1; k=$2
  /usr/bin/time -f '%U %S' -o "$W/cpu" "$G" sim shake --in "$W/beds.xyz" --amplitude "$A" \
    --shakes "$T" --every 0 --seed 7 --realizations "$R" --threads 1 --delta "$d" --sweeps "$k" \
    -o "$W/run.xyz" --log "$W/run.csv" -q
  secs=$(awk '{print $1 + $2}' "$W/cpu")
  awk -F, -v T="$T" -v R="$R" -v d="$d" -v k="$k" -v secs="$secs" '
    NR > 1 && $2 > T - T / 5 { s[$1] += $6; z[$1] += $7; c[$1]++ }
    END {
      for (r in s) { m = s[r] / c[r]; sum += m; sq += m * m; zs += z[r] / c[r]; n++ }
      mean = sum / n; var = (sq - n * mean * mean) / (n - 1); if (var < 0) var = 0
      printf "| %s | %s | %.4f +- %.4f | %.3f | %.3f |\n", d, k, mean, sqrt(var / n), zs / n, secs / (T * R)
    }' "$W/run.csv"
}
for d in 0.1 0.05 0.02 0.01 0.005; do row "$d" 1; done
for k in 2 4; do row 0.02 "$k"; done
