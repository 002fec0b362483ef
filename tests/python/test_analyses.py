"""The layer, front and fit analyses of the Python module against the command line
(`analyze order --layers/--summary/--json`, `analyze front`, `analyze fit`, `analyze model`):
every column of every row, to the digits the CLI prints (shortest round-trip doubles, so
equal means bit for bit).  Run by ctest (python_module) with PYTHONPATH=<build>/python and
GRANWAVE=<build>/granwave."""
import csv
import json
import inspect
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import granwave

G = os.environ.get("GRANWAVE", "granwave")
HERE = os.path.dirname(os.path.abspath(__file__))
PLANT = os.path.join(HERE, "..", "analyze", "make_front_traj.py")


def run(*args):
    subprocess.run([G, *map(str, args)], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def table(path):
    with open(path, newline="") as fp:
        return list(csv.DictReader(fp))


def same(cell, value):
    """A CLI cell against a Python value: empty is NaN, numbers exactly, texts as texts."""
    if isinstance(value, str):
        return cell == value
    if cell == "":
        return math.isnan(value)
    return float(cell) == value


def check_rows(rows, cols, skip=()):
    """Every column of the CLI's rows against the dict of arrays, row by row."""
    assert rows, "the CLI wrote no rows"
    for name in rows[0]:
        if name in skip:
            continue
        assert name in cols, name
        assert len(cols[name]) == len(rows), name
        bad = [(k, r[name], cols[name][k]) for k, r in enumerate(rows)
               if not same(r[name], cols[name][k])]
        assert not bad, (name, bad[:3])


def jnum(x):
    return float("nan") if x is None else x


def same_num(cli, value):
    """A JSON number against a Python value: cJSON prints 15 significant digits (17 when
    15 do not read back within its tolerance), so equal to the printed digits."""
    a, b = jnum(cli), jnum(value)
    return (math.isnan(a) and math.isnan(b)) or a == b or a == float("%.15g" % b)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp("analyses")
    # a planted front: 20 frames of 2 realizations, 1000 spheres (make_front_traj.py)
    subprocess.run([sys.executable, PLANT, str(d / "plant.xyz"), "20", "2", "3", "1000"], check=True)
    # a simulated bed, shaken
    run("sim", "deposit", "--n", "300", "--box", "5x5", "--seed", "3", "-o", d / "bed.xyz", "-q")
    run("sim", "shake", "--in", d / "bed.xyz", "-A", "0.4", "-T", "2", "-o", d / "run.xyz", "-q")
    # an fcc crystal of 5 layers under 150 random spheres: a crystalline front to find
    a = math.sqrt(2.0)
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array([[i, j, k] for i in range(4) for j in range(4) for k in range(3)])
    xtal = ((cells[:, None, :] + basis[None, :, :]).reshape(-1, 3) + 0.25) * a
    xtal = xtal[xtal[:, 2] < 5 * a / 2]
    xtal[:, 2] += 0.5 - xtal[:, 2].min()
    rng = np.random.default_rng(7)
    gas = rng.random((150, 3)) * [4 * a, 4 * a, 4.0] + [0, 0, xtal[:, 2].max() + 1.0]
    granwave.write_xyz(d / "xtal.xyz", granwave.Frame(np.vstack([xtal, gas]), box=(4 * a, 4 * a)))
    return d


@pytest.mark.parametrize("opts", [{}, {"layer_cut": "auto", "fields": "q6,phi"},
                                  {"dz": 0.8, "psi_cutoff": 1.2, "neighbors": "cutoff:1.3"}])
def test_layers_match_cli(data, tmp_path, opts):
    args = []
    for k, v in opts.items():
        args += ["--" + k.replace("_", "-"), v]
    for src in ("run.xyz", "xtal.xyz"):
        run("analyze", "order", "--in", data / src, "--layers", tmp_path / "l.csv", "-q", *args)
        rows = table(tmp_path / "l.csv")
        for k, f in enumerate(granwave.open(data / src)):
            mine = [r for r in rows if int(r["frame"]) == k]
            check_rows(mine, granwave.layers(f, **opts), skip=("frame", "shake", "realization"))


def test_order_summary_and_front_speeds_match_cli(data, tmp_path):
    for src, opts in (("xtal.xyz", {}), ("run.xyz", {"fields": "q4,q6,w6", "front_by": "solid"}),
                      ("plant.xyz", {"speed_window": 30.0, "front_level": 0.3})):
        args = []
        for k, v in opts.items():
            args += ["--" + k.replace("_", "-"), v]
        run("analyze", "order", "--in", data / src, "--summary", tmp_path / "s.csv",
            "--json", tmp_path / "s.json", "-q", *args)
        mine = granwave.order_summary(data / src, **opts)
        check_rows(table(tmp_path / "s.csv"), mine)
        per = json.load(open(tmp_path / "s.json"))["per_frame"]
        assert len(per) == len(mine["frame"])
        for k, o in enumerate(per):
            cf = o["crystalline_front"]
            for key, col in (("speed", "front_speed"), ("speed_err", "front_speed_err"),
                             ("ordered_speed", "ordered_speed"),
                             ("ordered_speed_err", "ordered_speed_err")):
                assert same_num(cf.get(key), mine[col][k]), (src, k, key)
    # the crystal's front sits on top of its five layers
    s = granwave.order_summary(data / "xtal.xyz")
    assert s["front_fit_ok"][0] == 1 and 3.0 < s["front_h"][0] < 5.0


@pytest.mark.parametrize("opts", [{}, {"shape": "erf", "speed_window": 40.0, "base_skip": 0.5},
                                  {"ensemble": True}, {"ensemble": True, "zmax": 20.0,
                                                       "top_skip": 1.0, "dz": 0.4}])
def test_front_matches_cli(data, tmp_path, opts):
    args = []
    for k, v in opts.items():
        args += ["--" + k.replace("_", "-")] + ([] if v is True else [v])
    run("analyze", "front", "--in", data / "plant.xyz", "-o", tmp_path / "f.csv", "-q", *args)
    mine = granwave.front(data / "plant.xyz", **opts)
    rows = table(tmp_path / "f.csv")
    check_rows(rows, mine)
    # the planted front is found (two realizations and single frames are noisy)
    assert sum(mine["fit_ok"]) >= (5 if opts.get("ensemble") else 3)
    # a list of Frames is the same as the path
    again = granwave.front(list(granwave.open(data / "plant.xyz")), **opts)
    assert np.array_equal(again["h"], mine["h"], equal_nan=True)


def test_fit_matches_cli(data, tmp_path):
    # a compaction curve both laws fit (Knight's law with noise), and the planted run's
    # bulk tables, which neither law fits (converged=false with the reasons)
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 400.0, 4.0)
    phi = 0.64 - 0.06 / (1.0 + 0.8 * np.log1p(t / 12.0)) + rng.normal(0.0, 2e-4, len(t))
    with open(tmp_path / "law.csv", "w") as fp:
        fp.write("shake,phi_mean,phi_stderr\n")
        fp.writelines("%r,%r,%r\n" % (a, b, 2e-4) for a, b in zip(t, phi))
    run("analyze", "bulk", "--in", data / "plant.xyz", "-o", tmp_path / "b.csv",
        "--ensemble", tmp_path / "e.csv", "-q")
    for opts in ({"table": "law.csv", "sigma": "phi_stderr"}, {"table": "law.csv"},
                 {"table": "law.csv", "law": "kww", "tmin": 20, "tmax": 300},
                 {"table": "e.csv", "sigma": "phi_stderr"},
                 {"table": "b.csv", "x": "shake", "y": "phi", "law": "knight"}):
        opts = dict(opts)
        src = tmp_path / opts.pop("table")
        args = []
        for k, v in opts.items():
            args += ["--" + k, v]
        subprocess.run([G, "analyze", "fit", "--in", str(src), "-o", str(tmp_path / "fit.json"),
                        "--curve", str(tmp_path / "c.csv"), "--allow-no-fit", *map(str, args)],
                       check=True, stderr=subprocess.DEVNULL)
        cli = json.load(open(tmp_path / "fit.json"))
        mine = granwave.fit(src, allow_no_fit=True, **opts)
        assert mine["points"] == cli["points"] and mine["converged"] == cli["converged"]
        assert mine["preferred"] == cli["preferred"]
        assert len(cli["fits"]) == len(mine["fits"])
        for a, b in zip(cli["fits"], mine["fits"]):
            assert a["law"] == b["law"] and a["converged"] == b["converged"]
            if not a["converged"]:
                assert a["error"] == b["error"]
                continue
            for name, p in a["parameters"].items():
                assert same_num(p["value"], b["parameters"][name]["value"]), name
                assert same_num(p["error"], b["parameters"][name]["error"]), name
            for key in ("chi2", "dof", "chi2_red", "aicc", "bic", "akaike_weight", "iterations"):
                assert same_num(a[key], b[key]), key
            assert all(same_num(x, y) for ra, rb in zip(a["covariance"], b["covariance"])
                       for x, y in zip(ra, rb))
        check_rows(table(tmp_path / "c.csv"), mine["curve"])
    good = granwave.fit(tmp_path / "law.csv", sigma="phi_stderr")
    assert good["converged"] and all(f["converged"] for f in good["fits"])
    knight = good["fits"][0]["parameters"]
    assert knight["phi_f"]["value"] == pytest.approx(0.64, abs=0.005)
    # the same numbers from arrays as from the file
    arrays = {"shake": t, "phi_mean": phi, "phi_stderr": np.full(len(t), 2e-4)}
    assert granwave.fit(arrays, sigma="phi_stderr")["fits"] == good["fits"]


