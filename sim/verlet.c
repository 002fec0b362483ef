/* sim/verlet.c -- the Verlet lists of the cooperative rounds.
 *
 * Each MOBILE sphere gets every sphere within r (1 + delta + 2 eps_c + skin), sorted by
 * index.  The sorted order makes the lists canonical: a gather filters a list in list
 * order, so any superset of the true neighbours gives the same neighbours in the same
 * order, and the trajectory no longer depends on how or when the lists were built (the
 * skin, the cell grid, the build method are pure speed knobs).
 *
 * Lists are made for the moving spheres that are awake (sim/dormant.c: a sleeping sphere
 * needs none until it wakes).  Every sphere is filed in cells of side >= r; then, chosen by
 * the share of spheres that need a list:
 *  - a sweep over pairs of cells (each pair of cells once, half the 27-cell stencil), which
 *    halves the distance work and has no per-query setup;
 *  - one 27-cell query per sphere, when few need one (late in a recompression, or a deep
 *    bed with a thin moving top), so the cost follows them.
 * A sphere that wakes between builds gets its list by the same query at the positions of
 * the last build, so it is exactly the list that build would have made.
 *
 * The sweep also skips most of a falling bed.  A sphere is rigid while it has done nothing
 * but fall by exactly delta each round since its list was built (x and y untouched, z
 * lowered by the same subtraction).  Two rigid spheres have kept their separation (to
 * rounding, far inside the slack of eps_c), so a rigid sphere's old list is still right
 * about every rigid sphere and only pairs with a non-rigid member are measured again.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* Cells of side >= r over the bed, refilled by a counting sort at every build; at most
 * gw_grid_budget(n) of them (wider or taller ones where the box or the bed's height would
 * need more), so memory follows the spheres, not the box. */
struct gw_sim_vgrid {
  int mx, my, mz;      /* cells along x, y (periodic) and z */
  double hx, hy, z0, hz;
  double ix, iy, iz;    /* 1 / hx, 1 / hy, 1 / hz: filing multiplies */
  size_t ncell, ccap;  /* cells, and room in start */
  size_t n;            /* spheres filed */
  int *start;          /* ncell + 1: spheres of cell c are slot start[c] .. start[c+1] */
  int *idx;            /* n, sphere of each slot */
  double *p;           /* n x 3, their centres */
  unsigned char *mob;  /* n, their flags: needs a list (MOBILE and awake) */
  unsigned char *fix;  /* n, their rigid flags (the pair needs no new measurement) */
  unsigned char *cmob, *cfree; /* per cell: holds a MOBILE sphere, holds a non-rigid one */
  int *cell;           /* n, scratch: cell of each sphere */
  int *slot;           /* n, the slot of each sphere */
  double r;            /* the list radius of the last build */
};

void gw_sim_verlet_free(struct gw_sim_vgrid *g)
{
  if (g) {
    free(g->start);
    free(g->idx);
    free(g->p);
    free(g->mob);
    free(g->fix);
    free(g->cmob);
    free(g->cfree);
    free(g->cell);
    free(g->slot);
    free(g);
  }
}

/* Room for n spheres and ncell cells. */
static gw_status vgrid_reserve(struct gw_sim_vgrid *g, size_t n, size_t ncell)
{
  if (n > g->n) {
    int *a = realloc(g->idx, n * sizeof *a);
    if (a) g->idx = a;
    double *b = a ? realloc(g->p, 3 * n * sizeof *b) : NULL;
    if (b) g->p = b;
    unsigned char *c = b ? realloc(g->mob, n) : NULL;
    if (c) g->mob = c;
    unsigned char *e = c ? realloc(g->fix, n) : NULL;
    if (e) g->fix = e;
    int *d = e ? realloc(g->cell, n * sizeof *d) : NULL;
    if (d) g->cell = d;
    int *f = d ? realloc(g->slot, n * sizeof *f) : NULL;
    if (!f) {
      return gw_error(GW_ERR_NOMEM, "out of memory for Verlet cells of %zu spheres", n);
    }
    g->slot = f;
    g->n = n;
  }
  if (ncell + 1 > g->ccap) {
    int *s = realloc(g->start, (ncell + 1) * sizeof *s);
    if (s) g->start = s;
    unsigned char *a = s ? realloc(g->cmob, ncell) : NULL;
    if (a) g->cmob = a;
    unsigned char *b = a ? realloc(g->cfree, ncell) : NULL;
    if (!b) {
      return gw_error(GW_ERR_NOMEM, "out of memory for %zu Verlet cells", ncell);
    }
    g->cfree = b;
    g->ccap = ncell + 1;
  }
  return GW_OK;
}

