/* core/gw_core.h -- granwave core: data model, trajectory formats, errors, random
 * numbers, progress and atomic output, and the neighbourhood module every other library
 * uses: box geometry (minimum images, slab volumes), the dynamic cell list, the static
 * grid, structure-class names and the thread pool.
 *
 * Units: lengths in sphere diameters; the box is periodic in x and y and has a
 * hard base at z = 0 and a free top (README.md, "Conventions and file formats").  Every function that can
 * fail returns a gw_status and leaves a message in gw_error_message(); no
 * function in this library calls exit().
 */
#ifndef GW_CORE_H
#define GW_CORE_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ errors */

typedef enum gw_status {
  GW_OK = 0,          /* success */
  GW_END = 1,         /* no more frames: a normal end, not an error */
  GW_ERR_IO = -1,     /* a file could not be opened, read or written */
  GW_ERR_FORMAT = -2, /* input is malformed; the message names file and line */
  GW_ERR_NOMEM = -3,  /* an allocation failed */
  GW_ERR_ARG = -4,    /* an argument is out of its domain */
  GW_ERR_RANGE = -5,  /* a request matches nothing (no frame near A, say) */
  GW_ERR_NUMERIC = -6 /* a computation failed (no convergence, singular) */
} gw_status;

/* Called on every error with its status and full message. */
typedef void (*gw_error_handler)(gw_status status, const char *msg, void *user);

