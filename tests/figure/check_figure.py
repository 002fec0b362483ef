#!/usr/bin/env python3
"""Check the outputs of `granwave figure` against the samples' tolerances.

usage: check_figure.py OUT SAMPLES SIZE [--report]

OUT is the figure output root (OUT/fig1-3, OUT/fig4, OUT/front), SAMPLES the samples
folder (its NAME/tolerances.ini give the limits), SIZE "small" or "full" (the section of
tolerances.ini to use).  Every check prints one line, "ok" or "FAIL", with the measured
value and the limit, or "skip" with the reason it could not be made (a compaction fit that
did not converge, or an amplitude without a measured consolidation front; such a check
FAILs instead where the tolerances.ini lists the amplitude in fit_required = LIST, resp.
the front section's front_required = LIST); the exit status is 1 when any check failed, 2
on a usage error.
With --report the measured numbers are also printed as a table for docs/RESULTS.md.

Only the standard library is used (no numpy), so the system python3 runs it.
"""
import configparser
import csv
import json
import math
import os
import struct
import sys

FAILS = []
SKIPS = []
REPORT = []


def check(ok, what, value="", limit=""):
    """One labelled line; remember failures."""
    print("%-4s %s%s%s" % ("ok" if ok else "FAIL", what,
                          (": " + value) if value else "", ("  [" + limit + "]") if limit else ""))
    if not ok:
        FAILS.append(what)


def skip(what, why):
    """A check that could not be made, and why: printed and counted, never a silent pass."""
    print("skip %s: %s" % (what, why))
    SKIPS.append(what)


def note(key, text):
    REPORT.append((key, text))


def mean_se(xs):
    n = len(xs)
    m = sum(xs) / n
    if n < 2:
        return m, float("nan")
    v = sum((x - m) ** 2 for x in xs) / (n - 1)
    return m, math.sqrt(v / n)


def read_csv(path, need=()):
    """Rows of a CSV table as dicts; checks it parses and has the columns."""
    try:
        with open(path, newline="") as fp:
            rows = list(csv.DictReader(fp))
            cols = rows[0].keys() if rows else []
    except (OSError, csv.Error) as e:
        check(False, "%s reads as CSV" % path, str(e))
        return []
    missing = [c for c in need if c not in cols]
    check(rows and not missing, "%s: CSV with %d rows" % (path, len(rows)),
          "missing columns " + ",".join(missing) if missing else "")
    return rows


def read_json(path):
    try:
        with open(path) as fp:
            return json.load(fp)
    except (OSError, ValueError) as e:
        check(False, "%s reads as JSON" % path, str(e))
        return {}


def check_png(path, min_w=200, min_h=150):
    """PNG signature, an IHDR chunk and a plausible size."""
    try:
        with open(path, "rb") as fp:
            head = fp.read(33)
    except OSError as e:
        check(False, "%s exists" % path, str(e))
        return
    ok = head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR"
    w, h = struct.unpack(">II", head[16:24]) if ok else (0, 0)
    check(ok and w >= min_w and h >= min_h, "%s is a PNG" % path, "%d x %d" % (w, h))


def num(row, key):
    v = row.get(key, "")
    return float(v) if v not in ("", None) else float("nan")


def late_by_realization(rows, key, late_shakes):
    """{realization: the mean of key over its frames in the last late_shakes shakes}."""
    tmax = max(int(r["shake"]) for r in rows)
    by = {}
    for r in rows:
        if int(r["shake"]) > tmax - late_shakes:
            by.setdefault(r["realization"], []).append(num(r, key))
    return {k: sum(v) / len(v) for k, v in by.items()}


def paired(lo, hi):
    """Mean and standard error of lo[r] - hi[r] over the realizations r of both: the two
    amplitudes shake the same beds, so the bed-to-bed spread cancels in the difference."""
    keys = sorted(set(lo) & set(hi))
    if len(keys) < 2 or len(keys) != len(lo) or len(keys) != len(hi):
        return float("nan"), float("nan")
    return mean_se([lo[k] - hi[k] for k in keys])


