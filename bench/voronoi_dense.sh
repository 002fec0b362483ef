#!/bin/sh
# Voronoi cells of dense beds as users meet them (issue 15): whole processes reading a
# file on disk, granwave `analyze voronoi` (1 thread and all cores) against the voro++
# command line, interleaved, median and range of RUNS runs.
# usage: bench/voronoi_dense.sh BUILD_DIR [RUNS] [TILES...]
#   TILES: lateral tilings of the 1300-sphere 10 x 10 beds (default 9: 9 x 9 = 105 300
#   spheres; 28 gives 1 019 200).  BEDS="coop fcc" (environment) limits the beds.
# Beds: granwave sim deposit (cooperative, sequential), the sequential bed shaken at
# A = 0.05 for 300 shakes ("shaken"), each tiled laterally; and a jittered fcc stack.
# Same output on both sides: granwave's per-sphere CSV (position, volume, area, phi,
# faces, surface) and voro++ -c "%i %q %v %s %f %n" (id, position, volume, faces,
# face areas, neighbours).  Both x-y periodic with a wall at z = 0; voro++'s container
# z runs from 0 to granwave's top cut (highest centre + 0.5, --top-margin's default).
# The last column is the 1-minute load average before and after a bed's runs (the
# machine may be shared: the ratios, taken per round, are the figure to read).
set -eu
B=${1:-build}
RUNS=${2:-5}
shift $(($# > 2 ? 2 : $#))
TILES=${*:-9}
BEDS=${BEDS:-coop seq shaken fcc}
G=$(cd "$B" && pwd)/granwave
W=$(mktemp -d "${TMPDIR:-/tmp}/voronoi_dense.XXXXXX")
trap 'rm -rf "$W"' EXIT
command -v voro++ >/dev/null || { echo "voro++ not installed: skipped"; exit 0; }

"$G" sim deposit --n 1300 --box 10x10 --seed 1 -o "$W/coop1.xyz" -q
"$G" sim deposit --n 1300 --box 10x10 --seed 1 --mode sequential -o "$W/seq1.xyz" -q
"$G" sim shake --in "$W/seq1.xyz" -A 0.05 -T 300 --every 300 -o "$W/sh.xyz" --log none -q
# the last frame of the shaken run
awk 'NR == 1 { n = $1 } NR > n + 2 { print }' "$W/sh.xyz" \
  >"$W/shaken1.xyz"

# tile a one-frame 10 x 10 bed k x k times laterally (positions and ids only)
tile() {
  awk -v k="$2" 'NR == 1 { n = $1; print n * k * k; next }
    NR == 2 { print "Lattice=\"" 10 * k " 0 0 0 " 10 * k " 0 0 0 40\" " \
                    "Properties=species:S:1:pos:R:3:id:I:1 pbc=\"T T F\""; next }
    NR <= n + 2 { x[NR] = $2; y[NR] = $3; z[NR] = $4 }
    END { id = 0
      for (a = 0; a < k; a++) for (b = 0; b < k; b++) for (j = 3; j <= n + 2; j++)
        printf "X %.10f %.10f %.10f %d\n", x[j] + 10 * a, y[j] + 10 * b, z[j], id++ }' "$1"
}

# a jittered fcc stack: m x m cubic cells of side sqrt(2) (contact distance 1), h high
fcc() {
  awk -v m="$1" -v h="$2" 'BEGIN { a = sqrt(2); srand(7); L = m * a
    print 4 * m * m * h
    print "Lattice=\"" L " 0 0 0 " L " 0 0 0 " h * a + 2 "\" Properties=species:S:1:pos:R:3:id:I:1 pbc=\"T T F\""
    split("0 0 0 0.5 0.5 0 0.5 0 0.5 0 0.5 0.5", o, " "); id = 0
    for (k = 0; k < h; k++) for (i = 0; i < m; i++) for (j = 0; j < m; j++) for (b = 0; b < 4; b++)
      printf "X %.10f %.10f %.10f %d\n", ((i + o[3*b+1] + 0.25) * a + 0.02 * (rand() - 0.5) + L) % L,
        ((j + o[3*b+2] + 0.25) * a + 0.02 * (rand() - 0.5) + L) % L,
        0.5 + (k + o[3*b+3]) * a + 0.02 * (rand() - 0.5), id++ }'
}

# voro++ input (id x y z) and its container from a one-frame XYZ bed
vinput() {
  awk 'NR == 2 { match($0, /Lattice="[^"]*"/); split(substr($0, RSTART + 9, RLENGTH - 10), l, " ")
                 lx = l[1]; ly = l[5] }
       NR > 2 { print $5, $2, $3, $4 >"/dev/stdout"; if ($4 > zmax) zmax = $4 }
       END { printf "0 %s 0 %s 0 %.10f\n", lx, ly, zmax + 0.5 >"/dev/stderr" }' "$1" \
    >"$2" 2>"$2.box"
}

