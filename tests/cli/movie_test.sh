#!/bin/sh
# granwave render movie end to end: a movie decoded back by Debian's ffmpeg/ffprobe has one
# frame per selected frame, the lossless one holds render frame's pixels exactly and the
# H.264 one nearly (PSNR); a PNG series; bad names and selections refused with nothing left.
# usage: movie_test.sh GRANWAVE DATA_DIR
set -u
G=$1
DATA=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"
mkdir "$T/out"
command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null ||
  { echo "FAIL: ffmpeg and ffprobe are needed (make deps)"; exit 1; }
IN=$DATA/render/classes.xyz # 3 frames, shakes 0, 10, 20, with class and q6 columns

frames() { ffprobe -v error -count_frames -select_streams v:0 -show_entries \
  stream=nb_read_frames -of csv=p=0 "$1"; }
# raw RGBA of frame K of a movie or picture
raw() { ffmpeg -v error -i "$1" -vf "select=eq(n\,$2)" -frames:v 1 -f rawvideo -pix_fmt rgba -y "$3"; }

# --- help and usage errors, nothing written ---
expect 0 "$G" render movie --help
contains "$T/stdout" "{shake}"
expect 2 "$G" render movie "$IN" -o "$T/out/m.avi"
contains "$T/stderr" ".mp4, .webm or .mkv"
expect 2 "$G" render movie "$IN" -o "$T/out/f%d%d.png"
expect 2 "$G" render movie "$IN" -o "$T/out/m.mp4" --fps 0
expect 1 "$G" render movie "$IN" -o "$T/out/m.mp4" --shake 99 -q
expect 1 "$G" render movie "$IN" -o "$T/out/m.mp4" --color nosuch -q
contains "$T/stderr" "unknown colour field"
only_files ""

# --- lossless: every frame, the first exactly render frame's picture ---
expect 0 "$G" render movie "$IN" --color class -W 120 -H 200 -o "$T/out/m.mkv" -q
if [ "$(frames "$T/out/m.mkv")" = 3 ]; then ok; else bad "m.mkv: $(frames "$T/out/m.mkv") frames, wanted 3"; fi
expect 0 "$G" render frame "$IN" --frames 0 --color class -W 120 -H 200 \
  --label "shake 0   A = 0.3   irreversible" -o "$T/f0.png" -q
raw "$T/out/m.mkv" 0 "$T/m0.rgba"
raw "$T/f0.png" 0 "$T/f0.rgba"
if [ -s "$T/m0.rgba" ] && cmp -s "$T/m0.rgba" "$T/f0.rgba"; then ok; else bad "mkv frame 0 differs from render frame"; fi
# a later frame with the range and height fixed on both sides
expect 0 "$G" render movie "$IN" --color q6 --range 0.3:0.6 --zmax 6 -W 120 -H 200 \
  --label "{frame}" -o "$T/out/q.mkv" -q
expect 0 "$G" render frame "$IN" --frames 2 --color q6 --range 0.3:0.6 --zmax 6 -W 120 -H 200 \
  --label 2 -o "$T/f2.png" -q
raw "$T/out/q.mkv" 2 "$T/m2.rgba"
raw "$T/f2.png" 0 "$T/f2.rgba"
if [ -s "$T/m2.rgba" ] && cmp -s "$T/m2.rgba" "$T/f2.rgba"; then ok; else bad "mkv frame 2 differs from render frame"; fi

# --- H.264 and VP9: the frame count, and frame 0 close to the picture (lossy) ---
expect 0 "$G" render movie "$IN" --color class -W 120 -H 200 -o "$T/out/m.mp4" -q
if [ "$(frames "$T/out/m.mp4")" = 3 ]; then ok; else bad "m.mp4: $(frames "$T/out/m.mp4") frames, wanted 3"; fi
psnr=$(ffmpeg -v error -i "$T/out/m.mp4" -i "$T/f0.png" -filter_complex \
  "[0:v]select=eq(n\,0)[a];[a][1:v]psnr=stats_file=-" -frames:v 1 -f null - 2>/dev/null |
  sed -n 's/.*psnr_avg:\([0-9.inf]*\).*/\1/p' | head -1)
if awk -v p="$psnr" 'BEGIN { exit !(p == "inf" || p + 0 >= 30) }'; then ok; else bad "mp4 frame 0 PSNR '$psnr' dB, wanted >= 30"; fi
expect 0 "$G" render movie "$IN" --shake 10,20 -W 121 -H 201 -o "$T/out/m.webm" -q
if [ "$(frames "$T/out/m.webm")" = 2 ]; then ok; else bad "m.webm: $(frames "$T/out/m.webm") frames, wanted 2"; fi

# --- a PNG series ---
mkdir "$T/out/series"
expect 0 "$G" render movie "$IN" --color class -W 120 -H 200 -o "$T/out/series/f%03d.png" -q
if [ "$(ls "$T/out/series" | tr '\n' ' ')" = "f000.png f001.png f002.png " ]; then ok; else bad "series: $(ls "$T/out/series")"; fi
raw "$T/out/series/f000.png" 0 "$T/s0.rgba"
if cmp -s "$T/s0.rgba" "$T/f0.rgba"; then ok; else bad "series frame 0 differs from render frame"; fi

finish movie_cli