/* Cell index along an axis of m cells of size 1 / inv (clamped: x, y are wrapped already).
 * A centre within rounding of a cell's edge may be filed on either side: the stencil and
 * its gaps hold a margin of 1e-9 (cell_side, query_one's cut), far beyond that. */
static int axis_cell(double x, double inv, int m)
{
  int k = (int)(x * inv);
  return k < 0 ? 0 : (k >= m ? m - 1 : k);
}

/* Side of the sweep's cells: a hair wider than r, so no pair within r skips a cell. */
static double cell_side(double r)
{
  return r * (1 + 1e-9);
}

/* Columns of the sweep's cells: side >= r, and in a box too wide for the spheres' budget
 * wider ones (any cells of side >= r give the same lists). */
static void vgrid_columns(const gw_sim_state *s, double r, int *mx, int *my)
{
  gw_grid_columns(s->box.lx, s->box.ly, cell_side(r), 1e9, gw_grid_budget(s->n), mx, my);
}

/* Layers of side >= r over heights zlo .. zhi: as many as fit, or as many as the budget
 * leaves over per columns, taller then (everything above lands in the top one). */
static int vgrid_layers(double zlo, double zhi, double side, size_t per, size_t budget, double *hz)
{
  double dz = zhi - zlo, mz = dz >= 0 ? floor(dz / side) + 1 : 1;
  double most = fmax(1.0, floor((double)budget / (double)per));
  *hz = side;
  if (!(mz <= most)) {
    mz = most;
    *hz = fmax(side, dz / mz);
  }
  return (int)mz;
}

/* File every sphere into cells of side >= r by a counting sort. */
static gw_status vgrid_fill(struct gw_sim_vgrid *g, const gw_sim_state *s, double r)
{
  double zlo = INFINITY, zhi = -INFINITY;
  for (size_t i = 0; i < s->n; i++) {
    double z = s->pos[3 * i + 2];
    zlo = z < zlo ? z : zlo; /* not fmin: a libm call */
    zhi = z > zhi ? z : zhi;
  }
  double side = cell_side(r);
  vgrid_columns(s, r, &g->mx, &g->my);
  g->hx = s->box.lx / g->mx;
  g->hy = s->box.ly / g->my;
  g->z0 = zlo;
  g->mz = vgrid_layers(zlo, zhi, side, (size_t)g->mx * (size_t)g->my, gw_grid_budget(s->n), &g->hz);
  g->ix = 1 / g->hx;
  g->iy = 1 / g->hy;
  g->iz = 1 / g->hz;
  g->r = r;
  g->ncell = (size_t)g->mx * (size_t)g->my * (size_t)g->mz;
  gw_status st = vgrid_reserve(g, s->n, g->ncell);
  if (st != GW_OK) {
    return st;
  }
  memset(g->start, 0, (g->ncell + 1) * sizeof *g->start);
  memset(g->cmob, 0, g->ncell);
  memset(g->cfree, 0, g->ncell);
  for (size_t i = 0; i < s->n; i++) {
    const double *x = s->pos + 3 * i;
    int c = (axis_cell(x[2] - zlo, g->iz, g->mz) * g->my + axis_cell(x[1], g->iy, g->my)) * g->mx +
            axis_cell(x[0], g->ix, g->mx);
    g->cell[i] = c;
    g->start[c + 1]++;
    g->cmob[c] |= s->mobile[i] & !s->asleep[i];
    g->cfree[c] |= !s->rigid[i];
  }
  for (size_t c = 0; c < g->ncell; c++) {
    g->start[c + 1] += g->start[c];
  }
  for (size_t i = 0; i < s->n; i++) {
    int t = g->start[g->cell[i]]++; /* start[c] runs to the end of cell c ... */
    g->idx[t] = (int)i;
    g->slot[i] = t;
    memcpy(g->p + 3 * t, s->pos + 3 * i, 3 * sizeof *g->p);
    g->mob[t] = s->mobile[i] & !s->asleep[i];
    g->fix[t] = s->rigid[i];
  }
  for (size_t c = g->ncell; c > 0; c--) {
    g->start[c] = g->start[c - 1]; /* ... so shift back by one cell */
  }
  g->start[0] = 0;
  return GW_OK;
}

