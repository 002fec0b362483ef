"""granwave for Python: read and write trajectories, measure beds, with the C libraries of
the `granwave` program underneath (the same code, so the same numbers).

    import granwave
    for frame in granwave.open("run.xyz"):
        print(frame.shake, granwave.bulk(frame)["phi"])
        q = granwave.order(frame, fields="q6,class")     # numpy arrays by field name

    bed = granwave.deposit(300, box=(5, 5), seed=3)       # the simulator, as `granwave sim`
    run = granwave.anneal(bed, ramp=(0.05, 0.3), step=0.05, out="run.xyz")

Frames hold their arrays in C memory; `Frame.positions` and the columns are numpy views of
it, valid while the frame lives.  Errors raise GranwaveError with the C library's message
(file:line: what is wrong).  Long computations release the GIL (cffi releases it around
every call into C); deposit, shake and anneal stop after the shake under way on Ctrl-C.
"""
import math
import os
import tempfile
import threading

import numpy as np

from ._gw import ffi, lib

__all__ = ["GranwaveError", "Frame", "Trajectory", "open", "read", "write_xyz", "profile",
           "bulk", "voronoi", "order", "add_order_fields", "class_names", "layers", "order_summary",
           "front", "fit", "model", "render", "write_png",
           "read_png", "deposit", "shake", "anneal", "version"]


class GranwaveError(Exception):
    """An error reported by the C libraries; str() is their one-line message."""


def _check(status):
    if status < 0:
        msg = ffi.string(lib.gw_error_message()).decode("utf-8", "replace")
        lib.gw_error_clear()
        raise GranwaveError(msg or "granwave error %d" % status)
    return status


def version():
    """The version of the C libraries."""
    return ffi.string(lib.gw_version()).decode()


def _array(ptr, ctype, shape):
    """A numpy view of C memory (no copy); an empty array for a NULL pointer."""
    count = int(np.prod(shape))
    if ptr == ffi.NULL or count == 0:
        return np.zeros(shape, dtype=ctype)
    return np.frombuffer(ffi.buffer(ptr, count * np.dtype(ctype).itemsize), dtype=ctype).reshape(shape)


class Frame:
    """One configuration of a bed: positions (n x 3, in diameters), ids, the box, the header
    and the per-sphere columns.  Frame(positions, box=(lx, ly)) makes one from arrays."""

    def __init__(self, positions=None, box=(1.0, 1.0), lz=None, _ptr=None):
        if _ptr is not None:
            self._f = _ptr
            return
        f = lib.gw_frame_alloc()
        if f == ffi.NULL:
            raise MemoryError("granwave: out of memory")
        self._f = ffi.gc(f, lib.gw_frame_free)
        pos = np.ascontiguousarray(positions if positions is not None else np.zeros((0, 3)),
                                   dtype=np.float64).reshape(-1, 3)
        _check(lib.gw_frame_resize(self._f, len(pos)))
        self.positions[:] = pos
        self._f.box.lx, self._f.box.ly = float(box[0]), float(box[1])
        top = float(pos[:, 2].max()) + 1.0 if len(pos) else 1.0
        self._f.box.lz = float(lz) if lz is not None else top
        self._f.box.pbc = [1, 1, 0]

    def __len__(self):
        return int(self._f.n)

    @property
    def positions(self):
        """Sphere centres, an n x 3 float64 view (writable)."""
        return _array(self._f.pos, np.float64, (len(self), 3))

    @property
    def ids(self):
        return _array(self._f.id, np.int64, (len(self),))

    @property
    def box(self):
        """(lx, ly, lz): periodic lateral sizes and the written height."""
        b = self._f.box
        return (b.lx, b.ly, b.lz)

    def _meta(self, bit, value):
        return value if self._f.meta.set & bit else None

    @property
    def shake(self):
        return self._meta(lib.GW_META_SHAKE, self._f.meta.shake)

    @property
    def amplitude(self):
        return self._meta(lib.GW_META_A, self._f.meta.amplitude)

    @property
    def branch(self):
        return self._meta(lib.GW_META_BRANCH, ffi.string(self._f.meta.branch).decode())

    @property
    def realization(self):
        return self._meta(lib.GW_META_REALIZATION, self._f.meta.realization)

    @property
    def info(self):
        """The header's other key=value pairs, in file order."""
        m = self._f.meta
        return {ffi.string(m.extra[k].key).decode(): ffi.string(m.extra[k].value).decode()
                for k in range(m.nextra)}

    @property
    def columns(self):
        """Per-sphere columns by name: numpy views for numbers, lists for strings."""
        out = {}
        n = len(self)
        for k in range(self._f.ncol):
            c = self._f.col[k]
            name = ffi.string(c.name).decode()
            shape = (n,) if c.width == 1 else (n, c.width)
            if c.type == lib.GW_COL_REAL:
                out[name] = _array(c.real, np.float64, shape)
            elif c.type in (lib.GW_COL_INT, lib.GW_COL_BOOL):
                a = _array(c.integer, np.int64, shape)
                out[name] = a.astype(bool) if c.type == lib.GW_COL_BOOL else a
            else:
                size = lib.GW_STR_MAX
                raw = ffi.buffer(c.str, n * c.width * size)[:]
                vals = [raw[i * size:(i + 1) * size].split(b"\0", 1)[0].decode()
                        for i in range(n * c.width)]
                out[name] = vals if c.width == 1 else [vals[i::c.width] for i in range(c.width)]
        return out

    def add_column(self, name, values):
        """Add a real column (n values, or n x w) that write_xyz writes as Properties."""
        v = np.asarray(values, dtype=np.float64)
        width = 1 if v.ndim == 1 else v.shape[1]
        if v.shape[0] != len(self):
            raise GranwaveError("column %s: %d values for %d spheres" % (name, v.shape[0], len(self)))
        k = _check(lib.gw_frame_add_column(self._f, name.encode(), lib.GW_COL_REAL, width))
        _array(self._f.col[k].real, np.float64, v.shape)[:] = v

    def copy(self):
        g = Frame()
        _check(lib.gw_frame_copy(g._f, self._f))
        return g

    def __repr__(self):
        return "<granwave.Frame n=%d box=%.6g x %.6g shake=%s>" % (len(self), *self.box[:2], self.shake)


class Trajectory:
    """A trajectory file (extended XYZ or LAMMPS dump) read lazily, one frame at a time."""

    def __init__(self, path, diameter=0.0, format="auto"):
        self.path = str(path)
        self._opts = ffi.new("gw_read_opts *", lib.gw_read_opts_default())
        self._opts.diameter = float(diameter)
        self._opts.format = {"auto": lib.GW_FORMAT_AUTO, "extxyz": lib.GW_FORMAT_XYZ,
                             "lammps": lib.GW_FORMAT_LAMMPS}[format]

    def __iter__(self):
        rp = ffi.new("gw_reader **")
        _check(lib.gw_reader_open(self.path.encode(), self._opts, rp))
        reader = ffi.gc(rp[0], lib.gw_reader_close)
        while True:
            fr = Frame()
            if _check(lib.gw_reader_next(reader, fr._f)) == lib.GW_END:
                return
            yield fr

    def __repr__(self):
        return "<granwave.Trajectory %s>" % self.path


def open(path, diameter=0.0, format="auto"):  # noqa: A001 -- granwave.open, like io.open
    """A lazily read trajectory: iterate it for Frames."""
    return Trajectory(path, diameter, format)


def read(path, index=-1, **kw):
    """One frame of a trajectory (the last by default), or a list of all with index=None."""
    frames = list(open(path, **kw))
    if index is None:
        return frames
    if not frames:
        raise GranwaveError("%s: no frames" % path)
    return frames[index]


def write_xyz(path, frames):
    """Write frames (one Frame or an iterable) as extended XYZ; atomically, like the CLI."""
    if isinstance(frames, Frame):
        frames = [frames]
    af = ffi.new("gw_afile *")
    _check(lib.gw_afile_open(str(path).encode(), af))
    ok = 1
    try:
        for fr in frames:
            _check(lib.gw_xyz_write(af.fp, fr._f))
    except BaseException:
        ok = 0
        raise
    finally:
        st = lib.gw_afile_finish(af, ok)
    _check(st)


