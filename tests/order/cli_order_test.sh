#!/bin/sh
# granwave analyze voronoi / order end to end: help, usage and data errors with their exit
# statuses and no output left behind, and the physics of an fcc stack through the CLI
# (interior cells of volume sqrt(2)/2, q6 = 0.57452, class fcc, fields in extended XYZ).
# usage: cli_order_test.sh GRANWAVE
set -u
G=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"

absent() {
  if [ ! -e "$1" ]; then ok; else bad "$1 should not exist"; fi
}

# six ABC-stacked close-packed layers of 10 x 10 touching spheres, two frames
awk 'BEGIN {
  rh = sqrt(3) / 2; sp = sqrt(2 / 3); lx = 10; ly = 10 * rh
  for (f = 0; f < 2; f++) {
    print 600
    printf "Lattice=\"10 0 0 0 %.15f 0 0 0 20\" Properties=species:S:1:pos:R:3:id:I:1 pbc=\"T T F\" shake=%d\n", ly, 10 * f
    i = 0
    for (k = 0; k < 6; k++) {
      s = k % 3
      for (r = 0; r < 10; r++) for (c = 0; c < 10; c++) {
        x = c + 0.5 * (r % 2) + 0.5 * s; y = r * rh + s * sqrt(3) / 6
        x -= lx * int(x / lx); y -= ly * int(y / ly)
        printf "S %.17g %.17g %.17g %d\n", x, y, 0.5 + k * sp, i++
      }
    }
  }
}' > "$T/fcc.xyz"
printf '2\nLattice="4 0 0 0 4 0 0 0 4" Properties=species:S:1:pos:R:3\nS 1 1 0.5\nS 1 1 0.5\n' \
  > "$T/dup.xyz"
mkdir "$T/out"

for c in voronoi order; do
  expect 0 "$G" analyze $c --help
  contains "$T/stdout" "usage: granwave analyze $c"
done
expect 2 "$G" analyze voronoi --in "$T/fcc.xyz"
contains "$T/stderr" "missing -o"
expect 2 "$G" analyze order --in "$T/fcc.xyz" -o "$T/out/o.csv" --fields q6,q13
contains "$T/stderr" "unknown field 'q13'"
expect 2 "$G" analyze order --in "$T/fcc.xyz" -o "$T/out/o.csv" --neighbors 12nm
contains "$T/stderr" "unknown neighbour mode"
expect 2 "$G" analyze voronoi --in "$T/fcc.xyz" -o "$T/out/c.csv" --top-margin 0
expect 1 "$G" analyze voronoi --in "$T/missing.xyz" -o "$T/out/c.csv"
expect 1 "$G" analyze voronoi --in "$T/dup.xyz" -o "$T/out/c.csv"
contains "$T/stderr" "frame 0: spheres 0 and 1 have the same centre"
expect 1 "$G" analyze order --in "$T/dup.xyz" -o "$T/out/o.csv" --fields q6w
absent "$T/out/c.csv"
absent "$T/out/o.csv"
if [ -z "$(ls -A "$T/out")" ]; then ok; else bad "out/ not empty: $(ls -A "$T/out")"; fi

# cells: 1200 rows; layers 1-3 (ids 100-399) are interior rhombic dodecahedra
expect 0 "$G" analyze voronoi --in "$T/fcc.xyz" -o "$T/out/cells.csv" --layers "$T/out/vl.csv"
contains "$T/out/cells.csv" "^frame,shake,realization,index,id,x,y,z,volume,area,phi_local,faces,surface$"
n=$(awk -F, 'NR > 1 && $5 >= 100 && $5 < 400 && ($9 - sqrt(2) / 2)^2 < 1e-18 && $12 == 12 && $13 == 0' \
  "$T/out/cells.csv" | wc -l)
if [ "$n" -eq 600 ]; then ok; else bad "$n interior cells of volume sqrt(2)/2 with 12 faces, wanted 600"; fi
contains "$T/out/vl.csv" "^frame,shake,realization,layer,z_lo,z_hi,count,phi_local$"
# --digits: 14 significant digits by default, exact = the shortest round-trip text
contains "$T/out/cells.csv" ",0\.70710678118655,"
expect 0 "$G" analyze voronoi --in "$T/fcc.xyz" -o "$T/out/exact.csv" --digits exact
n=$(awk -F, 'NR > 1 && $5 >= 100 && $5 < 400 && length($9) >= 17' "$T/out/exact.csv" | wc -l)
if [ "$n" -eq 600 ]; then ok; else bad "$n interior volumes with 16+ digits under --digits exact, wanted 600"; fi
expect 0 "$G" analyze voronoi --in "$T/fcc.xyz" -o "$T/out/d3.csv" --digits 3
contains "$T/out/d3.csv" ",0\.707,"
rm -f "$T/out/exact.csv" "$T/out/d3.csv"
for d in 0 18 abc; do
  expect 2 "$G" analyze voronoi --in "$T/fcc.xyz" -o "$T/out/d.csv" --digits "$d"
  absent "$T/out/d.csv"
done

