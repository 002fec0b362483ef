/* core/cells.c -- a cell list for boxes periodic in x and y and open in z.
 *
 * Spheres are threaded through doubly linked lists per cell so one sphere can be
 * re-filed in O(1) after a move.  The grid grows upward as spheres rise; anything
 * below z = 0 is filed in the bottom layer, anything above the last layer the list may
 * have in the top one, so queries stay correct there too.  gw_cells_alloc_n bounds the
 * columns and layers by the number of spheres (gw_grid_budget): in a huge sparse box the
 * columns are wider, in a normal one the grid is the dense one.
 *
 * gw_cells_any_closer (the Monte Carlo overlap test) reads a second copy: per cell one
 * 64-byte record of up to GW_SLOTS positions as floats relative to the cell's corner.  A
 * float distance decides every candidate that is clearly nearer or farther than r; the
 * few within rounding of r are measured again in doubles exactly as the lists measure
 * them, so both give the same answer bit for bit.  Cells that overflow or hold a sphere
 * outside the cell's bounds (outside the box, below the base) are marked and scanned
 * through their lists.  The records are made on the first such query after a build or
 * an append and kept up by gw_cells_update.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gw_core.h"

#if defined(__SSE__) && !defined(GW_NO_SSE) /* GW_NO_SSE: the portable loop, for testing */
#include <xmmintrin.h>
#endif

#define GW_SLOTS 4 /* spheres a record holds: one cache line */
enum { GW_SLOT_EMPTY = -1, GW_SLOT_LISTED = -2 };

/* Up to GW_SLOTS spheres of one cell: offsets from the cell's lower corner and indices;
 * empty slots are far away in z, so they never pass a distance test.  idx[0] ==
 * GW_SLOT_LISTED: the cell is scanned through its list instead. */
typedef struct gw_slots {
  float x[GW_SLOTS], y[GW_SLOTS], z[GW_SLOTS];
  int32_t idx[GW_SLOTS];
} gw_slots;
_Static_assert(sizeof(gw_slots) == 64, "one record is one cache line");

#define GW_SLOT_FAR 1e30f /* z of an empty slot: its distance squared overflows to inf */

struct gw_cells {
  gw_box box;
  int mx, my, nz;       /* cells along x, y, z */
  int nzmax;            /* most layers: the top one also holds everything above */
  double hx, hy, hz;    /* cell edges, each >= the requested size */
  double ihx, ihy, ihz; /* their inverses */
  double hmax, rmax;    /* the longest edge; the largest query radius, half the box */
  size_t n;             /* spheres filed */
  size_t cap;           /* allocated spheres */
  const double *pos;    /* n x 3, owned by the caller */
  long *head;           /* mx x my x nz, first sphere of each cell or -1 */
  long *next, *prev;    /* n, neighbours in the cell's list or -1 */
  long *cell;           /* n, the cell each sphere is filed in */
  /* the records of gw_cells_any_closer */
  int slots_ok;      /* 1 while rec and slot mirror pos and the lists */
  int snz;           /* layers with records (every filed sphere lies below) */
  size_t rec_cap;    /* records allocated */
  gw_slots *rec;     /* mx x my x snz */
  signed char *slot; /* cap, each sphere's slot in its cell's record, -1 if listed */
};

size_t gw_grid_budget(size_t n)
{
  const size_t most = (size_t)1 << 30;
  return n > (most - GW_GRID_MIN_CELLS) / 8 ? most : GW_GRID_MIN_CELLS + 8 * n;
}

/* floor(l / h) in [1, cap] (NaN counts as 1) */
static double axis_count(double l, double h, double cap)
{
  double m = floor(l / h);
  return !(m >= 1) ? 1 : (m > cap ? cap : m);
}

void gw_grid_columns(double lx, double ly, double h, double cap, size_t budget, int *mx, int *my)
{
  double fx = axis_count(lx, h, cap), fy = axis_count(ly, h, cap);
  double b = budget < 1 ? 1 : (double)budget;
  if (fx * fy > b) {
    /* both shrunk by s keep the aspect; the thinner axis, at most sqrt(b) then, may end at
     * 1 column, and the other takes what remains of the budget */
    double s = sqrt(fx * fy / b), *thin = fx <= fy ? &fx : &fy, *wide = fx <= fy ? &fy : &fx;
    *thin = fmax(1.0, floor(*thin / s));
    *wide = fmin(*wide, fmax(1.0, floor(b / *thin)));
  }
  *mx = (int)fx;
  *my = (int)fy;
}