def profile(frame, dz=0.5, zbase=0.0, radius=0.5):
    """Exact layer packing fractions: dict of zlo, phi and count arrays."""
    par = lib.gw_profile_params_default()
    par.dz, par.zbase, par.radius = dz, zbase, radius
    pp = ffi.new("gw_profile **")
    _check(lib.gw_profile_alloc(ffi.new("gw_profile_params *", par), pp))
    pr = ffi.gc(pp[0], lib.gw_profile_free)
    _check(lib.gw_profile_compute(pr, frame._f))
    n = int(pr.nlayer)
    return {"zlo": np.array([lib.gw_profile_zlo(pr, k) for k in range(n)]),
            "phi": _array(pr.phi, np.float64, (n,)).copy(),
            "count": _array(pr.count, np.dtype("long"), (n,)).astype(np.int64)}


def bulk(frame, zone=(0.2, 1.8), radius=0.5):
    """Mean height Z, top, the central zone h0..h1, its exact phi and phi*Z."""
    par = lib.gw_bulk_params_default()
    par.zone_lo, par.zone_hi, par.radius = zone[0], zone[1], radius
    out = ffi.new("gw_bulk *")
    _check(lib.gw_bulk_compute(ffi.new("gw_bulk_params *", par), frame._f, out))
    return {k: getattr(out, k) for k in ("n", "area", "Z", "top", "h0", "h1", "phi", "phiZ")}


def _voronoi_params(halo=2.0, top_margin=0.5, face_threshold=1e-8, threads=1):
    vp = lib.gw_voronoi_params_default()
    vp.halo, vp.top_margin, vp.face_threshold, vp.threads = halo, top_margin, face_threshold, threads
    return vp


def voronoi(frame, halo=2.0, top_margin=0.5, face_threshold=1e-8, threads=1):
    """Voronoi cells (x-y periodic, base at z = 0, cut a margin above the top): dict of
    volume, area, phi (local packing fraction), faces (neighbour count) and surface."""
    vp = _voronoi_params(halo, top_margin, face_threshold, threads)
    vpp = ffi.new("gw_voronoi **")
    _check(lib.gw_voronoi_compute(ffi.new("gw_voronoi_params *", vp), frame._f, vpp))
    v = ffi.gc(vpp[0], lib.gw_voronoi_free)
    n = int(v.n)
    return {"volume": _array(v.volume, np.float64, (n,)).copy(),
            "area": _array(v.area, np.float64, (n,)).copy(),
            "phi": _array(v.phi, np.float64, (n,)).copy(),
            "faces": _array(v.nface, np.intc, (n,)).astype(np.int64),
            "surface": _array(v.surface, np.intc, (n,)).astype(bool)}


def _layer_cut(layer_cut, dz):
    """--layer-cut auto|D or --dz D as the CLI reads them: the slab thickness, 0 for auto."""
    if dz is not None:
        if layer_cut not in (None, 1.0):
            raise GranwaveError("layer_cut and dz both give the layers; use one")
        layer_cut = dz
    if layer_cut is None:
        return 1.0
    if layer_cut == "auto":
        return 0.0
    if not float(layer_cut) > 0.0:
        raise GranwaveError("layer_cut needs 'auto' or a positive thickness, got %r" % (layer_cut,))
    return float(layer_cut)


def _order_plan(fields, neighbors="12nn", solid_threshold=0.7, solid_bonds=7, halo=2.0,
                top_margin=0.5, face_threshold=1e-8, threads=1, layer_cut=1.0, dz=None,
                psi_cutoff=1.4, front_by="crystal", front_level=0.5, _layers=False):
    """The plan of `granwave analyze order --fields FIELDS` with these options (the layers
    and the ordered front as --layer-cut / --dz, --psi-cutoff, --front-by, --front-level)."""
    plan = ffi.new("gw_order_plan *")
    plan.bp = lib.gw_bond_params_default()
    _check(lib.gw_bond_mode_parse(neighbors.encode(), ffi.addressof(plan, "bp")))
    plan.sp = lib.gw_solid_params_default()
    plan.sp.d_c, plan.sp.xi_c = solid_threshold, int(solid_bonds)
    plan.lop = lib.gw_layer_order_params_default()
    plan.lop.cut.dz = _layer_cut(layer_cut, dz)
    if not float(psi_cutoff) > 0.0:
        raise GranwaveError("psi_cutoff must be positive, got %r" % (psi_cutoff,))
    plan.lop.cutoff = float(psi_cutoff)
    if not 0.0 < float(front_level) < 1.0:
        raise GranwaveError("front_level must be between 0 and 1, got %g" % front_level)
    plan.lop.level = float(front_level)
    plan.lop.by = _enum("front_by", front_by, {"crystal": lib.GW_FRONT_CRYSTAL,
                                               "solid": lib.GW_FRONT_SOLID})
    plan.vp = _voronoi_params(halo, top_margin, face_threshold, threads)
    _check(lib.gw_order_plan_add(plan, fields.encode()))
    lib.gw_order_plan_finish(plan, int(_layers))
    return plan


def add_order_fields(frame, fields, **options):
    """Add order fields to frame as columns, exactly as `analyze order --xyz-out` writes
    them (class, solid, bonds and surface as integers); options as for order()."""
    plan = _order_plan(fields, **options)
    of = ffi.new("gw_order_frame *")
    try:
        _check(lib.gw_order_frame_compute(plan, frame._f, of))
        _check(lib.gw_order_frame_columns(plan, of, frame._f))
    finally:
        lib.gw_order_frame_release(of)
    return frame


def order(frame, fields="q4,q6", **options):
    """Per-sphere order fields by name, as `granwave analyze order --fields` computes them:
    q<l>, w<l>, q<l>bar, w<l>bar, q<l>w, w<l>w, solid, bonds, class (0 disordered, 1 fcc,
    2 hcp, 3 bcc, 4 ico: class_names()), phi, surface, psi4, psi6.  Options: neighbors
    ("12nn", "cutoff:R", "voronoi", "voronoi-weighted"), solid_threshold, solid_bonds, the
    layers of psi4 / psi6 (layer_cut=1.0 or "auto", or dz; psi_cutoff=1.4), and the Voronoi
    halo, top_margin, face_threshold, threads.  Returns a dict of arrays."""
    plan = _order_plan(fields, **options)
    of = ffi.new("gw_order_frame *")
    try:
        _check(lib.gw_order_frame_compute(plan, frame._f, of))
        n = len(frame)
        out = {}
        for k in range(plan.nf):
            fd = ffi.addressof(plan.f[k])
            vals = np.fromiter((lib.gw_order_field_value(fd, of, i) for i in range(n)),
                               dtype=np.float64, count=n)
            if fd.kind in (lib.GW_OF_CLASS, lib.GW_OF_SOLID, lib.GW_OF_BONDS, lib.GW_OF_SURF):
                vals = vals.astype(np.int64)
            out[ffi.string(fd.name).decode()] = vals
        return out
    finally:
        lib.gw_order_frame_release(of)


def class_names():
    """The structure classes of order(..., fields="class"), by their numbers."""
    return [ffi.string(lib.gw_class_label(c)).decode() for c in range(lib.GW_CLASS_COUNT)]


# ------------------------------------------------------------ layers, fronts, fits
#
# What `analyze order --layers / --summary / --json`, `analyze front`, `analyze fit` and
# `analyze model` compute, with their options as keyword arguments (dashes as
# underscores, the same defaults) and the same C functions underneath.


def _frames(frames):
    """(index, Frame) pairs of a path (read lazily), one Frame, or an iterable of Frames."""
    if isinstance(frames, Frame):
        frames = [frames]
    elif isinstance(frames, (str, os.PathLike)):
        frames = open(frames)
    return enumerate(frames)


def _frame_time(f, index):
    """The shake of a frame (its index when the header has none), as the CLI's rows."""
    return f.shake if f.shake is not None else index


