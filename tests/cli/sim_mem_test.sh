#!/bin/sh
# tests/cli/sim_mem_test.sh GRANWAVE -- issue #14: huge boxes and absurd sphere counts from
# the command line: they run or fail with one line (exit 1 or 2), never crash, and leave
# neither the output nor its temporary file behind on failure.
set -u
G="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
bad() { printf 'FAIL: %s\n' "$*"; fail=1; }

# run CMD...: its exit status in $rc, stderr in err.txt; a crash (>= 128) fails
run() {
  "$@" >"$T/out.txt" 2>"$T/err.txt"
  rc=$?
  [ "$rc" -lt 128 ] || { bad "crashed ($rc): $*"; cat "$T/err.txt"; }
}
# no temporary files left in $T (the outputs' .NAME.XXXXXX)
no_temps() {
  left=$(ls -A "$T" | grep '^\.' || true)
  [ -z "$left" ] || bad "temporary files left behind after $*: $left"
}
# a failure: exit 1 or 2, one line on stderr, no output file
clean_failure() {
  out=$1; shift
  [ "$rc" = 1 ] || [ "$rc" = 2 ] || bad "exit $rc (want 1 or 2): $*"
  [ "$(wc -l <"$T/err.txt")" -le 1 ] || { bad "more than one line on stderr: $*"; cat "$T/err.txt"; }
  [ ! -e "$out" ] || bad "output written on failure: $*"
}

for box in 1e9x10 10x1e9 1000000x1000000 1e15x1e15; do
  run "$G" sim deposit --n 10 --box "$box" -q -o "$T/b.xyz"
  if [ "$rc" = 0 ]; then
    run "$G" sim shake --in "$T/b.xyz" --amplitude 0.5 --shakes 2 -q -o "$T/r.xyz"
    [ "$rc" = 0 ] || { bad "shake of a bed in $box: exit $rc"; cat "$T/err.txt"; }
  else
    clean_failure "$T/b.xyz" deposit --box "$box"
  fi
  no_temps "$box"
  rm -f "$T/b.xyz" "$T/r.xyz" "$T/r.csv"
done

# 10 spheres in 10^6 x 10^6: quick (the grids used to be dense: 10^12 cells)
run "$G" sim deposit --n 10 --box 1000000x1000000 --check -o "$T/b.xyz"
[ "$rc" = 0 ] || { bad "deposit in 10^6 x 10^6: exit $rc"; cat "$T/err.txt"; }

# more spheres than the machine holds (10^8 at about 1 KB each): refused up front, with the
# estimate, before anything is written
mem_kb=$(awk '/^MemTotal:/ {print $2}' /proc/meminfo 2>/dev/null || echo 0)
if [ "${mem_kb:-0}" -gt 0 ] && [ "$mem_kb" -lt 90000000 ]; then
  run "$G" sim deposit --n 100000000 --box 10x10 -o "$T/big.xyz"
  clean_failure "$T/big.xyz" deposit --n 100000000
  grep -q "estimated" "$T/err.txt" || { bad "no estimate in the refusal"; cat "$T/err.txt"; }
  no_temps "--n 100000000"
fi
run "$G" sim deposit --help
grep -q "estimated memory" "$T/out.txt" || bad "sim deposit --help does not state the memory limit"

[ "$fail" = 0 ] && echo "sim_mem: all passed"
exit "$fail"
