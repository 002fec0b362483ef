#!/bin/sh
# tests/mutate/mutate.sh -- mutation testing: apply each one-line mutation of
# tests/mutate/mutations.txt to a scratch copy of the tree, rebuild it (one build dir,
# incrementally), run the ctest suite and report which mutations survived (no test failed).
#
#   sh tests/mutate/mutate.sh [WORKDIR]      (`make mutate`; WORKDIR defaults to build-mutate)
#
# The checked-out sources are never modified: the copy lives in WORKDIR/src, its build in
# WORKDIR/build.  Environment:
#   MUTATE_ONLY=RE     run only the mutations whose line matches the extended regex RE
#   MUTATE_EXCLUDE=RE  ctest -E for every run (default figure_e2e: the end-to-end figure
#                      test takes 5-10 min; MUTATE_EXCLUDE='^$' runs it too)
#   MUTATE_TIMEOUT=S   a mutant whose suite runs longer is killed and counted as caught
#                      (default: 4 times the unmutated suite, at least 120 s)
#   JOBS=N             build and ctest parallelism (default 2)
# Exit status: 0 when every mutation was caught, 1 when one survived or did not apply or
# build, 2 when the unmutated tree does not build or pass.
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
LIST=$ROOT/tests/mutate/mutations.txt
WORK=${1:-$ROOT/build-mutate}
case $WORK in /*) ;; *) WORK=$(pwd)/$WORK ;; esac
SRC=$WORK/src
BLD=$WORK/build
JOBS=${JOBS:-2}
EXCLUDE=${MUTATE_EXCLUDE:-figure_e2e}
ONLY=${MUTATE_ONLY:-}
PY=$(command -v python3) || { echo "mutate: python3 is needed" >&2; exit 2; }
mkdir -p "$SRC" "$BLD"
REPORT=$WORK/report.txt
: >"$REPORT"
say() { echo "$*" | tee -a "$REPORT"; }

# the copy: tracked and untracked (not ignored) files, modification times kept so that
# make rebuilds only what changed since the last run
(cd "$ROOT" && git ls-files -co --exclude-standard -z | xargs -0 tar cf - --no-recursion) |
  (cd "$SRC" && tar xpf -)
# a run killed before its last rebuild may leave objects built from a mutated file whose
# restored copy now has the original (older) time: touch those so they rebuild
if [ -f "$WORK/dirty" ]; then
  sort -u "$WORK/dirty" | while IFS= read -r f; do touch "$SRC/$f"; done
fi

# restore the file a mutation touched, even when interrupted (a fresh mtime: it rebuilds)
CUR=
restore() {
  if [ -n "$CUR" ]; then
    cat "$ROOT/$CUR" >"$SRC/$CUR"
    CUR=
  fi
}
trap 'restore' EXIT
trap 'restore; echo "mutate: interrupted" >&2; exit 130' INT TERM

build() { cmake --build "$BLD" -j "$JOBS" >"$WORK/build.log" 2>&1; }
# ctest SECONDS LOG ARGS...: the suite (less EXCLUDE), stopping at the first failing test
run_ctest() {
  t=$1 log=$2; shift 2
  (cd "$BLD" && timeout "$t" ctest -j "$JOBS" --stop-on-failure -E "$EXCLUDE" "$@" >"$log" 2>&1)
}
# suite SECONDS: a mutant's suite in two passes, the tests that took under 5 s unmutated
# first (most mutants die there), then the rest; each pass under its own timeout
suite() {
  run_ctest "$1" "$WORK/ctest.log" -R "$FAST" || return 1
  run_ctest "$1" "$WORK/ctest.log" -R "$SLOW"
}

if [ ! -f "$BLD/CMakeCache.txt" ]; then
  cmake -S "$SRC" -B "$BLD" -DCMAKE_BUILD_TYPE=Release -DGW_LTO=OFF >"$WORK/configure.log" 2>&1 ||
    { echo "mutate: configure failed, see $WORK/configure.log" >&2; exit 2; }
fi
build || { echo "mutate: the unmutated tree does not build, see $WORK/build.log" >&2; exit 2; }
rm -f "$WORK/dirty"
t0=$(date +%s)
run_ctest 3600 "$WORK/ctest-base.log" ||
  { echo "mutate: the unmutated suite fails, see $WORK/ctest-base.log" >&2; exit 2; }
base=$(($(date +%s) - t0))
# the two passes, from the unmutated times ("Test #3: name ....   Passed   0.07 sec")
base_times() { sed -n 's/.*Test *#[0-9]*: \([^ ]*\) .*Passed *\([0-9.]*\) sec.*/\1 \2/p' "$WORK/ctest-base.log"; }
FAST="^($(base_times | awk '$2 < 5 { print $1 }' | paste -sd'|' -))\$"
SLOW="^($(base_times | awk '$2 >= 5 { print $1 }' | paste -sd'|' -))\$"
TIMEOUT=${MUTATE_TIMEOUT:-$((4 * base > 120 ? 4 * base : 120))}
say "mutate: unmutated suite passes in ${base} s (ctest -E '$EXCLUDE'); mutant timeout ${TIMEOUT} s"

start=$(date +%s)
n=0 killed=0 survived=0 broken=0
# one mutation a line: file @@ text found exactly once @@ its replacement @@ description
while IFS= read -r line <&3; do
  case $line in '' | '#'*) continue ;; esac
  if [ -n "$ONLY" ] && ! printf '%s\n' "$line" | grep -Eq -- "$ONLY"; then
    continue
  fi
  n=$((n + 1))
  file=$(printf '%s\n' "$line" | sed 's/ *@@.*//')
  desc=$(printf '%s\n' "$line" | sed 's/.*@@ *//')
  t1=$(date +%s)
  CUR=$file
  echo "$file" >>"$WORK/dirty"
  if ! "$PY" - "$SRC/$file" "$line" <<'PYEOF'; then
import sys
path, line = sys.argv[1], sys.argv[2]
parts = [p.strip() for p in line.split("@@")]
if len(parts) != 4:
    sys.exit("want: file @@ find @@ replace @@ description")
_, find, repl, _ = parts
text = open(path).read()
if text.count(find) != 1:
    sys.exit("'%s' occurs %d times in %s, want once" % (find, text.count(find), path))
open(path, "w").write(text.replace(find, repl))
PYEOF
    say "BAD      $file: $desc (the pattern does not apply)"
    broken=$((broken + 1))
    restore
    continue
  fi
  if ! build; then
    say "NOBUILD  $file: $desc (see $WORK/build.log)"
    cp "$WORK/build.log" "$WORK/build-$n.log"
    broken=$((broken + 1))
    restore
    continue
  fi
  if suite "$TIMEOUT"; then
    survived=$((survived + 1))
    say "SURVIVED $file: $desc ($(($(date +%s) - t1)) s)"
  else
    by=$(grep -E '\*\*\*|Failed|Timeout|Exception' "$WORK/ctest.log" | sed -n 's/.*Test *#[0-9]*: \([^ ]*\).*/\1/p' | sort -u | tr '\n' ' ')
    [ -n "$by" ] || by="suite timed out after $TIMEOUT s"
    killed=$((killed + 1))
    say "caught   $file: $desc -- by ${by% } ($(($(date +%s) - t1)) s)"
  fi
  restore
done 3<"$LIST"
build >/dev/null 2>&1 && rm -f "$WORK/dirty" # leave the scratch build unmutated
total=$(($(date +%s) - start))
say "mutate: $n mutations, $killed caught, $survived survived, $broken did not apply or build; ${total} s"
[ "$survived" -eq 0 ] && [ "$broken" -eq 0 ]