def _frame_realization(f):
    return f.realization if f.realization is not None else 0


def _text(chars):
    return ffi.string(chars).decode("utf-8", "replace")


def _nan(ok, x):
    return x if ok else float("nan")


def _order_frame(plan, frame):
    """The order of one frame (gw_order_frame_compute); release it after."""
    of = ffi.new("gw_order_frame *")
    st = lib.gw_order_frame_compute(plan, frame._f, of)
    if st < 0:
        lib.gw_order_frame_release(of)
        _check(st)
    return of


def layers(frame, fields="q4,q6", neighbors="12nn", layer_cut=1.0, dz=None, psi_cutoff=1.4,
           solid_threshold=0.7, solid_bonds=7, halo=2.0, top_margin=0.5, face_threshold=1e-8,
           threads=0):
    """Layer-resolved order of one frame, the rows of `analyze order --layers`: a dict of
    arrays, one entry per layer, keyed by the CSV's columns (layer, z_lo, z_hi, count, the
    class fractions by class name, crystalline, z, areal_density, areal_rel, solid,
    psi_count, psi6_local, psi6_global, psi4_local, psi4_global).  Options as order():
    layer_cut (1.0, or "auto") or dz, psi_cutoff (1.4), neighbors, ...; threads=0: all
    cores, as the CLI."""
    plan = _order_plan(fields, neighbors, solid_threshold, solid_bonds, halo, top_margin,
                       face_threshold, threads, layer_cut, dz, psi_cutoff, _layers=True)
    of = _order_frame(plan, frame)
    try:
        lo = of.lay
        st = [lo.stats[k] for k in range(lo.nlayer)]
        names = class_names()
        out = {"layer": np.arange(len(st), dtype=np.int64),
               "z_lo": np.array([s.z_lo for s in st]), "z_hi": np.array([s.z_hi for s in st]),
               "count": np.array([s.count for s in st], dtype=np.int64)}
        for c, name in enumerate(names):
            out[name] = np.array([s.frac[c] for s in st])
        # the CSV's sum, in its order: fcc + hcp + bcc
        out["crystalline"] = np.array([s.frac[1] + s.frac[2] + s.frac[3] for s in st])
        for key, attr in (("z", "z"), ("areal_density", "areal"), ("areal_rel", "areal_rel"),
                          ("solid", "solid")):
            out[key] = np.array([getattr(s, attr) for s in st])
        out["psi_count"] = np.array([s.psi_count for s in st], dtype=np.int64)
        for key in ("psi6_local", "psi6_global", "psi4_local", "psi4_global"):
            out[key] = np.array([getattr(s, key) for s in st])
        return out
    finally:
        lib.gw_order_frame_release(of)


def _order_row(plan, frame, index, of):
    """One --summary row of `analyze order` as a dict (its CSV columns)."""
    n = len(frame)
    lo = of.lay
    s = ffi.new("gw_order_summary *")
    _check(lib.gw_order_frame_summary(plan, frame._f, of, s))
    row = {"frame": index, "shake": _frame_time(frame, index),
           "realization": _frame_realization(frame), "n": int(s.n)}
    for l in range(lib.GW_LMIN, lib.GW_LMAX + 1):
        if plan.lmode & (1 << l):
            row["Q%d" % l], row["W%d" % l] = s.Q[l], s.W[l]
    for c, name in enumerate(class_names()):
        row[name] = s.frac[c]
    surface = float(frame.positions[:, 2].max()) if n else 0.0
    cf = ffi.new("gw_crystal_front *")
    _check(lib.gw_crystal_front_layers(lo, max(surface, 0.0), cf))
    row.update(front_h=cf.h, front_h_err=cf.h_err, front_w=cf.w, front_w_err=cf.w_err,
               front_h_mid=cf.h_mid, front_fit_ok=int(cf.fit_ok), front_why=_text(cf.why),
               layers=int(lo.nlayer), layer_spacing=lo.spacing, ordered_h=lo.front.h,
               ordered_h_err=lo.front.h_err, ordered_layers=int(lo.front.nordered),
               ordered_why=_text(lo.front.why),
               A=frame.amplitude if frame.amplitude is not None else float("nan"),
               branch=frame.branch or "", ramp=_text(frame._f.meta.ramp))
    return row


def _series_speeds(real, t, h, err, window):
    """The speeds `analyze order --json` gives a front: per realization 0, 1, ... a fit of
    the frames where the front exists (gw_front_speeds); NaN elsewhere."""
    n = len(t)
    v, ve = ffi.new("double[]", max(n, 1)), ffi.new("double[]", max(n, 1))
    _check(lib.gw_front_speeds(n, [int(r) for r in real], [float(x) for x in t],
                               [float(x) for x in h], [float(x) for x in err], window, v, ve))
    found = np.isfinite(np.asarray(h, dtype=float))
    speed = np.where(found, np.array(ffi.unpack(v, n), dtype=float), np.nan)
    speed_err = np.where(found, np.array(ffi.unpack(ve, n), dtype=float), np.nan)
    return speed, speed_err


def order_summary(frames, fields="q4,q6", front_by="crystal", front_level=0.5,
                  speed_window=50.0, neighbors="12nn", layer_cut=1.0, dz=None, psi_cutoff=1.4,
                  solid_threshold=0.7, solid_bonds=7, halo=2.0, top_margin=0.5,
                  face_threshold=1e-8, threads=0):
    """Per frame what `analyze order --summary` writes and `--json` adds: the global Q_l and
    W_l of the q/w fields, class fractions, the crystalline front (front_h, front_h_err,
    front_w, front_w_err, front_h_mid, front_fit_ok, front_why), the layer count and
    spacing, the ordered front (ordered_h, ordered_h_err, ordered_layers, ordered_why), A,
    branch, ramp, and the fronts' speeds per realization over shakes t +- speed_window
    (front_speed, front_speed_err, ordered_speed, ordered_speed_err).  frames: a path, a
    Frame or a list of Frames.  Returns a dict of arrays (lists for the texts), one entry per
    frame; the options of layers(), and the ordered front's front_by ("crystal" or "solid")
    and front_level (0.5)."""
    if not float(speed_window) > 0.0:
        raise GranwaveError("speed_window must be positive, got %r" % (speed_window,))
    plan = _order_plan(fields, neighbors, solid_threshold, solid_bonds, halo, top_margin,
                       face_threshold, threads, layer_cut, dz, psi_cutoff, front_by,
                       front_level, _layers=True)
    rows = []
    for index, fr in _frames(frames):
        of = _order_frame(plan, fr)
        try:
            rows.append(_order_row(plan, fr, index, of))
        finally:
            lib.gw_order_frame_release(of)
    keys = list(rows[0]) if rows else ["frame", "shake", "realization", "n"]
    out = {}
    for k in keys:
        vals = [r[k] for r in rows]
        out[k] = vals if k in ("front_why", "ordered_why", "branch", "ramp") else np.array(vals)
    real = [r["realization"] for r in rows]
    shake = [r["shake"] for r in rows]
    for h, err, name in (("front_h", "front_h_err", "front"), ("ordered_h", "ordered_h_err", "ordered")):
        v, ve = _series_speeds(real, shake, [r[h] for r in rows], [r[err] for r in rows],
                               float(speed_window))
        out[name + "_speed"], out[name + "_speed_err"] = v, ve
    return out


_FRONT_COLUMNS = ("frame", "shake", "realization", "count", "Z", "surface", "z_lo", "z_hi",
                  "fit_ok", "h", "h_err", "w", "w_err", "w_fixed", "phi_below", "phi_below_err",
                  "phi_above", "phi_above_err", "chi2_red", "h_mid", "speed", "speed_err", "note")