def test_model_matches_cli(data, tmp_path):
    run("analyze", "bulk", "--in", data / "plant.xyz", "-o", tmp_path / "b.csv",
        "--ensemble", tmp_path / "e.csv", "-q")
    run("analyze", "front", "--in", data / "plant.xyz", "--ensemble", "-o", tmp_path / "fe.csv", "-q")
    run("analyze", "front", "--in", data / "plant.xyz", "--ensemble", "--min-signif", "1e6",
        "-o", tmp_path / "nf.csv", "-q")
    e, b = tmp_path / "e.csv", tmp_path / "b.csv"
    cases = [{"sim": e, "front": tmp_path / "fe.csv"}, {"sim": e, "fit_speed": True},
             {"sim": b, "fit_speed": True, "late": 5},
             {"phi0": 0.55, "phimax": 0.6, "z00": 14, "speed": 0.01, "t_end": 300, "dt": 7},
             {"sim": e, "speed": 0.02, "phimax": 0.63, "zone_lo": 0.3},
             {"sim": e, "front": tmp_path / "nf.csv", "allow_no_front": True}]
    for opts in cases:
        args = []
        for k, v in opts.items():
            args += ["--" + k.replace("_", "-")] + ([] if v is True else [v])
        subprocess.run([G, "analyze", "model", "-o", str(tmp_path / "m.csv"), "--json",
                        str(tmp_path / "m.json"), *map(str, args)], check=True,
                       stderr=subprocess.DEVNULL)
        mine = granwave.model(**opts)
        check_rows(table(tmp_path / "m.csv"), mine["table"])
        cli = json.load(open(tmp_path / "m.json"))
        for key, value in cli.items():
            if key in ("command", "front", "why"):
                continue
            if isinstance(value, dict):
                for k2, v2 in value.items():
                    assert same_num(v2, mine["summary"][key][k2]), (opts, key, k2)
            else:
                assert same_num(value, mine["summary"][key]), (opts, key)
        assert set(cli) - {"command"} <= set(mine["summary"])
    # front()'s own table drives the model as its CSV does
    fe = granwave.front(data / "plant.xyz", ensemble=True)
    a = granwave.model(sim=e, front=fe)["table"]
    bb = granwave.model(sim=e, front=tmp_path / "fe.csv")["table"]
    assert all(np.array_equal(a[k], bb[k], equal_nan=True) for k in a)


