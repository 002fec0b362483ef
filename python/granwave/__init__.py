"""granwave for Python: read and write trajectories, measure beds, with the C libraries of
the `granwave` program underneath (the same code, so the same numbers).

    import granwave
    for frame in granwave.open("run.xyz"):
        print(frame.shake, granwave.bulk(frame)["phi"])
        q = granwave.order(frame, fields="q6,class")     # numpy arrays by field name

Frames hold their arrays in C memory; `Frame.positions` and the columns are numpy views of
it, valid while the frame lives.  Errors raise GranwaveError with the C library's message
(file:line: what is wrong).  Long computations release the GIL.
"""
import threading

import numpy as np

from ._gw import ffi, lib

__all__ = ["GranwaveError", "Frame", "Trajectory", "open", "read", "write_xyz", "profile",
           "bulk", "voronoi", "order", "add_order_fields", "class_names", "render", "write_png",
           "read_png", "version"]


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


def _order_plan(fields, neighbors="12nn", solid_threshold=0.7, solid_bonds=7, halo=2.0,
                top_margin=0.5, face_threshold=1e-8, threads=1):
    """The plan of `granwave analyze order --fields FIELDS` with these options."""
    plan = ffi.new("gw_order_plan *")
    plan.bp = lib.gw_bond_params_default()
    _check(lib.gw_bond_mode_parse(neighbors.encode(), ffi.addressof(plan, "bp")))
    plan.sp = lib.gw_solid_params_default()
    plan.sp.d_c, plan.sp.xi_c = solid_threshold, int(solid_bonds)
    plan.vp = _voronoi_params(halo, top_margin, face_threshold, threads)
    _check(lib.gw_order_plan_add(plan, fields.encode()))
    lib.gw_order_plan_finish(plan, 0)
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
    ("12nn", "cutoff:R", "voronoi", "voronoi-weighted"), solid_threshold, solid_bonds, and
    the Voronoi halo, top_margin, face_threshold, threads.  Returns a dict of arrays."""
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