def _front_row(frame, shake, realization, count, Z, fr):
    ok = bool(fr.fit_ok)
    f = fr.fit
    return {"frame": frame, "shake": shake, "realization": realization, "count": count, "Z": Z,
            "surface": 2.0 * Z, "z_lo": fr.z_lo, "z_hi": fr.z_hi, "fit_ok": int(ok),
            "h": _nan(ok, f.h), "h_err": _nan(ok, f.h_err), "w": _nan(ok, f.w),
            "w_err": _nan(ok, f.w_err), "w_fixed": f.w_fixed if ok else 0,
            "phi_below": _nan(ok, f.lo), "phi_below_err": _nan(ok, f.lo_err),
            "phi_above": _nan(ok, f.hi), "phi_above_err": _nan(ok, f.hi_err),
            "chi2_red": _nan(ok, f.chi2_red), "h_mid": _nan(fr.mid_ok, fr.h_mid),
            "note": _text(fr.why)}


def _front_params(shape, base_skip, top_skip, smooth, min_signif):
    """gw_front_params from analyze front's options, checked as the CLI checks them."""
    par = ffi.new("gw_front_params *", lib.gw_front_params_default())
    par.step.shape = _enum("shape", shape, {"tanh": lib.GW_STEP_TANH, "erf": lib.GW_STEP_ERF})
    par.base_skip, par.top_skip, par.smooth = float(base_skip), float(top_skip), float(smooth)
    par.min_signif = float(min_signif)
    if not (par.base_skip >= 0.0 and par.top_skip >= 0.0 and par.smooth >= 0.0):
        raise GranwaveError("base_skip, top_skip and smooth must be >= 0")
    return par


def _layer_centres(pr, nl):
    dz = pr.par.dz
    return np.array([lib.gw_profile_zlo(pr, k) + 0.5 * dz for k in range(nl)])


def _front_frames(par, pr, frames):
    """One front per frame: the fit to its layer profile, below the surface 2Z."""
    bp = ffi.new("gw_bulk_params *", lib.gw_bulk_params_default())
    b, fr = ffi.new("gw_bulk *"), ffi.new("gw_front *")
    rows = []
    for index, f in _frames(frames):
        _check(lib.gw_bulk_compute(bp, f._f, b))
        _check(lib.gw_profile_compute(pr, f._f))
        nl = int(pr.nlayer)
        z = _layer_centres(pr, nl)
        phi = _array(pr.phi, np.float64, (nl,)).copy()
        _check(lib.gw_front_find(par, nl, ffi.from_buffer("double[]", z),
                                 ffi.from_buffer("double[]", phi), ffi.NULL, 2.0 * b.Z, fr))
        rows.append(_front_row(index, _frame_time(f, index), _frame_realization(f), 1, b.Z, fr))
    return rows


def _front_ensemble(par, pr, frames, zmax):
    """One front per shake: Z and the profile averaged over the realizations (the layer
    range fixed on the first frame), fitted weighted by their standard errors."""
    bp = ffi.new("gw_bulk_params *", lib.gw_bulk_params_default())
    b, fr = ffi.new("gw_bulk *"), ffi.new("gw_front *")
    ens = None
    for index, f in _frames(frames):
        _check(lib.gw_bulk_compute(bp, f._f, b))
        if ens is None:
            # room for the bed to dilate by half again above its first top
            top = float(zmax) if zmax is not None and zmax > 0.0 else 1.5 * b.top + 2.0
            pr.par.nfixed = int(np.ceil((top - pr.par.zbase) / pr.par.dz))
            ep = ffi.new("gw_ensemble **")
            _check(lib.gw_ensemble_alloc(1 + int(pr.par.nfixed), ep))
            ens = ffi.gc(ep[0], lib.gw_ensemble_free)
        _check(lib.gw_ensemble_require_n(ens, len(f), index))
        _check(lib.gw_profile_compute(pr, f._f))
        if pr.lost:
            raise GranwaveError("%d spheres reach above the profile range %g; raise zmax"
                                % (pr.lost, lib.gw_profile_zlo(pr, pr.nlayer)))
        x = np.concatenate(([b.Z], _array(pr.phi, np.float64, (int(pr.nlayer),))))
        _check(lib.gw_ensemble_add(ens, _frame_time(f, index), ffi.from_buffer("double[]", x),
                                   ffi.NULL))
    rows = []
    nl = int(pr.par.nfixed)
    z = _layer_centres(pr, nl)
    for g in range(ens.ngroup if ens is not None else 0):
        Z = lib.gw_ensemble_mean(ens, g, 0)
        _check(lib.gw_front_find_mean(par, ens, g, 1, nl, ffi.from_buffer("double[]", z), 2.0 * Z, fr))
        rows.append(_front_row(-1, ens.key[g], -1, ens.count[g], Z, fr))
    return rows


_INT_COLUMNS = ("frame", "shake", "realization", "count", "fit_ok", "w_fixed")


def front(frames, dz=0.5, shape="tanh", base_skip=1.0, top_skip=1.5, smooth=1.0,
          speed_window=50.0, min_signif=5.0, ensemble=False, zmax=None):
    """The consolidation front of every frame, as `granwave analyze front`: a smooth step
    fitted to the layer profile (height h, width w, the plateaus phi_below / phi_above, with
    errors), the model-free midpoint h_mid, and the speed over shakes t +- speed_window.
    With ensemble=True the profiles of all realizations are averaged per shake first (zmax:
    top of the profile, default 1.5 top + 2).  frames: a path, a Frame or a list of Frames.
    Returns a dict of the CSV's columns (arrays; note a list of texts, "" or why no front)."""
    par = _front_params(shape, base_skip, top_skip, smooth, min_signif)
    if not (float(dz) > 0.0 and float(speed_window) > 0.0):
        raise GranwaveError("dz and speed_window must be positive")
    pp = lib.gw_profile_params_default()
    pp.dz = float(dz)
    prp = ffi.new("gw_profile **")
    _check(lib.gw_profile_alloc(ffi.new("gw_profile_params *", pp), prp))
    pr = ffi.gc(prp[0], lib.gw_profile_free)
    rows = _front_ensemble(par, pr, frames, zmax) if ensemble else _front_frames(par, pr, frames)
    out = {}
    for k in _FRONT_COLUMNS:
        vals = [r[k] for r in rows] if k not in ("speed", "speed_err") else []
        out[k] = vals if k == "note" else np.array(vals, dtype=np.int64 if k in _INT_COLUMNS else np.float64)
    # the speeds along each realization's series, the shakes as doubles as the CLI has them
    n = len(rows)
    speed, speed_err = np.full(n, np.nan), np.full(n, np.nan)
    if n:
        t = out["shake"].astype(np.float64)
        _check(lib.gw_front_speeds(n, ffi.from_buffer("long long[]", out["realization"]),
                                   ffi.from_buffer("double[]", t), ffi.from_buffer("double[]", out["h"]),
                                   ffi.from_buffer("double[]", out["h_err"]), float(speed_window),
                                   ffi.from_buffer("double[]", speed),
                                   ffi.from_buffer("double[]", speed_err)))
    out["speed"], out["speed_err"] = speed, speed_err
    return out


def _columns(table, what):
    """A table as {name: float array}: a CSV path read by the C library (as the CLI reads
    it), or a mapping of arrays (front()'s or a dict of your own)."""
    if isinstance(table, (str, os.PathLike)):
        tp = ffi.new("gw_table **")
        _check(lib.gw_table_read(os.fspath(table).encode(), tp))
        t = ffi.gc(tp[0], lib.gw_table_free)
        return {_text(t.name[c]): np.array([lib.gw_table_num(t, r, c) for r in range(t.nrow)])
                for c in range(t.ncol)}
    out = {}
    for k, v in dict(table).items():
        try:
            out[k] = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            pass  # a column of texts: no numbers for a fit
    if not out:
        raise GranwaveError("%s: a CSV path or a dict of arrays, not %r" % (what, type(table)))
    return out


def _name(table):
    return os.fspath(table) if isinstance(table, (str, os.PathLike)) else "<table>"


def _column(cols, table, name):
    if name not in cols:
        raise GranwaveError("%s has no column \"%s\"" % (_name(table), name))
    return cols[name]


