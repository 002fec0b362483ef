"""The Python module against the command line: the same C code, so the same numbers.
Run by ctest (python_module) with PYTHONPATH=<build>/python and GRANWAVE=<build>/granwave."""
import csv
import os
import subprocess

import numpy as np
import pytest

import granwave

G = os.environ.get("GRANWAVE", "granwave")


def run(*args):
    subprocess.run([G, *args], check=True, stdout=subprocess.DEVNULL)


def table(path):
    with open(path, newline="") as fp:
        return list(csv.DictReader(fp))


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    d = tmp_path_factory.mktemp("bed")
    run("sim", "deposit", "--n", "300", "--box", "5x5", "--seed", "3", "-o", str(d / "bed.xyz"), "-q")
    run("sim", "shake", "--in", str(d / "bed.xyz"), "-A", "0.4", "-T", "3", "-o", str(d / "run.xyz"), "-q")
    return d


def test_frames_and_header(bed):
    frames = list(granwave.open(bed / "run.xyz"))
    assert [f.shake for f in frames] == [0, 1, 2, 3]
    f = frames[-1]
    assert len(f) == 300 and f.positions.shape == (300, 3)
    assert f.box[:2] == (5.0, 5.0)
    assert f.amplitude == pytest.approx(0.4)
    assert (f.positions[:, 2] >= 0.5).all()
    assert "supports" in f.columns


def test_write_is_byte_identical_to_convert(bed, tmp_path):
    run("convert", str(bed / "run.xyz"), "-o", str(tmp_path / "cli.xyz"))
    granwave.write_xyz(tmp_path / "py.xyz", granwave.open(bed / "run.xyz"))
    assert (tmp_path / "py.xyz").read_bytes() == (tmp_path / "cli.xyz").read_bytes()


def test_frame_from_arrays_round_trip(tmp_path):
    pos = np.array([[0.5, 0.5, 0.5], [1.5, 0.5, 0.5], [1.0, 1.2, 1.3]])
    f = granwave.Frame(pos, box=(3, 3))
    f.add_column("q6", [0.1, 0.2, 0.3])
    granwave.write_xyz(tmp_path / "a.xyz", f)
    g = granwave.read(tmp_path / "a.xyz")
    assert np.array_equal(g.positions, pos)
    assert np.array_equal(g.columns["q6"], [0.1, 0.2, 0.3])


def test_profile_and_bulk_match_cli(bed, tmp_path):
    run("analyze", "profile", "--in", str(bed / "run.xyz"), "-o", str(tmp_path / "p.csv"), "-q")
    run("analyze", "bulk", "--in", str(bed / "run.xyz"), "-o", str(tmp_path / "b.csv"), "-q")
    rows_p, rows_b = table(tmp_path / "p.csv"), table(tmp_path / "b.csv")
    for k, f in enumerate(granwave.open(bed / "run.xyz")):
        p = granwave.profile(f)
        cli = [r for r in rows_p if int(r["frame"]) == k]
        assert len(cli) == len(p["phi"])
        # the CLI prints shortest round-trip doubles: equality is exact
        assert [float(r["phi"]) for r in cli] == list(p["phi"])
        assert [int(r["count"]) for r in cli] == list(p["count"])
        b = granwave.bulk(f)
        assert float(rows_b[k]["phi"]) == b["phi"] and float(rows_b[k]["Z"]) == b["Z"]


def test_voronoi_matches_cli_and_fills_the_box(bed, tmp_path):
    run("analyze", "voronoi", "--in", str(bed / "run.xyz"), "--frames", "3", "--digits", "exact",
        "-o", str(tmp_path / "v.csv"), "-q")
    f = granwave.read(bed / "run.xyz")
    v = granwave.voronoi(f)
    cli = table(tmp_path / "v.csv")
    # CGAL visits a cell's faces in an order that follows its memory layout, so the sums
    # agree to rounding (about 1e-16 relative), not bit for bit, across processes
    assert np.allclose([float(r["volume"]) for r in cli], v["volume"], rtol=1e-13, atol=0)
    assert [int(r["faces"]) for r in cli] == list(v["faces"])
    ztop = f.positions[:, 2].max() + 0.5
    assert v["volume"].sum() == pytest.approx(25.0 * ztop, rel=1e-12)


def test_order_matches_cli(bed, tmp_path):
    fields = "q4,q6,w6,q6bar,class"
    run("analyze", "order", "--in", str(bed / "run.xyz"), "--frames", "3", "--fields", fields,
        "-o", str(tmp_path / "o.csv"), "-q")
    o = granwave.order(granwave.read(bed / "run.xyz"), fields=fields)
    cli = table(tmp_path / "o.csv")
    for name in ("q4", "q6", "w6", "q6bar"):
        assert [float(r[name]) for r in cli] == list(o[name])
    names = granwave.class_names()
    assert [r["class"] for r in cli] == [names[c] for c in o["class"]]


def test_fcc_reference_value():
    # a perfect fcc crystal, 4 x 4 x 4 cells of side sqrt(2): q6 = 0.57452 for every sphere
    a = np.sqrt(2.0)
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array([[i, j, k] for i in range(4) for j in range(4) for k in range(6)])
    pos = ((cells[:, None, :] + basis[None, :, :]).reshape(-1, 3) + 0.25) * a
    pos[:, 2] += 0.5
    f = granwave.Frame(pos, box=(4 * a, 4 * a))
    q6 = granwave.order(f, fields="q6")["q6"]
    inner = (pos[:, 2] > 2.0) & (pos[:, 2] < pos[:, 2].max() - 1.5)
    assert np.allclose(q6[inner], 0.57452, atol=5e-5)


def test_errors_carry_the_c_message(tmp_path):
    bad = tmp_path / "bad.xyz"
    bad.write_text("2\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=pos:R:3\n0 0 0.5\nnot a line\n")
    with pytest.raises(granwave.GranwaveError, match=r"bad\.xyz:4"):
        list(granwave.open(bad))
    with pytest.raises(granwave.GranwaveError, match="nosuch"):
        granwave.order(granwave.Frame([[0.5, 0.5, 0.5]], box=(2, 2)), fields="nosuch")
    with pytest.raises(granwave.GranwaveError):
        list(granwave.open(tmp_path / "missing.xyz"))


def test_render_matches_render_frame(bed, tmp_path):
    run("render", "frame", "--in", str(bed / "run.xyz"), "--frames", "3", "--color", "q6",
        "-W", "160", "-H", "320",
        "-o", str(tmp_path / "cli.png"), "-q")
    img = granwave.render(granwave.read(bed / "run.xyz"), color="q6", width=160, height=320)
    assert img.shape == (320, 160, 4)
    assert np.array_equal(img, granwave.read_png(tmp_path / "cli.png"))
    granwave.write_png(tmp_path / "py.png", img, {"Software": "granwave"})
    assert np.array_equal(granwave.read_png(tmp_path / "py.png"), img)


def test_render_strip_and_bad_field(bed):
    frames = list(granwave.open(bed / "run.xyz"))[:3]
    img = granwave.render(frames, color="class", width=100, height=200, labels=["0", "1", "2"])
    assert img.shape[1] >= 300 and img.shape[0] >= 200
    # categories: more than one colour besides the white background
    assert len(np.unique(img.reshape(-1, 4), axis=0)) > 3
    with pytest.raises(granwave.GranwaveError, match="nosuch"):
        granwave.render(frames[0], color="nosuch")
