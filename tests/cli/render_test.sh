#!/bin/sh
# granwave render end to end: help and exit codes, PNGs with their tEXt chunks, and bad
# scenes that fail with "file:line: message", exit status 1 and no output file.
# usage: render_test.sh GRANWAVE DATA_DIR SOURCE_DIR
set -u
G=$1
DATA=$2
SRC=$3
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"
mkdir "$T/out"

# --- help and usage errors ---
expect 0 "$G" render --help
contains "$T/stdout" "strip"
expect 0 "$G" render frame --help
contains "$T/stdout" "--backend"
expect 0 "$G" render strip --help
expect 2 "$G" render
expect 2 "$G" render paint
expect 2 "$G" render frame "$DATA/xyz/anneal.xyz"
expect 2 "$G" render frame "$DATA/xyz/anneal.xyz" -o "$T/out/x.png" --aa 7
expect 2 "$G" render frame "$DATA/xyz/anneal.xyz" -o "$T/out/x.png" --view sideways
expect 2 "$G" render strip -o "$T/out/x.png"
only_files ""

# --- one frame, chosen by amplitude on a branch; metadata in tEXt ---
expect 0 "$G" render frame "$DATA/render/classes.xyz" --amplitude 0.6 --branch irreversible \
  --tol 0.01 --color q6 -W 120 -H 160 -o "$T/out/frame.png" -q
only_files "frame.png "
contains "$T/out/frame.png" "tEXtframes"
contains "$T/out/frame.png" "tEXtfield"
contains "$T/out/frame.png" "q6"
contains "$T/out/frame.png" "granwave"
expect 0 "$G" render frame "$DATA/render/classes.xyz" --frames 2 --view perspective --backend egl \
  --color class --colorbar --label "frame 2" -W 120 -H 160 -o "$T/out/persp.png" -q
expect 0 "$G" render frame "$SRC/samples/lammps/fcc-bed.dump" --view top --slab 2:6 \
  --replicas 2:1 -W 100 -H 100 -o "$T/out/top.png" -q

# Mesa's shader cache is a convenience: a cache folder that cannot be made (under a
# regular file) or the cache turned off still draws, and the same pixels (the PNG writer
# is deterministic, so the same bytes)
expect 0 "$G" render frame "$DATA/render/classes.xyz" --frames 2 -W 120 -H 160 -o "$T/out/c0.png" -q
expect 0 env MESA_SHADER_CACHE_DIR="$T/out/c0.png/cache" XDG_CACHE_HOME="$T/out/c0.png" \
  "$G" render frame "$DATA/render/classes.xyz" --frames 2 -W 120 -H 160 -o "$T/out/c1.png" -q
expect 0 env MESA_SHADER_CACHE_DISABLE=true \
  "$G" render frame "$DATA/render/classes.xyz" --frames 2 -W 120 -H 160 -o "$T/out/c2.png" -q