/* Append j to the list of sphere i (a full list overflows: i will search the cells). */
static void list_add(gw_sim_state *s, int i, int j)
{
  int *n = &s->nvl[i];
  if (*n >= GW_VERLET_CAP) {
    *n = -1;
  } else if (*n >= 0) {
    s->vl[(size_t)i * GW_VERLET_CAP + (size_t)(*n)++] = j;
  }
}

/* All pairs between cell a and cell b (b shifted by sx lx, sy ly); same: a == b. */
static void cell_pairs(const struct gw_sim_vgrid *g, gw_sim_state *s, int a, int b, double sx,
                       double sy, double r2, int same)
{
  for (int u = g->start[a]; u < g->start[a + 1]; u++) {
    const double *x = g->p + 3 * u;
    double qx = x[0] - sx, qy = x[1] - sy, qz = x[2];
    for (int v = same ? u + 1 : g->start[b]; v < g->start[b + 1]; v++) {
      if (!(g->mob[u] | g->mob[v]) || (g->fix[u] & g->fix[v])) {
        continue; /* two that need no list; two rigid ones keep theirs */
      }
      const double *y = g->p + 3 * v;
      double dx = y[0] - qx, dy = y[1] - qy, dz = y[2] - qz;
      if (dx * dx + dy * dy + dz * dz <= r2) {
        if (g->mob[u]) {
          list_add(s, g->idx[u], g->idx[v]);
        }
        if (g->mob[v]) {
          list_add(s, g->idx[v], g->idx[u]);
        }
      }
    }
  }
}

/* The 13 forward offsets of the 27-cell stencil, plus the cell itself, for every cell. */
static void sweep(const struct gw_sim_vgrid *g, gw_sim_state *s, double r)
{
  double r2 = r * r;
  for (int iz = 0; iz < g->mz; iz++) {
    for (int iy = 0; iy < g->my; iy++) {
      for (int ix = 0; ix < g->mx; ix++) {
        int a = (iz * g->my + iy) * g->mx + ix;
        if (g->start[a] == g->start[a + 1]) {
          continue;
        }
        for (int dz = 0; dz <= 1; dz++) {
          int jz = iz + dz;
          for (int dy = -1; dy <= 1 && jz < g->mz; dy++) {
            for (int dx = -1; dx <= 1; dx++) {
              if (dz == 0 && (dy < 0 || (dy == 0 && dx < 0))) {
                continue; /* the backward half: visited from the other cell */
              }
              int jy = iy + dy, jx = ix + dx;
              double sy = jy < 0 ? -s->box.ly : (jy >= g->my ? s->box.ly : 0);
              double sx = jx < 0 ? -s->box.lx : (jx >= g->mx ? s->box.lx : 0);
              jy = jy < 0 ? jy + g->my : (jy >= g->my ? jy - g->my : jy);
              jx = jx < 0 ? jx + g->mx : (jx >= g->mx ? jx - g->mx : jx);
              int b = (jz * g->my + jy) * g->mx + jx;
              if ((g->cmob[a] | g->cmob[b]) && (g->cfree[a] | g->cfree[b])) {
                cell_pairs(g, s, a, b, sx, sy, r2, dx == 0 && dy == 0 && dz == 0);
              }
            }
          }
        }
      }
    }
  }
}

