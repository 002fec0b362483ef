#!/bin/sh
# tests/cli/mpi_test.sh GRANWAVE MPIEXEC -- ensembles across MPI ranks (docs/MPI.md):
# trajectories, logs and checkpoints byte-identical to one process for P = 1, 2, 3 ranks and
# R = 5 realizations (not a multiple of P); a failed rank ends the job with one line naming
# the rank and the realization, and --resume reruns only what did not finish, byte-identical;
# bad input is reported once, before any rank starts, with nothing written; sweeps
# (sim sweep) give every point the bytes of its plain run, on one process or across ranks,
# also when the sweep deposits its beds from --n and --box lists.
set -u
G="$1"
MPIRUN="$2"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
say() { printf '%s\n' "$*"; }
bad() { say "FAIL: $*"; fail=1; }

# Open MPI refuses root unless told twice; CI runs as root in a fresh container
if [ "$(id -u)" = 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
# more ranks than cores is fine here: the test is about bytes, not speed
mpi() { p=$1; shift; "$MPIRUN" --oversubscribe -n "$p" "$@"; }

# expect STATUS CMD...: run, compare the exit status
expect() {
  want=$1; shift
  "$@" >"$T/out.txt" 2>"$T/err.txt"
  got=$?
  [ "$got" = "$want" ] || { bad "exit $got (want $want): $*"; cat "$T/err.txt"; }
}

# granwave's own lines on stderr (mpirun adds its banner after an MPI_Abort)
own_lines() { grep -c '^granwave' "$T/err.txt"; }

# logs compared without the wall-time columns (named *seconds)
strip_times() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) keep[i] = $i !~ /seconds$/ }
           { s = ""; for (i = 1; i <= NF; i++) if (keep[i]) s = s $i ","; print s }' "$1"
}
same_log() { strip_times "$1" >"$T/l1"; strip_times "$2" >"$T/l2"; cmp -s "$T/l1" "$T/l2"; }

expect 0 "$G" sim deposit --n 120 --box 5x5 --seed 3 -o "$T/bed.xyz" -q

# the reference: one process, no MPI in the environment
S="--in $T/bed.xyz --amplitude 0.35 --shakes 24 --every 4 --seed 11 --realizations 5 -q"
expect 0 "$G" sim shake $S --threads 2 -o "$T/ref.xyz"

# 1. ensembles across ranks: the same bytes for P = 1, 2, 3 (R = 5)
for P in 1 2 3; do
  expect 0 mpi $P "$G" sim shake $S -o "$T/p$P.xyz"
  cmp -s "$T/ref.xyz" "$T/p$P.xyz" || bad "P = $P: trajectory differs from one process"
  same_log "$T/ref.csv" "$T/p$P.csv" || bad "P = $P: log differs from one process"
done
# more ranks than realizations: the idle rank takes part in the gather with nothing
expect 0 mpi 3 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.35 --shakes 6 --seed 11 \
  --realizations 2 -q -o "$T/two.xyz"
expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.35 --shakes 6 --seed 11 \
  --realizations 2 -q -o "$T/two_ref.xyz"
cmp -s "$T/two_ref.xyz" "$T/two.xyz" || bad "R < P: trajectory differs"