/* A cell list of at most budget columns and cells cells in all (SIZE_MAX: no bound). */
static gw_cells *cells_alloc(const gw_box *box, double h, size_t budget, size_t cells)
{
  if (!(box->lx > 0 && box->ly > 0 && h > 0 && isfinite(h))) {
    gw_error(GW_ERR_ARG, "cell list needs a positive box and cell size");
    return NULL;
  }
  gw_cells *c = calloc(1, sizeof *c);
  if (!c) {
    gw_error(GW_ERR_NOMEM, "out of memory for a cell list");
    return NULL;
  }
  c->box = *box;
  gw_grid_columns(box->lx, box->ly, h, 1024.0, budget, &c->mx, &c->my);
  size_t per = (size_t)c->mx * (size_t)c->my, layers = cells / per;
  /* as many layers as the budget leaves, at least 16; a layer index stays below 1e8 + 1 */
  c->nzmax = layers > 100000001 ? 100000001 : (layers < 16 ? 16 : (int)layers);
  c->hx = box->lx / c->mx;
  c->hy = box->ly / c->my;
  c->hz = h;
  c->ihx = 1 / c->hx;
  c->ihy = 1 / c->hy;
  c->ihz = 1 / h;
  c->hmax = fmax(c->hz, fmax(c->hx, c->hy));
  c->rmax = 0.5 * fmin(box->lx, box->ly);
  return c;
}

gw_cells *gw_cells_alloc(const gw_box *box, double h)
{
  return cells_alloc(box, h, SIZE_MAX, SIZE_MAX);
}

gw_cells *gw_cells_alloc_n(const gw_box *box, double h, size_t n)
{
  return cells_alloc(box, h, gw_grid_budget(n), gw_grid_budget(n > SIZE_MAX / 4 ? n : 4 * n));
}

void gw_cells_free(gw_cells *c)
{
  if (!c) {
    return;
  }
  free(c->head);
  free(c->next);
  free(c->prev);
  free(c->cell);
  free(c->rec);
  free(c->slot);
  free(c);
}

static int layer_of(const gw_cells *c, double z)
{
  int f = gw_floor_div_fast(z, c->ihz);
  if (f < 0) {
    double k = floor(z / c->hz);
    f = k < 0 ? 0 : (k >= c->nzmax ? c->nzmax - 1 : (int)k);
  }
  return f >= c->nzmax ? c->nzmax - 1 : f;
}

/* Upper bound of layer iz: the top layer reaches up without end. */
static double layer_top(const gw_cells *c, int iz)
{
  return iz >= c->nzmax - 1 ? INFINITY : (iz + 1) * c->hz;
}

static long cell_of(const gw_cells *c, const double *p, int iz)
{
  int ix = gw_column_of(p[0], c->box.lx, c->hx, c->ihx, c->mx);
  int iy = gw_column_of(p[1], c->box.ly, c->hy, c->ihy, c->my);
  return ((long)iz * c->my + iy) * c->mx + ix;
}

/* make room for layers up to iz; new cells start empty */
static gw_status grow_layers(gw_cells *c, int iz)
{
  if (iz < c->nz) {
    return GW_OK;
  }
  int nz = c->nz ? c->nz : 4;
  while (nz <= iz) {
    nz *= 2;
  }
  nz = nz > c->nzmax ? c->nzmax : nz;
  size_t per = (size_t)c->mx * (size_t)c->my;
  long *h = realloc(c->head, per * (size_t)nz * sizeof *h);
  if (!h) {
    return gw_error(GW_ERR_NOMEM, "out of memory growing a cell list to %d layers", nz);
  }
  for (size_t k = per * (size_t)c->nz; k < per * (size_t)nz; k++) {
    h[k] = -1;
  }
  c->head = h;
  c->nz = nz;
  return GW_OK;
}

static void link(gw_cells *c, size_t i, long cell)
{
  c->cell[i] = cell;
  c->prev[i] = -1;
  c->next[i] = c->head[cell];
  if (c->head[cell] >= 0) {
    c->prev[c->head[cell]] = (long)i;
  }
  c->head[cell] = (long)i;
}

static void unlink_sphere(gw_cells *c, size_t i)
{
  if (c->prev[i] >= 0) {
    c->next[c->prev[i]] = c->next[i];
  } else {
    c->head[c->cell[i]] = c->next[i];
  }
  if (c->next[i] >= 0) {
    c->prev[c->next[i]] = c->prev[i];
  }
}

static gw_status file_sphere(gw_cells *c, size_t i)
{
  const double *p = c->pos + 3 * i;
  if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
    return gw_error(GW_ERR_ARG, "sphere %zu has a non-finite position", i);
  }
  int iz = layer_of(c, p[2]);
  gw_status st = grow_layers(c, iz);
  if (st == GW_OK) {
    link(c, i, cell_of(c, p, iz));
  }
  return st;
}

static gw_status reserve(gw_cells *c, size_t n)
{
  if (n <= c->cap) {
    return GW_OK;
  }
  size_t cap = n < 2 * c->cap ? 2 * c->cap : n;
  long *a = realloc(c->next, cap * sizeof *a);
  if (a)
    c->next = a;
  long *b = a ? realloc(c->prev, cap * sizeof *b) : NULL;
  if (b)
    c->prev = b;
  long *d = b ? realloc(c->cell, cap * sizeof *d) : NULL;
  if (d)
    c->cell = d;
  if (!d) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a cell list of %zu spheres", n);
  }
  c->cap = cap;
  return GW_OK;
}

