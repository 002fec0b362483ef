#!/bin/sh
# tests/cli/sweep_test.sh GRANWAVE -- sweeps on one process (docs/MPI.md, "Sweeps"): N and
# the box as lists, the beds deposited by the sweep itself, byte for byte `sim deposit`
# followed by `sim shake|anneal --in` at every point; bad lists refused before any work;
# a failed task resumed; and `analyze bulk|front --sweep PREFIX.csv`, whose rows per point
# are those of the command on that point's trajectory alone.
set -u
G="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"

# same CMP A B: the files are byte-identical
same() { if cmp -s "$1" "$2"; then ok; else bad "$1 and $2 differ"; fi; }
# logs compared without the wall-time columns (named *seconds)
strip_times() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) keep[i] = $i !~ /seconds$/ }
           { s = ""; for (i = 1; i <= NF; i++) if (keep[i]) s = s $i ","; print s }' "$1"
}
same_log() {
  strip_times "$1" >"$T/l1"
  strip_times "$2" >"$T/l2"
  if cmp -s "$T/l1" "$T/l2"; then ok; else bad "logs $1 and $2 differ"; fi
}
# one_line: the command said one line on stderr
one_line() { if [ "$(wc -l <"$T/stderr")" = 1 ]; then ok; else bad "not one line:"; cat "$T/stderr"; fi; }

mkdir "$T/w"
# 1. two N times two boxes times two amplitudes, R = 2; the deposits' seed is --seed + 1
W="--n 40,60 --box 4x4,5x4 --amplitudes 0.2,0.45 --shakes 6 --every 3 --seed 11 --realizations 2 -q"
expect 0 "$G" sim sweep shake $W -o "$T/w/sw"
expect 0 "$G" sim deposit --n 60 --box 5x4 --seed 12 --realizations 2 -q -o "$T/bed60.xyz"
same "$T/bed60.xyz" "$T/w/sw_n60_box5x4_bed.xyz"
for A in 0.2 0.45; do
  expect 0 "$G" sim shake --in "$T/bed60.xyz" --amplitude $A --shakes 6 --every 3 --seed 11 \
    --realizations 2 -q -o "$T/p$A.xyz"
  same "$T/p$A.xyz" "$T/w/sw_n60_box5x4_A$A.xyz"
  same_log "$T/p$A.csv" "$T/w/sw_n60_box5x4_A$A.csv"
done
expect 0 "$G" sim deposit --n 40 --box 4x4 --seed 12 --realizations 2 -q -o "$T/bed40.xyz"
same "$T/bed40.xyz" "$T/w/sw_n40_box4x4_bed.xyz"
contains "$T/w/sw.csv" "^n60_box5x4_A0.45,shake,sw_n60_box5x4_bed.xyz,0.45,,6,60,5,4,0,2,11,sw_n60_box5x4_A0.45.xyz,sw_n60_box5x4_A0.45.csv\$"
contains "$T/w/sw.csv" "^n40_box4x4_A0.2,shake,sw_n40_box4x4_bed.xyz,0.2,,6,40,4,4,0,2,11,"
if [ "$(wc -l <"$T/w/sw.csv")" = 9 ]; then ok; else bad "the table has not 8 points"; fi

# 2. one N and one box (left out of the names), an annealing sweep, --deposit-seed; and one
# realization of a sweep, as `sim deposit --realization 1` then `sim anneal --realization 1`
N="--ramp 0.1,0.5,0.1 --every 2 --seed 5 -q"
expect 0 "$G" sim sweep anneal --n 50 --box 4x4 --deposit-seed 3 --steps 0.1,0.05 $N \
  --realizations 3 -o "$T/w/an"
expect 0 "$G" sim deposit --n 50 --box 4x4 --seed 3 --realizations 3 -q -o "$T/bed50.xyz"
same "$T/bed50.xyz" "$T/w/an_bed.xyz"
expect 0 "$G" sim anneal --in "$T/bed50.xyz" --step 0.05 $N --realizations 3 -o "$T/a.xyz"
same "$T/a.xyz" "$T/w/an_step0.05.xyz"
expect 0 "$G" sim sweep anneal --n 50 --box 4x4 --deposit-seed 3 --steps 0.1 $N \
  --realizations 3 --realization 1 -o "$T/w/one"
expect 0 "$G" sim deposit --n 50 --box 4x4 --seed 3 --realizations 3 --realization 1 -q \
  -o "$T/bed1.xyz"
same "$T/bed1.xyz" "$T/w/one_bed.xyz"
expect 0 "$G" sim anneal --in "$T/bed1.xyz" --step 0.1 $N --realizations 3 --realization 1 \
  -o "$T/a1.xyz"
same "$T/a1.xyz" "$T/w/one_step0.1.xyz"

# 3. bad lists and options: one line, exit 2, nothing written
mkdir "$T/out"
B="--amplitudes 0.2 --shakes 3 -o $T/out/bad"
for args in "--n 60,x" "--n 60,60" "--n 60.5" "--n 0" "--n 60 --box 4x4,4x4" \
  "--n 60 --box 4x4,2x2" "--n 60 --box 4x" "--n 60 --mode drop" "--n 60 --in $T/bed40.xyz" \
  "--in $T/bed40.xyz --box 4x4" "--in $T/bed40.xyz --deposit-seed 2" "--shakes 3"; do
  expect 2 "$G" sim sweep shake $B $args
  one_line
