#!/bin/sh
# tests/update_golden.sh -- rewrite the renderer's golden image, tests/data/render/golden_strip.png,
# from tests/data/render/strip.ini on the OSMesa backend of BUILD's granwave (`make golden`).
# A separate command, never a mode of test_render: look at the new image before committing.
#   sh tests/update_golden.sh [BUILD]      (BUILD defaults to build)
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-build}
case $BUILD in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
G=$BUILD/granwave
DATA=$ROOT/tests/data/render
[ -x "$G" ] || { echo "update_golden: no granwave in $BUILD (make build first)" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
# from the repository's root with a relative scene path: the PNG's text chunks record the scene
# and input paths, and no path of this machine belongs in the repository
(cd "$ROOT" && "$G" render strip --backend osmesa --scene tests/data/render/strip.ini \
  -o "$T/golden_strip.png" -q)
mv "$T/golden_strip.png" "$DATA/golden_strip.png"
echo "update_golden: wrote $DATA/golden_strip.png; checking test_render against it"
(cd "$ROOT/tests" && GW_TEST_DATA=$ROOT/tests/data "$BUILD/tests/test_render")