def _law_result(law, ok, why, f, weight):
    """One law's entry of `analyze fit`'s JSON."""
    o = {"law": _text(lib.gw_law_name(law)), "converged": ok}
    if not ok:
        o["error"] = why
        return o
    np_ = lib.GW_LAW_NP
    o["parameters"] = {_text(lib.gw_law_param_name(law, k)): {"value": f.p[k], "error": f.err[k]}
                       for k in range(np_)}
    o["covariance"] = [[f.cov[a * np_ + b] for b in range(np_)] for a in range(np_)]
    o.update(chi2=f.chi2, dof=f.dof, chi2_red=f.chi2_red, aicc=f.aic, bic=f.bic,
             akaike_weight=weight, iterations=f.iter)
    return o


def fit(table, x="shake", y="phi_mean", sigma=None, law="both", tmin=None, tmax=None,
        allow_no_fit=False):
    """Compaction laws fitted to phi(t), as `granwave analyze fit`: Knight's inverse
    logarithm and the stretched exponential (law="knight", "kww" or "both"), with errors,
    chi2, AICc, BIC and Akaike weights.  table: a CSV path (e.g. analyze bulk's) or a dict
    of arrays; x, y, sigma name its columns; rows with empty or non-finite values, or t
    outside [tmin, tmax], are left out.  Returns the JSON's dict (points, converged, fits,
    preferred) and the fitted curves ("curve": t, y and one array per law)."""
    laws = {"knight": [lib.GW_LAW_KNIGHT], "kww": [lib.GW_LAW_KWW],
            "both": [lib.GW_LAW_KNIGHT, lib.GW_LAW_KWW]}
    laws = _enum("law", law, laws)
    cols = _columns(table, "fit")
    t, v = _column(cols, table, x), _column(cols, table, y)
    s = _column(cols, table, sigma) if sigma is not None else np.ones_like(t)
    lo = -np.inf if tmin is None else float(tmin)
    hi = np.inf if tmax is None else float(tmax)
    with np.errstate(invalid="ignore"):
        use = np.isfinite(t) & np.isfinite(v) & np.isfinite(s) & (s > 0) & (t >= lo) & (t <= hi)
    t, v, s = (np.ascontiguousarray(a[use]) for a in (t, v, s))
    n = len(t)
    fits, sts, whys = [], [], []
    for lw in laws:
        f = ffi.new("gw_law_fit *")
        st = lib.gw_law_fit_run(lw, n, ffi.from_buffer("double[]", t), ffi.from_buffer("double[]", v),
                                ffi.from_buffer("double[]", s) if sigma is not None else ffi.NULL, f)
        whys.append("" if st == 0 else _text(lib.gw_error_message()))
        lib.gw_error_clear()
        fits.append(f)
        sts.append(st)
    ok = [st == 0 for st in sts]
    if not any(ok) and not allow_no_fit:
        raise GranwaveError("%s: no law could be fitted: %s (allow_no_fit=True returns "
                            "converged=False)" % (_name(table), whys[0]))
    weights = [float("nan")] * len(laws)
    good = [k for k in range(len(laws)) if ok[k]]
    if good:
        arr = ffi.new("gw_law_fit[]", [fits[k][0] for k in good])
        w = ffi.new("double[]", len(good))
        lib.gw_law_akaike_weights(len(good), arr, w)
        for j, k in enumerate(good):
            weights[k] = w[j]
    out = {"x": x, "y": y}
    if sigma is not None:
        out["sigma"] = sigma
    out.update(points=n, converged=bool(good),
               fits=[_law_result(laws[k], ok[k], whys[k], fits[k], weights[k])
                     for k in range(len(laws))])
    best = None
    for k in good:
        best = k if best is None or weights[k] > weights[best] else best
    out["preferred"] = _text(lib.gw_law_name(laws[best])) if best is not None else None
    curve = {"t": t, "y": v}
    for k, lw in enumerate(laws):
        p = fits[k].p
        curve[_text(lib.gw_law_name(lw))] = np.array(
            [lib.gw_law_eval(lw, p, ti) if ok[k] else np.nan for ti in t])
    out["curve"] = curve
    return out


def _mean_last(vals, late):
    """The mean of the last late values, summed in order (as the CLI sums them)."""
    k = min(int(late), len(vals))
    total = 0.0
    for a in vals[len(vals) - k:]:
        total += float(a)
    return total / k


def _sim_table(sim, late, wp, phi0, phimax, z00):
    """The simulation's columns (ensemble names first, per-frame names second) and the
    defaults of phi0, z00 and phimax they give."""
    cols = _columns(sim, "sim")

    def pick(*names):
        return next((cols[k] for k in names if k in cols), None)

    s = {"t": pick("shake"), "Z": pick("Z_mean", "Z"), "phi": pick("phi_mean", "phi"),
         "Ze": pick("Z_stderr"), "phie": pick("phi_stderr"), "prod": pick("product_norm"),
         "prode": pick("product_norm_stderr")}
    if s["t"] is None or s["Z"] is None or s["phi"] is None or len(s["t"]) == 0:
        raise GranwaveError("%s needs rows with shake, Z (or Z_mean) and phi (or phi_mean): "
                            "a table from analyze bulk" % _name(sim))
    if phi0 is None:
        wp.phi0 = s["phi"][0]
    if z00 is None:
        wp.z00 = 2.0 * s["Z"][0]
    if phimax is None:
        wp.phimax = _mean_last(s["phi"], late)
    return s


def _front_path(front, allow_no_front, path):
    """Fill path from a front table; the reason there is none (allowed), else None."""
    fc = _columns(front, "front")
    if "shake" not in fc or "h" not in fc:
        raise GranwaveError("%s needs columns shake and h (from analyze front)" % _name(front))
    ft, fh = (np.ascontiguousarray(fc[k], dtype=np.float64) for k in ("shake", "h"))
    _check(lib.gw_wave_path_points(len(ft), ffi.from_buffer("double[]", ft),
                                   ffi.from_buffer("double[]", fh), path))
    if path.n > 0:
        return None
    why = ("%s holds no fitted front heights (analyze front resolved no step in its %d rows)"
           % (_name(front), len(ft)))
    if not allow_no_front:
        raise GranwaveError(why + "; allow_no_front=True records that as a result")
    return why


def _fit_speed(wp, s):
    """The constant speed fitted to the simulation's phi, weighted by phi_stderr when every
    usable row has a positive one."""
    ok = np.isfinite(s["t"]) & np.isfinite(s["phi"])
    e = np.ascontiguousarray(s["phie"][ok]) if s["phie"] is not None else None
    weighted = e is not None and bool(np.all(e > 0.0))
    t, phi = np.ascontiguousarray(s["t"][ok]), np.ascontiguousarray(s["phi"][ok])
    sf = ffi.new("gw_wave_speed_fit *")
    _check(lib.gw_wave_fit_speed(wp, len(t), ffi.from_buffer("double[]", t),
                                 ffi.from_buffer("double[]", phi),
                                 ffi.from_buffer("double[]", e) if weighted else ffi.NULL, sf))
    return sf


def _rms(a, b):
    """sqrt(mean (a - b)^2), summed in order as the CLI sums it; NaN for no rows."""
    total = 0.0
    for x, y in zip(a, b):
        total += (x - y) * (x - y)
    return math.sqrt(total / len(a)) if len(a) else float("nan")


def _model_compare(tab, s, late, none, summary):
    """The simulation's columns beside the model's, and the differences, into tab and
    summary."""
    nan = float("nan")
    n = len(tab["shake"])
    prod = s["prod"] if s["prod"] is not None else s["phi"] * s["Z"] / _mean_last(s["phi"] * s["Z"], late)
    for key, col in (("Z_sim", s["Z"]), ("Z_sim_err", s["Ze"]), ("phi_sim", s["phi"]),
                     ("phi_sim_err", s["phie"]), ("product_sim", prod),
                     ("product_sim_err", s["prode"])):
        tab[key] = np.array(col if col is not None else [nan] * n, dtype=np.float64)
    fin = np.isfinite(prod)
    summary["product_min_sim"] = float(prod[fin].min()) if fin.any() else nan
    if none:  # no model to compare: the keys stay, NaN
        summary.update(rms_phi=nan, rms_Z=nan, rms_product=nan)
        return
    summary.update(rms_phi=_rms(tab["phi"], s["phi"]), rms_Z=_rms(tab["Z"], s["Z"]),
                   rms_product=_rms(tab["product"][fin], prod[fin]))


