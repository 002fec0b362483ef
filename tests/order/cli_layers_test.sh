#!/bin/sh
# granwave analyze order, layer by layer: --layer-cut auto on an fcc(111) stack finds its
# close-packed layers (0.816 apart, psi6 = 1, close-packed areal density) where 1-diameter
# slabs alias it; the psi4 / psi6 fields in the CSV and --xyz-out; the ordered front of a
# growing crystal and its speed in JSON; and bad options, each a one-line usage error
# naming the option, exit 2, nothing written.
# usage: cli_layers_test.sh GRANWAVE
set -u
G=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"

# frames f = 0..NF-1 at shake 10 f: K0 + f ABC close-packed layers of 10 x 10 touching
# spheres, then (GAS = 1) random loose spheres 4 diameters deep above them
stack() {
  awk -v NF_="$1" -v K0="$2" -v GAS="$3" 'BEGIN {
    srand(7); rh = sqrt(3) / 2; sp = sqrt(2 / 3); lx = 10; ly = 10 * rh
    for (f = 0; f < NF_; f++) {
      K = K0 + f; n = 0
      for (k = 0; k < K; k++) {
        s = k % 3
        for (r = 0; r < 10; r++) for (c = 0; c < 10; c++) {
          x = c + 0.5 * (r % 2) + 0.5 * s; y = r * rh + s * sqrt(3) / 6
          x -= lx * int(x / lx); y -= ly * int(y / ly)
          X[n] = x; Y[n] = y; Z[n] = 0.5 + k * sp; n++
        }
      }
      z0 = 0.5 + (K - 1) * sp + 1; m0 = n
      for (tries = 0; GAS && tries < 20000 && n - m0 < 180; tries++) {
        x = lx * rand(); y = ly * rand(); z = z0 + 4 * rand(); okp = 1
        for (j = m0; j < n && okp; j++) {
          dx = x - X[j]; dy = y - Y[j]; dz = z - Z[j]
          dx -= lx * int(2 * dx / lx); dy -= ly * int(2 * dy / ly)
          if (dx * dx + dy * dy + dz * dz < 1) okp = 0
        }
        if (okp) { X[n] = x; Y[n] = y; Z[n] = z; n++ }
      }
      print n
      printf "Lattice=\"10 0 0 0 %.15f 0 0 0 30\" Properties=species:S:1:pos:R:3:id:I:1 pbc=\"T T F\" shake=%d\n", ly, 10 * f
      for (i = 0; i < n; i++) printf "S %.17g %.17g %.17g %d\n", X[i], Y[i], Z[i], i
    }
  }'
}
stack 1 8 0 > "$T/fcc.xyz"
stack 7 3 1 > "$T/grow.xyz"
mkdir "$T/out"

# help names the new options
expect 0 "$G" analyze order --help
for o in --layer-cut --psi-cutoff --front-by --front-level psi6; do
  contains "$T/stdout" -- "$o"
done

# bad input: one line naming the option, exit 2, nothing written
one_line_error() { # OPTION ARGS...: the run fails with exit 2 and one line naming OPTION
  opt=$1
  shift
  expect 2 "$G" analyze order --in "$T/fcc.xyz" --layers "$T/out/l.csv" -o "$T/out/o.csv" "$@"
  # the message is one line naming the option; the usual hint to --help may follow
  if [ "$(grep -c '^granwave analyze order: ' "$T/stderr")" -eq 1 ] &&
    head -n 1 "$T/stderr" | grep -q -- "^granwave analyze order: $opt "; then ok
  else bad "not one error line naming $opt: $(cat "$T/stderr")"; fi
}
one_line_error --psi-cutoff --psi-cutoff abc
one_line_error --psi-cutoff --psi-cutoff -1
one_line_error --psi-cutoff --psi-cutoff 0
one_line_error --layer-cut --layer-cut abc
one_line_error --layer-cut --layer-cut -0.5
one_line_error --layer-cut --layer-cut 0
one_line_error --dz --dz -1
one_line_error --dz --dz x1
one_line_error --layer-cut --layer-cut auto --dz 0.5
one_line_error --front-by --front-by fcc
one_line_error --front-level --front-level 1.5
one_line_error --front-level --front-level nan
if [ -z "$(ls -A "$T/out")" ]; then ok; else bad "out/ not empty: $(ls -A "$T/out")"; fi
# a cutoff wider than half the box is a runtime error of the frame, nothing written
expect 1 "$G" analyze order --in "$T/fcc.xyz" --layers "$T/out/l.csv" --psi-cutoff 5
contains "$T/stderr" "cutoff"
if [ -z "$(ls -A "$T/out")" ]; then ok; else bad "out/ not empty: $(ls -A "$T/out")"; fi