# whole-process wall time, peak RSS and CPU time (user + system) of a command
timed() {
  /usr/bin/time -f "%e %M %U %S" -o "$W/t" "$@" >/dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
  awk '{ printf "%s %s %.2f\n", $1, $2, $3 + $4 }' "$W/t"
}

# median and range of a list of numbers
stats() { sort -g | awk '{ v[NR] = $1 } END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
                         printf "%.2f (%.2f-%.2f)", m, v[1], v[NR] }'; }

# the 1-minute load average
load() { cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo "?"; }

beds=""
for k in $TILES; do
  for b in $BEDS; do
    if [ "$b" = fcc ]; then
      m=$(awk -v k="$k" 'BEGIN { printf "%d", (k * k * 1300 / 10) ^ (1 / 3) + 0.5 }')
      fcc "$((m))" "$((m * 5 / 2))" >"$W/fcc-$k.xyz"
    else
      tile "$W/${b}1.xyz" "$k" >"$W/$b-$k.xyz"
    fi
    beds="$beds $b-$k"
  done
done
NC=$(nproc)
echo "granwave $("$G" --version 2>&1 | head -1); $(voro++ -h 2>&1 | grep -m1 -i 'voro++' || echo voro++); $NC cores; $RUNS interleaved runs"
echo
echo "| bed | N | phi (bulk) | granwave 1 thread s | granwave $NC threads s | voro++ s | voro++ / granwave 1 t | voro++ / granwave $NC t | CPU s: granwave 1 t, $NC t, voro++ | granwave peak RSS bytes/sphere (1 t, $NC t) | CSV bytes/sphere | voro++ .vol bytes/sphere | load |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for bed in $beds; do
  f="$W/$bed.xyz"
  n=$(head -1 "$f")
  vinput "$f" "$W/v.txt"
  set -- $(cat "$W/v.txt.box")
  phi=$("$G" analyze voronoi --in "$f" --json - -q --threads 0 | sed -n 's/.*"phi_local_mean":[[:space:]]*\([0-9.]*\).*/\1/p' | head -1)
  load0=$(load)
  : >"$W/g1"; : >"$W/gn"; : >"$W/vp"; : >"$W/r1"; : >"$W/rn"; : >"$W/c1"; : >"$W/cn"; : >"$W/cv"
  for r in $(seq "$RUNS"); do
    timed "$G" analyze voronoi --in "$f" -o "$W/c.csv" --threads 1 -q >"$W/x"
    cut -d' ' -f1 "$W/x" >>"$W/g1"; cut -d' ' -f2 "$W/x" >>"$W/r1"; cut -d' ' -f3 "$W/x" >>"$W/c1"
    timed "$G" analyze voronoi --in "$f" -o "$W/c.csv" --threads 0 -q >"$W/x"
    cut -d' ' -f1 "$W/x" >>"$W/gn"; cut -d' ' -f2 "$W/x" >>"$W/rn"; cut -d' ' -f3 "$W/x" >>"$W/cn"
    timed voro++ -px -py -c "%i %q %v %s %f %n" "$@" "$W/v.txt" >"$W/x"
    cut -d' ' -f1 "$W/x" >>"$W/vp"; cut -d' ' -f3 "$W/x" >>"$W/cv"
  done
  paste "$W/vp" "$W/g1" | awk '{ print $1 / $2 }' >"$W/q1"
  paste "$W/vp" "$W/gn" | awk '{ print $1 / $2 }' >"$W/qn"
  rss=$(sort -g "$W/r1" | tail -1); rssn=$(sort -g "$W/rn" | tail -1)
  med() { sort -g | awk '{ v[NR] = $1 } END { printf "%.2f", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
  printf "| %s | %s | %.3f | %s | %s | %s | %s | %s | %s, %s, %s | %d, %d | %d | %d | %s-%s |\n" "$bed" "$n" "$phi" \
    "$(stats <"$W/g1")" "$(stats <"$W/gn")" "$(stats <"$W/vp")" "$(stats <"$W/q1")" \
    "$(stats <"$W/qn")" "$(med <"$W/c1")" "$(med <"$W/cn")" "$(med <"$W/cv")" \
    "$((rss * 1024 / n))" "$((rssn * 1024 / n))" "$(($(wc -c <"$W/c.csv") / n))" \
    "$(($(wc -c <"$W/v.txt.vol") / n))" "$load0" "$(load)"
done