def model(sim=None, phi0=None, phimax=None, z00=None, speed=None, front=None, fit_speed=False,
          late=10, t_end=1000.0, dt=1.0, zone_lo=0.2, zone_hi=1.8, allow_no_front=False):
    """The consolidation-wave model (the seed's eqs. 1-7, eq. 8 with its first term
    squared), as `granwave analyze model`: a front z_max(t) with phimax below and phi0 above
    predicts Z(t), the central-zone phi(t) and phi Z / (phimax Z(inf)).  The front moves at
    a constant speed, or follows front (analyze front's table: a CSV path or front()'s
    dict), or fit_speed fits the speed to the simulation's phi.  sim: a table of analyze
    bulk (a CSV path or a dict of arrays: shake, Z or Z_mean, phi or phi_mean, ...), which
    gives the defaults of phi0 (first phi), z00 (2 Z(0)) and phimax (mean of the last late
    phi).  Returns {"table": the CSV's columns as arrays, "summary": the JSON's values}."""
    if (speed is not None) + (front is not None) + bool(fit_speed) != 1:
        raise GranwaveError("give exactly one of speed, front and fit_speed")
    if fit_speed and sim is None:
        raise GranwaveError("fit_speed needs sim")
    if allow_no_front and front is None:
        raise GranwaveError("allow_no_front goes with front")
    if speed is not None and not float(speed) >= 0.0:
        raise GranwaveError("speed must be >= 0")
    if sim is None and None in (phi0, phimax, z00):
        raise GranwaveError("without sim, give phi0, phimax and z00")
    if not (float(t_end) > 0.0 and float(dt) > 0.0) or not 1 <= int(late) <= 1000000000:
        raise GranwaveError("t_end and dt must be positive, late in [1, 1e9]")
    nan = float("nan")
    wp = ffi.new("gw_wave_params *", lib.gw_wave_params_make(nan, nan, nan))
    wp.zone_lo, wp.zone_hi = float(zone_lo), float(zone_hi)
    for key, val in (("phi0", phi0), ("phimax", phimax), ("z00", z00)):
        if val is not None:
            setattr(wp, key, float(val))
    s = _sim_table(sim, late, wp, phi0, phimax, z00) if sim is not None else None
    _check(lib.gw_wave_check(wp))
    path = ffi.gc(ffi.new("gw_wave_path *"), lib.gw_wave_path_free)
    path.speed = float(speed) if speed is not None else 0.0
    why = _front_path(front, allow_no_front, path) if front is not None else None
    none = why is not None
    sf = _fit_speed(wp, s) if fit_speed else None
    if sf is not None:
        path.speed = sf.v
    # at the simulation's times, or on the grid 0, dt, ... t_end
    times = (list(s["t"]) if s is not None
             else [r * float(dt) for r in range(int(math.floor(float(t_end) / float(dt) + 1e-9)) + 1)])
    w = ffi.new("gw_wave_state *")
    cols = {k: [] for k in ("zmax", "z0", "Z", "phi", "product", "regime")}
    for t in times:
        if not none:
            lib.gw_wave_eval(wp, lib.gw_wave_path_at(path, t), w)
        for k in cols:
            cols[k].append(nan if none else getattr(w, k))
    tab = {"shake": np.array(times, dtype=np.float64)}
    tab.update({("z_max" if k == "zmax" else k): np.array(v, dtype=np.float64) for k, v in cols.items()})
    summary = {"phi0": wp.phi0, "phimax": wp.phimax, "z00": wp.z00, "zone_lo": wp.zone_lo,
               "zone_hi": wp.zone_hi, "z_final": lib.gw_wave_zfinal(wp)}
    if front is not None:
        summary["front"] = None if none else _name(front)
        if none:
            summary["why"] = why
        summary["front_points"] = int(path.n)
    else:
        summary["speed"] = path.speed
    if sf is not None:
        summary["speed_fit"] = {"speed": sf.v, "error": sf.v_err, "chi2": sf.chi2, "dof": sf.dof,
                                "chi2_red": sf.chi2_red}
    summary["product_min_model"] = float(np.min(tab["product"])) if times and not none else nan
    if s is not None:
        _model_compare(tab, s, late, none, summary)
    return {"table": tab, "summary": summary}


_renderers = {}
_render_lock = threading.Lock()  # one GL context per backend, used by one thread at a time


def _renderer(backend):
    if backend not in _renderers:
        kind = ffi.new("gw_backend *")
        _check(lib.gw_backend_parse(backend.encode(), kind))
        rp = ffi.new("gw_renderer **")
        _check(lib.gw_renderer_alloc(kind[0], rp))
        _renderers[backend] = ffi.gc(rp[0], lib.gw_renderer_free)
    return _renderers[backend]


def render(frames, color="z", width=400, height=800, view="side", aa=2, ao=True, outline=True,
           labels=None, title=None, colorbar=False, columns=0, colormap=None, range=None,
           zmax=0.0, backend="osmesa", **order_options):
    """Draw one frame, or a strip of several side by side, as `granwave render frame` /
    `render strip` do; returns an h x w x 4 uint8 RGBA array (write_png saves it).  A colour
    field the frames lack but the order analysis computes (q6, class, psi6, ...) is computed
    first, with order_options as for order()."""
    if isinstance(frames, Frame):
        frames = [frames]
    frames = list(frames)
    strip = ffi.new("gw_strip *")
    lib.gw_strip_init(strip)
    p = strip.params
    p.width, p.height, p.aa, p.ao, p.outline, p.zmax = width, height, aa, int(ao), int(outline), zmax
    vk = ffi.new("gw_view_kind *")
    _check(lib.gw_view_parse(view.encode(), vk))
    p.view = vk[0]
    strip.colorbar, strip.columns = int(colorbar), columns
    keep = []  # C strings and frames the strip points at
    if title:
        keep.append(ffi.new("char[]", title.encode()))
        strip.title = keep[-1]
    field = ffi.new("gw_order_field *")
    for k, fr in enumerate(frames):
        if color not in fr.columns and lib.gw_order_field_parse(color.encode(), field):
            fr = add_order_fields(fr.copy(), color, **order_options)
        keep.append(fr)
        panel = lib.gw_strip_add_panel(strip)
        if panel == ffi.NULL:
            raise GranwaveError("render: at most %d panels" % lib.GW_STRIP_MAX_PANELS)
        panel.frame = fr._f
        panel.view = vk[0]
        panel.field = color.encode()
        if labels is not None:
            keep.append(ffi.new("char[]", str(labels[k]).encode()))
            panel.label = keep[-1]
        if colormap is not None:
            cm = ffi.new("gw_cmap *")
            _check(lib.gw_cmap_parse(colormap.encode(), cm))
            panel.cmap, panel.cmap_set = cm[0], 1
        if range is not None:
            panel.range = [float(range[0]), float(range[1])]
            panel.range_set = 1
    _check(lib.gw_strip_check(strip))
    img = ffi.new("gw_image *")
    with _render_lock:
        try:
            _check(lib.gw_strip_render(_renderer(backend), strip, img))
            out = _array(img.px, np.uint8, (img.h, img.w, 4)).copy()
        finally:
            lib.gw_image_free(img)
    return out


