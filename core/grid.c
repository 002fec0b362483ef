/* core/grid.c -- the static grid: spheres sorted cell by cell (x fastest, then y, then z)
 * by a counting sort, with their positions copied in that order.
 *
 * Beside the cell list (core/cells.c, which re-files one sphere in O(1) as it moves),
 * this is the grid of a fixed configuration: a query reads a few contiguous runs of
 * memory, consecutive queries in grid order stay in cache, and a sweep over pairs of
 * neighbouring cells meets every close pair once.  Spheres are filed by the cell list's
 * rule (gw_column_of), and the cells are bounded by gw_grid_budget(n) as the cell list's
 * are, so memory follows the spheres, not the box.
 */
#if defined(__linux__) && !defined(_DEFAULT_SOURCE)
#define _DEFAULT_SOURCE /* madvise, for huge pages under big arrays */
#endif
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "gw_core.h"

/* Room for a large array, in transparent huge pages where Linux offers them: the first
 * touch of each 4 KiB page cost 5-20 us on the shared VM measured (more than finding the
 * bonds at 10^6 spheres), of a 2 MiB page about as much.  Freed with free(). */
void *gw_big_alloc(size_t size)
{
#if defined(MADV_HUGEPAGE)
  const size_t huge = (size_t)2 << 20;
  if (size >= 4 * huge) {
    void *p = NULL;
    size_t round = (size + huge - 1) / huge * huge;
    if (posix_memalign(&p, huge, round) != 0)
      return NULL;
    (void)madvise(p, round, MADV_HUGEPAGE); /* advice only: small pages if refused */
    return p;
  }
#endif
  return malloc(size ? size : 1);
}

void gw_grid_free(gw_grid *g)
{
  free(g->cstart);
  free(g->pos);
  free(g->idx);
  free(g->slot);
  memset(g, 0, sizeof *g);
}

/* layer of height z: monotone in z, clamped to the grid */
static inline int grid_layer(const gw_grid *g, double z)
{
  int f = gw_floor_div_fast(z - g->z0, g->ihz);
  if (f < 0) {
    double k = floor((z - g->z0) / g->hz);
    f = k < 0 ? 0 : (k >= g->mz ? g->mz - 1 : (int)k);
  }
  return f >= g->mz ? g->mz - 1 : f;
}

void gw_grid_cell(const gw_grid *g, const double p[3], int c[3])
{
  c[0] = gw_column_of(p[0], g->box.lx, g->hx, g->ihx, g->mx);
  c[1] = gw_column_of(p[1], g->box.ly, g->hy, g->ihy, g->my);
  c[2] = grid_layer(g, p[2]);
}

/* the index of the cell gw_grid_cell gives (inline: a build files every sphere) */
static inline uint32_t cell_index(const gw_grid *g, const double p[3])
{
  int ix = gw_column_of(p[0], g->box.lx, g->hx, g->ihx, g->mx);
  int iy = gw_column_of(p[1], g->box.ly, g->hy, g->ihy, g->my);
  return (uint32_t)(((size_t)grid_layer(g, p[2]) * (size_t)g->my + (size_t)iy) * (size_t)g->mx +
                    (size_t)ix);
}

/* Layers of side >= h over heights zlo .. zhi: as many as fit, or as many as the budget
 * leaves over per columns, taller then (everything above lands in the top one). */
static int grid_layers(double zlo, double zhi, double h, size_t per, size_t budget, double *hz)
{
  double dz = zhi - zlo, mz = dz >= 0 ? floor(dz / h) + 1 : 1;
  double most = fmax(1.0, floor((double)budget / (double)per));
  *hz = h;
  if (!(mz <= most)) {
    mz = most;
    *hz = fmax(h, dz / mz);
  }
  return (int)mz;
}

