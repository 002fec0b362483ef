#!/bin/sh
# tests/cli/hardening_test.sh GRANWAVE DATA_DIR -- what a careless command line must not do:
# overwrite an input with an output, let two outputs clobber each other, write a file named
# "-", accept a list with holes or a schedule of 10^12 shakes.  Every refusal is one line on
# stderr, the documented exit status (1 bad data, 2 usage) and no file left behind.
set -u
G=$1
DATA=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"
mkdir "$T/out"
cd "$T/out" || exit 1

# one_line: the last command wrote exactly one line on stderr
one_line() {
  n=$(wc -l <"$T/stderr")
  if [ "$n" -eq 1 ]; then ok; else bad "stderr has $n lines, wanted 1"; cat "$T/stderr"; fi
}
# unchanged FILE: FILE still equals its copy FILE.orig
unchanged() {
  if cmp -s "$1" "$1.orig"; then ok; else bad "$1 was modified"; fi
}

"$G" sim deposit --n 60 --box 4x4 --seed 2 -o bed.xyz -q || exit 1
cp bed.xyz bed.xyz.orig
ln bed.xyz link.xyz

# --- an output that is an input: refused before any work, the input intact ---
expect 2 "$G" sim shake --in bed.xyz -o bed.xyz -A 0.3 -T 1 -q
contains "$T/stderr" "same file as input --in"
one_line
expect 2 "$G" sim shake --in bed.xyz -o ./link.xyz -A 0.3 -T 1 -q
expect 2 "$G" sim anneal --in bed.xyz -o "$T/out/bed.xyz" --ramp 0.3,0.1 --step 0.1 -q
expect 2 "$G" analyze bulk --in bed.xyz -o bed.xyz -q
expect 2 "$G" analyze voronoi --in bed.xyz -o bed.xyz -q
expect 2 "$G" analyze order --in bed.xyz --xyz-out bed.xyz -q
expect 2 "$G" render frame --in bed.xyz -o bed.xyz -q
expect 2 "$G" convert bed.xyz -o link.xyz
expect 2 "$G" convert - -o bed.xyz <bed.xyz
contains "$T/stderr" "standard input comes from"
unchanged bed.xyz

# --- outputs that are each other ---
expect 2 "$G" sim shake --in bed.xyz -o c.xyz --log c.xyz -A 0.3 -T 1 -q
contains "$T/stderr" "same file as output --log"
expect 2 "$G" analyze bulk --in bed.xyz -o c.csv --json c.csv -q
expect 2 "$G" sim shake --in bed.xyz -o - --log - -A 0.3 -T 1 -q
# the default log (OUT with .csv) must not be the input either
cp bed.xyz run.csv
expect 2 "$G" sim shake --in run.csv -o run.xyz -A 0.3 -T 1 -q
contains "$T/stderr" "default log"
rm -f run.csv
# a checkpoint may be resumed from the file it keeps writing
expect 0 "$G" sim shake --in bed.xyz -o r.xyz -A 0.3 -T 2 --checkpoint r.ck -q
rm -f r.xyz r.csv r.ck
only_files "bed.xyz bed.xyz.orig link.xyz "

# --- "-" is standard output and standard input, never a file named "-" ---
expect 0 "$G" sim shake --in bed.xyz -o - -A 0.3 -T 2 --log none -q
contains "$T/stdout" "shake=2"
expect 0 "$G" sim anneal --in bed.xyz -o - --ramp 0.3,0.1 --step 0.1 --log none -q
contains "$T/stdout" "shake=2 A=0.1 branch=reversible ramp=down"
expect 2 "$G" sim shake --in bed.xyz -o - -A 0.3 -T 2 --checkpoint x.ck -q
expect 0 "$G" sim shake --in - -o - -A 0.3 -T 1 --log none -q <bed.xyz
contains "$T/stdout" "shake=1"
expect 0 "$G" render frame --in - -o frame.png -W 40 -H 60 -q <bed.xyz
expect 0 "$G" analyze bulk --in - -o - --frames 0 -q <bed.xyz
contains "$T/stdout" "^0,0,"
expect 0 "$G" render frame --in bed.xyz -o - -W 40 -H 60 -q
contains "$T/stdout" "PNG"
expect 2 "$G" render strip --scene - -o strip.png </dev/null
contains "$T/stderr" "a scene is read from a file"
# a PNG is not written to a terminal (script gives the command one)
script -qec "'$G' render frame --in bed.xyz -o - -W 40 -H 60" /dev/null >"$T/tty.txt" 2>&1
contains "$T/tty.txt" "refusing to write a PNG to a terminal"
rm -f frame.png
only_files "bed.xyz bed.xyz.orig link.xyz "

