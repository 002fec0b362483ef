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

# --- one grammar (issue 18): --in or FILE, '-', --threads 0, one prefix, summaries, JSON ---
W=$T/g
mkdir "$W"
# same A B: the two files hold the same bytes
same() { if cmp -s "$1" "$2"; then ok; else bad "$1 and $2 differ"; fi; }
# prefixed CMD: the last stderr is not empty and every line of it starts "granwave CMD: "
prefixed() {
  if [ -s "$T/stderr" ] && ! grep -v -q "^granwave$1: " "$T/stderr"; then ok; else
    bad "stderr is not all 'granwave$1: ...'"
    cat "$T/stderr"
  fi
}
# summary CMD: the last stderr holds one summary line "granwave CMD: wrote ... in S s"
summary() {
  if [ "$(grep -c "^granwave $1: wrote .* in [0-9.]* s\$" "$T/stderr")" -eq 1 ]; then ok; else
    bad "no summary line of $1"
    cat "$T/stderr"
  fi
}
# silent: the last stderr is empty (-q)
silent() { if [ ! -s "$T/stderr" ]; then ok; else bad "-q still printed:" "$(cat "$T/stderr")"; fi; }

# the simulator: --threads 0 is all cores, the bed by --in, as FILE or on standard input
expect 0 "$G" sim deposit --n 40 --box 3x3 -o "$W/bed.xyz" --threads 0
summary "sim deposit"
for sub in "shake --amplitude 0.3 --shakes 4" "anneal --ramp 0.1,0.4,0.1 --step 0.05"; do
  name="sim ${sub%% *}"
  expect 0 "$G" sim $sub "$W/bed.xyz" -o "$W/p.xyz" --threads 0
  summary "$name"
  contains "$T/stderr" "wrote $W/p.xyz (1 realization, [0-9]* shakes, 40 spheres) and $W/p.csv in"
  expect 0 "$G" sim $sub --in "$W/bed.xyz" -o "$W/i.xyz" -q
  silent
  same "$W/p.xyz" "$W/i.xyz"
  cut -d, -f1-19 "$W/p.csv" >"$W/p.log" # the last two columns are seconds
  cut -d, -f1-19 "$W/i.csv" >"$W/i.log"
  same "$W/p.log" "$W/i.log"
  expect 0 "$G" sim $sub - -o - -q <"$W/bed.xyz"
  same "$W/p.xyz" "$T/stdout"
done
A=$W/p.xyz # the anneal: 13 frames
expect 0 "$G" sim sweep shake "$W/bed.xyz" --amplitudes 0.2,0.3 --shakes 2 -o "$W/sw" --threads 0
summary "sim sweep shake"
contains "$T/stderr" "wrote 2 points ($W/sw_\*.xyz, .csv and $W/sw.csv; 1 realization each, 2 shakes)"

# the streaming commands: FILE and --in give the same bytes, '-' reads and writes streams
for c in "convert" "analyze profile" "analyze bulk" "analyze front" "analyze voronoi" \
  "analyze order"; do
  expect 0 "$G" $c "$A" -o "$W/p.out"
  summary "$c"
  expect 0 "$G" $c --in "$A" -o "$W/i.out" -q
  silent
  same "$W/p.out" "$W/i.out"
  expect 0 "$G" $c - -o - -q <"$A"
  same "$W/p.out" "$T/stdout"
  expect 0 "$G" $c - --frames 2:9:3 -o "$W/s.out" -q <"$A" # a selection spools the stream
  expect 0 "$G" $c "$A" --frames 2:9:3 -o - -q
  same "$W/s.out" "$T/stdout"
done
expect 0 "$G" info "$A"
grep -v '^file:' "$T/stdout" >"$W/p.info"
expect 0 "$G" info --in "$A"
grep -v '^file:' "$T/stdout" >"$W/i.info"
same "$W/p.info" "$W/i.info"
expect 0 "$G" info - <"$A"
grep -v '^file:' "$T/stdout" >"$W/s.info"
same "$W/p.info" "$W/s.info"

# the tables: fit by --in, TABLE or '-' (its JSON names the input), model, plot
expect 0 "$G" analyze bulk "$A" -o "$W/b.csv" --ensemble "$W/ens.csv" --json "$W/b.json"
contains "$T/stderr" "^granwave analyze bulk: wrote $W/b.csv (13 frames, N = 40), $W/ens.csv and $W/b.json in"
expect 0 "$G" analyze fit "$W/ens.csv" -o "$W/p.json" --allow-no-fit
summary "analyze fit"
expect 0 "$G" analyze fit --in "$W/ens.csv" -o "$W/i.json" --allow-no-fit -q
same "$W/p.json" "$W/i.json"
expect 0 "$G" analyze fit - -o - --allow-no-fit -q <"$W/ens.csv"
grep -v '"input"' "$T/stdout" >"$W/s.json"
grep -v '"input"' "$W/p.json" >"$W/p2.json"
same "$W/p2.json" "$W/s.json"
expect 0 "$G" analyze model --sim "$W/ens.csv" --speed 0.01 -o "$W/m.csv" --json "$W/m.json"
summary "analyze model"
expect 0 "$G" plot xy --x shake --y phi "$W/b.csv" -o "$W/b.png"
summary "plot"