/* Size the grid for n spheres with cells of edge >= h. */
static void grid_shape(gw_grid *g, const gw_box *box, size_t n, const double *pos, double h)
{
  double zlo = INFINITY, zhi = -INFINITY;
  for (size_t i = 0; i < n; i++) {
    double z = pos[3 * i + 2];
    zlo = z < zlo ? z : zlo; /* not fmin: a libm call */
    zhi = z > zhi ? z : zhi;
  }
  size_t budget = gw_grid_budget(n);
  g->box = *box;
  gw_grid_columns(box->lx, box->ly, h, GW_GRID_MAXCOL, budget, &g->mx, &g->my);
  g->hx = box->lx / g->mx;
  g->hy = box->ly / g->my;
  g->z0 = n ? zlo : 0.0;
  g->mz = grid_layers(zlo, zhi, h, (size_t)g->mx * (size_t)g->my, budget, &g->hz);
  g->ihx = 1 / g->hx;
  g->ihy = 1 / g->hy;
  g->ihz = 1 / g->hz;
  g->n = n;
  g->ncell = (size_t)g->mx * (size_t)g->my * (size_t)g->mz;
}

/* Room for n spheres and the cells of the shape. */
static gw_status grid_reserve(gw_grid *g, size_t n)
{
  if (g->ncell + 2 > g->ccap) {
    free(g->cstart);
    g->ccap = 0;
    if (!(g->cstart = gw_big_alloc((g->ncell + 2) * sizeof *g->cstart)))
      return gw_error(GW_ERR_NOMEM, "out of memory for a grid of %zu cells", g->ncell);
    g->ccap = g->ncell + 2;
  }
  if (n > g->cap || !g->pos) {
    free(g->pos);
    free(g->idx);
    free(g->slot);
    g->cap = 0;
    g->pos = gw_big_alloc((3 * n + 3) * sizeof *g->pos);
    g->idx = gw_big_alloc((n + 1) * sizeof *g->idx);
    g->slot = gw_big_alloc((n + 1) * sizeof *g->slot);
    if (!g->pos || !g->idx || !g->slot)
      return gw_error(GW_ERR_NOMEM, "out of memory for a grid of %zu spheres", n);
    g->cap = n;
  }
  return GW_OK;
}

/* Sort the spheres into the grid by counting (stable: a cell lists its spheres in index
 * order); slot holds each sphere's cell until it gets its entry. */
gw_status gw_grid_build(gw_grid *g, const gw_box *box, size_t n, const double *pos, double h)
{
  if (!(box->lx > 0 && box->ly > 0 && h > 0 && isfinite(h)))
    return gw_error(GW_ERR_ARG, "a grid needs a positive box and cell size");
  if (n >= INT32_MAX)
    return gw_error(GW_ERR_ARG, "a grid holds fewer than 2^31 spheres, not %zu", n);
  grid_shape(g, box, n, pos, h);
  gw_status st = grid_reserve(g, n);
  if (st != GW_OK) {
    gw_grid_free(g);
    return st;
  }
  memset(g->cstart, 0, (g->ncell + 2) * sizeof *g->cstart);
  for (size_t i = 0; i < n; i++) {
    g->slot[i] = cell_index(g, pos + 3 * i);
    g->cstart[g->slot[i] + 2]++;
  }
  // cstart[c + 1] becomes the fill cursor of cell c, and ends as its end
  for (size_t c = 2; c < g->ncell + 2; c++)
    g->cstart[c] += g->cstart[c - 1];
  for (size_t i = 0; i < n; i++) {
    uint32_t t = g->cstart[g->slot[i] + 1]++;
    memcpy(g->pos + 3 * t, pos + 3 * i, 3 * sizeof *pos);
    g->idx[t] = (int32_t)i;
    g->slot[i] = t;
  }
  return GW_OK;
}

/* (r2, idx) before h in the neighbour order (ties in distance go to the lower index) */
static int hit_before(double r2, int32_t idx, const gw_hit *h)
{
  return r2 < h->r2 || (r2 == h->r2 && idx < h->idx);
}