# --layer-cut auto: 8 layers of 100, spacing sqrt(2/3), psi6 = 1, areal_rel = 1
expect 0 "$G" analyze order --in "$T/fcc.xyz" --fields q6,psi6,psi4 --layer-cut auto \
  --layers "$T/out/auto.csv" --summary "$T/out/s.csv" -o "$T/out/o.csv" --xyz-out "$T/out/o.xyz"
n=$(awk -F, 'NR > 1 && $7 == 100 && ($19 - 1)^2 < 1e-20 && ($20 - 1)^2 < 1e-20 && ($16 - 1)^2 < 1e-20' \
  "$T/out/auto.csv" | wc -l)
if [ "$n" -eq 8 ]; then ok; else bad "$n automatic layers of 100 with psi6 = 1, wanted 8"; fi
sp=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i } NR == 2 { print $c["layer_spacing"] }' "$T/out/s.csv")
if awk -v s="$sp" 'BEGIN { exit !((s - sqrt(2 / 3))^2 < 1e-18) }'; then ok; else bad "layer spacing $sp, wanted 0.8164966"; fi
contains "$T/out/s.csv" "layers,layer_spacing,ordered_h,ordered_h_err,ordered_layers,ordered_why,A,branch,ramp$"
contains "$T/out/o.csv" "^frame,shake,realization,index,id,z,q6,psi6,psi4$"
contains "$T/out/o.xyz" "Properties=species:S:1:pos:R:3:id:I:1:q6:R:1:psi6:R:1:psi4:R:1"
n=$(awk -F, 'NR > 1 && ($8 - 1)^2 < 1e-20 && $9 * $9 < 1e-20' "$T/out/o.csv" | wc -l)
if [ "$n" -eq 800 ]; then ok; else bad "$n spheres with psi6 = 1 and psi4 = 0, wanted 800"; fi
expect 0 "$G" info "$T/out/o.xyz"
# slabs of 1 alias the stack: some slab holds two layers, whose psi6 cancels
expect 0 "$G" analyze order --in "$T/fcc.xyz" --fields psi6 --layers "$T/out/slab.csv"
n=$(awk -F, 'NR > 1 && $7 == 200 && $19 < 0.5' "$T/out/slab.csv" | wc -l)
if [ "$n" -ge 1 ]; then ok; else bad "no aliased slab of 200 spheres with low psi6"; fi
# --dz is --layer-cut D
expect 0 "$G" analyze order --in "$T/fcc.xyz" --fields psi6 --layers "$T/out/slab2.csv" --layer-cut 1
if cmp -s "$T/out/slab.csv" "$T/out/slab2.csv"; then ok; else bad "--layer-cut 1 differs from the default"; fi

# the ordered front of a crystal growing one layer per 10 shakes: speed sqrt(2/3)/10
expect 0 "$G" analyze order --in "$T/grow.xyz" --fields q6 --layer-cut auto --speed-window 100 \
  --json "$T/out/grow.json"
contains "$T/out/grow.json" '"layer_cut":[[:space:]]*"auto"'
contains "$T/out/grow.json" '"psi_cutoff":[[:space:]]*1.4'
n=$(grep -o '"ordered_speed":[^,}]*' "$T/out/grow.json" | awk '{ v = $2 + 0; if (v > 0.0816 - 0.008 && v < 0.0816 + 0.008) k++ } END { print k + 0 }')
if [ "$n" -eq 7 ]; then ok; else bad "$n of 7 frames have an ordered-front speed within 0.008 of 0.0816"; fi
n=$(grep -o '"ordered_h_err":[^,}]*' "$T/out/grow.json" | awk '{ v = $2 + 0; if (v > 0 && v < 0.8165) k++ } END { print k + 0 }')
if [ "$n" -eq 7 ]; then ok; else bad "$n of 7 frames have an ordered-front error in (0, 0.8165)"; fi
expect 0 "$G" analyze order --in "$T/grow.xyz" --fields q6 --front-by solid --summary "$T/out/gs.csv"
n=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { h = $c["ordered_h"]; top = 0.5 + (2 + NR - 1) * sqrt(2 / 3); if (h != "" && (h - top)^2 < 2 / 3) k++ }
  END { print k + 0 }' "$T/out/gs.csv")
if [ "$n" -eq 7 ]; then ok; else bad "$n of 7 solid-fraction fronts within a layer spacing of the crystal's top"; fi

finish cli_layers_test