def test_errors_carry_the_message(data, tmp_path):
    with pytest.raises(granwave.GranwaveError, match="shape must be tanh or erf"):
        granwave.front(data / "plant.xyz", shape="cubic")
    with pytest.raises(granwave.GranwaveError, match='no column "nosuch"'):
        granwave.fit({"shake": [0, 1, 2], "phi_mean": [0.5, 0.6, 0.6]}, y="nosuch")
    with pytest.raises(granwave.GranwaveError, match="no law could be fitted"):
        granwave.fit({"shake": [0, 1, 2], "phi_mean": [0.5, 0.6, 0.6]})
    with pytest.raises(granwave.GranwaveError, match="exactly one of"):
        granwave.model(phi0=0.55, phimax=0.6, z00=14)
    with pytest.raises(granwave.GranwaveError, match="raise zmax"):
        granwave.front(data / "plant.xyz", ensemble=True, zmax=2.0)
    with pytest.raises(granwave.GranwaveError, match="needs auto|positive thickness"):
        granwave.layers(granwave.read(data / "run.xyz"), layer_cut=-1)
    with pytest.raises(granwave.GranwaveError, match="neighbo"):
        granwave.order_summary(data / "run.xyz", neighbors="nosuch")


def cli_defaults(cmd):
    """{option: default} of `granwave analyze CMD --help`."""
    text = subprocess.run([G, "analyze", cmd, "--help"], check=True, capture_output=True,
                          text=True).stdout
    opts = {}
    for line in text.splitlines():
        m = re.match(r"\s+(?:-\w, )?--([a-z0-9-]+)(?: [A-Za-z|]+)?\s.*?(?:\[default: (.*)\])?$", line)
        if m:
            opts[m.group(1)] = m.group(2)
    return opts