gw_status gw_cells_build(gw_cells *c, size_t n, const double *pos)
{
  gw_status st = reserve(c, n > 0 ? n : 1);
  if (st != GW_OK) {
    return st;
  }
  size_t cells = (size_t)c->mx * (size_t)c->my * (size_t)c->nz;
  for (size_t k = 0; k < cells; k++) {
    c->head[k] = -1;
  }
  c->pos = pos;
  c->n = 0;
  c->slots_ok = 0;
  return gw_cells_append(c, n, pos);
}

gw_status gw_cells_append(gw_cells *c, size_t n, const double *pos)
{
  if (n < c->n) {
    return gw_error(GW_ERR_ARG, "gw_cells_append: %zu spheres is fewer than the %zu filed", n,
                    c->n);
  }
  gw_status st = reserve(c, n);
  c->pos = pos;
  c->slots_ok = 0; /* remade by the next gw_cells_any_closer */
  for (size_t i = c->n; st == GW_OK && i < n; i++) {
    st = file_sphere(c, i);
    c->n = st == GW_OK ? i + 1 : c->n;
  }
  return st;
}

/* ---- the records of gw_cells_any_closer */

/* Cell number k's lower corner. */
static void cell_corner(const gw_cells *c, long k, double o[3])
{
  long per = (long)c->mx * c->my;
  long iz = k / per, iy = (k % per) / c->mx, ix = k % c->mx;
  o[0] = (double)ix * c->hx;
  o[1] = (double)iy * c->hy;
  o[2] = (double)iz * c->hz;
}

/* Offsets of sphere j from corner o as floats; 0 if some offset is outside the cell by
 * more than rounding could put it (the float bound of the query assumes it is not). */
static int slot_offsets(const gw_cells *c, size_t j, const double o[3], float f[3])
{
  const double *p = c->pos + 3 * j;
  const double h[3] = {c->hx, c->hy, c->hz}, tol = 1e-11;
  for (int k = 0; k < 3; k++) {
    double u = p[k] - o[k];
    if (!(u >= -tol && u <= h[k] + tol)) {
      return 0;
    }
    f[k] = (float)u;
  }
  return 1;
}

static void record_clear(gw_slots *r)
{
  for (int k = 0; k < GW_SLOTS; k++) {
    r->x[k] = r->y[k] = 0;
    r->z[k] = GW_SLOT_FAR;
    r->idx[k] = GW_SLOT_EMPTY;
  }
}

/* Cell k is scanned through its list from now on. */
static void record_list(gw_cells *c, long k)
{
  record_clear(c->rec + k);
  c->rec[k].idx[0] = GW_SLOT_LISTED;
  c->rec[k].z[0] = NAN; /* counts as near in every distance test: the query looks closer */
  for (long j = c->head[k]; j >= 0; j = c->next[j]) {
    c->slot[j] = -1;
  }
}

/* Put sphere j into the record of its cell k (corner o), or list the cell. */
static void record_add(gw_cells *c, long k, size_t j, const double o[3])
{
  gw_slots *r = c->rec + k;
  float f[3];
  int s = 0;
  while (s < GW_SLOTS && r->idx[s] >= 0) {
    s++;
  }
  if (r->idx[0] == GW_SLOT_LISTED || s == GW_SLOTS || !slot_offsets(c, j, o, f)) {
    record_list(c, k);
    return;
  }
  r->x[s] = f[0];
  r->y[s] = f[1];
  r->z[s] = f[2];
  r->idx[s] = (int32_t)j;
  c->slot[j] = (signed char)s;
}

/* Remake the record of cell k from its list (a listed cell may fit again). */
static void record_refill(gw_cells *c, long k)
{
  double o[3];
  cell_corner(c, k, o);
  record_clear(c->rec + k);
  for (long j = c->head[k]; j >= 0 && c->rec[k].idx[0] != GW_SLOT_LISTED; j = c->next[j]) {
    record_add(c, k, (size_t)j, o);
  }
}

/* Take sphere j out of the record of cell k: the last sphere fills its slot. */
static void record_remove(gw_cells *c, long k, size_t j)
{
  gw_slots *r = c->rec + k;
  if (r->idx[0] == GW_SLOT_LISTED) {
    record_refill(c, k);
    return;
  }
  int s = c->slot[j], last = GW_SLOTS - 1;
  while (r->idx[last] < 0) {
    last--;
  }
  r->x[s] = r->x[last];
  r->y[s] = r->y[last];
  r->z[s] = r->z[last];
  r->idx[s] = r->idx[last];
  c->slot[r->idx[s]] = (signed char)s;
  r->x[last] = r->y[last] = 0;
  r->z[last] = GW_SLOT_FAR;
  r->idx[last] = GW_SLOT_EMPTY;
}

