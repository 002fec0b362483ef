#!/bin/sh
# tests/cli/frames_mpi_test.sh GRANWAVE MPIEXEC -- analysis across frames (docs/MPI.md):
# analyze profile, bulk, voronoi and order give the same bytes (CSV, JSON, --xyz-out) on one
# thread, on two, and across 2 and 3 MPI ranks, for 14 frames on 3 ranks, 13 selected on 2
# and 3, and one selected; a frame that fails stops the job with one line naming the rank and
# the frame, and nothing written; bad input is reported once, before any rank starts.
set -u
G="$1"
MPIRUN="$2"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"

# Open MPI refuses root unless told twice; CI runs as root in a fresh container
if [ "$(id -u)" = 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
mpi() { p=$1; shift; "$MPIRUN" --oversubscribe -n "$p" "$@"; }

# granwave's own lines on stderr (mpirun adds its banner after an MPI_Abort)
own_lines() { grep -c '^granwave' "$T/stderr"; }

# same A B WHAT: the files are byte for byte the same
same() { if cmp -s "$1" "$2"; then ok; else bad "$3: $(basename "$2") differs"; fi; }

expect 0 "$G" sim deposit --n 300 --box 6x6 --seed 3 -q -o "$T/bed.xyz"
expect 0 "$G" sim anneal --in "$T/bed.xyz" --ramp 0.1,0.4,0.1 --step 0.05 --every 2 --seed 5 \
  --realizations 2 -q -o "$T/a.xyz"
[ "$(grep -c Lattice "$T/a.xyz")" = 14 ] && ok || bad "the trajectory has not 14 frames"

# all4 DIR SEL PREFIX...: the four commands with every output, selection SEL, under PREFIX
# (the options after the subcommand come last, in $X)
all4() {
  d="$T/$1"
  sel=$2
  shift 2
  mkdir -p "$d"
  expect 0 "$@" analyze profile --in "$T/a.xyz" $sel -o "$d/prof.csv" --json "$d/prof.json" -q $X
  expect 0 "$@" analyze bulk --in "$T/a.xyz" $sel -o "$d/bulk.csv" --ensemble "$d/ens.csv" \
    --late 1 --json "$d/bulk.json" -q $X
  expect 0 "$@" analyze voronoi --in "$T/a.xyz" $sel -o "$d/cells.csv" --layers "$d/vl.csv" \
    --json "$d/vor.json" -q $X
  expect 0 "$@" analyze order --in "$T/a.xyz" $sel -f q4,q6,w6,q6bar,class,psi6,phi \
    -o "$d/ord.csv" --xyz-out "$d/ord.xyz" --layers "$d/ol.csv" --summary "$d/os.csv" \
    --json "$d/ord.json" --speed-window 10 -q $X
}

# compare DIR WHAT: every output of DIR against the one-thread run of the same selection
compare() {
  for f in "$T/$REF"/*; do
    same "$f" "$T/$1/$(basename "$f")" "$2"
  done
}

# the JSON summaries record --threads: the same value everywhere
X="--threads 1"
for S in all sel one; do
  case $S in
    all) SEL="" ;;
    sel) SEL="--frames 1:14" ;; # 13 frames
    one) SEL="--frames 5:6" ;;  # one frame: its own work keeps the threads
  esac
  REF=${S}_ref
  all4 "$REF" "$SEL" "$G"
  if [ $S != all ]; then # 13 frames and one frame on 2 ranks
    all4 "${S}_m2" "$SEL" mpi 2 "$G"
    compare "${S}_m2" "$S, 2 ranks"
  fi
  if [ $S != one ]; then # 14 and 13 frames on 3 ranks
    all4 "${S}_m3" "$SEL" mpi 3 "$G"
    compare "${S}_m3" "$S, 3 ranks"
  fi
done
X="--threads 2"
all4 all_ref2 "" "$G"
all4 all_t2 "" mpi 2 "$G"
REF=all_ref2
compare all_t2 "2 ranks of 2 threads"
# two threads in one process against one thread: the same rows (the JSON says its threads)
for f in prof.csv bulk.csv ens.csv cells.csv vl.csv ord.csv ord.xyz ol.csv os.csv; do
  same "$T/all_ref/$f" "$T/all_ref2/$f" "2 threads"
done
X="--threads 2"
all4 one_t2 "--frames 5:6" "$G"
same "$T/one_ref/cells.csv" "$T/one_t2/cells.csv" "one frame, 2 threads"
# standard output, in frame order from 3 ranks
"$G" analyze order --in "$T/a.xyz" -f q6,class -o - -q --threads 1 >"$T/o1.csv" && ok ||
  bad "order to stdout"
mpi 3 "$G" analyze order --in "$T/a.xyz" -f q6,class -o - -q --threads 1 >"$T/o3.csv" && ok ||
  bad "order to stdout, 3 ranks"
same "$T/o1.csv" "$T/o3.csv" "stdout, 3 ranks"

# a frame that fails: frame 4 has a sphere below the base (the cells refuse it); frame 4 is
# on rank 1 of 3 and on rank 0 of 2
awk 'BEGIN { fr = -1 } /^[0-9]+$/ { fr++; ln = 0 } { ln++; if (fr == 4 && ln == 3) $4 = "-3"; print }' \
  "$T/a.xyz" >"$T/bad.xyz"
mkdir "$T/out"
expect 1 "$G" analyze voronoi --in "$T/bad.xyz" -o "$T/out/c.csv" -q --threads 1
contains "$T/stderr" "^granwave analyze voronoi: $T/bad.xyz: frame 4: voronoi: sphere 0 is not above"
cp "$T/stderr" "$T/serial_err"
expect 1 "$G" analyze voronoi --in "$T/bad.xyz" -o "$T/out/c.csv" -q --threads 2
same "$T/serial_err" "$T/stderr" "a failed frame on 2 threads: the message"
for P in 2 3; do
  "$MPIRUN" --oversubscribe -n $P "$G" analyze voronoi --in "$T/bad.xyz" -o "$T/out/c.csv" \
    --json "$T/out/c.json" -q >"$T/stdout" 2>"$T/stderr" && bad "a failed frame, $P ranks: exit 0"
  [ "$(own_lines)" = 1 ] && ok || { bad "a failed frame, $P ranks: $(own_lines) lines"; cat "$T/stderr"; }
  contains "$T/stderr" "^granwave analyze voronoi: rank $((4 % P)): $T/bad.xyz: frame 4: voronoi"
done
"$MPIRUN" --oversubscribe -n 3 "$G" analyze order --in "$T/bad.xyz" -f phi -o "$T/out/o.csv" \
  --summary "$T/out/s.csv" -q >"$T/stdout" 2>"$T/stderr" && bad "order, a failed frame: exit 0"
contains "$T/stderr" "^granwave analyze order: rank 1: $T/bad.xyz: frame 4: "
# a frame that cannot be read (frame 5, rank 2 of 3: the others skip its spheres)
awk 'BEGIN { fr = -1 } /^[0-9]+$/ { fr++; ln = 0 } { ln++; if (fr == 5 && ln == 9) $3 = "x"; print }' \
  "$T/a.xyz" >"$T/unread.xyz"
expect 1 "$G" analyze profile --in "$T/unread.xyz" -o "$T/out/p.csv" -q
"$MPIRUN" --oversubscribe -n 3 "$G" analyze profile --in "$T/unread.xyz" -o "$T/out/p.csv" \
  -q >"$T/stdout" 2>"$T/stderr" && bad "an unreadable frame, 3 ranks: exit 0"
[ "$(own_lines)" = 1 ] && ok || { bad "an unreadable frame: $(own_lines) lines"; cat "$T/stderr"; }
contains "$T/stderr" "^granwave analyze profile: rank 2: $T/unread.xyz:"
only_files ""

# bad input, found once before any rank starts: one line, the usual exit, nothing written
expect 1 mpi 3 "$G" analyze bulk --in "$T/missing.xyz" -o "$T/out/b.csv"
[ "$(own_lines)" = 1 ] && ok || { bad "unreadable input: $(own_lines) lines"; cat "$T/stderr"; }
expect 1 mpi 2 "$G" analyze order --in "$T/a.xyz" --shake 99999 -o "$T/out/o.csv"
[ "$(own_lines)" = 1 ] && ok || { bad "empty selection: $(own_lines) lines"; cat "$T/stderr"; }
expect 2 mpi 2 "$G" analyze profile --in - -o "$T/out/p.csv" <"$T/a.xyz"
contains "$T/stderr" "under MPI every rank reads the input"
expect 2 mpi 3 "$G" analyze voronoi --in "$T/a.xyz" --dz -1 -o "$T/out/c.csv"
[ "$(own_lines)" = 1 ] && ok || { bad "bad option: $(own_lines) lines"; cat "$T/stderr"; }
expect 1 mpi 2 "$G" analyze profile --in "$T/a.xyz" -o "$T/out/no/p.csv"
[ "$(own_lines)" = 1 ] && ok || { bad "unwritable output: $(own_lines) lines"; cat "$T/stderr"; }
only_files ""

finish frames_mpi