/* Insert into the sorted buffer of the keep nearest: no sort, and at most keep moves. */
static void hits_keep(gw_hits *s, double r2, int32_t idx, uint32_t t)
{
  s->found++;
  if (s->n == s->keep && !hit_before(r2, idx, &s->h[s->n - 1]))
    return;
  size_t a = s->n < s->keep ? s->n++ : s->n - 1;
  for (; a > 0 && hit_before(r2, idx, &s->h[a - 1]); a--)
    s->h[a] = s->h[a - 1];
  s->h[a] = (gw_hit){r2, idx, t};
}

/* Append to an unbounded buffer (cutoff mode). */
static gw_status hits_push(gw_hits *s, double r2, int32_t idx, uint32_t t)
{
  if (s->n == s->cap) {
    size_t cap = s->cap ? 2 * s->cap : 64;
    gw_hit *h = realloc(s->h, cap * sizeof *h);
    if (!h)
      return gw_error(GW_ERR_NOMEM, "out of memory for %zu neighbours", cap);
    s->h = h;
    s->cap = cap;
  }
  s->h[s->n++] = (gw_hit){r2, idx, t};
  s->found++;
  return GW_OK;
}

int gw_hit_cmp(const void *a, const void *b)
{
  const gw_hit *x = a, *y = b;
  return hit_before(x->r2, x->idx, y) ? -1 : (hit_before(y->r2, y->idx, x) ? 1 : 0);
}

/* Columns within r of x along one axis, each once, and their squared gaps (0 when the
 * whole axis is covered); r is widened a little so rounding never loses a column. */
static void span_axis(double x, double r, double h, int m, int *lo, int *cnt, double *gap)
{
  double rr = r * (1.0 + 1e-9) + 1e-12;
  int a = (int)floor((x - rr) / h), b = (int)floor((x + rr) / h);
  int full = b - a + 1 >= m;
  *lo = full ? 0 : a;
  *cnt = full ? m : b - a + 1;
  for (int k = 0; k < *cnt; k++) {
    double left = (*lo + k) * h, right = left + h;
    double g = full ? 0.0 : (x < left ? left - x : (x > right ? x - right : 0.0));
    gap[k] = g * g;
  }
}

/* squared gap from z to layer iz (layer 0 reaches down, the top layer up, without end) */
static double layer_gap(const gw_grid *g, double z, int iz)
{
  double lo = iz == 0 ? -INFINITY : g->z0 + iz * g->hz;
  double hi = iz == g->mz - 1 ? INFINITY : g->z0 + (iz + 1) * g->hz;
  double d = z < lo ? lo - z : (z > hi ? z - hi : 0.0);
  return d * d;
}

/* k modulo m for k within one box of [0, m) */
static int wrap_col(int k, int m)
{
  return k < 0 ? k + m : (k >= m ? k - m : k);
}

/* Scan entries [t0, t1) for neighbours of q within r2max (not self) into s. */
static gw_status scan_run(const gw_grid *g, uint32_t t0, uint32_t t1, const double q[3],
                          double r2max, int32_t self, gw_hits *s)
{
  for (uint32_t t = t0; t < t1; t++) {
    double d[3], r2 = gw_grid_delta(&g->box, q, g->pos + 3 * (size_t)t, d);
    if (r2 > r2max || g->idx[t] == self)
      continue;
    if (s->keep)
      hits_keep(s, r2, g->idx[t], t);
    else if (hits_push(s, r2, g->idx[t], t) != GW_OK)
      return GW_ERR_NOMEM;
  }
  return GW_OK;
}

/* One row of cells (layer iz, wrapped column iy): trim its out-of-reach ends, then scan
 * the rest as one contiguous run, or two where it wraps in x. */