# --- bad data exits 1 naming file and frame; usage errors are one line, exit 2 ---
# sphere 1 put half a diameter beside sphere 0
awk 'NR == 3 { x = $2; y = $3; z = $4 } NR == 4 { $2 = x + 0.5; $3 = y; $4 = z } { print }' \
  bed.xyz >overlap.xyz
expect 1 "$G" sim shake --in overlap.xyz -o o.xyz -A 0.3 -T 1 -q
contains "$T/stderr" "overlap.xyz: frame 0: .*overlap"
one_line
expect 2 "$G" sim shake --in bed.xyz -o o.xyz -A 0.3 -T 1 --bogus
one_line
# a control byte on the command line is shown escaped, not sent to the terminal
expect 2 "$G" sim shake --in bed.xyz -o o.xyz -A "$(printf '0.3\033[2J')" -T 1
contains "$T/stderr" '0.3\\x1b\[2J'
one_line
# granwave info shows a file name with a control byte escaped too
esc=$(printf 'e\033[2J.xyz')
cp bed.xyz "$esc"
expect 0 "$G" info "$esc"
contains "$T/stdout" 'e\\x1b\[2J.xyz'
if grep -q "$(printf '\033')" "$T/stdout"; then bad "info sent an escape byte"; else ok; fi
rm -f "$esc"
expect 1 "$G" render frame --in bed.xyz --color nosuch -o o.png -q
contains "$T/stderr" "unknown colour field"
rm -f overlap.xyz

# --- a strip of nine 16384 x 16384 panels is refused before anything is drawn ---
printf '[scene]\ninput = bed.xyz\nwidth = 16384\nheight = 16384\n' >big.ini
for k in 1 2 3 4 5 6 7 8 9; do printf '[panel p%d]\nframe = 0\n' "$k" >>big.ini; done
expect 1 "$G" render strip --scene big.ini -o big.png -q
contains "$T/stderr" "big.ini:3: 9 panels of 16384 x 16384 pixels"
one_line
rm -f big.ini

# --- lists with holes and implausible schedules ---
expect 2 "$G" sim anneal --in bed.xyz -o o.xyz --ramp 0.05,,1 -q
contains "$T/stderr" "empty item 2"
expect 2 "$G" sim anneal --in bed.xyz -o o.xyz --ramp 0.05,1, -q
expect 2 "$G" sim anneal --in bed.xyz -o o.xyz --step 1e-12 -q
contains "$T/stderr" "more than the limit"
expect 2 "$G" sim anneal --in bed.xyz -o o.xyz --step 1e-300 -q
expect 2 "$G" sim anneal --in bed.xyz -o o.xyz --at 0.5,2 -q
contains "$T/stderr" "outside the ramps"
expect 2 "$G" sim shake --in bed.xyz -o o.xyz -A 0.3 -T 1000000000 -q
expect 2 "$G" analyze bulk --in bed.xyz -o o.csv --shake 0,,2 -q
contains "$T/stderr" "empty item 2"
expect 2 "$G" analyze bulk --in bed.xyz -o o.csv --amplitude 0.3, -q
only_files "bed.xyz bed.xyz.orig link.xyz "
unchanged bed.xyz

cd / || exit 1
finish hardening