def write_png(path, image, text=None):
    """Save an h x w x 3 or x 4 uint8 image as an 8-bit RGB PNG (atomically), with optional
    text chunks {key: value}."""
    a = np.asarray(image, dtype=np.uint8)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise GranwaveError("write_png: want an h x w x 3 or x 4 array, got shape %s" % (a.shape,))
    if a.shape[2] == 3:
        a = np.concatenate([a, np.full(a.shape[:2] + (1,), 255, np.uint8)], axis=2)
    a = np.ascontiguousarray(a)
    img = ffi.new("gw_image *")
    img.w, img.h = a.shape[1], a.shape[0]
    img.px = ffi.from_buffer("uint8_t[]", a)
    items = list((text or {}).items())
    chunks = ffi.new("gw_png_text[]", max(1, len(items)))
    strings = []
    for k, (key, value) in enumerate(items):
        strings += [ffi.new("char[]", str(key).encode("latin-1")), ffi.new("char[]", str(value).encode())]
        chunks[k].key, chunks[k].value = strings[-2], strings[-1]
    _check(lib.gw_png_write(str(path).encode(), img, chunks, len(items)))


def read_png(path):
    """A PNG as an h x w x 4 uint8 RGBA array."""
    img = ffi.new("gw_image *")
    _check(lib.gw_png_read(str(path).encode(), img, 0, ffi.NULL, ffi.NULL))
    try:
        return _array(img.px, np.uint8, (img.h, img.w, 4)).copy()
    finally:
        lib.gw_image_free(img)


# ------------------------------------------------------------------ the simulator
#
# deposit, shake and anneal take the options of `granwave sim deposit|shake|anneal` under
# the same names (dashes as underscores) with the same defaults, and call the C functions
# the command line calls (sim/run.c): the same seeds give the same bytes.


def _box(box):
    if isinstance(box, str):
        lx, sep, ly = box.lower().partition("x")
        try:
            return float(lx), float(ly)
        except ValueError:
            raise GranwaveError("box wants LXxLY (e.g. 10x8.660254), not '%s'" % box) from None
    lx, ly = box
    return float(lx), float(ly)


def _enum(name, value, table):
    if value not in table:
        raise GranwaveError("%s must be %s, not '%s'" % (name, " or ".join(table), value))
    return table[value]


_MODES = {"cooperative": 0, "sequential": 1}
_RULES = {"reach": 0, "fixed": 1}


def _job(delta, recompression, mc_rule, mc_reach, mc_accept, mc_max_sweeps, sweeps, field, eps_c,
         eps_lat, no_wedged, max_rounds, rng, seed, check):
    """A gw_sim_job holding the knobs every subcommand takes, checked as the CLI checks them;
    returns (job, what it points at)."""
    job = ffi.new("gw_sim_job *")
    p = job.p
    lib.gw_sim_params_default(ffi.addressof(job, "p"))
    p.delta, p.mc_reach, p.mc_accept, p.g_mc = delta, mc_reach, mc_accept, field
    p.eps_c, p.eps_lat = eps_c, eps_lat
    p.recomp = _enum("recompression", recompression, _MODES)
    p.mc_rule = _enum("mc_rule", mc_rule, _RULES)
    if sweeps is not None and mc_rule != "fixed":
        raise GranwaveError("sweeps belongs to mc_rule='fixed' (the reach rule sets its own)")
    if not 1 <= int(sweeps or 1) <= 1000:
        raise GranwaveError("sweeps must be in [1, 1000], got %s" % sweeps)
    if not 1 <= int(max_rounds) <= 100000000:
        raise GranwaveError("max_rounds must be in [1, 100000000], got %s" % max_rounds)
    if not 0 <= int(seed) <= 0x7FFFFFFFFFFFFFFF:
        raise GranwaveError("seed must be in [0, 2^63 - 1], got %s" % seed)
    if not (0 <= field <= 1e6):
        raise GranwaveError("field must be in [0, 1e+06], got %g" % field)
    p.n_sweeps, p.mc_max_sweeps, p.max_rounds = int(sweeps or 1), int(mc_max_sweeps), int(max_rounds)
    name = ffi.new("char[]", rng.encode())
    p.rng_name = name
    p.wedged, p.check = int(not no_wedged), int(bool(check))
    job.master = int(seed)
    return job, [name]


def _realizations(realizations, realization):
    """(r0, count) as --realizations R and --realization R give them."""
    if not 1 <= int(realizations) <= 100000:
        raise GranwaveError("realizations must be in [1, 100000], got %s" % realizations)
    if realization is None:
        return 0, int(realizations)
    if not 0 <= int(realization) <= 100000:
        raise GranwaveError("realization must be in [0, 100000], got %s" % realization)
    if realizations != 1 and realization >= realizations:
        raise GranwaveError("realization %d is not below realizations %d" % (realization, realizations))
    return int(realization), 1


def _threads(threads):
    return int(threads) if threads else int(lib.gw_sim_default_threads())


def _interruptible(call):
    """Run call() (C work with the GIL released) on a worker thread, so that Ctrl-C reaches
    the main thread: it sets the run's stop flag, the C loop stops after the shake under way
    (checkpointing when asked), and KeyboardInterrupt is raised once it has."""
    stop = ffi.new("sig_atomic_t *")
    box = {}

    def work():
        try:
            box["value"] = call(stop)
        except BaseException as e:  # re-raised on the caller's thread
            box["error"] = e

    t = threading.Thread(target=work, name="granwave-sim", daemon=True)
    t.start()
    interrupted = False
    while t.is_alive():
        try:
            t.join(0.1)
        except KeyboardInterrupt:
            stop[0] = 1
            interrupted = True
    if interrupted:
        raise KeyboardInterrupt("granwave: stopped after the shake under way")
    if "error" in box:
        raise box["error"]
    return box.get("value")


def _ensemble(job, fn, r0, count, threads, out, log):
    """Realizations r0 .. r0 + count - 1 of the C task fn on threads, written atomically to
    out and log (nullable, with the header), as `granwave sim` writes an ensemble."""
    af = ffi.new("gw_afile *")
    lf = ffi.new("gw_afile *")
    _check(lib.gw_afile_open(str(out).encode(), af))
    if log is not None:
        st = lib.gw_afile_open(str(log).encode(), lf)
        if st < 0:
            lib.gw_afile_finish(af, 0)
            _check(st)
        lib.fputs(lib.gw_sim_log_header(), lf.fp)
    st = lib.gw_sim_ensemble(r0, count, threads, fn, job, af.fp, lf.fp if log is not None else ffi.NULL)
    ok = st >= 0
    if not ok:  # the message is this thread's: read it before anything else reports
        msg = ffi.string(lib.gw_error_message()).decode("utf-8", "replace")
    s1 = lib.gw_afile_finish(af, ok)
    s2 = lib.gw_afile_finish(lf, ok and s1 >= 0) if log is not None else 0
    if not ok:
        lib.gw_error_clear()
        raise GranwaveError(msg)
    _check(s1)
    _check(s2)


def _default_log(out):
    """The CLI's default log: OUT with .xyz replaced by .csv (none for '-')."""
    out = str(out)
    if out == "-" or (os.path.exists(out) and not os.path.isfile(out)):
        return None
    return (out[:-4] if len(out) > 4 and out.endswith(".xyz") else out) + ".csv"


def _run(call, out, tmp):
    """Run call(stop) interruptibly, then the frames it wrote: a lazy Trajectory over out, or
    read back from the temporary folder tmp (removed either way)."""
    try:
        _interruptible(call)
        if tmp is None:
            return open(out)
        return read(out, index=None)
    finally:
        if tmp is not None:
            tmp.cleanup()


def _outputs(out, log):
    """(out path, log path or None, temporary folder or None) as the CLI's -o and --log."""
    tmp = None
    if out is None:
        tmp = tempfile.TemporaryDirectory(prefix="granwave-")
        out = os.path.join(tmp.name, "run.xyz")
        log = None if log is None or log == "none" else log
    elif log == "none":
        log = None
    elif log is None:
        log = _default_log(out)
    return str(out), (str(log) if log is not None else None), tmp


