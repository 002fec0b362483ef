#!/bin/sh
# tests/cli/sim_cli_test.sh GRANWAVE -- granwave sim from the command line: help, exit codes,
# nothing written on bad input, determinism, ensembles, interrupt + resume byte-identical
# (one realization, and an ensemble with a checkpoint per realization).
set -u
G="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
say() { printf '%s\n' "$*"; }
bad() { say "FAIL: $*"; fail=1; }

# expect STATUS CMD...: run, compare the exit status
expect() {
  want=$1; shift
  "$@" >"$T/out.txt" 2>"$T/err.txt"
  got=$?
  [ "$got" = "$want" ] || { bad "exit $got (want $want): $*"; cat "$T/err.txt"; }
}

for sub in deposit shake anneal; do
  expect 0 "$G" sim "$sub" --help
  grep -q "usage: granwave sim $sub" "$T/out.txt" || bad "no usage in sim $sub --help"
done
expect 2 "$G" sim
expect 2 "$G" sim frobnicate

# a small bed
expect 0 "$G" sim deposit --n 150 --box 5x5 --seed 3 -o "$T/bed.xyz" --check
grep -q "central phi" "$T/err.txt" || bad "deposit does not report the central phi"

# bad input: exit 2 and nothing written
expect 2 "$G" sim deposit --n 0 -o "$T/x.xyz"
expect 2 "$G" sim deposit --n 10 --box 0.5x10 -o "$T/x.xyz"
expect 2 "$G" sim deposit --n ten -o "$T/x.xyz"
expect 2 "$G" sim shake --in "$T/bed.xyz" --amplitude -0.1 --shakes 3 -o "$T/x.xyz"
expect 2 "$G" sim shake --in "$T/bed.xyz" --amplitude abc --shakes 3 -o "$T/x.xyz"
expect 2 "$G" sim anneal --in "$T/bed.xyz" --ramp 0.05,1.0 --step 0.3 -o "$T/x.xyz"
expect 2 "$G" sim anneal --in "$T/bed.xyz" --ramp 0.05 --step 0.01 -o "$T/x.xyz"
# the Monte Carlo knobs: one line naming the option, exit 2, nothing written
for bad_mc in "--mc-accept 0" "--mc-accept 1" "--mc-accept 1.5" "--mc-accept x" \
              "--mc-reach 0" "--mc-reach -1" "--mc-reach abc" "--mc-max-sweeps 0" \
              "--field -1" "--mc-rule sometimes" "--sweeps 4"; do
  # shellcheck disable=SC2086
  expect 2 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.1 --shakes 3 -o "$T/x.xyz" $bad_mc
  opt=${bad_mc%% *}
  grep -q -- "$opt" "$T/err.txt" || bad "the error for $bad_mc does not name $opt"
  [ "$(grep -c . "$T/err.txt")" -le 2 ] || bad "more than one error line for $bad_mc"
done
# the log has stage (b)'s columns, and the fixed rule still runs
expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.2 --shakes 2 --every 2 -o "$T/m.xyz" --log "$T/m.csv" -q
head -1 "$T/m.csv" | grep -q "accepted_fraction,.*sweeps,mc_step,mc_reach,mc_rms_xy,mc_rms_z,rms_xy,rms_z,mc_seconds,seconds" \
  || bad "the log lacks stage (b)'s columns"
expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.2 --shakes 2 --every 2 -o "$T/m.xyz" --log "$T/m.csv" -q --mc-rule fixed --sweeps 3 --field 1
awk -F, 'NR == 3 && $13 != 3 { exit 1 }' "$T/m.csv" || bad "the fixed rule did not run 3 sweeps"
printf '3\nLattice="5 0 0 0 5 0 0 0 5" Properties=species:S:1:pos:R:3 pbc="T T F"\nX 1 1 0.5\nX 1.5 1 0.5\nX 3 3 0.5\n' >"$T/overlap.xyz"
expect 1 "$G" sim shake --in "$T/overlap.xyz" --amplitude 0.1 --shakes 2 -o "$T/x.xyz"
grep -q "overlap (distance 0.5" "$T/err.txt" || bad "overlap message does not name the pair and distance"
printf '2\nLattice="5 0 0 0 5 0 0 0 5" Properties=species:S:1:pos:R:3 pbc="T T F"\nX 1 1 0.2\nX 3 3 0.5\n' >"$T/below.xyz"
expect 1 "$G" sim shake --in "$T/below.xyz" --amplitude 0.1 --shakes 2 -o "$T/x.xyz"
ls "$T"/x.xyz* "$T"/x.csv* >/dev/null 2>&1 && bad "a failed run left output behind"

