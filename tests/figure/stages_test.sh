#!/bin/sh
# tests/figure/stages_test.sh GRANWAVE SOURCE_DIR -- the stages.ini format of
# samples/README.md on small synthetic samples: a malformed stages file is one line
# "FILE:LINE: message" and exit 1, nothing written; a sample of cheap stages (convert,
# info) runs end to end with its ${param} substitutions, foreach and when, and the stamps
# are honoured: a second run runs nothing, a touched input re-runs what reads it.
set -u
G="$1"
SRC="$2"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"

# malformed NAME LINE MESSAGE: samples/NAME/stages.ini is stdin; running it exits 1 with
# the one line "granwave figure: FILE:LINE: MESSAGE..." and writes nothing
n_bad=0
malformed() {
  n_bad=$((n_bad + 1))
  d="$T/bad$n_bad"
  mkdir -p "$d/demo"
  cat >"$d/demo/stages.ini"
  expect 1 "$G" figure demo --samples "$d" -o "$T/x"
  want="granwave figure: $d/demo/stages.ini:$2: $3"
  [ "$(wc -l <"$T/stderr")" = 1 ] || { bad "$1: not one line:"; cat "$T/stderr"; }
  case "$(cat "$T/stderr")" in
    "$want"*) ;;
    *) bad "$1: got \"$(cat "$T/stderr")\", want \"$want...\"" ;;
  esac
  [ ! -e "$T/x" ] || { bad "$1: wrote $T/x"; rm -rf "$T/x"; }
}

malformed "unknown parameter" 3 'unknown parameter ${src}' <<'X'
[copy]
out = ${out}/demo/a.xyz
command = convert --in=${src} -o ${out}/demo/a.xyz
X
malformed "missing command" 2 'stage [copy] has no command' <<'X'
; a comment
[copy]
in = a.xyz
out = b.xyz
X
malformed "bad line" 3 'not an INI line' <<'X'
[copy]
command = info a.xyz
this line is neither a key nor a section
X
{ printf '[copy]\ncommand = info '; printf '%0200d\n' 0; } >"$T/long.ini"
malformed "long line" 2 'line too long (at most 198 characters)' <"$T/long.ini"
malformed "unknown key" 2 'unknown key "argz"' <<'X'
[copy]
argz = 1
X
malformed "unknown command" 2 'unknown command "frobnicate"' <<'X'
[copy]
command = frobnicate --in=a.xyz
X
malformed "unknown sample" 2 'unknown sample "fig9"' <<'X'
[copy]
command = info ${fig9.n}
X
malformed "bad foreach" 2 'foreach: expected NAME in LIST' <<'X'
[copy ${a}]
foreach = a of fig1-3.amplitudes
command = info a.xyz
X
malformed "bad when" 3 'when: expected NUMBER OP NUMBER' <<'X'
[copy]
command = info a.xyz
when = ${fig1-3.n} is big
X
malformed "cycle" 1 'stage "demo: a" reads, through the stages before it, a file it writes' <<'X'
[a]
command = info b.xyz
in = b.xyz
out = a.xyz
[b]
command = info a.xyz
in = a.xyz
out = b.xyz
X

# a synthetic sample: convert a LAMMPS dump, keep frames k..k+1, summarise each file
S="$T/syn"
O="$T/out"
mkdir -p "$S/demo"
cat >"$S/demo/params.ini" <<X
[full]
dump = $SRC/samples/lammps/fcc-bed.dump
k = 0
names = bed,first
[small]
dump = $SRC/samples/lammps/fcc-bed.dump
k = 0
names = bed,first
X
cat >"$S/demo/stages.ini" <<'X'
; a synthetic figure of cheap stages
[bed]
command = convert --in=${dump} -o ${out}/demo/bed.xyz ${quiet}
in      = ${dump}
out     = ${out}/demo/bed.xyz

[first frames]
command = convert --in=${out}/demo/bed.xyz --frames=${k}:${k+1}
          -o ${out}/demo/first.xyz ${quiet}
in      = ${out}/demo/bed.xyz
out     = ${out}/demo/first.xyz

[summary ${f}]
foreach = f in names
command = info "${out}/demo/${f}.xyz"
in      = ${out}/demo/${f}.xyz

[never]
when    = ${k} > 0
command = info ${out}/demo/none.xyz
X
expect 0 "$G" figure demo --small --samples "$S" -o "$O"
cp "$T/stderr" "$T/first.txt"
[ "$(grep -c ': running$' "$T/first.txt")" = 4 ] || { bad "first run: not 4 stages"; cat "$T/first.txt"; }
grep -q "granwave convert --in=$O/demo/bed.xyz --frames=0:1 -o $O/demo/first.xyz\$" "$T/first.txt" ||
  bad "\${k}:\${k+1} is not 0:1"
grep -q 'demo: summary first: running' "$T/first.txt" || bad "foreach did not make [summary first]"
grep -q 'never' "$T/first.txt" && bad "a stage whose when = is false ran"
"$G" info "$O/demo/first.xyz" | grep -q 'frames: *1\b' || bad "first.xyz is not one frame"
[ -s "$O/demo/.stamps/demo--bed.stamp" ] || bad "no stamp for [bed]"

# a second run: every stage up to date, the outputs untouched
ls -l --time-style=full-iso "$O/demo" >"$T/ls1.txt"
expect 0 "$G" figure demo --small --samples "$S" -o "$O"
grep -q ': running$' "$T/stderr" && { bad "second run re-ran:"; grep ': running$' "$T/stderr"; }
[ "$(grep -c ': up to date$' "$T/stderr")" = 4 ] || bad "second run: not 4 stages up to date"
ls -l --time-style=full-iso "$O/demo" >"$T/ls2.txt"
cmp -s "$T/ls1.txt" "$T/ls2.txt" || bad "second run changed outputs"

# a touched bed re-runs what reads it, not the stage that wrote it
sleep 1
touch "$O/demo/bed.xyz"
expect 0 "$G" figure demo --small --samples "$S" -o "$O"
grep -q 'demo: bed: up to date' "$T/stderr" || bad "the touched bed's stage re-ran"
for s in 'first frames' 'summary bed' 'summary first'; do
  grep -q "demo: $s: running" "$T/stderr" || bad "touched bed did not re-run [$s]"
done

# --quiet: ${quiet} reaches the commands, and no progress lines
expect 0 "$G" figure demo --small --quiet --samples "$S" -o "$O"
[ ! -s "$T/stderr" ] || { bad "--quiet printed:"; cat "$T/stderr"; }
grep -q '^arg --quiet$' "$O/demo/.stamps/demo--bed.stamp" || bad "\${quiet} is not --quiet"

# a key of params.ini that no stage uses is taken for a typo: exit 2, FILE:LINE, nothing run
cp -r "$S" "$T/syn2"
printf 'kk = 1\n' >>"$T/syn2/demo/params.ini"
expect 2 "$G" figure demo --small --samples "$T/syn2" -o "$T/x"
grep -q "^granwave figure: $T/syn2/demo/params.ini:9: unknown key \"kk\" (valid: dump, k, names)\$" \
  "$T/stderr" || { bad "no FILE:LINE for an unused key:"; cat "$T/stderr"; }
[ ! -e "$T/x" ] || bad "an unused key wrote $T/x"

echo "stages: $n_bad malformed files rejected, the synthetic sample ran"
finish figure_stages