/* Sort a short list of sphere indices (insertion sort: lists hold a few tens). */
static void sort_ints(int *a, int n)
{
  for (int k = 1; k < n; k++) {
    int x = a[k], b = k;
    while (b > 0 && a[b - 1] > x) {
      a[b] = a[b - 1];
      b--;
    }
    a[b] = x;
  }
}

/* Squared gap along one axis between coordinate x and cell k of side h (0 inside it). */
static double cell_gap2(double x, int k, double h)
{
  double lo = k * h, hi = lo + h, g = x < lo ? lo - x : (x > hi ? x - hi : 0);
  return g * g;
}

/* Append to found (n entries so far) the spheres in slots v0 .. v1 - 1 within sqrt(r2) of
 * x, shifted by (sx, sy), except sphere i; -1 if they might not fit in room.  Written
 * without branches on the distances: every entry is stored, the hits are counted. */
static int scan_slots(const struct gw_sim_vgrid *g, const double x[3], int i, int v0, int v1,
                      double sx, double sy, double r2, int *found, int n, int room)
{
  if (n + (v1 - v0) > room) {
    return -1;
  }
  for (int v = v0; v < v1; v++) {
    const double *y = g->p + 3 * v;
    double ex = y[0] + sx - x[0], ey = y[1] + sy - x[1], ez = y[2] - x[2];
    found[n] = g->idx[v];
    n += (ex * ex + ey * ey + ez * ez <= r2) & (g->idx[v] != i);
  }
  return n;
}

/* The list of sphere i from the 27 cells around its slot (positions of the last fill).
 * Cells whose box lies beyond r are skipped (about a quarter: the stencil's corners).  The
 * kept cells of a row that need no periodic shift are consecutive in the fill, so they are
 * scanned as one run of slots.  With fewer than 3 cells along an axis the stencil meets a
 * cell more than once, under other periodic shifts; r < half the box keeps at most one
 * image of a sphere within r. */
static void query_one(const struct gw_sim_vgrid *g, gw_sim_state *s, int i)
{
  enum { ROOM = 1024 };
  int found[ROOM];
  const double *x = g->p + 3 * (size_t)g->slot[i];
  double r2 = g->r * g->r, cut = r2 * (1 + 1e-9); /* a gap is pruned only beyond rounding */
  int cx = axis_cell(x[0], g->ix, g->mx), cy = axis_cell(x[1], g->iy, g->my);
  int cz = axis_cell(x[2] - g->z0, g->iz, g->mz), n = 0;
  double gxlo = cell_gap2(x[0], cx - 1, g->hx), gxhi = cell_gap2(x[0], cx + 1, g->hx);
  for (int jz = cz - 1; jz <= cz + 1 && n >= 0; jz++) {
    if (jz < 0 || jz >= g->mz) {
      continue;
    }
    /* layer 0 reaches down to every centre, mz - 1 up to every centre */
    double gz = jz == cz || (jz < cz && jz == 0) ? 0 : cell_gap2(x[2] - g->z0, jz, g->hz);
    for (int dy = -1; dy <= 1 && n >= 0; dy++) {
      double gyz = gz + (dy ? cell_gap2(x[1], cy + dy, g->hy) : 0);
      if (gyz > cut) {
        continue;
      }
      int jy = cy + dy;
      double sy = jy < 0 ? -s->box.ly : (jy >= g->my ? s->box.ly : 0);
      jy = jy < 0 ? jy + g->my : (jy >= g->my ? jy - g->my : jy);
      const int *row = g->start + (size_t)(jz * g->my + jy) * (size_t)g->mx;
      int dlo = gyz + gxlo <= cut ? -1 : 0, dhi = gyz + gxhi <= cut ? 1 : 0;
      int a = cx + dlo < 0 ? 0 : dlo, b = cx + dhi >= g->mx ? 0 : dhi; /* the unshifted run */
      if (dlo < a) { /* the cell left of column 0: the last one, one box to the left */
        n = scan_slots(g, x, i, row[g->mx - 1], row[g->mx], -s->box.lx, sy, r2, found, n, ROOM);
      }
      if (n >= 0) {
        n = scan_slots(g, x, i, row[cx + a], row[cx + b + 1], 0, sy, r2, found, n, ROOM);
      }
      if (n >= 0 && dhi > b) { /* the cell right of the last column: column 0, shifted */
        n = scan_slots(g, x, i, row[0], row[1], s->box.lx, sy, r2, found, n, ROOM);
      }
    }
  }
  if (n < 0 || n > GW_VERLET_CAP) {
    s->nvl[i] = -1; /* far more than a list holds */
    return;
  }
  memcpy(s->vl + (size_t)i * GW_VERLET_CAP, found, (size_t)n * sizeof *found);
  s->nvl[i] = n;
}

