"""Make an extended XYZ input by plain text, or check that ASE reads granwave's output of it.

make OUT: frames with awkward doubles, an extra real column and a string column.
check IN OUT: ASE reads OUT; N, cell, pbc, positions, q6 and header keys must equal IN's
values parsed here without ASE (floats compared exactly: granwave writes 17 digits).
"""
import random
import shlex
import sys

import numpy as np


def make(path):
    rng = random.Random(11)
    lines = []
    for frame, n in enumerate([7, 1, 300]):
        lines.append(str(n))
        lines.append('Lattice="10 0 0 0 8.660254037844386 0 0 0 40" '
                     'Properties=species:S:1:pos:R:3:id:I:1:q6:R:1:cls:S:1 pbc="T T F" '
                     f'shake={frame * 100} A={0.05 + frame * 0.1:.17g} branch=irreversible ramp=up')
        for i in range(n):
            x, y, z = (rng.uniform(0, 10), rng.uniform(0, 8.66), rng.uniform(0.5, 20))
            if i == 0:
                x, y, z = 0.1, 1.0 / 3.0, 0.5
            lines.append(f"X {x!r} {y!r} {z!r} {i} {rng.random()!r} {'fcc' if i % 2 else 'hcp'}")
    with open(path, "w") as fp:
        fp.write("\n".join(lines) + "\n")


def plain_frames(path):
    """Parse extended XYZ by hand: [(header dict, rows)] -- independent of ASE and granwave."""
    with open(path) as fp:
        lines = fp.read().splitlines()
    frames, k = [], 0
    while k < len(lines):
        if not lines[k].strip():
            k += 1
            continue
        n = int(lines[k])
        header = dict(tok.split("=", 1) for tok in shlex.split(lines[k + 1]))
        rows = [lines[k + 2 + i].split() for i in range(n)]
        frames.append((header, rows))
        k += 2 + n
    return frames


def check(src, out):
    from ase.io import read
    want = plain_frames(src)
    got = read(out, index=":", format="extxyz")
    assert len(got) == len(want), f"ASE read {len(got)} frames, expected {len(want)}"
    for (header, rows), atoms in zip(want, got):
        assert len(atoms) == len(rows), (len(atoms), len(rows))
        lat = np.array([float(v) for v in header["Lattice"].split()]).reshape(3, 3)
        assert np.array_equal(atoms.cell.array, lat), (atoms.cell.array, lat)
        assert list(atoms.pbc) == [True, True, False], atoms.pbc
        pos = np.array([[float(v) for v in r[1:4]] for r in rows]).reshape(-1, 3)
        assert np.array_equal(atoms.positions, pos), "positions differ"
        assert atoms.info["shake"] == int(header["shake"]), atoms.info
        assert atoms.info["A"] == float(header["A"]), atoms.info
        assert atoms.info["branch"] == header["branch"]
        assert list(atoms.arrays["id"]) == [int(r[4]) for r in rows]
        if "q6" in header["Properties"]:
            q6 = np.array([float(r[5]) for r in rows])
            assert np.array_equal(atoms.arrays["q6"], q6), "q6 differs"
            assert list(atoms.arrays["cls"]) == [r[6] for r in rows]
    print(f"ASE {__import__('ase').__version__} read {len(got)} frames of {out} exactly")


if __name__ == "__main__":
    if sys.argv[1] == "make":
        make(sys.argv[2])
    else:
        check(sys.argv[2], sys.argv[3])
