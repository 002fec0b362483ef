#!/bin/sh
# Rendering as users meet it (issue 15): whole processes, cold, from files on disk,
# granwave against Tachyon and POV-Ray, interleaved, median and range of RUNS runs.
# usage: bench/render_cold.sh BUILD_DIR [RUNS]
# 1. one frame: a deposited 1300-sphere bed (sim deposit, 10 x 10, seed 1), 800 x 1600,
#    orthographic side view; granwave plain (--aa 1 --no-ao --no-outline) and at its
#    default quality (aa 2, AO, outlines); Tachyon -mediumshade (no AA, one directional
#    light, no shadows) and POV-Ray (-A, no AA, one parallel light with shadows) on a
#    scene written from the same positions, the same window and 64 colours by height.
# 2. a nine-panel strip like samples/fig5/height.ini (220 x 280 panels, aa 2, AO,
#    outlines, colour bar, title) from a 285-frame annealing-like trajectory of that bed
#    (shake/A/branch/ramp headers, 28 MB), against nine Tachyon processes, one a panel.
set -eu
B=${1:-build}
RUNS=${2:-5}
G=$(cd "$B" && pwd)/granwave
W=$(mktemp -d "${TMPDIR:-/tmp}/render_cold.XXXXXX")
trap 'rm -rf "$W"' EXIT
for p in tachyon povray; do
  command -v $p >/dev/null || { echo "$p not installed: skipped"; exit 0; }
done
"$G" sim deposit --n 1300 --box 10x10 --seed 1 -o "$W/bed.xyz" -q
# the floor of a granwave frame: one sphere of that bed (process, libraries, context,
# shaders, clear, read-back and PNG), and the same at 8 x 16 pixels (no per-pixel work)
awk 'NR == 1 { print 1; next } NR <= 3' "$W/bed.xyz" >"$W/one.xyz"

