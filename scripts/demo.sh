#!/bin/sh
# The demo: the paper's Fig. 4 curve and (when the renderer is built) its Fig. 5 strips,
# end to end from the built-in parameters (samples/fig4/params.ini holds the same values).
# usage: scripts/demo.sh BUILD_DIR   (run from the repository root; 1 to 2½ minutes on 2 cores)
set -eu
B=${1:-build}
G="$B/granwave"
if ! "$G" figure --help >/dev/null 2>&1; then
  echo "scripts/demo.sh: $G has no figure command (sim and analyze must be in the build)" >&2
  exit 1
fi
echo "== granwave $("$G" --version | cut -d' ' -f2): annealed shaking of 1300 spheres," \
     "A 0.05 -> 1 -> 0.05 -> 1 by 0.002 (1425 shakes), then its structure and pictures"
start=$(date +%s)
"$G" figure fig5 -o out
echo "== done in $(( $(date +%s) - start )) s (finished stages are reused on the next run)"
echo "== outputs:"
echo "   out/fig4/fig4-single.png   Fig. 4: packing fraction against A, branches and ramps"
if [ -s out/fig5/height.png ]; then
  echo "   out/fig5/height.png        Fig. 5: nine side views coloured by height"
  echo "   out/fig5/class.png         Fig. 5: the same coloured by local structure"
  echo "   out/fig5/psi6.png          Fig. 5: the same coloured by in-layer order psi6"
else
  echo "   (no Fig. 5 strips: this build has no render command; the frames are ready in"
  echo "    out/fig4/anneal.xyz and out/fig4/anneal-classes.xyz)"
fi
echo "   out/fig4/anneal.xyz        the trajectory (extended XYZ: OVITO, ase.io.read)"
echo "   out/fig4/bulk.csv          Z, phi and phi*Z of every frame"
echo "   out/fig4/order-summary.csv global Q6, structure classes and crystalline front per frame"
echo "The other figures: $G figure fig1-3 | fig4 | front | all (see samples/README.md)."