/* Records for layers [0, nz) (64-byte aligned, so each is one cache line); new ones empty.
 * Returns 0 when out of memory: the lists then answer alone, so no error is raised. */
static int records_reserve(gw_cells *c, int nz)
{
  size_t per = (size_t)c->mx * (size_t)c->my, need = per * (size_t)nz;
  if (need > c->rec_cap) {
    size_t cap = need < 2 * c->rec_cap ? 2 * c->rec_cap : need;
    gw_slots *r = aligned_alloc(sizeof *r, cap * sizeof *r);
    if (!r) {
      return 0;
    }
    if (c->rec) {
      memcpy(r, c->rec, per * (size_t)c->snz * sizeof *r);
    }
    free(c->rec);
    c->rec = r;
    c->rec_cap = cap;
  }
  for (size_t k = per * (size_t)c->snz; k < need; k++) {
    record_clear(c->rec + k);
  }
  c->snz = nz;
  return 1;
}

/* Make every record from the lists: up to the highest filed layer, and two more so that
 * spheres rising a little do not grow them at once.  Returns 0 if it cannot. */
static int records_build(gw_cells *c)
{
  if (c->n > INT32_MAX) {
    return 0;
  }
  long per = (long)c->mx * c->my, top = 0;
  for (size_t i = 0; i < c->n; i++) {
    top = c->cell[i] / per > top ? c->cell[i] / per : top;
  }
  signed char *sl = realloc(c->slot, (c->cap ? c->cap : 1) * sizeof *sl);
  if (!sl) {
    return 0;
  }
  c->slot = sl;
  c->snz = 0;
  int ok = records_reserve(c, (int)top + 3 > c->nzmax ? c->nzmax : (int)top + 3);
  for (size_t i = 0; ok && i < c->n; i++) {
    double o[3];
    cell_corner(c, c->cell[i], o);
    if (c->rec[c->cell[i]].idx[0] != GW_SLOT_LISTED) {
      record_add(c, c->cell[i], i, o);
    }
  }
  c->slots_ok = ok;
  return ok;
}

/* Keep the records after sphere i moved from cell old to its cell now (in layer iz); out
 * of memory, drop them. */
static gw_status slots_update(gw_cells *c, size_t i, long old, int iz)
{
  long k = c->cell[i], inlayer = k - (long)iz * c->my * c->mx;
  int iy = (int)(inlayer / c->mx), ix = (int)(inlayer - (long)iy * c->mx);
  const double o[3] = {ix * c->hx, iy * c->hy, iz * c->hz}; /* as cell_corner has it */
  int want = iz + 1 > 2 * c->snz ? iz + 1 : 2 * c->snz;
  if (iz >= c->snz && !records_reserve(c, want > c->nzmax ? c->nzmax : want)) {
    c->slots_ok = 0;
    return GW_OK;
  }
  if (k != old) {
    record_remove(c, old, i);
    record_add(c, k, i, o);
    return GW_OK;
  }
  float f[3];
  int s = c->slot[i];
  if (s >= 0 && slot_offsets(c, i, o, f)) {
    c->rec[k].x[s] = f[0];
    c->rec[k].y[s] = f[1];
    c->rec[k].z[s] = f[2];
  } else {
    record_refill(c, k);
  }
  return GW_OK;
}

gw_status gw_cells_update(gw_cells *c, size_t i)
{
  const double *p = c->pos + 3 * i;
  if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
    return gw_error(GW_ERR_ARG, "sphere %zu has a non-finite position", i);
  }
  int iz = layer_of(c, p[2]);
  gw_status st = grow_layers(c, iz);
  if (st != GW_OK) {
    return st;
  }
  long cell = cell_of(c, p, iz), old = c->cell[i];
  if (cell != old) {
    unlink_sphere(c, i);
    link(c, i, cell);
  }
  return c->slots_ok ? slots_update(c, i, old, iz) : GW_OK;
}

/* room for need entries in a neighbour list */
static gw_status nb_reserve(gw_nblist *l, size_t need)
{
  if (need <= l->cap) {
    return GW_OK;
  }
  size_t cap = need < 2 * l->cap ? 2 * l->cap : (need > 32 ? need : 32);
  size_t *a = realloc(l->idx, cap * sizeof *a);
  if (a)
    l->idx = a;
  double *b = a ? realloc(l->d, cap * 3 * sizeof *b) : NULL;
  if (b)
    l->d = b;
  double *e = b ? realloc(l->r2, cap * sizeof *e) : NULL;
  if (e)
    l->r2 = e;
  if (!e) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a neighbour list");
  }
  l->cap = cap;
  return GW_OK;
}