# anneal, a checkpointed ensemble, deposit and one realization, each at one P
N="--in $T/bed.xyz --ramp 0.1,0.5,0.1 --step 0.05 --every 2 --seed 5 --realizations 5 -q"
expect 0 "$G" sim anneal $N -o "$T/aref.xyz"
expect 0 mpi 2 "$G" sim anneal $N -o "$T/a2.xyz"
cmp -s "$T/aref.xyz" "$T/a2.xyz" || bad "anneal, P = 2: trajectory differs"
same_log "$T/aref.csv" "$T/a2.csv" || bad "anneal, P = 2: log differs"
expect 0 mpi 3 "$G" sim shake $S -o "$T/ck3.xyz" --checkpoint "$T/ck3" --checkpoint-every 5
cmp -s "$T/ref.xyz" "$T/ck3.xyz" || bad "checkpointed ensemble, P = 3: trajectory differs"
same_log "$T/ref.csv" "$T/ck3.csv" || bad "checkpointed ensemble, P = 3: log differs"
ls "$T" | grep -q -e '\.part$' -e '^ck3\.r' && bad "checkpointed ensemble left parts or checkpoints"
D="--n 60 --box 4x4 --seed 2 --realizations 3 -q"
expect 0 "$G" sim deposit $D -o "$T/dref.xyz"
expect 0 mpi 2 "$G" sim deposit $D -o "$T/d2.xyz"
cmp -s "$T/dref.xyz" "$T/d2.xyz" || bad "deposit, P = 2: beds differ"
O="--in $T/bed.xyz --amplitude 0.35 --shakes 10 --seed 11 --realization 3 -q"
expect 0 "$G" sim shake $O -o "$T/oref.xyz"
expect 0 mpi 2 "$G" sim shake $O -o "$T/o2.xyz"
cmp -s "$T/oref.xyz" "$T/o2.xyz" || bad "one realization, P = 2: trajectory differs"

# 2. faults: realization 4 cannot write its part (a folder is in the way).  One process runs
# the others to the end and fails; under MPI the rank holding realization 4 (the last, P - 1)
# says so in one line and aborts the job.  After the cause is gone, --resume finishes the
# job byte-identical, and realization 3 (done before the fault, on the failing rank) is not
# rerun: its log rows keep their wall times.  The P = 3 job is resumed on 2 ranks.
C="--checkpoint-every 4"
for P in 1 2 3; do
  d="$T/f$P"
  mkdir -p "$d/f.xyz.r4.part"
  if [ $P = 1 ]; then
    expect 1 "$G" sim shake $S --threads 1 -o "$d/f.xyz" --checkpoint "$d/ck" $C
    grep -q '^granwave sim shake: realization 4: ' "$T/err.txt" || bad "P = 1: no line naming realization 4"
  else
    expect 1 mpi $P "$G" sim shake $S --threads 1 -o "$d/f.xyz" --checkpoint "$d/ck" $C
    grep -q "^granwave sim shake: rank $((P - 1)): realization 4: .*f.xyz.r4.part" "$T/err.txt" ||
      { bad "P = $P: no line naming rank $((P - 1)) and realization 4"; cat "$T/err.txt"; }
  fi
  [ "$(own_lines)" = 1 ] || { bad "P = $P: the fault took $(own_lines) lines"; cat "$T/err.txt"; }
  [ -f "$d/f.xyz" ] && bad "P = $P: a failed job wrote its output"
  [ -f "$d/ck.r3" ] || bad "P = $P: realization 3 finished but left no checkpoint"
  [ $P = 1 ] && cp "$d/ck.r3" "$T/ck.r3.ref" && cp "$d/f.xyz.r3.part" "$T/r3.part.ref"
  cmp -s "$T/ck.r3.ref" "$d/ck.r3" || bad "P = $P: realization 3's checkpoint differs from one process"
  cmp -s "$T/r3.part.ref" "$d/f.xyz.r3.part" || bad "P = $P: realization 3's part differs"
  cp "$d/f.csv.r3.part" "$d/r3_before.csv"
  rmdir "$d/f.xyz.r4.part"
  RP=$P; [ $P = 3 ] && RP=2 # a resume may have other ranks than the run it continues
  expect 0 mpi $RP "$G" sim shake $S --threads 1 -o "$d/f.xyz" --resume "$d/ck" $C
  cmp -s "$T/ref.xyz" "$d/f.xyz" || bad "P = $P: resumed trajectory differs from one process"
  same_log "$T/ref.csv" "$d/f.csv" || bad "P = $P: resumed log differs"
  grep '^3,' "$d/f.csv" | cmp -s - "$d/r3_before.csv" || bad "P = $P: the resume reran realization 3"
  ls "$d" | grep -q -e '\.part$' -e '^ck\.r' && bad "P = $P: the resume left parts or checkpoints"