# peer scenes for a PXW x PXH side view with granwave's window (render/camera.c:
# margin 2 % of the larger extent, the base kept on the bottom edge; Tachyon's ZOOM 0.948 / wh
# matches granwave's framing by eye, within a few per cent)
peers() {
  awk -v pw="$2" -v ph="$3" -v dat="$4" -v pov="$5" '
    NR == 2 { match($0, /Lattice="[^"]*"/); split(substr($0, RSTART + 9, RLENGTH - 10), l, " "); lx = l[1] }
    NR > 2 { n++; x[n] = $2; y[n] = $3; z[n] = $4; if ($4 > zt) zt = $4 }
    END {
      zt += 0.5; mg = 0.02 * (lx > zt ? lx : zt)
      ww = lx + 2 * mg; wh = zt + 2 * mg; s = pw / ww < ph / wh ? pw / ww : ph / wh
      ww = pw / s; wh = ph / s; cx = lx / 2; cz = -mg + wh / 2
      printf "BEGIN_SCENE\n  RESOLUTION %d %d\nCAMERA\n  PROJECTION ORTHOGRAPHIC\n  ZOOM %g\n" \
        "  ASPECTRATIO 1.0\n  ANTIALIASING 0\n  RAYDEPTH 4\n  CENTER %g -10 %g\n" \
        "  VIEWDIR 0 1 0\n  UPDIR 0 0 1\nEND_CAMERA\nBACKGROUND 1 1 1\n" \
        "DIRECTIONAL_LIGHT DIRECTION 0.4 1 -0.6 COLOR 1 1 1\n", pw, ph, 0.948 / wh, cx, cz >dat
      printf "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\nbackground { color rgb <1,1,1> }\n" \
        "camera { orthographic location <%g,-10,%g> sky <0,0,1> up <0,0,%g> right <%g,0,0> look_at <%g,0,%g> }\n" \
        "light_source { <%g,-1000,%g> color rgb 1 parallel point_at <%g,0,%g> }\n", \
        cx, cz, wh, ww, cx, cz, cx - 400, cz + 600, cx, cz >pov
      for (k = 0; k < 64; k++) {
        t = k / 63; r = 0.27 + 0.7 * t; g = 0.0 + 0.9 * t; b = 0.33 + 0.2 * t - 0.4 * t * t
        printf "TEXDEF t%d AMBIENT 0.25 DIFFUSE 0.7 SPECULAR 0.0 OPACITY 1.0 PHONG PLASTIC 0.3 " \
          "PHONG_SIZE 40 COLOR %.4f %.4f %.4f TEXFUNC 0\n", k, r, g, b >dat
        printf "#declare T%d = texture { pigment { color rgb <%.4f,%.4f,%.4f> } " \
          "finish { ambient 0.25 diffuse 0.7 specular 0.3 } }\n", k, r, g, b >pov
      }
      for (i = 1; i <= n; i++) {
        k = int(63 * z[i] / zt)
        printf "SPHERE CENTER %.5f %.5f %.5f RAD 0.5 t%d\n", x[i], y[i], z[i], k >dat
        printf "sphere { <%.5f,%.5f,%.5f>, 0.5 texture { T%d } }\n", x[i], y[i], z[i], k >pov
      }
      print "END_SCENE" >dat }' "$1"
}
peers "$W/bed.xyz" 800 1600 "$W/frame.dat" "$W/frame.pov"
peers "$W/bed.xyz" 220 280 "$W/panel.dat" "$W/panel.pov"

# the strip's trajectory: frames every 5 shakes of 0.05 -> 1 -> 0.05 -> 1 at dA 0.002
awk 'NR == 1 { n = $1 } NR == 2 { h = $0; sub(/ shake=.*/, "", h) } NR > 2 { l[NR - 2] = $0 }
  END { for (s = 0; s <= 1425; s += 5) {
      leg = s < 475 ? 0 : s < 950 ? 1 : 2
      a = leg == 1 ? 1 - 0.002 * (s - 475) : 0.05 + 0.002 * (s - (leg ? 950 : 0))
      print n; printf "%s shake=%d A=%.3f branch=%s ramp=%s\n", h, s, a,
        leg ? "reversible" : "irreversible", leg == 1 ? "down" : "up"
      for (i = 1; i <= n; i++) print l[i] } }' "$W/bed.xyz" >"$W/anneal.xyz"
sed -e 's|^input = .*|input = anneal.xyz|' "$(dirname "$0")/../samples/fig5/height.ini" >"$W/strip.ini"

# timed CMD...: one whole process; appends its wall time to $T.w and its CPU time (user +
# system, all threads) to $T.c.  CPU time is the steadier figure on a shared VM.
timed() {
  /usr/bin/time -f "%e %U %S" -o "$W/t" "$@" >/dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
  awk -v w="$W/$T.w" -v c="$W/$T.c" '{ print $1 >>w; print $2 + $3 >>c }' "$W/t"
}
# nine Tachyon processes, one a panel, as one timed job
for k in 1 2 3 4 5 6 7 8 9; do
  echo "tachyon '$W/panel.dat' -mediumshade -format PNG -o '$W/p$k.png'"
done >"$W/nine.sh"
stats() { sort -g | awk '{ v[NR] = $1 } END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
                         printf "%.3f (%.2f-%.2f)", m, v[1], v[NR] }'; }
ratio() { paste "$1" "$2" | awk '{ print $1 / $2 }' | stats; }
# cell KEY: "wall median (range) / CPU median"
cell() { printf "%s / %s" "$(stats <"$W/$1.w")" "$(stats <"$W/$1.c" | cut -d' ' -f1)"; }

# granwave keeps Mesa's on-disk shader cache where Mesa puts it ($XDG_CACHE_HOME or
# ~/.cache, mesa_shader_cache); one untimed run of each job fills it, as any earlier run
# would have.  "cache off" (MESA_SHADER_CACHE_DISABLE) is what the very first run costs.
FRAME="render frame --in $W/bed.xyz -o $W/g.png -W 800 -H 1600 -q"
PLAIN="--aa 1 --no-ao --no-outline"
"$G" $FRAME $PLAIN && "$G" $FRAME && "$G" $FRAME $PLAIN --backend egl
"$G" render strip --scene "$W/strip.ini" -o "$W/s.png" -q
for r in $(seq "$RUNS"); do
  T=gp timed "$G" $FRAME $PLAIN
  T=tp timed tachyon "$W/frame.dat" -mediumshade -format PNG -o "$W/t.png"
  T=gq timed "$G" $FRAME
  T=tt timed tachyon "$W/frame.dat" -mediumshade -o "$W/t.tga"
  T=ge timed "$G" $FRAME $PLAIN --backend egl
  T=gc timed env MESA_SHADER_CACHE_DISABLE=true "$G" $FRAME $PLAIN
  T=pp timed povray +I"$W/frame.pov" +O"$W/p.png" +W800 +H1600 -D +FN -A -GA
  T=g1 timed "$G" render frame --in "$W/one.xyz" -o "$W/g1.png" -W 800 -H 1600 -q $PLAIN
  T=g0 timed "$G" render frame --in "$W/one.xyz" -o "$W/g0.png" -W 8 -H 16 -q $PLAIN
  T=gs timed "$G" render strip --scene "$W/strip.ini" -o "$W/s.png" -q
  T=ts timed sh "$W/nine.sh"
done
echo "$RUNS interleaved runs, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg) at the end; whole processes;"
echo "seconds: wall median (range) / CPU median (user + system, all threads); ratios of wall times, per run"
echo
echo "| job | granwave | Tachyon PNG | Tachyon TGA | POV-Ray PNG | Tachyon PNG / granwave | Tachyon TGA / granwave | POV-Ray / granwave |"
echo "|---|---|---|---|---|---|---|---|"
row() { # label key
  echo "| $1 | $(cell "$2") | $(cell tp) | $(cell tt) | $(cell pp) | $(ratio "$W/tp.w" "$W/$2.w") | $(ratio "$W/tt.w" "$W/$2.w") | $(ratio "$W/pp.w" "$W/$2.w") |"
}
row "frame 800 x 1600, plain (aa 1, no AO, no outlines)" gp
row "the same, EGL surfaceless" ge
row "the same, Mesa shader cache off (a first run)" gc
row "frame 800 x 1600, granwave default (aa 2, AO, outlines) vs peers plain" gq
row "floor: one sphere, 800 x 1600, plain" g1
row "floor: one sphere, 8 x 16, plain" g0
echo "| nine-panel strip (fig5-like) vs nine Tachyon PNG panels, 220 x 280 | $(cell gs) | $(cell ts) | - | - | $(ratio "$W/ts.w" "$W/gs.w") | - | - |"
if [ -x "$B/bench/bench_render" ]; then
  echo
  echo "Warm in-process (bench_render --quick --peers-only: a synthetic 1300-sphere bed, granwave one panel in a warm renderer):"
  "$B/bench/bench_render" --quick --peers-only | grep -A4 '^| scene'
fi
