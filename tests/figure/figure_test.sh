#!/bin/sh
# tests/figure/figure_test.sh GRANWAVE SOURCE_DIR PYTHON -- every sample end to end at the
# CI size (`granwave figure all --small`): the outputs exist and are well formed, the
# claims that are robust at a few hundred spheres hold (tests/figure/check_figure.py with
# samples/*/tolerances.ini [small]), a second run reuses every stage, a touched input
# re-runs what depends on it, and usage errors exit 2.  About 2 minutes on 2 cores.
set -u
G="$1"
SRC="$2"
PY="${3:-python3}"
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
  [ "$got" = "$want" ] || { bad "exit $got (want $want): $*"; tail -20 "$T/err.txt"; }
}

# help and usage errors
expect 0 "$G" figure --help
grep -q "usage: granwave figure NAME" "$T/out.txt" || bad "no usage in figure --help"
expect 2 "$G" figure
expect 2 "$G" figure fig9 -o "$T/x"
expect 2 "$G" figure fig4 --frobnicate
[ ! -e "$T/x" ] || bad "a usage error wrote $T/x"

# a params.ini with an unknown key: exit 2, the message names file:line, nothing run
mkdir -p "$T/samples/fig4"
printf '[small]\nn = 100\nshakez = 3\n' >"$T/samples/fig4/params.ini"
expect 2 "$G" figure fig4 --small --samples "$T/samples" -o "$T/x"
grep -q "params.ini:3: unknown key \"shakez\"" "$T/err.txt" || { bad "no file:line for a bad key"; cat "$T/err.txt"; }
[ ! -e "$T/x" ] || bad "a bad params.ini wrote $T/x"

# every sample, small
O="$T/out"
start=$(date +%s)
expect 0 "$G" figure all --small --samples "$SRC/samples" -o "$O"
say "figure all --small: $(( $(date +%s) - start )) s"
cp "$T/err.txt" "$T/first.txt"
n_run=$(grep -c ': running$' "$T/first.txt")
[ "$n_run" -ge 25 ] || bad "only $n_run stages ran"
for png in height class psi6; do
  [ -s "$O/fig5/$png.png" ] || bad "$O/fig5/$png.png is missing"
done
# the annealed run's movie: one frame per frame of the class trajectory
movie=$O/fig5/anneal-classes.mp4
want=$(grep -c '^[0-9][0-9]*$' "$O/fig4/anneal-classes.xyz")
got=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
  -of csv=p=0 "$movie" 2>/dev/null)
[ "$got" = "$want" ] || bad "$movie: '$got' frames, wanted $want"

# the claims and the shape of every table
"$PY" "$SRC/tests/figure/check_figure.py" "$O" "$SRC/samples" small --report >"$T/check.txt" 2>&1 ||
  { bad "check_figure.py"; grep -v '^ok ' "$T/check.txt"; }
grep -c '^ok ' "$T/check.txt" | sed 's/^/checks passed: /'
# checks that could not be made (e.g. a compaction fit that did not converge and that
# tolerances.ini does not require) are named, never passed in silence
grep '^skip ' "$T/check.txt"

# a second run reuses every stage and leaves the outputs alone
ls -l --time-style=full-iso "$O"/*/ >"$T/ls1.txt"
expect 0 "$G" figure all --small --samples "$SRC/samples" -o "$O"
if grep -q ': running$' "$T/err.txt"; then bad "second run re-ran stages:"; grep ': running$' "$T/err.txt"; fi
ls -l --time-style=full-iso "$O"/*/ >"$T/ls2.txt"
cmp -s "$T/ls1.txt" "$T/ls2.txt" || bad "second run changed outputs"

# the built-in defaults are the committed params.ini files: without samples/ every stage
# has the same command, so nothing runs
mkdir -p "$T/empty"
expect 0 "$G" figure all --small --samples "$T/empty" -o "$O"
if grep -q ': running$' "$T/err.txt"; then bad "built-in defaults differ from samples/*/params.ini:"; grep -A1 ': running$' "$T/err.txt"; fi
grep -q 'built-in defaults' "$T/err.txt" || bad "no note that the built-in defaults were used"

# touching the fig4 bed re-runs the fig4 stages and what reads them, nothing of fig1-3
sleep 1
touch "$O/fig4/bed.xyz"
expect 0 "$G" figure all --small --samples "$SRC/samples" -o "$O"
grep -q 'fig4: anneal (realization 0, Fig. 5 frames): running' "$T/err.txt" || bad "touched bed did not re-run the anneal"
grep -q 'fig4: order and classes: running' "$T/err.txt" || bad "re-run anneal did not re-run the order stage"
if grep -q 'fig1-3: .*: running$' "$T/err.txt"; then bad "touching fig4 re-ran fig1-3"; fi
grep -q 'fig4: deposit: up to date' "$T/err.txt" || bad "the fig4 deposit was re-run"

# a failed stage leaves no stamp: a missing input is a runtime error naming the file
rm "$O/fig1-3/ens-A0.5.csv"
expect 0 "$G" figure fig1-3 --small --samples "$SRC/samples" -o "$O"
grep -q 'fig1-3: bulk A = 0.5: running' "$T/err.txt" || bad "a missing output did not re-run its stage"

exit $fail