done

# a signal to the ranks (SIGTERM, as a batch system's scancel sends every task) checkpoints
# every rank's realizations, and a resume on other ranks is byte-identical.  The one
# "interrupted" line is not required: mpirun aborts the job when the first rank exits
# non-zero and may drop that rank's last output (Open MPI's I/O forwarding); at most one
# line, and never one per rank.
I="--in $T/bed.xyz --amplitude 0.4 --shakes 900 --every 5 --seed 9 --realizations 3 -q"
expect 0 "$G" sim shake $I -o "$T/iref.xyz"
"$MPIRUN" --oversubscribe -n 2 "$G" sim shake $I -o "$T/int.xyz" --checkpoint "$T/ick" \
  2>"$T/err.txt" &
pid=$!
# both ranks running (rank 0 has realizations 0-1, rank 1 has 2), however loaded the machine
for i in $(seq 1 1200); do
  [ -f "$T/int.xyz.r0.part" ] && [ -f "$T/int.xyz.r2.part" ] && break
  sleep 0.05
done
[ -f "$T/int.xyz.r2.part" ] || bad "interrupt: the ranks did not start within 60 s"
sleep 0.1 # (a few shakes in: the job has seconds left even on an idle machine)
pkill -TERM -P $pid 2>/dev/null
if wait $pid; then
  bad "the interrupted job finished first: resume after a signal not tested (make it longer)"
else
  [ "$(own_lines)" -le 1 ] || { bad "interrupt: $(own_lines) lines"; cat "$T/err.txt"; }
  for r in 0 1 2; do
    [ -f "$T/ick.r$r" ] || bad "interrupt: no checkpoint of realization $r"
  done
  expect 0 mpi 3 "$G" sim shake $I -o "$T/int.xyz" --resume "$T/ick"
  cmp -s "$T/iref.xyz" "$T/int.xyz" || bad "resumed after a signal: trajectory differs"
  same_log "$T/iref.csv" "$T/int.csv" || bad "resumed after a signal: log differs"
fi

# 3. bad input, found once before any rank starts: one line, the usual exit, nothing written
expect 1 mpi 3 "$G" sim shake --in "$T/missing.xyz" --amplitude 0.3 --shakes 3 -o "$T/x.xyz"
[ "$(own_lines)" = 1 ] || { bad "unreadable input: $(own_lines) lines"; cat "$T/err.txt"; }
grep -q 'missing.xyz' "$T/err.txt" || bad "unreadable input: the line does not name the file"
expect 2 mpi 3 "$G" sim shake --in "$T/bed.xyz" --amplitude abc --shakes 3 -o "$T/x.xyz"
[ "$(own_lines)" = 1 ] || { bad "bad option: $(own_lines) lines"; cat "$T/err.txt"; }
expect 2 mpi 2 "$G" sim shake $S -o "$T/x.xyz" --resume "$T/nothing"
[ "$(own_lines)" = 1 ] || { bad "nothing to resume: $(own_lines) lines"; cat "$T/err.txt"; }
[ -f "$T/x.xyz" ] && bad "bad input under MPI wrote output"

# 4. sweeps: every point the bytes of its own plain run; the same for one process and P = 3;
# a table of every point, its seed and its files
W="--in $T/bed.xyz --amplitudes 0.2,0.45 --shakes 12 --every 4 --seed 11 --realizations 3 -q"
mkdir "$T/w1" "$T/w3"
expect 0 "$G" sim sweep shake $W -o "$T/w1/sw.xyz"
expect 0 mpi 3 "$G" sim sweep shake $W -o "$T/w3/sw.xyz"
for A in 0.2 0.45; do
  expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude $A --shakes 12 --every 4 --seed 11 \
    --realizations 3 -q -o "$T/plain$A.xyz"
  cmp -s "$T/plain$A.xyz" "$T/w1/sw_A$A.xyz" || bad "sweep point A = $A differs from its plain run"
  same_log "$T/plain$A.csv" "$T/w1/sw_A$A.csv" || bad "sweep point A = $A: log differs"
  cmp -s "$T/w1/sw_A$A.xyz" "$T/w3/sw_A$A.xyz" || bad "sweep point A = $A: P = 3 differs"
  same_log "$T/w1/sw_A$A.csv" "$T/w3/sw_A$A.csv" || bad "sweep point A = $A: P = 3 log differs"
