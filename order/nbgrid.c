/* order/nbgrid.c -- the neighbour grid of the distance bonds: spheres sorted cell by cell
 * (x fastest, then y, then z) with their positions copied in that order, so a query reads
 * a few contiguous runs of memory and consecutive queries in grid order stay in cache. */
#if defined(__linux__) && !defined(_DEFAULT_SOURCE)
#define _DEFAULT_SOURCE /* madvise, for huge pages under big arrays */
#endif
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "nbgrid.h"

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

void gw_nbgrid_free(gw_nbgrid *g)
{
  free(g->cstart);
  free(g->pos);
  free(g->idx);
}

/* column of x along a periodic axis of m cells of size h (the core cell list's rule) */
static int grid_column(double x, double l, double h, int m)
{
  int k = (int)floor((x - l * floor(x / l)) / h);
  return k < 0 ? 0 : (k >= m ? m - 1 : k);
}

/* layer of height z: monotone in z, clamped to the gw_nbgrid */
static int grid_layer(const gw_nbgrid *g, double z)
{
  double k = floor((z - g->z0) / g->hz);
  return k < 0 ? 0 : (k >= g->mz ? g->mz - 1 : (int)k);
}

/* cell of a position */
static size_t grid_cell(const gw_nbgrid *g, const double *p)
{
  int ix = grid_column(p[0], g->box.lx, g->hx, g->mx);
  int iy = grid_column(p[1], g->box.ly, g->hy, g->my);
  return ((size_t)grid_layer(g, p[2]) * (size_t)g->my + (size_t)iy) * (size_t)g->mx +
         (size_t)ix;
}

/* Size the grid for n spheres with cells of about h; at most a few cells per sphere, so
 * a tall sparse frame does not allocate empty layers. */
static void grid_shape(gw_nbgrid *g, const gw_box *box, size_t n, const double *pos, double h)
{
  double zlo = INFINITY, zhi = -INFINITY;
  for (size_t i = 0; i < n; i++) {
    zlo = fmin(zlo, pos[3 * i + 2]);
    zhi = fmax(zhi, pos[3 * i + 2]);
  }
  g->box = *box;
  g->mx = (int)fmax(1.0, fmin(GW_NBGRID_MAXCOL, floor(box->lx / h)));
  g->my = (int)fmax(1.0, fmin(GW_NBGRID_MAXCOL, floor(box->ly / h)));
  g->hx = box->lx / g->mx;
  g->hy = box->ly / g->my;
  g->z0 = n ? zlo : 0.0;
  g->hz = h;
  double per = (double)g->mx * g->my;
  double maxz = fmin(1e8, fmax(1.0, floor((4.0 * (double)n + 64.0) / per)));
  double mz = n ? floor((zhi - zlo) / h) + 1.0 : 1.0;
  if (mz > maxz) {
    mz = maxz;
    g->hz = (zhi - zlo) / mz;
  }
  g->mz = (int)mz;
}

/* Sort the spheres into the grid by counting. */
gw_status gw_nbgrid_build(gw_nbgrid *g, const gw_box *box, size_t n, const double *pos, double h)
{
  memset(g, 0, sizeof *g);
  grid_shape(g, box, n, pos, h);
  size_t cells = (size_t)g->mx * (size_t)g->my * (size_t)g->mz;
  g->cstart = gw_big_alloc((cells + 2) * sizeof *g->cstart);
  g->pos = gw_big_alloc((3 * n + 3) * sizeof *g->pos);
  g->idx = gw_big_alloc((n + 1) * sizeof *g->idx);
  uint32_t *cell = gw_big_alloc((n + 1) * sizeof *cell);
  if (!g->cstart || !g->pos || !g->idx || !cell) {
    free(cell);
    gw_nbgrid_free(g);
    return gw_error(GW_ERR_NOMEM, "out of memory for a grid of %zu spheres", n);
  }
  memset(g->cstart, 0, (cells + 2) * sizeof *g->cstart);
  for (size_t i = 0; i < n; i++) {
    cell[i] = (uint32_t)grid_cell(g, pos + 3 * i);
    g->cstart[cell[i] + 2]++;
  }
  // cstart[c + 1] becomes the fill cursor of cell c, and ends as its end
  for (size_t c = 2; c < cells + 2; c++)
    g->cstart[c] += g->cstart[c - 1];
  for (size_t i = 0; i < n; i++) {
    uint32_t t = g->cstart[cell[i] + 1]++;
    memcpy(g->pos + 3 * t, pos + 3 * i, 3 * sizeof *pos);
    g->idx[t] = (int32_t)i;
  }
  free(cell);
  return GW_OK;
}

/* Minimum-image separation p - q and its square, exactly as the core cell list computes
 * them (so the neighbours, their order and their directions do not change). */
double gw_nbgrid_delta(const gw_box *box, const double q[3], const double p[3], double d[3])
{
  d[2] = p[2] - q[2];
  d[0] = p[0] - q[0];
  d[1] = p[1] - q[1];
  if (fabs(d[0]) > 0.5 * box->lx)
    d[0] -= box->lx * nearbyint(d[0] / box->lx);
  if (fabs(d[1]) > 0.5 * box->ly)
    d[1] -= box->ly * nearbyint(d[1] / box->ly);
  return d[2] * d[2] + d[0] * d[0] + d[1] * d[1];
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
static double layer_gap(const gw_nbgrid *g, double z, int iz)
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
static gw_status scan_run(const gw_nbgrid *g, uint32_t t0, uint32_t t1, const double q[3],
                          double r2max, int32_t self, gw_hits *s)
{
  for (uint32_t t = t0; t < t1; t++) {
    double d[3], r2 = gw_nbgrid_delta(&g->box, q, g->pos + 3 * (size_t)t, d);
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
static gw_status scan_row(const gw_nbgrid *g, const gw_nbspan *sp, size_t row, double g2, double r2cut,
                          const double q[3], double r2max, int32_t self, gw_hits *s)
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
gw_status gw_nbgrid_query(const gw_nbgrid *g, const double q[3], double r, int32_t self, gw_hits *s,
                            gw_nbspan *sp)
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
      size_t row = ((size_t)iz * (size_t)g->my + (size_t)wrap_col(sp->y0 + a, g->my)) *
                   (size_t)g->mx;
      gw_status st = scan_row(g, sp, row, g2, r2cut, q, r2max, self, s);
      if (st != GW_OK)
        return st;
    }
  }
  return GW_OK;
}