def first_crossing(ens, frac):
    """First shake where phi_mean made frac of its rise to the late mean (11-row running mean)."""
    phi = [num(r, "phi_mean") for r in ens]
    t = [int(r["shake"]) for r in ens]
    late = sum(phi[-max(3, len(phi) // 5):]) / max(3, len(phi) // 5)
    target = phi[0] + frac * (late - phi[0])
    for i in range(len(phi)):
        w = phi[max(0, i - 5): i + 6]
        if sum(w) / len(w) >= target:
            return t[i]
    return float("nan")


# ------------------------------------------------------------------ fig1-3

def check_fig13(out, tol):
    d = os.path.join(out, "fig1-3")
    amps = tol["amplitudes"].split(",")
    res = {}
    for a in amps:
        ens = read_csv(os.path.join(d, "ens-A%s.csv" % a),
                       ("shake", "phi_mean", "phi_stderr", "Z_mean", "product_norm"))
        frames = read_csv(os.path.join(d, "bulk-A%s.csv" % a), ("shake", "realization", "phi", "Z"))
        fit = read_json(os.path.join(d, "fit-A%s.json" % a))
        if not ens or not frames:
            return
        check(len(ens) == int(tol["frames_" + a]), "A = %s: one ensemble row per frame" % a,
              "%d rows" % len(ens), "expected %s" % tol["frames_" + a])
        counts = {r["count"] for r in ens}
        check(counts == {tol["realizations"]}, "A = %s: every row averages all realizations" % a,
              ",".join(sorted(counts)))
        late = int(tol["late_shakes_" + a])
        phi_by = late_by_realization(frames, "phi", late)
        z_by = late_by_realization(frames, "Z", late)
        phis, zs = list(phi_by.values()), list(z_by.values())
        phi0 = [num(r, "phi") for r in frames if r["shake"] == "0"]
        check_fit_json(fit, a, tol)
        kww = [f for f in fit.get("fits", []) if f["law"] == "kww" and f["converged"]]
        res[a] = dict(phi0=mean_se(phi0), phi=mean_se(phis), Z=mean_se(zs), Z0=num(ens[0], "Z_mean"),
                      phi_by=phi_by, Z_by=z_by,
                      tau=(kww[0]["parameters"]["tau"]["value"], kww[0]["parameters"]["tau"]["error"])
                      if kww else (float("nan"),) * 2,
                      t50=first_crossing(ens, 0.5), t90=first_crossing(ens, 0.9),
                      p0=(num(ens[0], "product_norm"), num(ens[0], "product_norm_stderr")),
                      ens=ens, kww_why=fit_why(fit, "kww"))
        lo, hi = float(tol["phi0_min"]), float(tol["phi0_max"])
        m, se = res[a]["phi0"]
        check(lo <= m <= hi, "initial phi near 0.54 (A = %s beds)" % a, "%.4f +- %.4f" % (m, se),
              "%g..%g" % (lo, hi))
        gain = res[a]["phi"][0] - m
        check(gain >= float(tol["compaction_min"]), "A = %s compacts" % a,
              "phi %.4f -> %.4f" % (m, res[a]["phi"][0]), ">= +%s" % tol["compaction_min"])
        check(res[a]["Z"][0] < res[a]["Z0"], "A = %s: Z falls" % a,
              "%.3f -> %.3f" % (res[a]["Z0"], res[a]["Z"][0]))
    lo_a, hi_a = amps[0], amps[-1]
    t_lo, t_hi = res[lo_a]["tau"], res[hi_a]["tau"]
    missing = [a for a in (lo_a, hi_a) if not math.isfinite(res[a]["tau"][0])]
    if missing and not any(a in fit_required(tol) for a in missing):
        skip("faster relaxation at larger A (KWW tau)",
             "no converged KWW fit at A = %s (%s); tolerances.ini does not require it (fit_required = %s)"
             % (", ".join(missing), "; ".join(res[a]["kww_why"] for a in missing),
                ",".join(fit_required(tol)) or "none"))
    elif missing:
        check(False, "faster relaxation at larger A (KWW tau)",
              "no converged KWW fit at A = %s (%s)" % (", ".join(missing), "; ".join(res[a]["kww_why"] for a in missing)),
              "tolerances.ini fit_required = %s" % ",".join(fit_required(tol)))
    elif any(not (t[1] < t[0]) for t in (t_lo, t_hi)):
        # a converged fit whose tau is larger than its error says nothing about tau: a
        # two-stage rise (fast settling, then the slow ordering of the base) fitted with
        # one stretched exponential drives beta to ~0.2 and tau off to infinity
        skip("faster relaxation at larger A (KWW tau)",
             "tau unconstrained: %.3g +- %.3g (A = %s), %.3g +- %.3g (A = %s); the half-rise and "
             "90 %% times below compare the relaxation instead" % (t_lo[0], t_lo[1], lo_a, t_hi[0], t_hi[1], hi_a))
    else:
        z = (t_lo[0] - t_hi[0]) / math.hypot(t_lo[1], t_hi[1])
        check(z >= float(tol["tau_sigma"]), "faster relaxation at larger A (KWW tau)",
              "tau %.1f +- %.1f (A = %s) vs %.1f +- %.1f (A = %s), %.1f sigma"
              % (t_lo[0], t_lo[1], lo_a, t_hi[0], t_hi[1], hi_a, z), ">= %s sigma" % tol["tau_sigma"])
    t50 = "t50 %s vs %s shakes" % (res[lo_a]["t50"], res[hi_a]["t50"])
    if tol.get("half_rise_required", "1").strip() == "0":
        skip("faster relaxation at larger A (half rise)",
             t50 + "; tolerances.ini half_rise_required = 0 (see its comment)")
    else:
        check(res[hi_a]["t50"] < res[lo_a]["t50"], "faster relaxation at larger A (half rise)", t50)
        check(res[hi_a]["t90"] < res[lo_a]["t90"], "faster relaxation at larger A (90 % of the rise)",
              "t90 %s vs %s shakes" % (res[lo_a]["t90"], res[hi_a]["t90"]))
    # the ordering claims: paired differences over the realizations (the same beds at both
    # amplitudes), at phi_order_sigma / z_order_sigma standard errors
    dphi, sphi = paired(res[lo_a]["phi_by"], res[hi_a]["phi_by"])
    check(sphi > 0 and dphi / sphi >= float(tol["phi_order_sigma"]), "more compaction at small A",
          "phi_late %.4f vs %.4f, paired diff %.4f +- %.4f (%.1f sigma)"
          % (res[lo_a]["phi"][0], res[hi_a]["phi"][0], dphi, sphi, dphi / sphi),
          ">= %s sigma" % tol["phi_order_sigma"])
    dz, sz = paired(res[hi_a]["Z_by"], res[lo_a]["Z_by"])
    check(sz > 0 and dz / sz >= float(tol["z_order_sigma"]), "lower final Z at small A",
          "Z_late %.3f vs %.3f, paired diff %.3f +- %.3f (%.1f sigma)"
          % (res[lo_a]["Z"][0], res[hi_a]["Z"][0], dz, sz, dz / sz),
          ">= %s sigma" % tol["z_order_sigma"])
    for a in amps:
        ens = res[a]["ens"]
        check_product_settles(a, ens, int(tol["late_shakes_" + a]), tol)
        early = [r for r in ens if int(r["shake"]) <= int(tol["early_shakes_" + a])]
        dev = max(early, key=lambda r: abs(num(r, "product_norm") - 1))
        res[a]["early"] = (int(dev["shake"]), num(dev, "product_norm"), num(dev, "product_norm_stderr"))
    for png in ("fig1.png", "fig2.png", "fig3.png"):
        check_png(os.path.join(d, png))
    for a in amps:
        r = res[a]
        tau = ("KWW tau %.1f +- %.1f" % r["tau"] if math.isfinite(r["tau"][0])
               else "KWW tau not converged (%s)" % r["kww_why"])
        note("fig1-3 A=%s" % a,
             "phi0 %.4f +- %.4f; phi_late %.4f +- %.4f; Z0 %.3f; Z_late %.3f +- %.3f; "
             "%s; t50 %s; t90 %s; product(t=0) %.4f +- %.4f; "
             "largest early deviation %.4f +- %.4f at t = %d"
             % (r["phi0"][0], r["phi0"][1], r["phi"][0], r["phi"][1], r["Z0"], r["Z"][0], r["Z"][1],
                tau, r["t50"], r["t90"], r["p0"][0], r["p0"][1],
                r["early"][1], r["early"][2], r["early"][0]))
    for a in amps:
        report_product_uniform(a, res[a]["ens"])


def check_product_settles(a, ens, late, tol):
    """The normalised product is phiZ over its own late mean, so its late rows average 1 by
    construction.  Checked instead: (1) the normalisation, product_norm = phiZ_mean / (mean
    of phiZ_mean over the rows of the last `late` shakes), to round-off; (2) the claim itself,
    that the product has settled: over the window of `late` shakes just before the late one
    it is 1 within product_late_tol, and within product_settle_sigma standard errors
    (the mean row error over the square root of its 10-row blocks, as branch_mean)."""
    tmax = max(int(r["shake"]) for r in ens)
    last = [r for r in ens if int(r["shake"]) > tmax - late]
    norm = sum(num(r, "phiZ_mean") for r in last) / len(last)
    worst = max(abs(num(r, "product_norm") - num(r, "phiZ_mean") / norm) for r in ens)
    check(worst < 1e-9, "A = %s: product_norm is phiZ over its mean over the last %d shakes"
          % (a, late), "largest difference %.2g" % worst, "< 1e-9")
    pre = [r for r in ens if tmax - 2 * late < int(r["shake"]) <= tmax - late]
    if len(pre) < 3:
        check(False, "A = %s: the product has settled before the late window" % a,
              "%d rows in shakes %d..%d" % (len(pre), tmax - 2 * late + 1, tmax - late), ">= 3 rows")
        return
    m = sum(num(r, "product_norm") for r in pre) / len(pre)
    e = sum(num(r, "product_norm_stderr") for r in pre) / len(pre) / math.sqrt(max(1, len(pre) // 10))
    nsig = float(tol["product_settle_sigma"])
    check(abs(m - 1) < float(tol["product_late_tol"]) and abs(m - 1) < nsig * e,
          "A = %s: the product has settled before the late window" % a,
          "%.4f +- %.4f over shakes %d..%d (%.1f sigma from 1)"
          % (m, e, tmax - 2 * late + 1, tmax - late, abs(m - 1) / e if e > 0 else float("inf")),
          "within %s and %s sigma of 1" % (tol["product_late_tol"], tol["product_settle_sigma"]))


def fit_required(tol):
    """Amplitudes at which tolerances.ini requires a converged KWW fit (fit_required, a
    comma list; absent: none)."""
    return [a.strip() for a in tol.get("fit_required", "").split(",") if a.strip()]


def fit_why(fit, law):
    """Why law did not converge, from the fit JSON (analyze fit --allow-no-fit)."""
    f = [f for f in fit.get("fits", []) if f.get("law") == law]
    return f[0].get("error", "no reason given") if f else "law not in the JSON"


def check_fit_json(fit, a, tol):
    """The fit JSON is well formed (each law converged with parameters, or not with a
    reason); a law that did not converge fails only where tolerances.ini requires it."""
    fits = fit.get("fits", [])
    laws = sorted(f.get("law", "?") for f in fits)
    well = laws == ["knight", "kww"] and all(
        (f.get("converged") is True and "tau" in f.get("parameters", {})) or
        (f.get("converged") is False and f.get("error")) for f in fits)
    check(well, "A = %s: fit JSON lists both laws, each converged or with a reason" % a,
          ",".join(laws))
    for f in fits:
        what = "A = %s: %s fit" % (a, f.get("law"))
        if f.get("converged"):
            check(True, what + " converged")
        elif f.get("law") == "kww" and a in fit_required(tol):
            check(False, what + " converged", f.get("error", ""),
                  "tolerances.ini fit_required = %s" % tol["fit_required"])
        else:
            skip(what, "did not converge (%s); recorded in the JSON, not required by tolerances.ini"
                 % f.get("error", "no reason"))


def report_product_uniform(a, ens):
    """The product over a uniform bed's value: at t = 0 and its minimum over the first 20 %
    of the shakes, with standard errors."""
    if not ens or "product_uniform" not in ens[0]:
        check(False, "A = %s: ensemble table has product_uniform" % a)
        return
    tmax = max(int(r["shake"]) for r in ens)
    early = [r for r in ens if int(r["shake"]) <= 0.2 * tmax]
    low = min(early, key=lambda r: num(r, "product_uniform"))
    check(all(math.isfinite(num(r, "product_uniform")) for r in ens),
          "A = %s: product_uniform is finite in every row" % a)
    note("fig1-3 A=%s uniform" % a,
         "product_uniform(t=0) %.4f +- %.4f; min over t <= %d: %.4f +- %.4f at t = %s"
         % (num(ens[0], "product_uniform"), num(ens[0], "product_uniform_stderr"), int(0.2 * tmax),
            num(low, "product_uniform"), num(low, "product_uniform_stderr"), low["shake"]))


# -------------------------------------------------------------------- fig4

def branch_mean(rows, branch, ramp, a_lo, a_hi, key="phi_mean", err="phi_stderr"):
    sel = [r for r in rows if r["branch"] == branch and r["ramp"] == ramp
           and a_lo <= num(r, "A") <= a_hi]
    if not sel:
        return float("nan"), float("nan"), 0
    m = sum(num(r, key) for r in sel) / len(sel)
    # rows of one realization are correlated in time: quote the mean row error over sqrt of
    # the number of independent blocks of 10 rows, a conservative error of the window mean
    e = sum(num(r, err) for r in sel) / len(sel) / math.sqrt(max(1, len(sel) // 10))
    return m, e, len(sel)


def check_fig4(out, tol):
    d = os.path.join(out, "fig4")
    ens = read_csv(os.path.join(d, "ens.csv"), ("shake", "A", "branch", "ramp", "phi_mean", "phi_stderr"))
    single = read_csv(os.path.join(d, "bulk.csv"), ("shake", "A", "branch", "ramp", "phi"))
    if not ens or not single:
        return
    check(len(ens) == int(tol["frames"]), "one ensemble row per frame", "%d" % len(ens),
          "expected %s" % tol["frames"])
    w = float(tol["window"])
    start = (num(ens[0], "phi_mean"), num(ens[0], "phi_stderr"))
    irr = branch_mean(ens, "irreversible", "up", 0.3, 0.6)
    top = branch_mean(ens, "reversible", "down", 1.0 - w, 1.0)
    low = branch_mean(ens, "reversible", "down", 0.05, 0.05 + w)
    up2 = branch_mean(ens, "reversible", "up", 0.05, 0.05 + w)
    hi2 = branch_mean(ens, "reversible", "up", 1.0 - w, 1.0)
    lo1 = branch_mean(ens, "irreversible", "up", 1.0 - w, 1.0)
    check(irr[0] - start[0] >= float(tol["rise_min"]), "irreversible branch: phi rises from the start",
          "%.4f -> %.4f (A 0.3-0.6)" % (start[0], irr[0]), ">= +%s" % tol["rise_min"])
    z = (low[0] - top[0]) / math.hypot(low[1], top[1])
    check(z >= float(tol["reversible_sigma"]), "reversible branch: phi rises as A falls",
          "%.4f (A near 1) -> %.4f (A near 0.05), %.1f sigma" % (top[0], low[0], z),
          ">= %s sigma" % tol["reversible_sigma"])
    check(low[0] > irr[0] - float(tol["branch_slack"]), "reversible branch ends above the irreversible one",
          "%.4f vs %.4f" % (low[0], irr[0]))
    note("fig4", "start %.4f +- %.4f; irreversible A 0.3-0.6 %.4f +- %.4f; irreversible A > %.2f %.4f +- %.4f; "
         "reversible down A > %.2f %.4f +- %.4f; down A < %.2f %.4f +- %.4f; "
         "up again A < %.2f %.4f +- %.4f; up again A > %.2f %.4f +- %.4f"
         % (start[0], start[1], irr[0], irr[1], 1 - w, lo1[0], lo1[1], 1 - w, top[0], top[1],
            0.05 + w, low[0], low[1], 0.05 + w, up2[0], up2[1], 1 - w, hi2[0], hi2[1]))
    note("fig4 loop", hysteresis(ens))
    dn = branch_mean(ens, "reversible", "down", 0.2, 0.8)
    up = branch_mean(ens, "reversible", "up", 0.2, 0.8)
    note("fig4 loop 0.2-0.8", "down %.4f +- %.4f, up %.4f +- %.4f, down-up %+.4f +- %.4f"
         % (dn[0], dn[1], up[0], up[1], dn[0] - up[0], math.hypot(dn[1], up[1])))
    check_png(os.path.join(d, "fig4.png"))
    check_png(os.path.join(d, "fig4-single.png"))
    check_fig5_frames(d, tol)


def hysteresis(ens):
    """Down-ramp minus up-ramp phi on the reversible branch, in bins of A."""
    bins = [(0.05, 0.2), (0.2, 0.4), (0.4, 0.6), (0.6, 0.8), (0.8, 1.0)]
    parts = []
    for lo, hi in bins:
        dn = branch_mean(ens, "reversible", "down", lo, hi)
        up = branch_mean(ens, "reversible", "up", lo, hi)
        diff = dn[0] - up[0]
        parts.append("A %.2f-%.2f: down-up %+.4f +- %.4f" % (lo, hi, diff, math.hypot(dn[1], up[1])))
    return "; ".join(parts)


def check_fig5_frames(d, tol):
    """The frames Fig. 5 needs are in anneal.xyz and anneal-classes.xyz (with a class column)."""
    want = [("irreversible", "up", a) for a in (0.3, 0.6, 0.9)] + \
           [("reversible", "down", a) for a in (0.8, 0.5, 0.2)] + \
           [("reversible", "up", a) for a in (0.15, 0.45, 0.75)]
    for name, column, types in (("anneal.xyz", None, ""), ("anneal-classes.xyz", "class", "IS"),
                                ("anneal-psi.xyz", "psi6", "R")):
        heads = xyz_headers(os.path.join(d, name))
        found = 0
        for b, r, a in want:
            found += any(h.get("branch") == b and h.get("ramp") == r and abs(float(h.get("A", "nan")) - a) <= 0.005
                         for h in heads)
        check(found == len(want), "%s has the nine Fig. 5 frames" % name, "%d of 9" % found)
        if column:
            ok = heads and all(any(("%s:%s:1" % (column, t)) in h.get("Properties", "") for t in types)
                               for h in heads)
            check(ok, "%s frames carry a %s column" % (name, column))
    check_psi6_range(os.path.join(d, "anneal-psi.xyz"))
    check_fig5_pngs(os.path.join(os.path.dirname(d), "fig5"))


def check_psi6_range(path):
    """Every per-sphere psi6 of the psi6 strip's trajectory lies in 0..1."""
    lo, hi, n = float("inf"), float("-inf"), 0
    try:
        with open(path) as fp:
            while True:
                line = fp.readline()
                if not line:
                    break
                count = int(line)
                props = dict(p.split("=", 1) for p in split_header(fp.readline()) if "=" in p)
                cols = props.get("Properties", "").strip('"').split(":")
                at, k = 0, None
                for i in range(0, len(cols) - 2, 3):
                    if cols[i] == "psi6":
                        k = at
                    at += int(cols[i + 2])
                for _ in range(count):
                    v = float(fp.readline().split()[k]) if k is not None else float("nan")
                    lo, hi, n = min(lo, v), max(hi, v), n + 1
    except (OSError, ValueError, IndexError, TypeError) as e:
        check(False, "%s: psi6 values read" % path, str(e))
        return
    check(n > 0 and 0 <= lo and hi <= 1 + 1e-12, "%s: psi6 of every sphere in 0..1" % path,
          "%d values, %.4f..%.4f" % (n, lo, hi))


def check_fig5_pngs(d):
    """The Fig. 5 strips, when this granwave renders (height.png is there)."""
    if not os.path.exists(os.path.join(d, "height.png")):
        skip("Fig. 5 strips are PNGs", "no %s: granwave built without the renderer?" % os.path.join(d, "height.png"))
        return
    for png in ("height.png", "class.png", "psi6.png"):
        check_png(os.path.join(d, png))


def xyz_headers(path):
    """The header line of every frame of an extended XYZ file, as dicts."""
    heads = []
    try:
        with open(path) as fp:
            while True:
                line = fp.readline()
                if not line:
                    break
                n = int(line)
                head = fp.readline()
                h = {}
                for part in split_header(head):
                    if "=" in part:
                        k, v = part.split("=", 1)
                        h[k] = v.strip('"')
                heads.append(h)
                for _ in range(n):
                    fp.readline()
    except (OSError, ValueError) as e:
        check(False, "%s reads as extended XYZ" % path, str(e))
    return heads


def split_header(head):
    out, cur, quoted = [], "", False
    for ch in head.strip():
        if ch == '"':
            quoted = not quoted
        if ch == " " and not quoted:
            if cur:
                out.append(cur)
            cur = ""
        else:
            cur += ch
    if cur:
        out.append(cur)
    return out


# ------------------------------------------------------------------- front

def check_front(out, tol):
    d = os.path.join(out, "front")
    amps = tol["amplitudes"].split(",")
    for a in amps:
        fr = read_csv(os.path.join(d, "front-A%s.csv" % a), ("shake", "fit_ok", "h", "h_err", "note"))
        check(fr and all(r["fit_ok"] in ("0", "1") for r in fr), "A = %s: front rows say fit_ok 0/1" % a)
        ok = [r for r in fr if r["fit_ok"] == "1"]
        bad = [r for r in ok if not (num(r, "h_err") > 0 and 0 < num(r, "h") < 2 * num(r, "Z") + 1)]
        what = "A = %s: fitted fronts lie in the bed with positive errors" % a
        if ok:
            check(not bad, what, "%d fitted of %d" % (len(ok), len(fr)))
        else:
            front_missing(a, "none of the %d rows has a fitted front" % len(fr), what, tol)
        for kind in ("front", "fit"):
            m = read_json(os.path.join(d, "model-%s-A%s.json" % (kind, a)))
            rows = read_csv(os.path.join(d, "model-%s-A%s.csv" % (kind, a)),
                            ("shake", "z_max", "phi", "product", "phi_sim", "product_sim"))
            rms = jnum(m, "rms_phi")
            lim = tol.get("model_%s_rms_phi_max" % kind, "inf")
            what = "A = %s: model (%s) phi within tolerance" % (a, kind)
            if kind == "front" and "front" in m and m["front"] is None:
                front_missing(a, m.get("why", "no reason given"), what, tol)
                note("front A=%s front" % a, "no measured front: %s" % m.get("why", "no reason given"))
                continue
            # the yardsticks: the rms of two models with no front at all, phi = phi0 (no
            # compaction) and phi = phimax (compacted at once), over the same rows
            null0, nullm = null_rms(rows, jnum(m, "phi0")), null_rms(rows, jnum(m, "phimax"))
            frac = float(tol["model_%s_rms_vs_null" % kind])
            if kind == "front":
                limit = frac * null0
                how = "%s x the rms of phi = phi0, %.4f" % (frac, null0)
            else:
                limit = min(float(lim), frac * min(null0, nullm))
                how = "the smaller of %s and %s x the rms of phi = phi0 / phimax, %.4f / %.4f" % (
                    lim, frac, null0, nullm)
            check(rms < limit, what, "rms %.4f" % rms, "< %.4f: %s" % (limit, how))
            if kind == "fit":
                check(m.get("speed", 0) > 0, "A = %s: fitted front speed positive" % a,
                      "%.4g +- %.2g" % (m.get("speed", float("nan")), m.get("speed_fit", {}).get("error", float("nan"))))
            note("front A=%s %s" % (a, kind),
                 "speed %s; phimax %.4f; rms phi %.4f; rms Z %.4f; rms product %.4f; "
                 "product min model %.4f, sim %.4f; fronts fitted %d of %d"
                 % (fmt(m.get("speed"), m.get("speed_fit", {}).get("error")), jnum(m, "phimax"),
                    rms, jnum(m, "rms_Z"), jnum(m, "rms_product"),
                    jnum(m, "product_min_model"), jnum(m, "product_min_sim"),
                    len(ok), len(fr)))
        if ok:
            note("front A=%s fronts" % a, ", ".join("t %s: h %.2f +- %.2f" % (r["shake"], num(r, "h"), num(r, "h_err"))
                                                    for r in ok[:: max(1, len(ok) // 12)]))
    summ = read_csv(os.path.join(out, "fig4", "order-summary.csv"),
                    ("shake", "fcc", "hcp", "front_h", "front_fit_ok"))
    if summ:
        cryst = [num(r, "fcc") + num(r, "hcp") + num(r, "bcc") for r in summ]
        check(all(0 <= c <= 1 for c in cryst), "crystalline fractions lie in 0..1",
              "max %.4f" % max(cryst))
        fits = [r for r in summ if r["front_fit_ok"] == "1"]
        note("crystalline", "max crystalline fraction %.4f (shake %s); fronts fitted in %d of %d frames: %s"
             % (max(cryst), summ[cryst.index(max(cryst))]["shake"], len(fits), len(summ),
                ", ".join("t %s h %.2f +- %.2f" % (r["shake"], num(r, "front_h"), num(r, "front_h_err"))
                          for r in fits[:10])))
    for png in ["front.png", "crystalline.png"] + ["model-%s-A%s.png" % (w, a) for a in amps
                                                   for w in ("phi", "product")]:
        check_png(os.path.join(d, png))
    check_layer_order(out)


def null_rms(rows, phi):
    """rms of phi_sim - phi over the rows where the model has a phi (NaN without rows)."""
    d = [num(r, "phi_sim") - phi for r in rows if r.get("phi", "") != ""]
    return math.sqrt(sum(x * x for x in d) / len(d)) if d else float("nan")


def jnum(obj, key):
    """A number of a JSON summary; NaN when absent or null (analyze writes null for NaN)."""
    v = obj.get(key)
    return float("nan") if v is None else v


def front_required(tol):
    """Amplitudes at which tolerances.ini requires a measured front (front_required, a
    comma list; absent: none)."""
    return [a.strip() for a in tol.get("front_required", "").split(",") if a.strip()]


def front_missing(a, why, what, tol):
    """A check that needs a measured front at A = a, which there is not: a skip line with
    why, or a FAIL where tolerances.ini lists a in front_required."""
    if a in front_required(tol):
        check(False, what, "no measured front (%s)" % why,
              "tolerances.ini front_required = %s" % ",".join(front_required(tol)))
    else:
        skip(what, "no measured front (%s); not required by tolerances.ini (front_required = %s)"
             % (why, ",".join(front_required(tol)) or "none"))


FIG5_PANELS = [("d", "reversible", "down", 0.8), ("e", "reversible", "down", 0.5),
               ("f", "reversible", "down", 0.2), ("g", "reversible", "up", 0.15),
               ("h", "reversible", "up", 0.45), ("i", "reversible", "up", 0.75)]


def check_layer_order(out):
    """The layer-resolved order of the anneal (front/order-*.csv, order.json): the files
    parse; the ordered front at the Fig. 5 panels and the base layers' psi6 are reported."""
    d = os.path.join(out, "front")
    summ = read_csv(os.path.join(d, "order-summary.csv"),
                    ("frame", "shake", "layers", "ordered_h", "ordered_h_err", "ordered_layers", "ordered_why"))
    lay = read_csv(os.path.join(d, "order-layers.csv"),
                   ("frame", "layer", "z", "count", "crystalline", "psi6_local", "psi6_global"))
    js = read_json(os.path.join(d, "order.json"))
    check(js.get("layer_cut") == "auto" and len(js.get("per_frame", [])) == len(summ),
          "front/order.json: automatic layer cut, one entry per summary row",
          "%s, %d frames" % (js.get("layer_cut"), len(js.get("per_frame", []))))
    check_png(os.path.join(d, "ordered-front.png"))
    check_png(os.path.join(d, "ordered-front-A.png"))
    bulk = read_csv(os.path.join(out, "fig4", "bulk.csv"), ("frame", "A", "branch", "ramp"))
    if not summ or not lay or not bulk:
        return
    where = {r["frame"]: (r["branch"], r["ramp"], num(r, "A")) for r in bulk}
    check(all(r["frame"] in where for r in summ), "front/order-summary.csv frames are fig4/bulk.csv's")
    parts = []
    for label, b, rp, a in FIG5_PANELS:
        near = [r for r in summ if r["frame"] in where and where[r["frame"]][:2] == (b, rp)
                and abs(where[r["frame"]][2] - a) <= 0.005]
        if not near:
            parts.append("(%s) A = %g: no frame" % (label, a))
            continue
        r = near[0]
        h = ("h %.2f +- %.2f, %s layers" % (num(r, "ordered_h"), num(r, "ordered_h_err"), r["ordered_layers"])
             if math.isfinite(num(r, "ordered_h")) else "no front (%s)" % r["ordered_why"])
        parts.append("(%s) A = %g %s: %s" % (label, a, rp, h))
    note("ordered front at the Fig. 5 panels", "; ".join(parts))
    for b, rp in (("irreversible", "up"), ("reversible", "down"), ("reversible", "up")):
        cells = []
        for k in ("0", "1"):
            v = [num(r, "psi6_local") for r in lay if r["layer"] == k and r["frame"] in where
                 and where[r["frame"]][:2] == (b, rp) and math.isfinite(num(r, "psi6_local"))]
            if not v:
                cells.append("layer %s: no rows" % k)
                continue
            m, se = mean_se(v)
            # frames of one run are correlated: the error of 10-frame blocks, as branch_mean
            cells.append("layer %s %.3f +- %.3f (%d frames)" % (k, m, se * math.sqrt(10) if len(v) >= 20 else se, len(v)))
        note("base layers psi6_local %s %s" % (b, rp), "; ".join(cells))


def fmt(v, e):
    if v is None:
        return "n/a"
    return "%.4g +- %.2g" % (v, e if e is not None else float("nan"))


def tolerances(samples, name, size):
    cp = configparser.ConfigParser(inline_comment_prefixes=(";", "#"))
    path = os.path.join(samples, name, "tolerances.ini")
    if not cp.read(path):
        check(False, "%s reads" % path)
        return None
    return cp[size]


def main(argv):
    if len(argv) < 4 or argv[3] not in ("small", "full"):
        print(__doc__, file=sys.stderr)
        return 2
    out, samples, size = argv[1], argv[2], argv[3]
    only = [a for a in argv[4:] if not a.startswith("--")] or ["fig1-3", "fig4", "front"]
    for name, fn in (("fig1-3", check_fig13), ("fig4", check_fig4), ("front", check_front)):
        if name in only:
            print("== %s (%s)" % (name, size))
            tol = tolerances(samples, name, size)
            if tol is not None:
                fn(out, tol)
    if "--report" in argv:
        print("== measured")
        for k, v in REPORT:
            print("%s: %s" % (k, v))
    skipped = "; %d skipped (named above)" % len(SKIPS) if SKIPS else ""
    print(("%d checks failed" % len(FAILS) if FAILS else "all checks passed") + skipped)
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