# determinism: same seed, same bytes; another seed, other bytes
expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.2 --shakes 6 --every 2 --seed 5 -o "$T/a.xyz" --check
expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.2 --shakes 6 --every 2 --seed 5 -o "$T/b.xyz"
expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.2 --shakes 6 --every 2 --seed 6 -o "$T/c.xyz"
cmp -s "$T/a.xyz" "$T/b.xyz" || bad "same seed gave different trajectories"
cmp -s "$T/a.xyz" "$T/c.xyz" && bad "different seeds gave the same trajectory"
[ "$(grep -c Lattice "$T/a.xyz")" = 4 ] || bad "--every 2 over 6 shakes should give 4 frames"
[ "$(wc -l <"$T/a.csv")" = 8 ] || bad "the log should have a header and rows for shakes 0..6"

# physics: the log's central phi and Z are analyze bulk's on the frames written (the log
# prints 10 decimals: agreement to 1e-9), h0 and h1 are 0.2Z and 1.8Z, and the bed is a
# random packing (0.50 < phi < 0.64, well away from a gas or a crystal)
expect 0 "$G" analyze bulk --in "$T/a.xyz" -o "$T/a_bulk.csv" -q
awk -F, 'NR == FNR { if (FNR > 1) { phi[$2] = $6; Z[$2] = $7 }; next }
         FNR > 1 { n++; d = $12 - phi[$2]; e = $8 - Z[$2];
                   if (!($2 in phi) || d > 1e-9 || d < -1e-9 || e > 1e-9 || e < -1e-9) bad++;
                   if ($10 != 0.2 * $8 && ($10 - 0.2 * $8) ^ 2 > 1e-24) bad++;
                   if ($11 != 1.8 * $8 && ($11 - 1.8 * $8) ^ 2 > 1e-24) bad++;
                   if (!($12 > 0.50 && $12 < 0.64)) bad++ }
         END { exit !(n == 4 && bad == 0) }' "$T/a.csv" "$T/a_bulk.csv" ||
  bad "the log's central phi / Z differ from analyze bulk's, or the zone is not 0.2Z-1.8Z"

# ensembles: realizations alone, concatenated, equal the threaded ensemble
expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.3 --shakes 3 --realizations 3 --threads 2 -o "$T/ens.xyz" --log none
for r in 0 1 2; do
  expect 0 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.3 --shakes 3 --realization $r -o "$T/r$r.xyz" --log none
done
cat "$T/r0.xyz" "$T/r1.xyz" "$T/r2.xyz" | cmp -s - "$T/ens.xyz" || bad "ensemble differs from its realizations run alone"

# annealing frames carry the branch and ramp
expect 0 "$G" sim anneal --in "$T/bed.xyz" --ramp 0.05,0.15,0.05 --step 0.05 --every 1 -o "$T/ann.xyz"
grep -q 'shake=2 A=0.15 branch=irreversible ramp=up' "$T/ann.xyz" || bad "anneal frame header lacks branch/ramp"
grep -q 'shake=3 A=0.1 branch=reversible ramp=down' "$T/ann.xyz" || bad "reversible branch not marked"

# interrupted PART CMD...: run CMD in the background, interrupt it (SIGINT) once it has
# created PART (its handlers are installed before), return its exit status
interrupted() {
  part=$1; shift
  "$@" 2>"$T/err.txt" &
  pid=$!
  for i in $(seq 1 200); do [ -f "$part" ] && break; sleep 0.05; done
  sleep 0.1 # some shakes in, and far from the end even on an idle machine
  kill -INT $pid 2>/dev/null
  wait $pid
}

# mid_run TOTAL CHECKPOINT...: the interrupt landed mid-run: some checkpoint stopped at a shake
# strictly between 0 and TOTAL (a run that had ended would have left none)
mid_run() {
  total=$1; shift
  for ck in "$@"; do
    k=$(sed -n 's/^shake \([0-9]*\)$/\1/p' "$ck" 2>/dev/null | head -n 1)
    [ -n "$k" ] && [ "$k" -gt 0 ] && [ "$k" -lt "$total" ] && return 0
  done
  return 1
}