static gw_status push(gw_nblist *l, size_t j, const double d[3], double r2)
{
  gw_status st = nb_reserve(l, l->n + 1);
  if (st != GW_OK) {
    return st;
  }
  l->idx[l->n] = j;
  memcpy(l->d + 3 * l->n, d, 3 * sizeof *d);
  l->r2[l->n] = r2;
  l->n++;
  return GW_OK;
}

/* minimum-image separation b - a, or a value above r2max as soon as one axis rules b out;
 * cheap tests first, since most candidates of a cell search are rejected */
static double near_delta(const gw_box *box, const double a[3], const double b[3], double r2max,
                         double d[3])
{
  d[2] = b[2] - a[2];
  double r2 = d[2] * d[2];
  if (r2 > r2max) {
    return r2;
  }
  d[0] = gw_box_image(b[0] - a[0], box->lx);
  r2 += d[0] * d[0];
  if (r2 > r2max) {
    return r2;
  }
  d[1] = gw_box_image(b[1] - a[1], box->ly);
  return r2 + d[1] * d[1];
}

/* k modulo m in [0, m): a query's columns lie within one box of [0, m), so a compare and
 * an add do (integer division costs more than the distances of a whole cell) */
static int wrap_index(int k, int m)
{
  if (k >= 0 && k < m) {
    return k;
  }
  if (k < 0 && k >= -m) {
    return k + m;
  }
  if (k >= m && k < 2 * m) {
    return k - m;
  }
  return (k % m + m) % m;
}

/* the cells a query covers along one periodic axis: each visited once */
static void axis_span(double x, double r, double hcell, int m, int *lo, int *count)
{
  int a = (int)floor((x - r) / hcell), b = (int)floor((x + r) / hcell);
  if (b - a + 1 >= m) {
    *lo = 0;
    *count = m;
  } else {
    *lo = a;
    *count = b - a + 1;
  }
}

/* Squared gap between x and each covered cell [k h, (k + 1) h) along one axis, so cells
 * wholly beyond the radius (the corners of the covered block) are skipped unvisited.
 * With the whole axis covered (full) the gaps are left 0: no wrap-around arithmetic. */
static void axis_gaps(double x, int lo, int count, double hcell, int full, double *gap)
{
  for (int b = 0; b < count; b++) {
    double g = 0;
    if (!full) {
      double left = (lo + b) * hcell, right = left + hcell;
      g = x < left ? left - x : (x > right ? x - right : 0);
    }
    gap[b] = g * g;
  }
}

/* gaps of the covered layers z0..z1; layer 0 also holds everything below z = 0 */
static void layer_gaps(const gw_cells *c, double z, int z0, int z1, double *gap)
{
  for (int iz = z0; iz <= z1; iz++) {
    double lo = iz == 0 ? -INFINITY : iz * c->hz, hi = layer_top(c, iz);
    double g = z < lo ? lo - z : (z > hi ? z - hi : 0);
    gap[iz - z0] = g * g;
  }
}

/* Scan one cell's list into out. */
static gw_status scan_cell(const gw_cells *c, long j, const double q[3], double r2max, size_t skip,
                           gw_nblist *out)
{
  for (; j >= 0; j = c->next[j]) {
    double d[3];
    double r2 = near_delta(&c->box, q, c->pos + 3 * j, r2max, d);
    if (r2 <= r2max && (size_t)j != skip) {
      gw_status st = push(out, (size_t)j, d, r2);
      if (st != GW_OK) {
        return st;
      }
    }
  }
  return GW_OK;
}

/* What a query covers: columns x0 .. x0 + nxs - 1 (wrapped in xs), squared gaps to the
 * query point per column (gx), the radius and the pruning cut. */
typedef struct span {
  double q[3];         /* query point, wrapped into the box */
  double r2max, r2cut; /* radius squared; gaps above r2cut cannot hold a neighbour */
  int x0, nxs, prune;  /* covered columns; prune 0: gaps not computed (very tall queries) */
  size_t skip;         /* sphere left out */
  int xs[1025];        /* wrapped columns */
  double gx[1025];     /* squared column gaps */
} span;

/* One row of covered cells: those within reach, one by one. */
static gw_status plain_row(const gw_cells *c, const span *sp, long row, double g2, gw_nblist *out)
{
  for (int b = 0; b < sp->nxs; b++) {
    if (sp->prune && g2 + sp->gx[b] > sp->r2cut) {
      continue;
    }
    gw_status st = scan_cell(c, c->head[row + sp->xs[b]], sp->q, sp->r2max, sp->skip, out);
    if (st != GW_OK) {
      return st;
    }
  }
  return GW_OK;
}

/* The covered block of a query: its span in x, the wrapped rows (ys) and their gaps (gy),
 * the layers z0 .. z1 and their gaps (gz). */
typedef struct block {
  span sp;
  int nys, z0, z1;
  int ys[1025];
  double gy[1025], gz[64];
} block;

