#!/bin/sh
# bench/sim_seed_claims.sh GRANWAVE [R] [T_LOW] [T_HIGH] [THREADS] -- the seed's claims with
# statistics: at A = 0.05 against A = 0.5, the steady central phi (higher at low A), the final
# Z (lower at low A) and the time to the steady state (shorter at high A).
# R realizations (independent cooperative beds and noise); steady values are means over the
# last fifth of the run; tau90 is the first shake at which the ensemble-mean phi, smoothed
# over 11 shakes, has made 90 % of its rise.  Errors are standard errors over realizations.
set -eu
G="$1"; R="${2:-4}"; TL="${3:-1500}"; TH="${4:-300}"; TH_="${5:-2}"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
"$G" sim deposit --n 1300 --box 10x10 --seed 1 --realizations "$R" --threads "$TH_" -o "$W/beds.xyz" -q
printf '| A | shakes | phi0 | steady phi (+- SE) | final Z (+- SE) | tau90 (shakes) | s per shake |\n|---|---|---|---|---|---|---|\n'
for spec in "0.05 $TL" "0.5 $TH"; do
  set -- $spec
  t0=$(date +%s)
  "$G" sim shake --in "$W/beds.xyz" --amplitude "$1" --shakes "$2" --every 0 --seed 11 \
    --realizations "$R" --threads "$TH_" -o "$W/run.xyz" --log "$W/run.csv" -q
  t1=$(date +%s)
  awk -F, -v A="$1" -v T="$2" -v R="$R" -v secs="$((t1 - t0))" -v th="$TH_" '
    NR > 1 { phi[$2] += $6 / R; if ($2 > T - T / 5) { s[$1] += $6; z[$1] += $7; c[$1]++ }
             if ($2 == T) zf[$1] = $7 }
    END {
      for (r in s) { m = s[r] / c[r]; sum += m; sq += m * m; zz += zf[r]; zq += zf[r] * zf[r]; n++ }
      mean = sum / n; se = sqrt(((sq - n * mean * mean) > 0 ? (sq - n * mean * mean) : 0) / (n - 1) / n)
      zm = zz / n; zse = sqrt(((zq - n * zm * zm) > 0 ? (zq - n * zm * zm) : 0) / (n - 1) / n)
      target = phi[0] + 0.9 * (mean - phi[0]); tau = -1
      for (t = 5; t <= T - 5 && tau < 0; t++) {
        w = 0; for (u = t - 5; u <= t + 5; u++) w += phi[u] / 11
        if (w >= target) tau = t
      }
      printf "| %s | %d | %.4f | %.4f +- %.4f | %.3f +- %.3f | %d | %.3f |\n", A, T, phi[0], mean, se, zm, zse, tau, secs * th / (T * R)
    }' "$W/run.csv"
done