done
cmp -s "$T/w1/sw.csv" "$T/w3/sw.csv" || bad "sweep table differs between one process and P = 3"
grep -q "^A0.45,shake,$T/bed.xyz,0.45,,12,120,5,5,0,3,11,sw_A0.45.xyz,sw_A0.45.csv\$" "$T/w1/sw.csv" ||
  { bad "sweep table lacks the row of A = 0.45"; cat "$T/w1/sw.csv"; }
[ "$(wc -l <"$T/w1/sw.csv")" = 3 ] || bad "sweep table: not a header and two points"
ls "$T/w3" | grep -q '\.part$' && bad "sweep left parts"
# N and the box: two beds times two amplitudes, points named after their beds
expect 0 "$G" sim deposit --n 60 --box 4x4 --seed 2 -q -o "$T/small.xyz"
expect 0 mpi 2 "$G" sim sweep shake --in "$T/bed.xyz,$T/small.xyz" --amplitudes 0.2,0.45 \
  --shakes 6 --every 3 --seed 4 --realizations 2 -q -o "$T/w3/nb"
expect 0 "$G" sim shake --in "$T/small.xyz" --amplitude 0.45 --shakes 6 --every 3 --seed 4 \
  --realizations 2 -q -o "$T/small45.xyz"
cmp -s "$T/small45.xyz" "$T/w3/nb_small_A0.45.xyz" || bad "two-bed sweep: point small_A0.45 differs"
grep -q "^small_A0.2,shake,$T/small.xyz,0.2,,6,60,4,4,0,2,4,nb_small_A0.2.xyz," "$T/w3/nb.csv" ||
  { bad "two-bed sweep: table lacks small_A0.2"; cat "$T/w3/nb.csv"; }
[ "$(wc -l <"$T/w3/nb.csv")" = 5 ] || bad "two-bed sweep: not four points"
# N and the box as lists: the sweep deposits the beds over the ranks, the same bytes as
# one process (tests/cli/sweep_test.sh compares one process with sim deposit + sim shake)
DW="--n 40,60 --box 4x4,5x4 --amplitudes 0.2,0.45 --shakes 6 --every 3 --seed 4 --realizations 3 -q"
expect 0 "$G" sim sweep shake $DW -o "$T/w1/dep"
expect 0 mpi 3 "$G" sim sweep shake $DW -o "$T/w3/dep"
for f in $(cd "$T/w1" && ls dep*.xyz); do
  cmp -s "$T/w1/$f" "$T/w3/$f" || bad "deposit sweep: $f differs between one process and P = 3"
done
[ "$(cd "$T/w1" && ls dep*.xyz | wc -l)" = 12 ] || bad "deposit sweep: not 4 beds and 8 points"
cmp -s "$T/w1/dep.csv" "$T/w3/dep.csv" || bad "deposit sweep: tables differ"
expect 2 mpi 2 "$G" sim sweep shake --n 40,4x --amplitudes 0.2 --shakes 3 -o "$T/w3/bad"
[ "$(own_lines)" = 1 ] || { bad "bad --n list: $(own_lines) lines"; cat "$T/err.txt"; }
expect 2 mpi 2 "$G" sim sweep shake --n 40 --box 4x4,1x1 --amplitudes 0.2 --shakes 3 -o "$T/w3/bad"
[ "$(own_lines)" = 1 ] || { bad "bad --box list: $(own_lines) lines"; cat "$T/err.txt"; }
expect 2 "$G" sim sweep shake --in "$T/small.xyz,$T/w3/small.xyz" --amplitudes 0.2 --shakes 3 \
  -o "$T/w3/dup"
