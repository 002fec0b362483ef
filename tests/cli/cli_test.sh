#!/bin/sh
# CLI tests: help and version, option syntax, exit codes, and bad input that must fail
# with "file:line: message", exit status 1 and no output file (not even a temporary).
# usage: cli_test.sh GRANWAVE DATA_DIR
set -u
G=$1
DATA=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"

mkdir "$T/out"

# --- help, version, usage errors ---
expect 0 "$G" --help
contains "$T/stdout" "info"
contains "$T/stdout" "convert"
expect 0 "$G" --version
contains "$T/stdout" "granwave [0-9]"
expect 2 "$G"
expect 2 "$G" frobnicate
contains "$T/stderr" "unknown command 'frobnicate'"
for c in info convert; do
  expect 0 "$G" $c --help
  contains "$T/stdout" "usage: granwave $c"
  expect 0 "$G" $c -h
done
expect 2 "$G" convert --bogus x
contains "$T/stderr" "unknown option --bogus (valid: --in, --out"
expect 2 "$G" convert "$DATA/xyz/anneal.xyz"
contains "$T/stderr" "missing -o"
expect 2 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/out/x.xyz" --frames 5:2
contains "$T/stderr" "bad frame range"
expect 2 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/out/x.xyz" --format pdb
expect 2 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/out/x.xyz" --branch sideways --amplitude 0.3
expect 2 "$G" info
expect 2 "$G" info --json=yes "$DATA/xyz/anneal.xyz"
only_files ""

# --- info ---
expect 0 "$G" info "$DATA/xyz/anneal.xyz"
contains "$T/stdout" "frames:    6"
contains "$T/stdout" "spheres:   4"
contains "$T/stdout" "shakes:    0 to 50"
contains "$T/stdout" "amplitude: 0.05 to 0.8"
contains "$T/stdout" "branches:  irreversible reversible"
expect 0 "$G" info --json "$DATA/xyz/anneal.xyz"
contains "$T/stdout" '"frames":[[:space:]]*6'

# --- convert: both option spellings, selections ---
expect 0 "$G" convert --in="$DATA/xyz/anneal.xyz" --out="$T/out/all.xyz" -q
expect 0 "$G" convert "$T/out/all.xyz" -o "$T/out/again.xyz" -q
if cmp -s "$T/out/all.xyz" "$T/out/again.xyz"; then ok; else bad "convert is not idempotent"; fi
expect 0 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/out/sel.xyz" --frames 1:6:2 -q
expect 0 "$G" info "$T/out/sel.xyz"
contains "$T/stdout" "shakes:    10 to 50"
contains "$T/stdout" "frames:    3"
expect 0 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/out/amp.xyz" --amplitude 0.5 \
  --branch reversible --ramp down -q
contains "$T/out/amp.xyz" "shake=40 A=0.5 branch=reversible ramp=down"
expect 0 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/out/sh.xyz" --shake 20,0 -q
expect 0 "$G" info "$T/out/sh.xyz"
contains "$T/stdout" "shakes:    0 to 20"
expect 0 "$G" convert --in "$DATA/xyz/anneal.xyz" -o - --frames 0
contains "$T/stdout" "shake=0 A=0.05"
rm -f "$T/out/"*

# a FIFO (like /dev/null, not a regular file) is written in place, never replaced
mkfifo "$T/fifo"
timeout 20 cat "$T/fifo" >"$T/fifo.got" &
expect 0 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/fifo" -q
wait
if [ -p "$T/fifo" ]; then ok; else bad "the FIFO was replaced by a regular file"; fi
contains "$T/fifo.got" "shake=50"

# no frame near the asked amplitude: an error naming the nearest, nothing written
expect 1 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/out/none.xyz" --amplitude 0.3 \
  --branch reversible
contains "$T/stderr" "no frame within 1e-06 of A=0.3 on branch reversible"
expect 1 "$G" convert --in "$DATA/xyz/anneal.xyz" -o "$T/out/none.xyz" --shake 999
only_files ""

# --- bad input: file:line message, exit 1, nothing under the output name ---
check_bad() {
  file=$1
  words=$2
  expect 1 "$G" convert --in "$DATA/bad/$file" -o "$T/out/x.xyz" -q
  contains "$T/stderr" "$words"
  only_files ""
  expect 1 "$G" info "$DATA/bad/$file"
  contains "$T/stderr" "$words"
}
check_bad empty.xyz "bad/empty.xyz: empty file"
check_bad truncated.xyz "bad/truncated.xyz:4: truncated frame"
check_bad count-mismatch.xyz "bad/count-mismatch.xyz:4: expected a sphere count"
check_bad nonnumeric.xyz "bad/nonnumeric.xyz:4: bad or missing pos"
check_bad nan.xyz "bad/nan.xyz:4: non-finite"
check_bad inf.xyz "bad/inf.xyz:3: non-finite"
check_bad no-lattice.xyz "bad/no-lattice.xyz:2: header has no Lattice"
check_bad huge-count.xyz "bad/huge-count.xyz:4: truncated frame: the count says 1000000000000"
check_bad garbage.bin "bad/garbage.bin:1: NUL byte"
check_bad does-not-exist.xyz "does-not-exist.xyz: cannot open"

# an existing output survives a failed conversion untouched
echo keep >"$T/out/x.xyz"
expect 1 "$G" convert --in "$DATA/bad/truncated.xyz" -o "$T/out/x.xyz" -q
contains "$T/out/x.xyz" "^keep$"
only_files "x.xyz "
rm -f "$T/out/x.xyz"

# --- LAMMPS dumps: good ones convert, bad ones fail with file:line and write nothing ---
for d in "$DATA"/lammps/*.dump; do
  [ -e "$d" ] || continue
  case $(basename "$d") in
  bad_* | *_tilt.dump)
    expect 1 "$G" convert --in "$d" -o "$T/out/l.xyz" -q
    contains "$T/stderr" "$(basename "$d"):[0-9]*: "
    only_files ""
    ;;
  *)
    expect 0 "$G" convert --in "$d" -o "$T/out/l.xyz" -q
    expect 0 "$G" info "$T/out/l.xyz"
    contains "$T/stdout" "format:    extxyz"
    rm -f "$T/out/l.xyz"
    ;;
  esac
done

finish cli_test