# rendering: FILE and --in give the same PNG, '-' in and out; where a stream cannot work, a
# clear usage error (a scene's paths are relative to its folder, a movie is seekable)
expect 0 "$G" render frame "$A" -o "$W/p.png" -W 64 -H 96 --threads 0
summary "render frame"
expect 0 "$G" render frame --in "$A" -o "$W/i.png" -W 64 -H 96 -q
silent
same "$W/p.png" "$W/i.png"
expect 0 "$G" render frame - -o - -W 64 -H 96 -q <"$A"
contains "$T/stdout" "PNG"
expect 0 "$G" render strip "$DATA/render/strip.ini" -o "$W/strip.png"
summary "render strip"
expect 0 "$G" render movie "$A" --frames 0:3 -W 64 -H 96 -o "$W/f%02d.png"
summary "render movie"
contains "$T/stderr" "(3 frames)"
expect 2 "$G" render strip --scene - -o "$W/x.png"
contains "$T/stderr" "not standard input"
expect 2 "$G" render movie "$A" -o -
expect 2 "$G" plot xy --x shake --y phi - - -o "$W/x.png"
contains "$T/stderr" "standard input ('-') can be read only once"

# --threads: every command that has it says "0: all cores" the same way, default 0
for c in "sim deposit" "sim shake" "sim anneal" "sim sweep shake" "sim sweep anneal" \
  "analyze voronoi" "analyze order" "render frame" "render strip" "render movie"; do
  expect 0 "$G" $c --help
  contains "$T/stdout" "--threads T .* on T threads (0: all cores) \[default: 0\]"
done
expect 2 "$G" sim shake "$W/bed.xyz" --amplitude 0.3 --shakes 1 -o "$W/x.xyz" --threads -1
contains "$T/stderr" "--threads must be between 0 and 4096"

# every message of a failing command starts "granwave CMD: ", on one line
fails() { # STATUS CMD ARGS...: CMD the command's name (its words), the args after them
  want=$1
  name=$2
  shift 2
  expect "$want" "$G" $name "$@"
  prefixed " $name"
}
fails 2 info
fails 1 info "$W/none.xyz"
fails 2 info "$A" "$A"
fails 2 convert --bogus
fails 1 convert "$DATA/bad/truncated.xyz" -o "$W/x.xyz"
fails 2 "analyze profile" "$A"
fails 1 "analyze bulk" "$W/none.xyz" -o "$W/x.csv"
fails 2 "analyze front" "$A" -o "$W/x.csv" --shape box
fails 2 "analyze fit" -o "$W/x.json"
fails 1 "analyze fit" "$W/b.csv" -o "$W/x.json" --y nosuch
fails 2 "analyze model" -o "$W/x.csv"
fails 2 "analyze voronoi" "$A" -o "$W/x.csv" --threads x
fails 2 "analyze order" "$A" -o "$W/x.csv" --fields q99
fails 2 analyze
fails 2 analyze frobnicate
fails 2 sim
fails 2 sim frobnicate
fails 2 "sim deposit" --n 0 -o "$W/x.xyz"
fails 2 "sim shake" --amplitude 0.3 --shakes 2 -o "$W/x.xyz"
fails 1 "sim shake" "$W/none.xyz" --amplitude 0.3 --shakes 2 -o "$W/x.xyz"
fails 2 "sim anneal" "$W/bed.xyz" --step 0 -o "$W/x.xyz"
fails 2 "sim sweep"
fails 2 "sim sweep shake" "$W/bed.xyz" --shakes 2 -o "$W/x"
fails 2 render
fails 1 "render frame" "$W/none.xyz" -o "$W/x.png"
fails 2 "render movie" "$A" -o "$W/x.avi"
fails 2 plot xy
fails 2 figure nosuch --samples "$W"
expect 2 "$G" frobnicate
prefixed ""
[ ! -e "$W/x.xyz" ] && [ ! -e "$W/x.csv" ] && [ ! -e "$W/x.png" ] && ok || bad "a failure wrote"

# JSON summaries hold the measured values, not only the parameters
expect 0 "$G" analyze profile "$A" -o "$W/pr.csv" --json "$W/pr.json" -q
expect 0 "$G" analyze front "$A" -o "$W/fr.csv" --json "$W/fr.json" -q
if python3 - "$W" <<'PY'; then ok; else bad "the JSON summaries lack measured values"; fi
import csv, json, math, sys
w = sys.argv[1]
rows = list(csv.DictReader(open(w + "/b.csv")))
b = json.load(open(w + "/b.json"))
assert len(b["per_frame"]) == len(rows) == 13, b.keys()
for r, j in zip(rows, b["per_frame"]):
    for k in ("Z", "top", "phi", "phiZ"):
        assert abs(float(r[k]) - j[k]) <= 1e-9 * abs(j[k]), (k, r[k], j[k])
for k in ("Z", "top", "phi", "phiZ"):
    m = sum(float(r[k]) for r in rows) / len(rows)
    assert abs(b["mean"][k] - m) <= 1e-9 * abs(m), (k, b["mean"][k], m)
assert b["phiZ_late"] is not None
prof = list(csv.DictReader(open(w + "/pr.csv")))
p = json.load(open(w + "/pr.json"))
for j in p["per_frame"]:
    mine = [float(r["phi"]) for r in prof if int(r["frame"]) == j["frame"]]
    assert j["layers"] == len(mine) and abs(j["phi_max"] - max(mine)) <= 1e-9, j
front = list(csv.DictReader(open(w + "/fr.csv")))
f = json.load(open(w + "/fr.json"))
assert len(f["per_row"]) == len(front) == f["rows"]
for r, j in zip(front, f["per_row"]):
    assert j["fit_ok"] == (r["fit_ok"] == "1") and (j["h"] is None) == (r["h"] == ""), (r, j)
    assert j["Z"] == float(r["Z"]) or abs(j["Z"] - float(r["Z"])) < 1e-9
m = json.load(open(w + "/m.json"))
assert m["rms_phi"] is not None and m["rms_Z"] is not None, m.keys()
PY

finish cli_test
