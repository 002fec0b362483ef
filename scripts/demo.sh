#!/bin/sh
# The demo: the longest end-to-end run granwave has so far.  usage: scripts/demo.sh BUILD_DIR
set -eu
B=${1:-build}
G="$B/granwave"
mkdir -p out
echo "== granwave $("$G" --version | cut -d' ' -f2): convert a LAMMPS dump and summarise it"
"$G" convert --in samples/lammps/fcc-bed.dump -o out/fcc-bed.xyz
"$G" info out/fcc-bed.xyz
echo "== outputs: out/fcc-bed.xyz (extended XYZ; open it in OVITO or with ase.io.read)"
