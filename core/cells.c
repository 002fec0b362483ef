/* core/cells.c -- a cell list for boxes periodic in x and y and open in z.
 *
 * Spheres are threaded through doubly linked lists per cell so one sphere can be
 * re-filed in O(1) after a move.  The grid grows upward as spheres rise; anything
 * below z = 0 is filed in the bottom layer, so queries stay correct there too.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gw_core.h"

struct gw_cells {
  gw_box box;
  int mx, my, nz;     /* cells along x, y, z */
  double hx, hy, hz;  /* cell edges, each >= the requested size */
  size_t n;           /* spheres filed */
  size_t cap;         /* allocated spheres */
  const double *pos;  /* n x 3, owned by the caller */
  long *head;         /* mx x my x nz, first sphere of each cell or -1 */
  long *next, *prev;  /* n, neighbours in the cell's list or -1 */
  long *cell;         /* n, the cell each sphere is filed in */
};

gw_cells *gw_cells_alloc(const gw_box *box, double h)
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
  c->mx = (int)fmax(1.0, fmin(1024.0, floor(box->lx / h)));
  c->my = (int)fmax(1.0, fmin(1024.0, floor(box->ly / h)));
  c->hx = box->lx / c->mx;
  c->hy = box->ly / c->my;
  c->hz = h;
  return c;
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
  free(c);
}

static int layer_of(const gw_cells *c, double z)
{
  double k = floor(z / c->hz);
  return k < 0 ? 0 : (k > 1e8 ? 100000000 : (int)k);
}

static int column_of(double x, double l, double hcell, int m)
{
  int k = (int)floor((x - l * floor(x / l)) / hcell);
  return k < 0 ? 0 : (k >= m ? m - 1 : k);
}

static long cell_of(const gw_cells *c, const double *p, int iz)
{
  int ix = column_of(p[0], c->box.lx, c->hx, c->mx);
  int iy = column_of(p[1], c->box.ly, c->hy, c->my);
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
  if (a) c->next = a;
  long *b = a ? realloc(c->prev, cap * sizeof *b) : NULL;
  if (b) c->prev = b;
  long *d = b ? realloc(c->cell, cap * sizeof *d) : NULL;
  if (d) c->cell = d;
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
  return gw_cells_append(c, n, pos);
}

gw_status gw_cells_append(gw_cells *c, size_t n, const double *pos)
{
  if (n < c->n) {
    return gw_error(GW_ERR_ARG, "gw_cells_append: %zu spheres is fewer than the %zu filed", n, c->n);
  }
  gw_status st = reserve(c, n);
  c->pos = pos;
  for (size_t i = c->n; st == GW_OK && i < n; i++) {
    st = file_sphere(c, i);
    c->n = st == GW_OK ? i + 1 : c->n;
  }
  return st;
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
  long cell = cell_of(c, p, iz);
  if (cell != c->cell[i]) {
    unlink_sphere(c, i);
    link(c, i, cell);
  }
  return GW_OK;
}

/* room for need entries in a neighbour list */
static gw_status nb_reserve(gw_nblist *l, size_t need)
{
  if (need <= l->cap) {
    return GW_OK;
  }
  size_t cap = need < 2 * l->cap ? 2 * l->cap : (need > 32 ? need : 32);
  size_t *a = realloc(l->idx, cap * sizeof *a);
  if (a) l->idx = a;
  double *b = a ? realloc(l->d, cap * 3 * sizeof *b) : NULL;
  if (b) l->d = b;
  double *e = b ? realloc(l->r2, cap * sizeof *e) : NULL;
  if (e) l->r2 = e;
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
  d[0] = b[0] - a[0];
  if (fabs(d[0]) > 0.5 * box->lx) {
    d[0] -= box->lx * nearbyint(d[0] / box->lx);
  }
  r2 += d[0] * d[0];
  if (r2 > r2max) {
    return r2;
  }
  d[1] = b[1] - a[1];
  if (fabs(d[1]) > 0.5 * box->ly) {
    d[1] -= box->ly * nearbyint(d[1] / box->ly);
  }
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
    double lo = iz == 0 ? -INFINITY : iz * c->hz, hi = (iz + 1) * c->hz;
    double g = z < lo ? lo - z : (z > hi ? z - hi : 0);
    gap[iz - z0] = g * g;
  }
}

/* Scan one cell's list into out. */
static gw_status scan_cell(const gw_cells *c, long j, const double q[3], double r2max,
                           size_t skip, gw_nblist *out)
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
  double q[3];          /* query point, wrapped into the box */
  double r2max, r2cut;  /* radius squared; gaps above r2cut cannot hold a neighbour */
  int x0, nxs, prune;   /* covered columns; prune 0: gaps not computed (very tall queries) */
  size_t skip;          /* sphere left out */
  int xs[1025];         /* wrapped columns */
  double gx[1025];      /* squared column gaps */
} span;

/* One row of covered cells: those within reach, one by one. */
static gw_status plain_row(const gw_cells *c, const span *sp, long row, double g2,
                           gw_nblist *out)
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
static gw_status block_setup(const gw_cells *c, const double p[3], double r, size_t skip,
                             block *bk, int *any)
{
  *any = 0;
  if (!(r >= 0) || r > 0.5 * fmin(c->box.lx, c->box.ly)) {
    return gw_error(GW_ERR_ARG, "neighbour radius %g exceeds half the box (%g x %g)", r,
                    c->box.lx, c->box.ly);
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

gw_status gw_cells_any_closer(const gw_cells *c, const double p[3], double r, size_t skip,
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

void gw_nblist_free(gw_nblist *l)
{
  free(l->idx);
  free(l->d);
  free(l->r2);
  memset(l, 0, sizeof *l);
}