/* Set up the block a query of radius r around p covers; *any = 0 if it covers no layer. */
static gw_status block_setup(const gw_cells *c, const double p[3], double r, size_t skip, block *bk,
                             int *any)
{
  *any = 0;
  if (!(r >= 0) || r > 0.5 * fmin(c->box.lx, c->box.ly)) {
    return gw_error(GW_ERR_ARG, "neighbour radius %g exceeds half the box (%g x %g)", r, c->box.lx,
                    c->box.ly);
  }
  span *sp = &bk->sp;
  memcpy(sp->q, p, sizeof sp->q);
  gw_box_wrap(&c->box, sp->q);
  int y0;
  axis_span(sp->q[0], r, c->hx, c->mx, &sp->x0, &sp->nxs);
  axis_span(sp->q[1], r, c->hy, c->my, &y0, &bk->nys);
  bk->z0 = layer_of(c, sp->q[2] - r);
  bk->z1 = layer_of(c, sp->q[2] + r);
  bk->z1 = bk->z1 >= c->nz ? c->nz - 1 : bk->z1;
  if (bk->z1 < bk->z0) {
    return GW_OK;
  }
  /* wrap the covered columns once, not per cell: the modulos cost more than the distances */
  for (int b = 0; b < sp->nxs; b++) {
    sp->xs[b] = wrap_index(sp->x0 + b, c->mx);
  }
  for (int a = 0; a < bk->nys; a++) {
    bk->ys[a] = wrap_index(y0 + a, c->my);
  }
  sp->skip = skip;
  sp->r2max = r * r;
  /* a cell is skipped only if its gap exceeds r by more than rounding could account for */
  sp->r2cut = sp->r2max * (1 + 1e-9) + 1e-12;
  sp->prune = bk->z1 - bk->z0 < 64;
  if (sp->prune) {
    axis_gaps(sp->q[0], sp->x0, sp->nxs, c->hx, sp->nxs == c->mx, sp->gx);
    axis_gaps(sp->q[1], y0, bk->nys, c->hy, bk->nys == c->my, bk->gy);
    layer_gaps(c, sp->q[2], bk->z0, bk->z1, bk->gz);
  }
  *any = 1;
  return GW_OK;
}

/* Squared gap of row a of layer iz of the block (0 when not pruning). */
static double row_gap(const block *bk, int iz, int a)
{
  return bk->sp.prune ? bk->gz[iz - bk->z0] + bk->gy[a] : 0;
}

gw_status gw_cells_query(const gw_cells *c, const double p[3], double r, size_t skip,
                         gw_nblist *out)
{
  out->n = 0;
  block bk;
  int any;
  gw_status st = block_setup(c, p, r, skip, &bk, &any);
  for (int iz = bk.z0; any && st == GW_OK && iz <= bk.z1; iz++) {
    for (int a = 0; a < bk.nys && st == GW_OK; a++) {
      double g2 = row_gap(&bk, iz, a);
      if (g2 <= bk.sp.r2cut) {
        st = plain_row(c, &bk.sp, ((long)iz * c->my + bk.ys[a]) * c->mx, g2, out);
      }
    }
  }
  return st;
}

/* Is some sphere of cell list j (other than skip) closer than sqrt(r2) to q? */
static int cell_has_closer(const gw_cells *c, long j, const double q[3], double r2, size_t skip)
{
  for (; j >= 0; j = c->next[j]) {
    double d[3];
    if (near_delta(&c->box, q, c->pos + 3 * j, r2, d) < r2 && (size_t)j != skip) {
      return 1;
    }
  }
  return 0;
}

/* gw_cells_any_closer through the lists alone: the reference the records must agree with. */
static gw_status closer_by_lists(const gw_cells *c, const double p[3], double r, size_t skip,
                                 int *found)
{
  *found = 0;
  block bk;
  int any;
  gw_status st = block_setup(c, p, r, skip, &bk, &any);
  const span *sp = &bk.sp;
  for (int iz = bk.z0; any && iz <= bk.z1; iz++) {
    for (int a = 0; a < bk.nys; a++) {
      double g2 = row_gap(&bk, iz, a);
      if (g2 > sp->r2cut) {
        continue;
      }
      long row = ((long)iz * c->my + bk.ys[a]) * c->mx;
      for (int b = 0; b < sp->nxs; b++) {
        if (!(sp->prune && g2 + sp->gx[b] > sp->r2cut) &&
            cell_has_closer(c, c->head[row + sp->xs[b]], sp->q, sp->r2max, skip)) {
          *found = 1;
          return GW_OK;
        }
      }
    }
  }
  return st;
}

/* ---- gw_cells_any_closer through the records */

enum { GW_SPAN_MAX = 8 }; /* cells per axis the records are scanned for; wider: the lists */

#define GW_PAD 1e-9 /* cells are skipped only beyond r + GW_PAD: rounding can't reach that */