static gw_status scan_row(const gw_grid *g, const gw_gridspan *sp, size_t row, double g2,
                          double r2cut, const double q[3], double r2max, int32_t self, gw_hits *s)
{
  int lo = 0, hi = sp->nx - 1;
  while (lo <= hi && g2 + sp->gx[lo] > r2cut)
    lo++;
  while (hi >= lo && g2 + sp->gx[hi] > r2cut)
    hi--;
  if (lo > hi)
    return GW_OK;
  int start = wrap_col(sp->x0 + lo, g->mx), cnt = hi - lo + 1;
  int first = start + cnt <= g->mx ? cnt : g->mx - start;
  gw_status st = scan_run(g, g->cstart[row + (size_t)start],
                          g->cstart[row + (size_t)start + (size_t)first], q, r2max, self, s);
  if (st == GW_OK && first < cnt)
    st = scan_run(g, g->cstart[row], g->cstart[row + (size_t)(cnt - first)], q, r2max, self, s);
  return st;
}

/* All spheres other than self within r of q (q wrapped into the box), into s (emptied
 * first); cells are skipped only when their gap exceeds r by more than rounding. */
gw_status gw_grid_query(const gw_grid *g, const double q[3], double r, int32_t self, gw_hits *s,
                        gw_gridspan *sp)
{
  s->n = s->found = 0;
  span_axis(q[0], r, g->hx, g->mx, &sp->x0, &sp->nx, sp->gx);
  span_axis(q[1], r, g->hy, g->my, &sp->y0, &sp->ny, sp->gy);
  double rr = r * (1.0 + 1e-9) + 1e-12, r2max = r * r, r2cut = r2max * (1 + 1e-9) + 1e-12;
  int z0 = grid_layer(g, q[2] - rr), z1 = grid_layer(g, q[2] + rr);
  for (int iz = z0; iz <= z1; iz++) {
    double gz = layer_gap(g, q[2], iz);
    for (int a = 0; a < sp->ny; a++) {
      double g2 = gz + sp->gy[a];
      if (g2 > r2cut)
        continue;
      size_t row =
          ((size_t)iz * (size_t)g->my + (size_t)wrap_col(sp->y0 + a, g->my)) * (size_t)g->mx;
      gw_status st = scan_row(g, sp, row, g2, r2cut, q, r2max, self, s);
      if (st != GW_OK)
        return st;
    }
  }
  return GW_OK;
}

/* The 13 forward neighbours of cell (ix, iy, iz) that hold spheres, and the cell itself,
 * into nb; returns how many. */
static int forward_cells(const gw_grid *g, int ix, int iy, int iz, gw_cellnb nb[14])
{
  int n = 0;
  for (int dz = 0; dz <= 1 && iz + dz < g->mz; dz++) {
    for (int dy = -1; dy <= 1; dy++) {
      for (int dx = -1; dx <= 1; dx++) {
        if (dz == 0 && (dy < 0 || (dy == 0 && dx < 0)))
          continue; /* the backward half: visited from the other cell */
        int jy = iy + dy, jx = ix + dx;
        size_t b =
            ((size_t)(iz + dz) * (size_t)g->my + (size_t)wrap_col(jy, g->my)) * (size_t)g->mx +
            (size_t)wrap_col(jx, g->mx);
        if (g->cstart[b] == g->cstart[b + 1])
          continue;
        nb[n].b = b;
        nb[n].sy = jy < 0 ? -g->box.ly : (jy >= g->my ? g->box.ly : 0);
        nb[n].sx = jx < 0 ? -g->box.lx : (jx >= g->mx ? g->box.lx : 0);
        nb[n].same = dx == 0 && dy == 0 && dz == 0;
        n++;
      }
    }
  }
  return n;
}

void gw_grid_sweep(const gw_grid *g, gw_cellpair_fn fn, void *ctx)
{
  gw_cellnb nb[14];
  for (int iz = 0; iz < g->mz; iz++) {
    for (int iy = 0; iy < g->my; iy++) {
      for (int ix = 0; ix < g->mx; ix++) {
        size_t a = ((size_t)iz * (size_t)g->my + (size_t)iy) * (size_t)g->mx + (size_t)ix;
        if (g->cstart[a] != g->cstart[a + 1])
          fn(ctx, g, a, nb, forward_cells(g, ix, iy, iz, nb));
      }
    }
  }
}