/* Record an error (printf-style message) for this thread, call the handler, return status. */
gw_status gw_error(gw_status status, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Record an error located at file:line of some input (line 0 omits the line). */
gw_status gw_error_at(gw_status status, const char *file, long line, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Re-issue this thread's current message located at file:line ("file:line: message"). */
gw_status gw_error_prefix(gw_status status, const char *file, long line);

/* Copy src into dst (size bytes) with control bytes, C1 controls and invalid UTF-8 shown
 * as \r, \x1b, ... (every message goes through this: messages quote input, which must not
 * drive a terminal).  Returns the length written. */
size_t gw_error_escape(char *dst, size_t size, const char *src);

/* The message of this thread's most recent error ("" if none). */
const char *gw_error_message(void);

/* Clear this thread's error message. */
void gw_error_clear(void);

/* Install a handler for all threads (NULL restores the default, which does nothing). */
void gw_error_set_handler(gw_error_handler handler, void *user);

/* A short name for a status ("format error", ...). */
const char *gw_status_name(gw_status status);

/* ------------------------------------------------------------ data model */

#define GW_KEY_MAX 64 /* longest key or column name, including the NUL */
#define GW_STR_MAX 32 /* longest per-sphere string value, including the NUL */
#define GW_MAX_COLUMNS 48

/* The simulation box: x in [0, lx), y in [0, ly) periodic; base at z = 0. */
typedef struct gw_box {
  double lx, ly; /* periodic lateral sizes */
  double lz;     /* height of the written Lattice; a viewing height only */
  int pbc[3];    /* periodicity flags as read or to be written (x, y, z) */
} gw_box;

/* Flags saying which typed metadata fields of a frame are set. */
enum {
  GW_META_SHAKE = 1 << 0,
  GW_META_A = 1 << 1,
  GW_META_BRANCH = 1 << 2,
  GW_META_RAMP = 1 << 3,
  GW_META_REALIZATION = 1 << 4,
  GW_META_SEED = 1 << 5
};

/* One key=value pair of a frame header that has no typed field. */
typedef struct gw_kv {
  char key[GW_KEY_MAX];
  char *value; /* owned, NUL-terminated */
} gw_kv;

/* Frame metadata: typed fields for what granwave uses, the rest kept in order. */
typedef struct gw_meta {
  unsigned set;            /* GW_META_* bits of the fields below that are set */
  long long shake;         /* shake count (time) */
  double amplitude;        /* shaking amplitude A */
  char branch[GW_KEY_MAX]; /* "irreversible" or "reversible" */
  char ramp[GW_KEY_MAX];   /* "up" or "down" */
  long long realization;   /* index in an ensemble */
  unsigned long long seed; /* seed of this realization */
  int nextra;              /* number of other pairs */
  int extra_cap;           /* allocated pairs */
  gw_kv *extra;            /* nextra other pairs, in input order */
} gw_meta;

/* Element type of a per-sphere column, as spelled in an extended XYZ Properties. */
typedef enum gw_coltype {
  GW_COL_REAL = 'R',
  GW_COL_INT = 'I',
  GW_COL_STR = 'S',
  GW_COL_BOOL = 'L'
} gw_coltype;

/* A per-sphere column other than positions and ids (species, analysis fields). */
typedef struct gw_column {
  char name[GW_KEY_MAX];
  gw_coltype type;
  int width;          /* components per sphere */
  double *real;       /* cap x width, type R */
  long long *integer; /* cap x width, types I and L (0 or 1) */
  char *str;          /* cap x width x GW_STR_MAX bytes, type S */
} gw_column;

/* One configuration of the bed. */
typedef struct gw_frame {
  size_t n;   /* number of spheres */
  size_t cap; /* allocated spheres */
  gw_box box;
  double *pos;   /* n x 3, sphere centres */
  long long *id; /* n, sphere ids */
  gw_meta meta;
  int ncol;                      /* number of extra columns */
  gw_column col[GW_MAX_COLUMNS]; /* extra columns, in file order */
} gw_frame;

/* Allocate an empty frame (n = 0). Returns NULL on failure. */
gw_frame *gw_frame_alloc(void);

/* Free a frame and everything it owns. NULL is allowed. */
void gw_frame_free(gw_frame *f);

/* Make room for n spheres in every array, keeping the first f->n. */
gw_status gw_frame_reserve(gw_frame *f, size_t n);

/* Set the sphere count, reserving as needed; ids default to 0..n-1 for new spheres. */
gw_status gw_frame_resize(gw_frame *f, size_t n);

/* Deep-copy src into dst (dst keeps its allocations where it can). */
gw_status gw_frame_copy(gw_frame *dst, const gw_frame *src);

/* Remove all spheres, columns and metadata, keeping allocations. */
void gw_frame_clear(gw_frame *f);

/* Add a column (data zeroed) and return its index, or a negative status. */
int gw_frame_add_column(gw_frame *f, const char *name, gw_coltype type, int width);

/* Index of the column with this name, or -1. */
int gw_frame_find_column(const gw_frame *f, const char *name);

/* Remove the column at index k. */
void gw_frame_remove_column(gw_frame *f, int k);

/* Pointer to string component c of sphere i in string column k. */
char *gw_column_str(gw_column *col, size_t i, int c);

/* Set (or replace) an untyped metadata pair. */
gw_status gw_meta_set(gw_meta *m, const char *key, const char *value);

/* Value of an untyped metadata pair, or NULL. */
const char *gw_meta_get(const gw_meta *m, const char *key);

/* Release a metadata block's pairs and reset it. */
void gw_meta_clear(gw_meta *m);

/* ------------------------------------------------ box geometry and constants */

/* pi; strict C11 does not promise M_PI */
#define GW_PI 3.14159265358979323846

/* Wrap x and y of point p into [0, lx) x [0, ly). */
void gw_box_wrap(const gw_box *box, double p[3]);

/* Minimum-image separation b - a into d; returns |d|^2. */
double gw_box_delta(const gw_box *box, const double a[3], const double b[3], double d[3]);

/* The minimum image of a separation d along a periodic axis of length l: d where
 * |d| <= l / 2, else d - l nearbyint(d / l).  The cell lists and the static grid measure
 * with it (and sum z^2 + x^2 + y^2 in that order). */
static inline double gw_box_image(double d, double l)
{
  return fabs(d) > 0.5 * l ? d - l * nearbyint(d / l) : d;
}

/* The same for |d| < 1.5 l by two selects, which compile without branches (the
 * simulator's form: d - l, d + l or d); h is l / 2. */
static inline double gw_box_near(double d, double l, double h)
{
  d = d > h ? d - l : d;
  return d < -h ? d + l : d;
}

/* F(u) = pi (r^2 u - u^3 / 3), the antiderivative of a sphere's cross-section
 * pi (r^2 - u^2) at height u above its centre, u in [-r, r]. */
static inline double gw_cap_primitive(double u, double r)
{
  return GW_PI * (r * r * u - u * u * u / 3.0);
}

/* Volume of the part between the planes z = a and z = b of a sphere of radius r centred
 * at height zc: a difference of caps, F(u2) - F(u1). */
double gw_slab_volume(double zc, double r, double a, double b);

/* Packing fraction between z = a < b of n spheres of radius r at pos (n x 3) in a box of
 * lateral area lx ly: their slab volumes summed in index order over lx ly (b - a). */
double gw_slab_phi(const double *pos, size_t n, double lx, double ly, double r, double a, double b);

/* Mean centre height of n spheres at pos (n x 3), summed in index order; 0 for none. */
double gw_mean_height(const double *pos, size_t n);

/* ---- structure classes (the order library's gw_class; names used by every module) */

#define GW_CLASS_COUNT 5

/* Name of class k: "disordered", "fcc", "hcp", "bcc", "ico"; "unknown" out of range. */
const char *gw_class_label(int k);

/* ----------------------------------------------------------- trajectories */

typedef enum gw_format {
  GW_FORMAT_AUTO = 0,
  GW_FORMAT_XYZ,   /* extended XYZ */
  GW_FORMAT_LAMMPS /* LAMMPS text dump */
} gw_format;

/* Options for opening a trajectory for reading. */
typedef struct gw_read_opts {
  gw_format format; /* GW_FORMAT_AUTO detects from the first line */
  double diameter;  /* LAMMPS: sphere diameter in file units; 0 = from a column, else 1 */
} gw_read_opts;

typedef struct gw_reader gw_reader;

/* Default read options (auto format, diameter from the file). */
gw_read_opts gw_read_opts_default(void);

/* Open a trajectory for streaming; "-" reads standard input. */
gw_status gw_reader_open(const char *path, const gw_read_opts *opts, gw_reader **out);

/* Read the next frame into f; GW_END when the file is exhausted. */
gw_status gw_reader_next(gw_reader *r, gw_frame *f);

/* Skip the next frame, parsing only its header into f's box and meta (f->n is set to 0). */
gw_status gw_reader_skip(gw_reader *r, gw_frame *f);

/* Format of an open reader (after detection). */
gw_format gw_reader_format(const gw_reader *r);

/* Index of the frame the next call will return (0-based). */
long gw_reader_index(const gw_reader *r);

/* Close a reader. NULL is allowed. */
void gw_reader_close(gw_reader *r);

/* Name of a format ("extxyz", "lammps-dump"). */
const char *gw_format_name(gw_format fmt);

/* Write one frame as extended XYZ (positions with 17 significant digits). */
gw_status gw_xyz_write(FILE *fp, const gw_frame *f);

/* ------------------------------------------------------- atomic output */

/* A file written under a temporary name beside its target and renamed on commit. */
typedef struct gw_afile {
  FILE *fp;   /* write here */
  char *path; /* final name */
  char *tmp;  /* temporary name, NULL for standard output */
  int keep;   /* part mode: a failed or aborted file keeps its part (a checkpoint needs it) */
} gw_afile;

/* Open path for writing through a temporary file; "-" writes standard output, and an existing
 * non-regular file (/dev/null, a FIFO) is written in place. */
gw_status gw_afile_open(const char *path, gw_afile *af);

/* Flush, close and rename into place; on failure the temporary is removed. */
gw_status gw_afile_commit(gw_afile *af);

/* Close and remove the temporary; the target is left untouched. */
void gw_afile_abort(gw_afile *af);

/* True if path exists and is not a regular file (a device or FIFO; "-" is not). */
int gw_path_is_special(const char *path);

/* True if paths a and b name one file (same device and inode; for files not yet made, the
 * same folder and name).  "-" is the same only as "-"; devices such as /dev/null never are. */
int gw_path_same(const char *a, const char *b);

/* Commit when ok, else abort (returning GW_OK): the one call at the end of a command. */
gw_status gw_afile_finish(gw_afile *af, int ok);

/* Part mode, for outputs a checkpoint can resume: write PATH.part, a fixed name beside PATH,
 * fresh when resume_bytes < 0, else reopened and cut back to resume_bytes (its checkpointed
 * length; a missing part is GW_ERR_ARG).  Commit renames it to PATH; with keep, abort and a
 * failed commit leave the part for a resume.  "-" and special files are written in place. */
gw_status gw_afile_open_part(const char *path, long resume_bytes, int keep, gw_afile *af);

/* Flush and close a part, leaving it under its part name (to be joined or resumed); a write
 * error is reported.  The part survives either way. */
gw_status gw_afile_keep(gw_afile *af);

/* -------------------------------------------------------- frame selection */

/* Which frames to take from a trajectory; empty parts select nothing of their kind. */
typedef struct gw_select {
  int by_index;            /* use start:stop:step */
  long start, stop, step;  /* stop < 0 means to the end */
  int nshake;              /* shakes to take exactly */
  long long *shakes;       /* nshake values */
  int namp;                /* amplitudes to match (nearest frame) */
  double *amps;            /* namp values */
  char branch[GW_KEY_MAX]; /* required branch for amplitude matches ("" any) */
  char ramp[GW_KEY_MAX];   /* required ramp for amplitude matches ("" any) */
  double tol;              /* largest accepted |A - A_frame| */
} gw_select;

/* An empty selection (every frame), tolerance 1e-6. */
void gw_select_init(gw_select *s);

/* Release a selection's lists. */
void gw_select_free(gw_select *s);

/* Parse "START:STOP[:STEP]", "I" or "START:" into the index range. */
gw_status gw_select_parse_range(gw_select *s, const char *text);

/* A comma list of finite numbers into a new array *out (free it) of *n >= 1 entries; an
 * empty item ("1,,2", a trailing comma) or a bad number is GW_ERR_ARG naming it. */
gw_status gw_parse_doubles(const char *text, double **out, int *n);

/* Parse a comma list of shakes. */
gw_status gw_select_parse_shakes(gw_select *s, const char *text);

/* Parse a comma list of amplitudes. */
gw_status gw_select_parse_amps(gw_select *s, const char *text);

/* True when s selects every frame. */
int gw_select_is_all(const gw_select *s);

/* Resolve s against a trajectory file: sorted, unique frame indices into *idx. */
gw_status gw_select_resolve(const gw_select *s, const char *path, const gw_read_opts *opts,
                            long **idx, long *nidx);

/* Resolve ns selections against one trajectory in one pass over its headers: sel[k]'s
 * indices into idx[k] (nidx[k] of them); on an error *bad is the failing selection (-1:
 * the file) and no list is left allocated. */
gw_status gw_select_resolve_many(const gw_select *const *sel, int ns, const char *path,
                                 const gw_read_opts *opts, long **idx, long *nidx, int *bad);

/* ------------------------------------------------------------- cell lists */

typedef struct gw_cells gw_cells;

/* Neighbours found by a query: indices, minimum-image separations and distances squared. */
typedef struct gw_nblist {
  size_t n, cap;
  size_t *idx; /* n */
  double *d;   /* n x 3, neighbour minus query point (minimum image) */
  double *r2;  /* n */
} gw_nblist;

/* A cell list over spheres in box with cells of at least size h (x, y periodic, z open):
 * at most 1024 columns per axis, layers without bound (what the box needs). */
gw_cells *gw_cells_alloc(const gw_box *box, double h);

/* The same for about n spheres, with memory bounded by n whatever the box: at most
 * gw_grid_budget(n) columns (coarser ones in a huge sparse box) and gw_grid_budget(4 n)
 * cells in all; spheres above the top layer are filed in it.  A box whose dense grid fits
 * gets exactly the cells gw_cells_alloc gives. */
gw_cells *gw_cells_alloc_n(const gw_box *box, double h, size_t n);

/* ---- grids bounded by the work (the cell lists of core and sim) */

#define GW_GRID_MIN_CELLS 16384 /* cells a grid may always have (128 x 128 columns) */

/* Most cells a grid over n spheres should have: GW_GRID_MIN_CELLS + 8 n, saturating at
 * 2^30 (so a cell index fits an int).  Dense grids of normal boxes stay below it. */
size_t gw_grid_budget(size_t n);

/* Columns of side >= h over an lx x ly box: floor(l / h) per axis (at least 1, at most
 * cap), and if these are more than budget together, fewer and wider ones: both axes shrink
 * alike (the thinner to 1 column at least) and the wider takes what the budget leaves.
 * In doubles: no box overflows an int. */
void gw_grid_columns(double lx, double ly, double h, double cap, size_t budget, int *mx, int *my);

/* floor(x / h) for 0 <= x < 2^20 h without the division where x * ih (ih = 1 / h) is not
 * within 1e-9 of a whole number: both err by under 3e-10 there, so they round alike;
 * -1 if unsure. */
static inline int gw_floor_div_fast(double x, double ih)
{
  double t = x * ih;
  if (!(x >= 0 && t < 1048576.0)) {
    return -1;
  }
  int k = (int)t;
  double f = t - k;
  return f > 1e-9 && f < 1 - 1e-9 ? k : -1;
}

/* The one filing rule of the grids: x wrapped into [0, l), then its column of m of side
 * hcell (ih = 1 / hcell), clamped: floor((x - l floor(x / l)) / hcell), where
 * x < l (1 - 2^-50) wraps to itself. */
static inline int gw_column_of(double x, double l, double hcell, double ih, int m)
{
  int f = x < l * (1 - 1.0 / 1125899906842624.0) ? gw_floor_div_fast(x, ih) : -1;
  int k = f >= 0 ? f : (int)floor((x - l * floor(x / l)) / hcell);
  return k < 0 ? 0 : (k >= m ? m - 1 : k);
}

/* Free a cell list. NULL is allowed. */
void gw_cells_free(gw_cells *c);

/* Put n spheres (pos is n x 3, kept by pointer, not copied) into the cells. */
gw_status gw_cells_build(gw_cells *c, size_t n, const double *pos);

/* File spheres [filed, n) of pos (which may have moved in memory) after an append. */
gw_status gw_cells_append(gw_cells *c, size_t n, const double *pos);

/* Re-file sphere i after pos[i] changed. */
gw_status gw_cells_update(gw_cells *c, size_t i);

/* All spheres j != skip with minimum-image distance to p at most r (r <= min(lx,ly)/2). */
gw_status gw_cells_query(const gw_cells *c, const double p[3], double r, size_t skip,
                         gw_nblist *out);

/* *found = 1 if some sphere j != skip lies closer than r to p (strictly), else 0; stops at
 * the first such sphere (r <= min(lx,ly)/2).  It reads its own copy of the positions,
 * made at its first call after a build or an append (hence c is not const) and kept by
 * gw_cells_update: every change of pos must be followed by gw_cells_update or a build,
 * and two threads must not query one list at once. */
gw_status gw_cells_any_closer(gw_cells *c, const double p[3], double r, size_t skip, int *found);

/* Free a neighbour list's arrays. */
void gw_nblist_free(gw_nblist *l);

/* ------------------------------------------------------------ static grid */

#define GW_GRID_MAXCOL 1024 /* most cells along x or y, as in the cell list */

/* The spheres sorted cell by cell (x fastest, then y, then z) with their positions copied
 * in that order: a query reads a few contiguous runs of memory, and visiting the spheres
 * in this order keeps consecutive queries on cells already in cache.  Columns as the cell
 * list's (gw_grid_columns, cap GW_GRID_MAXCOL), layers from the lowest centre, and at most
 * gw_grid_budget(n) cells in all (taller layers then).  Zero it before the first build;
 * a build reuses the arrays of the last. */
typedef struct gw_grid {
  gw_box box;
  int mx, my, mz;       /* cells along x, y, z */
  double hx, hy, hz;    /* cell edges */
  double ihx, ihy, ihz; /* their inverses */
  double z0;            /* layer 0 starts here (and holds anything below) */
  size_t n, ncell;      /* spheres and cells */
  uint32_t *cstart;     /* ncell + 1: entries of cell c are cstart[c] .. cstart[c + 1] */
  double *pos;          /* n x 3, the positions in cell order */
  int32_t *idx;         /* n, the sphere of each entry */
  uint32_t *slot;       /* n, the entry of each sphere */
  size_t cap, ccap;     /* room for spheres and cells */
} gw_grid;

/* Neighbours found by one query: all of them, or the keep nearest by (distance, index). */
typedef struct gw_hit {
  double r2;
  int32_t idx; /* sphere */
  uint32_t t;  /* grid entry */
} gw_hit;

typedef struct gw_hits {
  gw_hit *h;
  size_t n, cap; /* held, room */
  size_t keep;   /* 0: keep all, else the nearest keep */
  size_t found;  /* within the radius, kept or not */
} gw_hits;

/* What one query covers along the periodic axes: columns lo .. lo + cnt - 1 (unwrapped)
 * with the squared gap from the query point to each (scratch of gw_grid_query). */
typedef struct gw_gridspan {
  int x0, nx, y0, ny;
  double gx[GW_GRID_MAXCOL + 1], gy[GW_GRID_MAXCOL + 1];
} gw_gridspan;

/* Sort the n spheres at pos into cells of edge at least h. */
gw_status gw_grid_build(gw_grid *g, const gw_box *box, size_t n, const double *pos, double h);

/* Free the grid's arrays (not g itself) and zero it. */
void gw_grid_free(gw_grid *g);

/* The cell (ix, iy, iz) a point is filed in (x and y wrapped into the box first). */
void gw_grid_cell(const gw_grid *g, const double p[3], int c[3]);

/* The spheres within r of q (sphere self left out, -1: none) into s: all, in grid order,
 * or the s->keep nearest by (distance, index).  r <= min(lx, ly) / 2. */
gw_status gw_grid_query(const gw_grid *g, const double q[3], double r, int32_t self, gw_hits *s,
                        gw_gridspan *sp);

/* qsort order of hits: distance, then the lower index. */
int gw_hit_cmp(const void *a, const void *b);

/* Minimum-image separation p - q into d and its square, as the grid and the cell list
 * measure them (z^2 + x^2 + y^2). */
static inline double gw_grid_delta(const gw_box *box, const double q[3], const double p[3],
                                   double d[3])
{
  d[2] = p[2] - q[2];
  d[0] = gw_box_image(p[0] - q[0], box->lx);
  d[1] = gw_box_image(p[1] - q[1], box->ly);
  return d[2] * d[2] + d[0] * d[0] + d[1] * d[1];
}

/* A neighbour cell b of a sweep's cell a: the images of b's spheres shifted by (sx, sy)
 * are neighbours of a's; same: b is a itself, unshifted (pairs u < v only). */
typedef struct gw_cellnb {
  size_t b;
  double sx, sy;
  int same;
} gw_cellnb;

/* Called for each non-empty cell a with its nnb non-empty forward neighbours nb. */
typedef void (*gw_cellpair_fn)(void *ctx, const gw_grid *g, size_t a, const gw_cellnb *nb, int nnb);

/* Every pair of neighbouring cells once (the forward half of the 27-cell stencil, cells
 * in grid order): with cells of edge >= r and r < min(lx, ly) / 2 every pair of spheres
 * within r is met exactly once, under the one shift that brings it within r -- also with
 * fewer than 3 cells along an axis, where one cell is met under several shifts. */
void gw_grid_sweep(const gw_grid *g, gw_cellpair_fn fn, void *ctx);

/* Room for size bytes, in transparent huge pages for large arrays where Linux offers
 * them; freed with free(). */
void *gw_big_alloc(size_t size);

/* ----------------------------------------------------------- threads */

/* Online processor cores (at least 1). */
int gw_core_count(void);

/* Work item item of a pool run, on worker thread worker (0 .. nthreads - 1). */
typedef void (*gw_pool_fn)(void *ctx, size_t item, int worker);

/* Run fn on items 0 .. nitems - 1, each exactly once, on up to nthreads threads (the
 * caller is worker 0) taking the next item from a shared counter; returns when all are
 * done.  Threads that cannot be started leave their work to the others. */
void gw_pool_run(int nthreads, size_t nitems, gw_pool_fn fn, void *ctx);

/* -------------------------------------------------------- random numbers */

typedef struct gw_rng gw_rng;

/* A generator of GSL type name ("mt19937", "ranlxd2", ...; NULL = mt19937) seeded with seed. */
gw_status gw_rng_alloc(const char *name, unsigned long long seed, gw_rng **out);

/* Free a generator. NULL is allowed. */
void gw_rng_free(gw_rng *r);

/* Uniform double in [0, 1). */
double gw_rng_uniform(gw_rng *r);

/* Uniform double in (0, 1). */
double gw_rng_uniform_pos(gw_rng *r);

/* The underlying gsl_rng (as void * so this header needs no GSL). */
void *gw_rng_gsl(gw_rng *r);

/* Name of the generator type. */
const char *gw_rng_name(const gw_rng *r);

/* Seed for realization k derived from a master seed (a 64-bit mix; never 0). */
unsigned long long gw_rng_derive_seed(unsigned long long master, unsigned long long k);

/* Save the exact generator state as one text line ("name hexbytes\n"). */
gw_status gw_rng_save(const gw_rng *r, FILE *fp);

/* Restore a state written by gw_rng_save into r (which must be of the same type). */
gw_status gw_rng_load(gw_rng *r, FILE *fp);

/* -------------------------------------------------------------- progress */

/* A progress line on stderr, shown only when stderr is a terminal and not quiet. */
typedef struct gw_progress {
  const char *label;
  double total; /* units of work expected, 0 if unknown */
  int enabled;
  double t0, last; /* start and last redraw, seconds */
} gw_progress;

/* Start a progress line; quiet or a non-terminal stderr disables it. */
void gw_progress_begin(gw_progress *p, const char *label, double total, int quiet);

/* Report done units of work (redrawn at most ten times a second). */
void gw_progress_update(gw_progress *p, double done);

/* Finish the line. */
void gw_progress_end(gw_progress *p);

/* Monotonic wall-clock seconds. */
double gw_clock(void);

/* ------------------------------------------------------------- numbers */

/* Parse a whole string as a finite double; GW_ERR_FORMAT otherwise. */
gw_status gw_parse_double(const char *s, double *out);

/* Parse a whole string as a long long; GW_ERR_FORMAT otherwise. */
gw_status gw_parse_ll(const char *s, long long *out);

/* strtod(s, end), the same value and end, with fast exact paths for plain decimals of up
 * to 19 significant digits and small exponents (the XYZ columns, the simulator's own). */
double gw_scan_double(const char *s, char **end);

/* Shortest %.{15,16,17}g text that reads back to exactly x; returns buf. */
char *gw_format_double(double x, char *buf, size_t size);

/* Room for any gw_format_g text and its NUL. */
#define GW_FORMAT_G_SIZE 32

/* The text of snprintf(buf, GW_FORMAT_G_SIZE, "%.*g", digits, x) for digits <= 17 (the
 * default rounding mode), its length returned: exact 128-bit integer arithmetic instead
 * of printf's multi-precision path for 10^(digits-23) <= |x| < 10^digits, printf itself
 * for other x (and where the compiler has no 128-bit integers). */
int gw_format_g(double x, int digits, char *buf);

/* The granwave version string. */
const char *gw_version(void);

#ifdef __cplusplus
}
#endif

#endif /* GW_CORE_H */
