#!/usr/bin/env python3
"""Write a synthetic extended-XYZ trajectory with a planted consolidation front.

Each frame holds N spheres as an ideal gas: packing fraction phid below the front at
h(t) = h0 + v t and phil above it, up to the surface that conserves N.  Realizations
differ only in their random positions.  Usage:
  make_front_traj.py OUT.xyz [frames] [realizations] [seed] [N]
"""
import math
import random
import sys


def frame(rng, out, t, r, n, lx, ly, h, phid, phil, amp, branch, ramp):
    v = math.pi / 6.0
    nd = min(n, int(round(phid * lx * ly * (h - 0.5) / v)))
    top = h + (n - nd) * v / (phil * lx * ly)
    out.write("%d\n" % n)
    out.write('Lattice="%r 0 0 0 %r 0 0 0 40" Properties=species:S:1:pos:R:3 '
              'pbc="T T F" shake=%d A=%g branch=%s ramp=%s realization=%d\n'
              % (lx, ly, t, amp, branch, ramp, r))
    for i in range(n):
        lo, hi = (0.5, h) if i < nd else (h, top)
        out.write("S %.10f %.10f %.10f\n" % (lx * rng.random(), ly * rng.random(),
                                              lo + (hi - lo) * rng.random()))


def main():
    path = sys.argv[1]
    frames = int(sys.argv[2]) if len(sys.argv) > 2 else 40
    reals = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    rng = random.Random(int(sys.argv[4]) if len(sys.argv) > 4 else 1)
    n = int(sys.argv[5]) if len(sys.argv) > 5 else 1300
    lx, ly = 10.0, 8.660254
    with open(path, "w") as out:
        for r in range(reals):
            for k in range(frames):
                t = 10 * k
                h = 2.0 + 0.02 * t
                amp = 0.05 + 0.002 * t
                frame(rng, out, t, r, n, lx, ly, h, 0.62, 0.45, amp, "irreversible", "up")


if __name__ == "__main__":
    main()