/* floor(t) for |t| < 2^31, without a libm call */
static int floor_int(double t)
{
  int k = (int)t;
  return k - (t < k);
}

/* The covered cells along a periodic axis: wrapped index, squared gap from x, and x
 * relative to the cell's lower corner (of the image the cell has there). */
typedef struct cover {
  int n;                                /* covered cells */
  int w[GW_SPAN_MAX];                   /* their wrapped indices times the axis' stride */
  double g2[GW_SPAN_MAX];               /* squared gaps, 0 at the cell holding x, growing outward */
  _Alignas(16) float q[GW_SPAN_MAX][4]; /* x from each cell's corner, once per SSE lane */
} cover;

/* v in all four lanes */
static void lanes(float v, float out[4])
{
  out[0] = out[1] = out[2] = out[3] = v;
}

static int cover_axis(double x, double r, double h, double ih, int m, int stride, cover *cv)
{
  int a0 = floor_int((x - r - GW_PAD) * ih), a1 = floor_int((x + r + GW_PAD) * ih);
  cv->n = a1 - a0 + 1;
  if (cv->n > GW_SPAN_MAX) {
    return 0;
  }
  for (int b = 0; b < cv->n; b++) {
    double left = (a0 + b) * h, right = left + h;
    double g = x < left ? left - x : (x > right ? x - right : 0);
    cv->g2[b] = g * g;
    cv->w[b] = wrap_index(a0 + b, m) * stride;
    lanes((float)(x - left), cv->q[b]);
  }
  return 1;
}

/* What a query through the records needs. */
typedef struct rquery {
  double q[3];               /* the point, wrapped as gw_box_wrap does */
  double r2, rp2;            /* r^2; cells with squared gaps above rp2 are skipped */
  float lo2;                 /* float distances^2 below lo2 are closer than r, from hi2 on not */
  _Alignas(16) float hi2[4]; /* (in every lane) */
  size_t skip;
  int z0, z1; /* covered layers */
  cover cx, cy;
} rquery;

/* Set up a query; 0 if the records cannot answer it (non-finite or very high points,
 * radii spanning many cells), so the lists must. */
static int rquery_setup(const gw_cells *c, const double p[3], double r, size_t skip, rquery *rq)
{
  if (!(isfinite(p[0]) && isfinite(p[1]) && fabs(p[2]) < 1e8 && r < 1e8)) {
    return 0;
  }
  memcpy(rq->q, p, sizeof rq->q);
  const double lx = c->box.lx, ly = c->box.ly;
  /* inside [0, l (1 - 2^-50)) gw_box_wrap leaves a coordinate as it is: skip its division */
  if (!(p[0] >= 0 && p[0] < lx * (1 - 0x1p-50) && p[1] >= 0 && p[1] < ly * (1 - 0x1p-50))) {
    gw_box_wrap(&c->box, rq->q);
  }
  double z = rq->q[2];
  rq->z0 = floor_int((z - r - GW_PAD) * c->ihz);
  rq->z1 = floor_int((z + r + GW_PAD) * c->ihz);
  /* layer 0 holds everything below z = 0, so a point below the base still covers it, and
   * the top layer everything above */
  rq->z0 = rq->z0 >= c->nzmax ? c->nzmax - 1 : rq->z0;
  rq->z1 = rq->z1 >= c->nzmax ? c->nzmax - 1 : rq->z1;
  rq->z0 = rq->z0 < 0 ? 0 : rq->z0;
  rq->z1 = rq->z1 < 0 ? 0 : (rq->z1 >= c->snz ? c->snz - 1 : rq->z1);
  if (!cover_axis(rq->q[0], r, c->hx, c->ihx, c->mx, 1, &rq->cx) ||
      !cover_axis(rq->q[1], r, c->hy, c->ihy, c->my, c->mx, &rq->cy)) {
    return 0;
  }
  rq->r2 = r * r;
  rq->rp2 = (r + GW_PAD) * (r + GW_PAD);
  /* float offsets (at most a cell) and float arithmetic err by a few 2^-24 (h + r)^2 in
   * the distance squared, the doubles they come from by 2^-52 of the coordinates */
  double hm = c->hmax;
  double band =
      32 * 0x1p-24 * (hm + r) * (hm + r) + 0x1p-44 * (r + 1) * (lx + ly + fabs(z) + r + hm + 1);
  rq->lo2 = (float)(rq->r2 - band);
  lanes((float)(rq->r2 + band), rq->hi2);
  rq->skip = skip;
  return 1;
}

/* The slots of record r nearer than hi2 (in all lanes of hi4) to the point at offsets
 * (qx, qy, qz) from the cell's corner (each in all lanes), or NaN (a listed cell's mark),
 * as a bit mask; d2 gets their
 * float distances squared.  Four lanes of one SSE register where there is one: the
 * same float operations either way. */