# logs compared without the seconds column (wall time)
same_log() { cut -d, -f1-12 "$1" >"$T/l1"; cut -d, -f1-12 "$2" >"$T/l2"; cmp -s "$T/l1" "$T/l2"; }

# interrupt and resume: byte-identical to the uninterrupted run
ARGS="--in $T/bed.xyz --amplitude 0.4 --shakes 400 --every 5 --seed 9"
expect 0 "$G" sim shake $ARGS -o "$T/full.xyz" -q
if ! interrupted "$T/part.xyz.part" "$G" sim shake $ARGS -o "$T/part.xyz" --checkpoint "$T/ck" -q; then
  [ -f "$T/ck" ] || bad "interrupted run left no checkpoint"
  grep -Eq 'interrupted at shake [1-9][0-9]*;' "$T/err.txt" || bad "interrupted run does not say where"
  mid_run 400 "$T/ck" || bad "the checkpoint is not of a shake strictly inside the run"
  [ -f "$T/part.xyz" ] && bad "interrupted run left its final output"
  # a checkpoint from another run is refused, nothing written
  expect 2 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.5 --shakes 400 --every 5 --seed 9 -o "$T/other.xyz" --resume "$T/ck"
  [ -f "$T/other.xyz" ] && bad "mismatched resume wrote output"
  expect 0 "$G" sim shake $ARGS -o "$T/part.xyz" --checkpoint "$T/ck" --resume "$T/ck" -q
else
  bad "the run finished before the interrupt landed: resume was not tested (make the run longer)"
fi
cmp -s "$T/full.xyz" "$T/part.xyz" || bad "resumed trajectory differs from the uninterrupted one"
same_log "$T/full.csv" "$T/part.csv" || bad "resumed log differs"

# a checkpointed ensemble writes what a plain one does, and leaves no parts or checkpoints
EARGS="--in $T/bed.xyz --amplitude 0.4 --shakes 300 --every 5 --seed 9 --realizations 3 --threads 2"
expect 0 "$G" sim shake $EARGS -o "$T/efull.xyz" -q
expect 0 "$G" sim shake $EARGS -o "$T/eck.xyz" --checkpoint "$T/eck" --checkpoint-every 7 -q
cmp -s "$T/efull.xyz" "$T/eck.xyz" || bad "checkpointed ensemble differs from the plain one"
same_log "$T/efull.csv" "$T/eck.csv" || bad "checkpointed ensemble's log differs"
ls "$T" | grep -q -e '\.part$' -e '^eck\.r' && bad "checkpointed ensemble left parts or checkpoints"

# nothing to resume, and a checkpoint of another run: exit 2, nothing written
expect 2 "$G" sim shake $EARGS -o "$T/enone.xyz" --resume "$T/nothing"
[ -f "$T/enone.xyz" ] && bad "ensemble resume without checkpoints wrote output"

# an interrupted ensemble resumes realization by realization, byte-identical
if ! interrupted "$T/eint.xyz.r0.part" "$G" sim shake $EARGS -o "$T/eint.xyz" --checkpoint "$T/eint" -q; then
  grep -q "interrupted" "$T/err.txt" || bad "interrupted ensemble does not say so"
  [ -f "$T/eint.xyz" ] && bad "interrupted ensemble left its final output"
  [ -f "$T/eint.r0" ] || bad "interrupted ensemble left no checkpoint of realization 0"
  mid_run 300 "$T"/eint.r? || bad "no realization's checkpoint is of a shake inside the run"
  expect 2 "$G" sim shake --in "$T/bed.xyz" --amplitude 0.5 --shakes 300 --every 5 --seed 9 \
    --realizations 3 -o "$T/eint.xyz" --resume "$T/eint"
  [ -f "$T/eint.xyz" ] && bad "mismatched ensemble resume wrote output"
  expect 0 "$G" sim shake $EARGS -o "$T/eint.xyz" --resume "$T/eint" -q
else
  bad "the ensemble finished before the interrupt landed: resume was not tested"
fi
cmp -s "$T/efull.xyz" "$T/eint.xyz" || bad "resumed ensemble differs from the uninterrupted one"
same_log "$T/efull.csv" "$T/eint.csv" || bad "resumed ensemble's log differs"

[ $fail = 0 ] && say "sim cli: all passed"
exit $fail