cp "$T/small.xyz" "$T/w3/in_A0.2.xyz"
expect 2 "$G" sim sweep shake --in "$T/w3/in_A0.2.xyz" --amplitudes 0.2 --shakes 3 -o "$T/w3/in"
cmp -s "$T/small.xyz" "$T/w3/in_A0.2.xyz" || bad "a sweep wrote over its input bed"
# an annealing sweep over ramp steps, P = 2
expect 0 mpi 2 "$G" sim sweep anneal --in "$T/bed.xyz" --ramp 0.1,0.5,0.1 --steps 0.1,0.05 \
  --every 2 --seed 5 --realizations 5 -q -o "$T/w3/an"
cmp -s "$T/aref.xyz" "$T/w3/an_step0.05.xyz" || bad "anneal sweep point 0.05 differs from its plain run"
# a failed task names its rank and its point and realization, once; nothing joined; then
# --resume reruns what did not finish, and every point is the bytes of the plain sweep
mkdir "$T/w3/f_A0.45.xyz.r1.part"
expect 1 mpi 2 "$G" sim sweep shake $W -o "$T/w3/f.xyz" --checkpoint "$T/w3/fck" --checkpoint-every 3
grep -q '^granwave sim sweep shake: rank [01]: point A0.45, realization 1: ' "$T/err.txt" ||
  { bad "sweep fault: no line naming the rank, the point and the realization"; cat "$T/err.txt"; }
[ "$(own_lines)" = 1 ] || { bad "sweep fault: $(own_lines) lines"; cat "$T/err.txt"; }
[ -f "$T/w3/f.csv" ] && bad "a failed sweep wrote its table"
rmdir "$T/w3/f_A0.45.xyz.r1.part"
expect 0 mpi 2 "$G" sim sweep shake $W -o "$T/w3/f.xyz" --resume "$T/w3/fck" --checkpoint-every 3
for A in 0.2 0.45; do
  cmp -s "$T/w1/sw_A$A.xyz" "$T/w3/f_A$A.xyz" || bad "resumed sweep point A = $A differs"
  same_log "$T/w1/sw_A$A.csv" "$T/w3/f_A$A.csv" || bad "resumed sweep point A = $A: log differs"
done
[ "$(wc -l <"$T/w3/f.csv")" = 3 ] || bad "resumed sweep: no table of two points"
ls "$T/w3" | grep -q -e '\.part$' -e '^fck' && bad "resumed sweep left parts or checkpoints"
expect 2 mpi 2 "$G" sim sweep shake $W -o "$T/w3/g.xyz" --resume "$T/w3/nothing"
[ "$(own_lines)" = 1 ] || { bad "sweep, nothing to resume: $(own_lines) lines"; cat "$T/err.txt"; }
# one process names the failed task the same way, without a rank
mkdir "$T/w3/h_A0.2.xyz.r2.part"
expect 1 "$G" sim sweep shake $W -o "$T/w3/h.xyz"
grep -q '^granwave sim sweep shake: point A0.2, realization 2: ' "$T/err.txt" ||
  { bad "sweep fault, one process: no line naming the point and realization"; cat "$T/err.txt"; }
ls "$T/w3" | grep '^h_.*\.part$' | grep -qv '^h_A0.2.xyz.r2.part$' &&
  bad "a failed sweep without checkpoints left parts"
# a list that does not parse: found once, before any rank starts
expect 2 mpi 2 "$G" sim sweep shake --in "$T/bed.xyz" --amplitudes 0.2,x --shakes 3 -o "$T/w3/bad"
[ "$(own_lines)" = 1 ] || { bad "bad sweep list: $(own_lines) lines"; cat "$T/err.txt"; }
ls "$T/w3" | grep -q '^bad' && bad "a bad sweep list wrote output"

[ $fail = 0 ] && say "mpi: all passed"
exit $fail