static unsigned slots_near(const gw_slots *r, const float qx[4], const float qy[4],
                           const float qz[4], const float hi4[4], float d2[GW_SLOTS])
{
#if defined(__SSE__) && !defined(GW_NO_SSE) && GW_SLOTS == 4
  __m128 dx = _mm_sub_ps(_mm_load_ps(r->x), _mm_load_ps(qx));
  __m128 dy = _mm_sub_ps(_mm_load_ps(r->y), _mm_load_ps(qy));
  __m128 dz = _mm_sub_ps(_mm_load_ps(r->z), _mm_load_ps(qz));
  __m128 s = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
  _mm_storeu_ps(d2, s);
  return (unsigned)_mm_movemask_ps(_mm_cmpnge_ps(s, _mm_load_ps(hi4)));
#else
  unsigned m = 0;
  for (int k = 0; k < GW_SLOTS; k++) {
    float dx = r->x[k] - qx[k], dy = r->y[k] - qy[k], dz = r->z[k] - qz[k];
    d2[k] = dx * dx + dy * dy + dz * dz;
    m |= (unsigned)!(d2[k] >= hi4[k]) << k;
  }
  return m;
#endif
}

/* Is a sphere of cell k (record r, near slots m) other than skip closer than r?  Slots
 * clearly inside by their float distance are; the others are measured as the lists do. */
static int cell_closer(const gw_cells *c, const rquery *rq, long k, unsigned m,
                       const float d2[GW_SLOTS])
{
  const gw_slots *r = c->rec + k;
  if (r->idx[0] == GW_SLOT_LISTED) {
    return cell_has_closer(c, c->head[k], rq->q, rq->r2, rq->skip);
  }
  for (int s = 0; s < GW_SLOTS; s++) {
    size_t j = (size_t)r->idx[s];
    if (!(m >> s & 1) || j == rq->skip) {
      continue;
    }
    double d[3];
    if (d2[s] < rq->lo2 || near_delta(&c->box, rq->q, c->pos + 3 * j, rq->r2, d) < rq->r2) {
      return 1;
    }
  }
  return 0;
}

/* One row of cells (layer iz, covered row a, the point's z offset fz in every lane): the
 * columns within the radius left after the row's squared gap g2, a range because the
 * column gaps only grow away from the point. */
static int row_closer(const gw_cells *c, const rquery *rq, long layer, int a, const float fz[4],
                      double g2)
{
  double rem = rq->rp2 - g2;
  int b0 = 0, b1 = rq->cx.n - 1;
  while (b0 < b1 && rq->cx.g2[b0] > rem) {
    b0++;
  }
  while (b1 > b0 && rq->cx.g2[b1] > rem) {
    b1--;
  }
  long row = layer + rq->cy.w[a];
  for (int b = b0; b <= b1; b++) {
    long k = row + rq->cx.w[b];
    float d2[GW_SLOTS];
    unsigned m = slots_near(c->rec + k, rq->cx.q[b], rq->cy.q[a], fz, rq->hi2, d2);
    if (m && cell_closer(c, rq, k, m, d2)) {
      return 1;
    }
  }
  return 0;
}

/* Layer iz of a query, row by row. */
static int layer_closer(const gw_cells *c, const rquery *rq, int iz)
{
  /* layer 0 also holds everything below z = 0 */
  double z = rq->q[2], lo = iz * c->hz, hi = iz >= c->nzmax - 1 ? INFINITY : lo + c->hz;
  double g = z > hi ? z - hi : (z < lo && iz > 0 ? lo - z : 0);
  _Alignas(16) float fz[4];
  lanes((float)(z - lo), fz);
  long layer = (long)iz * c->my * c->mx;
  for (int a = 0; a < rq->cy.n; a++) {
    double g2 = g * g + rq->cy.g2[a];
    if (g2 <= rq->rp2 && row_closer(c, rq, layer, a, fz, g2)) {
      return 1;
    }
  }
  return 0;
}

static int closer_by_records(const gw_cells *c, const rquery *rq)
{
  for (int iz = rq->z0; iz <= rq->z1; iz++) {
    if (layer_closer(c, rq, iz)) {
      return 1;
    }
  }
  return 0;
}

gw_status gw_cells_any_closer(gw_cells *c, const double p[3], double r, size_t skip, int *found)
{
  *found = 0;
  if (!(r >= 0) || r > c->rmax) {
    return gw_error(GW_ERR_ARG, "neighbour radius %g exceeds half the box (%g x %g)", r, c->box.lx,
                    c->box.ly);
  }
  rquery rq;
  if ((c->slots_ok || records_build(c)) && rquery_setup(c, p, r, skip, &rq)) {
    *found = closer_by_records(c, &rq);
    return GW_OK;
  }
  return closer_by_lists(c, p, r, skip, found);
}

void gw_nblist_free(gw_nblist *l)
{
  free(l->idx);
  free(l->d);
  free(l->r2);
  memset(l, 0, sizeof *l);
}
