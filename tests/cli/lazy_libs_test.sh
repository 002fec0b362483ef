#!/bin/sh
# Libraries loaded on first use (issue 15): granwave links neither Mesa's GL back ends,
# FFmpeg nor Open MPI; a command that draws nothing loads none of them, `render frame`
# loads its back end only and `render movie` FFmpeg too (the dynamic loader's own log).
# usage: lazy_libs_test.sh GRANWAVE DATA_DIR
set -u
G=$1
DATA=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/../lib/harness.sh"
mkdir "$T/out"
IN=$DATA/render/classes.xyz

# lacks FILE TEXT: no line of FILE matches TEXT
lacks() {
  if grep -a -q -- "$2" "$1"; then bad "$1 holds '$2'"; grep -a -- "$2" "$1" | head -3; else ok; fi
}

# the libraries the loader opened for CMD, one name a line, into $T/libs
loaded() {
  LD_DEBUG=files "$@" >"$T/stdout" 2>"$T/ld" || bad "exit $?: $*"
  sed -n 's/.*file=\([^ ]*\) .*\[0\].*/\1/p' "$T/ld" | sort -u >"$T/libs"
}

lazy='libOSMesa\|libEGL\|libGL\|libLLVM\|libgallium\|libav\|libswscale\|libmpi\|libopen-pal\|libhwloc'
objdump -p "$G" | sed -n 's/ *NEEDED *//p' >"$T/needed"
contains "$T/needed" 'libc\.so'
lacks "$T/needed" "$lazy"

loaded "$G" analyze voronoi --help
contains "$T/libs" 'libc\.so'
lacks "$T/libs" "$lazy"
loaded "$G" info "$IN"
lacks "$T/libs" "$lazy"

loaded "$G" render frame "$IN" -W 40 -H 60 -o "$T/out/f.png" -q
contains "$T/libs" 'libOSMesa\.so\.8'
lacks "$T/libs" 'libEGL\|libav\|libmpi'
loaded "$G" render frame "$IN" -W 40 -H 60 --backend egl -o "$T/out/e.png" -q
contains "$T/libs" 'libEGL\.so\.1'
lacks "$T/libs" 'libOSMesa\|libav\|libmpi'
loaded "$G" render movie "$IN" -W 40 -H 60 -o "$T/out/m.mkv" -q
contains "$T/libs" 'libavcodec'
contains "$T/libs" 'libswscale'
lacks "$T/libs" 'libmpi'
finish lazy_libs