# the cell rows written by 2 and 3 threads (chunks formatted in parallel, several batches
# of them per frame) are the bytes of one thread writing row by row
awk 'BEGIN { srand(3)
  for (f = 0; f < 2; f++) {
    print 3200
    print "Lattice=\"21 0 0 0 21 0 0 0 12\" Properties=species:S:1:pos:R:3:id:I:1 pbc=\"T T F\""
    for (i = 0; i < 3200; i++)
      printf "S %.10f %.10f %.10f %d\n", 1.05 * (i % 20) + 0.1 * rand(), 1.05 * (int(i / 20) % 20) + 0.1 * rand(),
        0.5 + 1.05 * int(i / 400) + 0.1 * rand(), i
  }
}' >"$T/jit.xyz"
for d in 14 exact; do
  expect 0 "$G" analyze voronoi --in "$T/jit.xyz" -o "$T/out/t1.csv" --layers "$T/out/l1.csv" \
    --digits "$d" --threads 1 -q
  for t in 2 3; do
    expect 0 "$G" analyze voronoi --in "$T/jit.xyz" -o "$T/out/t$t.csv" --layers "$T/out/l$t.csv" \
      --digits "$d" --threads "$t" -q
    if cmp -s "$T/out/t1.csv" "$T/out/t$t.csv" && cmp -s "$T/out/l1.csv" "$T/out/l$t.csv"; then
      ok
    else
      bad "--digits $d: the CSVs of --threads $t differ from --threads 1"
    fi
  done
  n=$(wc -l <"$T/out/t1.csv")
  if [ "$n" -eq 6401 ]; then ok; else bad "$n lines in the cells CSV, wanted 6401"; fi
done
rm -f "$T"/out/t?.csv "$T"/out/l?.csv

# order: interior q6 and Minkowski q'6 of fcc, class fcc; the fields as XYZ columns
expect 0 "$G" analyze order --in "$T/fcc.xyz" --fields q6,w6,q6bar,q6w,class -o "$T/out/o.csv" \
  --xyz-out "$T/out/o.xyz" --layers "$T/out/ol.csv" --summary "$T/out/s.csv"
contains "$T/out/o.csv" "^frame,shake,realization,index,id,z,q6,w6,q6bar,q6w,class$"
n=$(awk -F, 'NR > 1 && $5 >= 100 && $5 < 400 && ($7 - 0.574524)^2 < 1e-10 && ($10 - 0.574524)^2 < 1e-10 && $11 == "fcc"' \
  "$T/out/o.csv" | wc -l)
if [ "$n" -eq 600 ]; then ok; else bad "$n interior spheres with fcc q6, q'6 and class, wanted 600"; fi
contains "$T/out/o.xyz" "Properties=species:S:1:pos:R:3:id:I:1:q6:R:1:w6:R:1:q6bar:R:1:q6w:R:1:class:I:1"
expect 0 "$G" info "$T/out/o.xyz"
contains "$T/out/ol.csv" "^frame,shake,realization,layer,z_lo,z_hi,count,disordered,fcc,hcp,bcc,ico,crystalline,z,areal_density,areal_rel,solid,psi_count,psi6_local,psi6_global,psi4_local,psi4_global$"
contains "$T/out/s.csv" "front_h"
# JSON summaries: parameters, per-frame totals, the front
expect 0 "$G" analyze voronoi --in "$T/fcc.xyz" --json "$T/out/v.json"
contains "$T/out/v.json" '"command":[[:space:]]*"analyze voronoi"'
contains "$T/out/v.json" '"cut_box_volume"'
expect 0 "$G" analyze order --in "$T/fcc.xyz" --fields q6 --json "$T/out/o.json"
contains "$T/out/o.json" '"neighbors":[[:space:]]*"12nn"'
contains "$T/out/o.json" '"crystalline_front"'
contains "$T/out/o.json" '"Q6":'
# only the fields asked for: q4 alone needs no cells, so no surface column appears
expect 0 "$G" analyze order --in "$T/fcc.xyz" --fields q4 -o -
contains "$T/stdout" "^frame,shake,realization,index,id,z,q4$"

# the crystalline front's speed: a crystal growing by one close-packed layer (sqrt(2/3)) per
# 10 shakes under a loose random gas; the fitted heights' linear fit gives that speed
awk '
# frames f = 0..6 at shake 10 f: 3 + f close-packed ABC layers of 10 x 10 touching spheres,
# then a random loose gas (random sequential addition) 4 diameters deep above them
BEGIN {
  srand(7); rh = sqrt(3) / 2; sp = sqrt(2 / 3); lx = 10; ly = 10 * rh
  for (f = 0; f < 7; f++) {
    K = 3 + f; n = 0
    for (k = 0; k < K; k++) {
      s = k % 3
      for (r = 0; r < 10; r++) for (c = 0; c < 10; c++) {
        x = c + 0.5 * (r % 2) + 0.5 * s; y = r * rh + s * sqrt(3) / 6
        x -= lx * int(x / lx); y -= ly * int(y / ly)
        X[n] = x; Y[n] = y; Z[n] = 0.5 + k * sp; n++
      }
    }
    z0 = 0.5 + (K - 1) * sp + 1; m0 = n
    for (tries = 0; tries < 20000 && n - m0 < 180; tries++) {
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
}
' > "$T/grow.xyz"
expect 0 "$G" analyze order --in "$T/grow.xyz" --fields q6,class --dz 0.5 --speed-window 100 \
  --json "$T/out/grow.json"
n=$(grep -o '"speed":[^,}]*' "$T/out/grow.json" | awk '{ v = $2 + 0; if (v > 0.0816 - 0.008 && v < 0.0816 + 0.008) k++ } END { print k + 0 }')
if [ "$n" -eq 7 ]; then ok; else bad "$n of 7 frames have a front speed within 0.008 of 0.0816"; fi
expect 2 "$G" analyze order --in "$T/grow.xyz" --json "$T/out/g2.json" --speed-window 0
absent "$T/out/g2.json"

finish cli_order_test