def deposit(n, box=(10.0, 10.0), out=None, mode="cooperative", gas_phi=0.2, delta=0.02,
            recompression="cooperative", mc_rule="reach", mc_reach=0.4, mc_accept=0.2,
            mc_max_sweeps=100, sweeps=None, field=3.0, eps_c=1e-6, eps_lat=0.1, no_wedged=False,
            max_rounds=10000, rng="mt19937", seed=1, realizations=1, realization=None,
            threads=None, check=False):
    """Initial loose packings of n spheres, as `granwave sim deposit`: random sequential
    addition into a gas of packing fraction gas_phi, then one cooperative recompression (or
    mode="sequential").  Writes out (extended XYZ, atomically) when given and returns the
    beds: a lazy Trajectory over out, else a list of Frames (one per realization; with one
    realization, that Frame).  Same options, defaults and seeds as the command line."""
    if not 1 <= int(n) <= 100000000:
        raise GranwaveError("n must be in [1, 100000000], got %s" % n)
    # keep: the C strings job points at, alive through the run
    job, keep = _job(delta, recompression, mc_rule, mc_reach, mc_accept, mc_max_sweeps, sweeps,
                     field, eps_c, eps_lat, no_wedged, max_rounds, rng, seed, check)
    job.p.box.lx, job.p.box.ly = _box(box)
    job.p.n, job.p.gas_phi = int(n), gas_phi
    job.p.deposit = _enum("mode", mode, _MODES)
    r0, count = _realizations(realizations, realization)
    nthreads = _threads(threads)
    _check(lib.gw_sim_params_check(ffi.addressof(job, "p")))
    _check(lib.gw_sim_memory_check(job.p.n, min(count, nthreads)))
    path, _, tmp = _outputs(out, "none")

    def call(stop):
        job.run.stop = stop
        _ensemble(job, ffi.addressof(lib, "gw_sim_run_deposit_task"), r0, count, nthreads, path, None)

    beds = _run(call, path, tmp)
    return beds[0] if tmp is not None and count == 1 else beds


def _beds(bed):
    """Input beds: a path (every frame), a Frame, or a list of Frames."""
    if isinstance(bed, Frame):
        return [bed]
    if isinstance(bed, (str, os.PathLike)):
        return read(bed, index=None) or read(bed)  # read() names an empty file
    beds = list(bed)
    if not beds:
        raise GranwaveError("no input beds")
    return beds


def _protocol(bed, sched, out, every, log, checkpoint, checkpoint_every, resume, at, knobs,
              realizations, realization, threads):
    """Run shake or anneal: the schedule sched (a gw_schedule) from the beds."""
    job, keep = _job(**knobs)  # keep: the C strings job points at, alive through the run
    beds = _beds(bed)
    r0, count = _realizations(realizations, realization)
    if len(beds) > 1 and r0 + count > len(beds):
        raise GranwaveError("the input has %d beds but realization %d needs one of its own"
                            % (len(beds), r0 + count - 1))
    if not 0 <= int(every) <= 1 << 40 or not 0 <= int(checkpoint_every) <= 1 << 40:
        raise GranwaveError("every and checkpoint_every must be in [0, 2^40]")
    job.run.sched = sched
    job.run.every, job.run.checkpoint_every = int(every), int(checkpoint_every)
    at = list(at or [])
    if len(at) > lib.GW_MAX_AT:
        raise GranwaveError("at: more than %d values" % lib.GW_MAX_AT)
    job.run.nat = len(at)
    job.run.at[0:len(at)] = [float(a) for a in at]
    _check(lib.gw_schedule_check_at(ffi.addressof(job.run, "sched"), job.run.at, job.run.nat))
    _check(lib.gw_sim_params_check(ffi.addressof(job, "p")))
    frames = ffi.new("gw_frame *[]", [b._f for b in beds])
    job.beds, job.nbeds = frames, len(beds)
    nthreads = _threads(threads)
    checkpoint, resume = [os.fspath(x) if x is not None else None for x in (checkpoint, resume)]
    if resume is not None and checkpoint is None:
        checkpoint = resume  # a resumed run keeps checkpointing where it came from
    if (checkpoint is not None or resume is not None) and count > 1:
        raise GranwaveError("checkpointed ensembles: use `granwave sim` (one realization here)")
    if (checkpoint is not None or resume is not None) and out is None:
        raise GranwaveError("checkpoints need a file output (out=...)")
    path, logpath, tmp = _outputs(out, log)
    for b in beds:
        _check(lib.gw_sim_memory_check(len(b), min(count, nthreads)))

    def call(stop):
        job.run.stop = stop
        if count > 1:
            return _ensemble(job, ffi.addressof(lib, "gw_sim_run_task"), r0, count, nthreads,
                             path, logpath)
        enc = [x.encode() if x is not None else ffi.NULL for x in (logpath, resume, checkpoint)]
        shakes = ffi.new("long long *")
        st = lib.gw_sim_run_single(job, r0, path.encode(), *enc, ffi.NULL, shakes)
        if st == lib.GW_END:  # only through the stop flag: _interruptible raises
            return None
        _check(st)

    return _run(call, path, tmp)


def shake(bed, amplitude, shakes, out=None, every=1, log=None, checkpoint=None,
          checkpoint_every=0, resume=None, delta=0.02, recompression="cooperative",
          mc_rule="reach", mc_reach=0.4, mc_accept=0.2, mc_max_sweeps=100, sweeps=None,
          field=3.0, eps_c=1e-6, eps_lat=0.1, no_wedged=False, max_rounds=10000, rng="mt19937",
          seed=1, realizations=1, realization=None, threads=None, check=False):
    """Shake a bed (a path, a Frame, or one Frame per realization) `shakes` times at constant
    amplitude, as `granwave sim shake`.  Writes out and its log (default: out with .csv;
    log="none" for none; the seconds columns are wall time) and returns a lazy Trajectory
    over out, or without out a list of the Frames.  checkpoint / checkpoint_every / resume
    as on the command line (one realization); realizations run on threads (None or 0: all
    cores)."""
    sched = ffi.new("gw_schedule *")
    _check(lib.gw_schedule_constant(sched, float(amplitude), int(shakes)))
    knobs = dict(delta=delta, recompression=recompression, mc_rule=mc_rule, mc_reach=mc_reach,
                 mc_accept=mc_accept, mc_max_sweeps=mc_max_sweeps, sweeps=sweeps, field=field,
                 eps_c=eps_c, eps_lat=eps_lat, no_wedged=no_wedged, max_rounds=max_rounds,
                 rng=rng, seed=seed, check=check)
    return _protocol(bed, sched[0], out, every, log, checkpoint, checkpoint_every, resume, None,
                     knobs, realizations, realization, threads)


def anneal(bed, ramp=(0.05, 1.0, 0.05, 1.0), step=0.002, at=None, out=None, every=1, log=None,
           checkpoint=None, checkpoint_every=0, resume=None, delta=0.02,
           recompression="cooperative", mc_rule="reach", mc_reach=0.4, mc_accept=0.2,
           mc_max_sweeps=100, sweeps=None, field=3.0, eps_c=1e-6, eps_lat=0.1, no_wedged=False,
           max_rounds=10000, rng="mt19937", seed=1, realizations=1, realization=None,
           threads=None, check=False):
    """Annealed shaking, as `granwave sim anneal`: the amplitude moves linearly through the
    ramp's end points by step per shake (frames carry shake, A, branch, ramp); at lists
    amplitudes at which frames are also written.  Outputs and return value as shake()."""
    ends = [float(a) for a in ramp]
    if len(ends) > lib.GW_MAX_RAMP_ENDS:
        raise GranwaveError("ramp: more than %d values" % lib.GW_MAX_RAMP_ENDS)
    sched = ffi.new("gw_schedule *")
    _check(lib.gw_schedule_ramps(sched, ffi.new("double[]", ends or [0.0]), len(ends), float(step)))
    knobs = dict(delta=delta, recompression=recompression, mc_rule=mc_rule, mc_reach=mc_reach,
                 mc_accept=mc_accept, mc_max_sweeps=mc_max_sweeps, sweeps=sweeps, field=field,
                 eps_c=eps_c, eps_lat=eps_lat, no_wedged=no_wedged, max_rounds=max_rounds,
                 rng=rng, seed=seed, check=check)
    return _protocol(bed, sched[0], out, every, log, checkpoint, checkpoint_every, resume, at,
                     knobs, realizations, realization, threads)