cmp -s "$T/out/c0.png" "$T/out/c1.png" && ok || bad "an unwritable shader cache changed the picture"
cmp -s "$T/out/c0.png" "$T/out/c2.png" && ok || bad "the shader cache off changed the picture"
only_files "c0.png c1.png c2.png frame.png persp.png top.png "
rm -f "$T/out"/*.png

# --- a strip from a scene ---
expect 0 "$G" render strip --scene "$DATA/render/strip.ini" -o "$T/out/strip.png" --stats
contains "$T/stderr" "drawn"
only_files "strip.png "
rm -f "$T/out"/*.png

# --- failures leave nothing behind ---
expect 1 "$G" render frame "$DATA/render/classes.xyz" --color q_eight -o "$T/out/x.png"
contains "$T/stderr" "unknown colour field"
expect 1 "$G" render frame "$DATA/render/classes.xyz" --amplitude 0.95 --tol 0.01 -o "$T/out/x.png"
contains "$T/stderr" "no frame within"
printf '[scene]\ninput = %s\ncolour = z\n[panel]\nframe = 0\n' "$DATA/render/classes.xyz" >"$T/bad.ini"
expect 1 "$G" render strip --scene "$T/bad.ini" -o "$T/out/x.png"
contains "$T/stderr" "bad.ini:3: unknown key \"colour\""
printf '[scene]\ninput = %s\ncolor = q_eight\n[panel]\nframe = 0\n' "$DATA/render/classes.xyz" >"$T/bad.ini"
expect 1 "$G" render strip --scene "$T/bad.ini" -o "$T/out/x.png"
contains "$T/stderr" "bad.ini:3: unknown colour field"
printf '[scene]\ninput = %s\n[panel]\namplitude = 0.99\n' "$DATA/render/classes.xyz" >"$T/bad.ini"
expect 1 "$G" render strip --scene "$T/bad.ini" -o "$T/out/x.png"
contains "$T/stderr" "bad.ini:4: "
printf '[scene]\ninput = %s\nfont = %s\n[panel]\nframe = 0\n' "$DATA/render/classes.xyz" \
  "$T/bad.ini" >"$T/bad.ini"
expect 1 "$G" render strip --scene "$T/bad.ini" -o "$T/out/x.png"
contains "$T/stderr" "bad.ini:3: "
only_files ""

# order fields a file lacks are computed first, by the cli, as analyze order --xyz-out
# would (an fcc bed from LAMMPS); the renderer itself only colours by columns
ROOT=$(dirname "$0")/../..
"$G" convert --in "$ROOT/samples/lammps/fcc-bed.dump" -o "$T/fcc.xyz" -q
for field in class q6 q6w; do
  expect 0 "$G" render frame "$T/fcc.xyz" --color "$field" -o "$T/out/$field.png"
done
only_files "class.png q6.png q6w.png "
rm -f "$T/out/"*

# ... the same picture, byte for byte, as the bed after analyze order --xyz-out (with its
# options: psi6 in layers cut at the profile's minima, and its default 1-diameter slabs);
# both are rendered from a file of the same name, so the PNGs' tEXt chunks agree too
mkdir "$T/bare" "$T/analysed"
cp "$T/fcc.xyz" "$T/bare/bed.xyz"
for cut in auto 1; do
  expect 0 "$G" analyze order --in "$T/fcc.xyz" --fields psi6,class --layer-cut "$cut" \
    --xyz-out "$T/analysed/bed.xyz" -q
  for dir in bare analysed; do
    for field in psi6 class; do
      expect 0 env -C "$T/$dir" "$G" render frame bed.xyz --color "$field" --layer-cut "$cut" \
        --colorbar -W 90 -H 120 -o "$field.png" -q
    done
  done
  for field in psi6 class; do
    if cmp -s "$T/bare/$field.png" "$T/analysed/$field.png"; then ok; else
      bad "render --color $field --layer-cut $cut: a bare bed and its analyze order copy differ"
    fi
  done
done
if cmp -s "$T/bare/psi6.png" "$T/bare/class.png"; then bad "psi6 and class look the same"; else ok; fi
# the order options are checked like analyze order's, before anything is read or drawn
expect 2 "$G" render frame "$T/fcc.xyz" --color q6 --neighbors 12 -o "$T/out/x.png"
contains "$T/stderr" "render frame: "
expect 2 "$G" render strip --scene "$DATA/render/strip.ini" --layer-cut thin -o "$T/out/x.png"
contains "$T/stderr" "--layer-cut needs auto or a positive thickness"
# an analysis that cannot run on the data is bad data (exit 1), named by field and line
printf '[scene]\ninput = %s\n[panel]\nframe = 0\ncolor = psi6\n' "$T/fcc.xyz" >"$T/psi.ini"
expect 1 "$G" render strip --scene "$T/psi.ini" --psi-cutoff 99 -o "$T/out/x.png"
contains "$T/stderr" "psi.ini:5: computing colour field \"psi6\": "
expect 1 "$G" render frame "$T/fcc.xyz" --color psi6 --psi-cutoff 99 -o "$T/out/x.png"
contains "$T/stderr" "computing colour field \"psi6\""
only_files ""

finish render_test
