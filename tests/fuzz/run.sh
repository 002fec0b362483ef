#!/bin/sh
# tests/fuzz/run.sh BUILD SECONDS [TARGET...] -- replay every past crash and the seed corpus
# through each libFuzzer target of BUILD (made with -DGW_FUZZ=ON), then fuzz it for SECONDS.
# New inputs go to BUILD/fuzz/corpus/<t>/ (seeded from tests/fuzz/corpus/<t>/), crashes to
# BUILD/fuzz/crashes/<t>/; copy a crash to tests/fuzz/crashes/<t>/ once it is fixed.
# Prints each target's last libFuzzer status line (cov: ft: corp:); exits 1 on a crash.
set -eu
build=$1
seconds=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
targets=${*:-"xyz lammps scene checkpoint select numbers"}
# leaks are errors too; a slow input (10 s) or 2 GB of memory is a finding, not a hang
opts="-timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# the targets write each input to a scratch file: keep that in memory where there is a tmpfs
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then
  export TMPDIR=/dev/shm
fi
status=0
for t in $targets; do
  exe=$build/tests/fuzz/fuzz_$t
  [ -x "$exe" ] || { echo "fuzz: no $exe (build with -DGW_FUZZ=ON)" >&2; exit 1; }
  work=$build/fuzz/corpus/$t
  out=$build/fuzz/crashes/$t
  log=$build/fuzz/$t.log
  mkdir -p "$work" "$out"
  # past crashes first: each must now run clean
  if [ -d "$here/crashes/$t" ] && [ -n "$(ls "$here/crashes/$t")" ]; then
    if ! "$exe" $opts "$here/crashes/$t"/* >"$log" 2>&1; then
      echo "fuzz $t: a past crash reproduces again:"; tail -30 "$log"; status=1; continue
    fi
  fi
  dict=""
  [ -f "$here/dict/$t.dict" ] && dict="-dict=$here/dict/$t.dict"
  if "$exe" $opts $dict -max_total_time="$seconds" -artifact_prefix="$out/" "$work" "$here/corpus/$t" \
      >"$log" 2>&1; then
    echo "fuzz $t: ${seconds}s clean: $(grep -E '^#[0-9]+' "$log" | tail -1)"
  else
    echo "fuzz $t: FOUND A PROBLEM (input in $out/, log $log):"; tail -40 "$log"; status=1
  fi
done
exit $status