/* Start the lists of a sweep: rigid spheres keep their rigid entries, the rest start empty.
 * Rigid here also needs a list to keep; s->rigid is left as this definition.  A sleeping
 * sphere stays rigid (it only falls) but its list is not made now. */
static void keep_rigid(gw_sim_state *s, int keep)
{
  for (size_t i = 0; i < s->n; i++) {
    s->rigid[i] = (unsigned char)(keep && s->rigid[i] && s->mobile[i] &&
                                  (s->asleep[i] || s->nvl[i] >= 0));
  }
  for (size_t i = 0; i < s->n; i++) {
    if (s->asleep[i]) {
      continue;
    }
    int kept = 0, *l = s->vl + i * GW_VERLET_CAP;
    for (int k = 0; s->rigid[i] && k < s->nvl[i]; k++) {
      if (s->rigid[l[k]]) {
        l[kept++] = l[k];
      }
    }
    s->nvl[i] = kept;
  }
}

/* Sort a sphere's new list and note which build it is from. */
static void finish_list(gw_sim_state *s, size_t i)
{
  if (s->nvl[i] > 0) {
    sort_ints(s->vl + i * GW_VERLET_CAP, s->nvl[i]);
  }
  s->vat[i] = s->vbuild;
}

gw_status gw_sim_verlet_build(gw_sim_state *s, double r, size_t nawake, int keep)
{
  /* at least 3 cells per axis, or the stencil would visit a neighbour cell twice */
  int mx, my;
  vgrid_columns(s, r, &mx, &my);
  int sweepable = mx >= 3 && my >= 3;
  int swept = sweepable && 4 * nawake >= s->n;
  if (!s->vgrid && !(s->vgrid = calloc(1, sizeof *s->vgrid))) {
    return gw_error(GW_ERR_NOMEM, "out of memory for Verlet cells");
  }
  if (swept) {
    keep_rigid(s, keep);
  }
  gw_status st = vgrid_fill(s->vgrid, s, r);
  if (st != GW_OK) {
    return st;
  }
  s->vbuild++;
  if (swept) {
    sweep(s->vgrid, s, r);
  }
  for (size_t i = 0; i < s->n; i++) {
    if (s->mobile[i] && !s->asleep[i]) {
      if (!swept) {
        query_one(s->vgrid, s, (int)i);
      }
      finish_list(s, i);
    }
    s->rigid[i] = s->mobile[i]; /* rigid from now on until it does anything but fall */
  }
  return GW_OK;
}

void gw_sim_verlet_one(gw_sim_state *s, size_t i)
{
  query_one(s->vgrid, s, (int)i);
  finish_list(s, i);
}