# what the functions leave to Python: the input is a path, a Frame or a list of Frames (select
# them in Python), the outputs are the return values
NOT_OPTIONS = {"in", "out", "quiet", "help", "json", "format", "diameter", "frames", "shake",
               "amplitude", "branch", "ramp", "tol", "xyz-out", "layers", "summary", "curve",
               "sweep"}  # --sweep TABLE: the command over a sweep's points (a loop in Python)


@pytest.mark.parametrize("cmd,fns", [("order", ("layers", "order_summary")), ("front", ("front",)),
                                     ("fit", ("fit",)), ("model", ("model",))])
def test_same_options_and_defaults_as_the_cli(cmd, fns):
    for fn in fns:
        sig = inspect.signature(getattr(granwave, fn)).parameters
        for opt, default in cli_defaults(cmd).items():
            if opt in NOT_OPTIONS or (fn == "layers" and opt.startswith(("front-", "speed-"))):
                continue
            name = opt.replace("-", "_")
            assert name in sig, "granwave.%s lacks --%s" % (fn, opt)
            mine = sig[name].default
            if default is None:
                assert mine in (None, False), (fn, opt)  # not given, or a flag
            elif isinstance(mine, str):
                assert mine == default, (fn, opt)
            else:
                assert float(default) == mine, (fn, opt)


def test_psi_fields_use_the_cli_layers(data, tmp_path):
    # psi4 / psi6 are per layer: order() cuts the layers as --layer-cut does (1 by default)
    for opts in ({}, {"layer_cut": "auto"}, {"dz": 0.7, "psi_cutoff": 1.3}):
        args = []
        for k, v in opts.items():
            args += ["--" + k.replace("_", "-"), v]
        run("analyze", "order", "--in", data / "run.xyz", "--frames", "2", "--fields",
            "psi6,psi4", "-o", tmp_path / "o.csv", "-q", *args)
        mine = granwave.order(granwave.read(data / "run.xyz"), fields="psi6,psi4", **opts)
        check_rows(table(tmp_path / "o.csv"), mine,
                   skip=("frame", "shake", "realization", "index", "id", "z"))