done
expect 2 "$G" sim shake --n 60 --amplitude 0.2 --shakes 3 -o "$T/out/bad.xyz"
only_files ""

# 4. a failed task (a folder in the way of its part), then --resume: the bytes of the
# uninterrupted sweep, the beds reused; without checkpoints a failed sweep leaves nothing
W="--n 40,60 --box 4x4 --amplitudes 0.2,0.45 --shakes 12 --every 4 --seed 11 --realizations 3 -q"
expect 0 "$G" sim sweep shake $W -o "$T/w/ref"
mkdir "$T/w/f_n60_A0.45.xyz.r1.part"
expect 1 "$G" sim sweep shake $W -o "$T/w/f" --checkpoint "$T/w/ck" --checkpoint-every 3
contains "$T/stderr" "^granwave sim sweep shake: point n60_A0.45, realization 1: "
rmdir "$T/w/f_n60_A0.45.xyz.r1.part"
expect 0 "$G" sim sweep shake $W -o "$T/w/f" --resume "$T/w/ck" --checkpoint-every 3
for p in n40_A0.2 n40_A0.45 n60_A0.2 n60_A0.45; do
  same "$T/w/ref_$p.xyz" "$T/w/f_$p.xyz"
  same_log "$T/w/ref_$p.csv" "$T/w/f_$p.csv"
done
same "$T/w/ref_n60_bed.xyz" "$T/w/f_n60_bed.xyz"
if ls "$T/w" | grep -q -e '\.part$' -e '^ck'; then bad "the resumed sweep left parts or checkpoints"; else ok; fi
mkdir "$T/out/g_n40_A0.2.xyz.r0.part"
expect 1 "$G" sim sweep shake $W -o "$T/out/g"
[ -d "$T/out/g_n40_A0.2.xyz.r0.part" ] && ok || bad "the failed sweep removed a folder that was not its own"
rmdir "$T/out/g_n40_A0.2.xyz.r0.part"
only_files ""

# 5. analyze bulk --ensemble and analyze front over the sweep's table: one table each with a
# leading point column, every point's rows those of the command on its trajectory alone
expect 0 "$G" analyze bulk --sweep "$T/w/ref.csv" -o "$T/bulk.csv" --ensemble "$T/ens.csv" \
  --late 2 --json "$T/bulk.json" -q
expect 0 "$G" analyze front --sweep "$T/w/ref.csv" -o "$T/front.csv" --dz 0.25 -q
expect 0 "$G" analyze front --sweep "$T/w/ref.csv" -o "$T/fens.csv" --ensemble --dz 0.25 -q
contains "$T/bulk.csv" "^point,frame,shake,realization,A,"
contains "$T/ens.csv" "^point,shake,A,branch,ramp,count,"
contains "$T/front.csv" "^point,frame,shake,realization,count,Z,"
for p in n40_A0.2 n40_A0.45 n60_A0.2 n60_A0.45; do
  expect 0 "$G" analyze bulk --in "$T/w/ref_$p.xyz" -o "$T/b1.csv" --ensemble "$T/e1.csv" \
    --late 2 -q
  expect 0 "$G" analyze front --in "$T/w/ref_$p.xyz" -o "$T/f1.csv" --dz 0.25 -q
  expect 0 "$G" analyze front --in "$T/w/ref_$p.xyz" -o "$T/fe1.csv" --ensemble --dz 0.25 -q
  for pair in bulk:b1 ens:e1 front:f1 fens:fe1; do
    all=${pair%%:*} one=${pair#*:}
    grep "^$p," "$T/$all.csv" | cut -d, -f2- >"$T/mine.csv"
    tail -n +2 "$T/$one.csv" >"$T/alone.csv"
    if [ -s "$T/alone.csv" ] && cmp -s "$T/mine.csv" "$T/alone.csv"; then ok; else
      bad "$all.csv: point $p differs from the command on its trajectory alone"
    fi
  done
done
if [ "$(grep -c '"point":' "$T/bulk.json")" = 4 ]; then ok; else bad "bulk.json: not 4 points"; fi
contains "$T/bulk.json" '"phiZ_late":'

# bad tables and options: one line, nothing written
cp "$T/w/ref.csv" "$T/w/bad.csv"
echo "x,shake" >>"$T/w/bad.csv"
sed 's/ref_n40_A0.2.xyz/gone.xyz/' "$T/w/ref.csv" >"$T/w/gone.csv"
for t in "$T/w/missing.csv" "$T/bulk.csv" "$T/w/bad.csv" "$T/w/gone.csv"; do
  expect 1 "$G" analyze bulk --sweep "$t" -o "$T/out/x.csv" -q
  one_line
done
contains "$T/stderr" "gone.csv:2: point n40_A0.2: cannot read"
expect 2 "$G" analyze front --sweep "$T/w/ref.csv" --in "$T/w/ref_n40_A0.2.xyz" -o "$T/out/x.csv"
expect 2 "$G" analyze bulk --sweep "$T/w/ref.csv" -o "$T/w/ref_n40_A0.2.xyz"
same "$T/w/f_n40_A0.2.xyz" "$T/w/ref_n40_A0.2.xyz"
expect 1 "$G" analyze bulk --sweep "$T/w/ref.csv" -o "$T/out/x.csv" --ensemble "$T/out/e.csv" -q
one_line
only_files ""

finish sweep
