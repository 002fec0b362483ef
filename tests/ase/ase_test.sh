#!/bin/sh
# ASE (Debian's python3-ase) must read what granwave writes: N, cell, pbc, positions,
# per-sphere columns and header keys, compared with the input parsed as plain text.
# usage: ase_test.sh GRANWAVE PYTHON ase_check.py DATA_DIR
set -eu
G=$1
PY=$2
CHECK=$3
DATA=$4
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$PY" -c "import ase" || { echo "FAIL: $PY cannot import ase (install python3-ase)"; exit 1; }
"$PY" "$CHECK" make "$T/in.xyz"
"$G" convert "$T/in.xyz" -o "$T/out.xyz" -q
"$PY" "$CHECK" check "$T/in.xyz" "$T/out.xyz"
"$G" convert "$DATA/xyz/anneal.xyz" -o "$T/anneal.xyz" -q
"$PY" "$CHECK" check "$DATA/xyz/anneal.xyz" "$T/anneal.xyz"
