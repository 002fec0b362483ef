"""granwave.deposit / shake / anneal against `granwave sim`: the same C code (sim/run.c), so
the same seeds give the same bytes.  Tiny beds and few shakes: the whole file runs in seconds.
Run by ctest (python_module) with PYTHONPATH=<build>/python and GRANWAVE=<build>/granwave."""
import inspect
import os
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import granwave

G = os.environ.get("GRANWAVE", "granwave")


def run(*args):
    subprocess.run([G, *map(str, args)], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def same(a, b):
    return open(a, "rb").read() == open(b, "rb").read()


def log_without_times(path):
    """The per-shake log without its wall-time columns (mc_seconds, seconds)."""
    lines = open(path).read().splitlines()
    keep = [k for k, name in enumerate(lines[0].split(",")) if not name.endswith("seconds")]
    return [[row.split(",")[k] for k in keep] for row in lines]


@pytest.fixture(scope="module")
def beds(tmp_path_factory):
    d = tmp_path_factory.mktemp("sim")
    run("sim", "deposit", "--n", 120, "--box", "4x4", "--seed", 11, "-o", d / "bed.xyz", "-q")
    run("sim", "deposit", "--n", 80, "--box", "4x4", "--seed", 12, "--realizations", 2,
        "--threads", 2, "-o", d / "beds.xyz", "-q")
    return d


def test_deposit_same_bytes(beds, tmp_path):
    out = granwave.deposit(120, box=(4, 4), seed=11, out=tmp_path / "bed.xyz")
    assert same(tmp_path / "bed.xyz", beds / "bed.xyz")
    assert [f.shake for f in out] == [0]
    # an ensemble, on threads, and a sequential deposit given its box as the CLI writes it
    granwave.deposit(80, box="4x4", seed=12, realizations=2, threads=2, out=tmp_path / "beds.xyz")
    assert same(tmp_path / "beds.xyz", beds / "beds.xyz")
    run("sim", "deposit", "--n", 60, "--box", "4x4", "--mode", "sequential", "-o", tmp_path / "s.xyz", "-q")
    granwave.deposit(60, box="4x4", mode="sequential", out=tmp_path / "p.xyz")
    assert same(tmp_path / "s.xyz", tmp_path / "p.xyz")


def test_deposit_returns_frames_without_out(beds):
    f = granwave.deposit(120, box=(4, 4), seed=11)
    cli = granwave.read(beds / "bed.xyz")
    assert isinstance(f, granwave.Frame) and np.array_equal(f.positions, cli.positions)
    assert f.info["deposit"] == "cooperative" and f.info["phi_central"] == cli.info["phi_central"]
    two = granwave.deposit(80, box=(4, 4), seed=12, realizations=2)
    assert [g.realization for g in two] == [0, 1]
    # --realization R alone gives realization R of the ensemble
    one = granwave.deposit(80, box=(4, 4), seed=12, realization=1)
    assert np.array_equal(one.positions, two[1].positions)


def test_shake_same_bytes_and_log(beds, tmp_path):
    run("sim", "shake", "--in", beds / "bed.xyz", "-A", 0.4, "-T", 3, "--seed", 5, "-o",
        tmp_path / "cli.xyz", "-q")
    traj = granwave.shake(beds / "bed.xyz", amplitude=0.4, shakes=3, seed=5, out=tmp_path / "py.xyz")
    assert same(tmp_path / "cli.xyz", tmp_path / "py.xyz")
    # the log defaults to OUT with .csv, as on the command line; only wall times differ
    assert log_without_times(tmp_path / "cli.csv") == log_without_times(tmp_path / "py.csv")
    assert [f.shake for f in traj] == [0, 1, 2, 3]
    frames = granwave.shake(granwave.read(beds / "bed.xyz"), 0.4, 3, seed=5)
    assert [np.array_equal(a.positions, b.positions) for a, b in zip(frames, traj)] == [True] * 4


def test_anneal_same_bytes(beds, tmp_path):
    run("sim", "anneal", "--in", beds / "bed.xyz", "--ramp", "0.1,0.3,0.1", "--step", 0.1,
        "--at", 0.2, "--every", 2, "--mc-rule", "fixed", "--sweeps", 2, "-o", tmp_path / "cli.xyz",
        "--log", tmp_path / "cli.log", "-q")
    granwave.anneal(beds / "bed.xyz", ramp=(0.1, 0.3, 0.1), step=0.1, at=[0.2], every=2,
                    mc_rule="fixed", sweeps=2, out=tmp_path / "py.xyz", log=tmp_path / "py.log")
    assert same(tmp_path / "cli.xyz", tmp_path / "py.xyz")
    assert log_without_times(tmp_path / "cli.log") == log_without_times(tmp_path / "py.log")
    branches = [f.branch for f in granwave.open(tmp_path / "py.xyz")]
    assert "irreversible" in branches and "reversible" in branches


def test_ensemble_and_checkpoint_same_bytes(beds, tmp_path):
    # one bed per realization, two threads
    run("sim", "shake", "--in", beds / "beds.xyz", "-A", 0.3, "-T", 2, "--realizations", 2,
        "--threads", 2, "--log", "none", "-o", tmp_path / "cli.xyz", "-q")
    granwave.shake(beds / "beds.xyz", 0.3, 2, realizations=2, threads=2, log="none",
                   out=tmp_path / "py.xyz")
    assert same(tmp_path / "cli.xyz", tmp_path / "py.xyz")
    assert not (tmp_path / "py.csv").exists()
    # a checkpointed run writes the same checkpoint
    run("sim", "shake", "--in", beds / "bed.xyz", "-A", 0.3, "-T", 4, "--checkpoint",
        tmp_path / "cli.ck", "--checkpoint-every", 2, "-o", tmp_path / "ck_cli.xyz", "-q")
    granwave.shake(beds / "bed.xyz", 0.3, 4, checkpoint=tmp_path / "py.ck", checkpoint_every=2,
                   out=tmp_path / "ck_py.xyz")
    assert same(tmp_path / "cli.ck", tmp_path / "py.ck")
    assert same(tmp_path / "ck_cli.xyz", tmp_path / "ck_py.xyz")


def cli_defaults(sub):
    """{option: default} of `granwave sim SUB --help`."""
    text = subprocess.run([G, "sim", sub, "--help"], check=True, capture_output=True, text=True).stdout
    opts = {}
    for line in text.splitlines():
        m = re.match(r"\s+(?:-\w, )?--([a-z-]+)(?: [A-Z]+)?\s.*?(?:\[default: (.*)\])?$", line)
        if m:
            opts[m.group(1)] = m.group(2)
    return opts


@pytest.mark.parametrize("sub", ["deposit", "shake", "anneal"])
def test_same_options_and_defaults_as_the_cli(sub):
    sig = inspect.signature(getattr(granwave, sub)).parameters
    for opt, default in cli_defaults(sub).items():
        if opt in ("in", "out", "quiet", "help"):
            continue  # the bed is the first argument; out is a path or None; no progress line
        name = opt.replace("-", "_")
        assert name in sig, "granwave.%s lacks --%s" % (sub, opt)
        mine = sig[name].default
        if default is None or name in ("log", "threads"):
            continue  # the CLI's defaults in words: a flag, all cores, OUT with .csv
        if name == "sweeps":
            mine = 1  # None: not given (refused with the reach rule, like --sweeps)
        if name == "box":
            mine = "x".join("%g" % v for v in mine)
        if isinstance(mine, tuple):
            assert tuple(float(v) for v in default.split(",")) == mine, opt
        elif isinstance(mine, str):
            assert mine == default, opt
        else:
            assert float(default) == mine, opt


def test_bad_parameters_raise_with_the_c_message(beds, tmp_path):
    cases = [
        (lambda: granwave.deposit(50, box=(2, 4)), "too narrow"),
        (lambda: granwave.deposit(50, box=(4, 4), delta=0.5), r"delta = 0\.5 must be in \(0, 0\.2\]"),
        (lambda: granwave.deposit(50, box=(4, 4), gas_phi=0.6), "gas packing fraction 0.6"),
        (lambda: granwave.deposit(50, mode="upwards"), "mode must be cooperative or sequential"),
        (lambda: granwave.deposit(50, rng="nosuch"), "nosuch"),
        (lambda: granwave.shake(beds / "bed.xyz", -1, 3), r"amplitude A = -1 must be finite and >= 0"),
        (lambda: granwave.shake(beds / "bed.xyz", 0.1, 3, sweeps=2), "sweeps belongs to"),
        (lambda: granwave.anneal(beds / "bed.xyz", ramp=(0.1, 0.25), step=0.1), "not a whole"),
        (lambda: granwave.anneal(beds / "bed.xyz", ramp=(0.1, 0.3), step=0.1, at=[0.9]),
         "--at 0.9 lies outside the ramps' range"),
        (lambda: granwave.shake(beds / "beds.xyz", 0.1, 1, realizations=3), "needs one of its own"),
        (lambda: granwave.shake(tmp_path / "missing.xyz", 0.1, 1), "missing.xyz"),
    ]
    for call, message in cases:
        with pytest.raises(granwave.GranwaveError, match=message):
            call()
    # an overlapping bed is named by the C loader; nothing is left under the output's name
    bad = granwave.Frame([[1.0, 1.0, 0.5], [1.5, 1.0, 0.5]], box=(4, 4))
    with pytest.raises(granwave.GranwaveError, match="overlap"):
        granwave.shake(bad, 0.1, 2, out=tmp_path / "bad.xyz")
    assert sorted(os.listdir(tmp_path)) == []


def test_the_gil_is_released(beds, tmp_path):
    # OUT.part exists only while the C run is under way (made and renamed inside it): a
    # Python thread that sees it ran while the C code did, which it could not under the GIL
    part = tmp_path / "run.xyz.part"
    seen = []
    done = threading.Event()

    def watch():
        while not done.is_set() and not seen:
            if part.exists():
                seen.append(1)

    t = threading.Thread(target=watch)
    t.start()
    try:
        granwave.shake(beds / "bed.xyz", 0.4, 100, out=tmp_path / "run.xyz")
    finally:
        done.set()
        t.join()
    assert seen and not part.exists()


def test_ctrl_c_checkpoints_and_resumes(beds, tmp_path):
    T = 300
    script = ("import sys, granwave\n"
              "granwave.shake(sys.argv[1], 0.3, %d, out=sys.argv[2], checkpoint=sys.argv[3],"
              " checkpoint_every=1)\n" % T)
    out, ck = tmp_path / "run.xyz", tmp_path / "run.ck"
    p = subprocess.Popen([sys.executable, "-c", script, str(beds / "bed.xyz"), str(out), str(ck)],
                         stderr=subprocess.PIPE, text=True)
    for _ in range(6000):  # the first checkpoint, polled finely: the run must not end first
        if ck.exists() or p.poll() is not None:
            break
        time.sleep(0.005)
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=60)[1]
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
    assert not out.exists() and (tmp_path / "run.xyz.part").exists()
    granwave.shake(beds / "bed.xyz", 0.3, T, out=out, resume=ck, checkpoint_every=1)
    run("sim", "shake", "--in", beds / "bed.xyz", "-A", 0.3, "-T", T, "-o", tmp_path / "cli.xyz", "-q")
    assert same(out, tmp_path / "cli.xyz")
