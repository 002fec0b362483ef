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

/* Cells of side >= r over the bed: core's static grid, refilled at every build (at most
 * gw_grid_budget(n) cells, so memory follows the spheres, not the box), with the flags
 * the sweep reads beside it. */
struct gw_sim_vgrid {
  gw_grid g;                   /* the spheres in cell order, their centres copied */
  unsigned char *mob;          /* per entry: needs a list (MOBILE and awake) */
  unsigned char *fix;          /* per entry: rigid (the pair needs no new measurement) */
  unsigned char *cmob, *cfree; /* per cell: holds a MOBILE sphere, holds a non-rigid one */
  size_t n, ccap;              /* room for entries and cells */
  double r;                    /* the list radius of the last build */
};

void gw_sim_verlet_free(struct gw_sim_vgrid *g)
{
  if (g) {
    gw_grid_free(&g->g);
    free(g->mob);
    free(g->fix);
    free(g->cmob);
    free(g->cfree);
    free(g);
  }
}

/* Side of the sweep's cells: a hair wider than r, so no pair within r skips a cell. */
static double cell_side(double r)
{
  return r * (1 + 1e-9);
}

/* File every sphere into cells of side >= r (any such cells give the same lists). */
static gw_status vgrid_fill(struct gw_sim_vgrid *v, const gw_sim_state *s, double r)
{
  v->r = r;
  return gw_grid_build(&v->g, &s->box, s->n, s->pos, cell_side(r));
}

/* Two flag arrays grown together to n bytes; 0 on failure (what was grown is kept). */
static int grow_pair(unsigned char **a, unsigned char **b, size_t n)
{
  unsigned char *x = realloc(*a, n);
  if (x)
    *a = x;
  unsigned char *y = x ? realloc(*b, n) : NULL;
  if (y)
    *b = y;
  return y != NULL;
}

/* The flags of the entries and cells, from the state's (after keep_rigid). */
static gw_status vgrid_flags(struct gw_sim_vgrid *v, const gw_sim_state *s)
{
  const gw_grid *g = &v->g;
  if (s->n > v->n) {
    if (!grow_pair(&v->mob, &v->fix, s->n)) {
      return gw_error(GW_ERR_NOMEM, "out of memory for Verlet cells of %zu spheres", s->n);
    }
    v->n = s->n;
  }
  if (g->ncell > v->ccap) {
    if (!grow_pair(&v->cmob, &v->cfree, g->ncell)) {
      return gw_error(GW_ERR_NOMEM, "out of memory for %zu Verlet cells", g->ncell);
    }
    v->ccap = g->ncell;
  }
  for (size_t c = 0; c < g->ncell; c++) {
    unsigned char m = 0, f = 0;
    for (uint32_t t = g->cstart[c]; t < g->cstart[c + 1]; t++) {
      int i = g->idx[t];
      v->mob[t] = s->mobile[i] & !s->asleep[i];
      v->fix[t] = s->rigid[i];
      m |= v->mob[t];
      f |= !v->fix[t];
    }
    v->cmob[c] = m;
    v->cfree[c] = f;
  }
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

typedef struct sweep_ctx {
  const struct gw_sim_vgrid *v;
  gw_sim_state *s;
  double r2;
} sweep_ctx;

/* All pairs between cell a and cell b (b shifted by sx lx, sy ly); same: a == b. */
static void pairs_of(const sweep_ctx *c, const gw_grid *g, size_t a, size_t b, double sx, double sy,
                     int same)
{
  const struct gw_sim_vgrid *v = c->v;
  for (uint32_t u = g->cstart[a]; u < g->cstart[a + 1]; u++) {
    const double *x = g->pos + 3 * u;
    double qx = x[0] - sx, qy = x[1] - sy, qz = x[2];
    for (uint32_t w = same ? u + 1 : g->cstart[b]; w < g->cstart[b + 1]; w++) {
      if (!(v->mob[u] | v->mob[w]) || (v->fix[u] & v->fix[w])) {
        continue; /* two that need no list; two rigid ones keep theirs */
      }
      const double *y = g->pos + 3 * w;
      double dx = y[0] - qx, dy = y[1] - qy, dz = y[2] - qz;
      if (dx * dx + dy * dy + dz * dz <= c->r2) {
        if (v->mob[u]) {
          list_add(c->s, g->idx[u], g->idx[w]);
        }
        if (v->mob[w]) {
          list_add(c->s, g->idx[w], g->idx[u]);
        }
      }
    }
  }
}

/* The pairs of cell a with its forward neighbours that involve a sphere needing a list
 * and a non-rigid one. */
static void cell_pairs(void *ctx, const gw_grid *g, size_t a, const gw_cellnb *nb, int nnb)
{
  const sweep_ctx *c = ctx;
  const struct gw_sim_vgrid *v = c->v;
  for (int k = 0; k < nnb; k++) {
    size_t b = nb[k].b;
    if ((v->cmob[a] | v->cmob[b]) && (v->cfree[a] | v->cfree[b])) {
      pairs_of(c, g, a, b, nb[k].sx, nb[k].sy, nb[k].same);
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
static int scan_slots(const gw_grid *g, const double x[3], int i, int v0, int v1, double sx,
                      double sy, double r2, int *found, int n, int room)
{
  if (n + (v1 - v0) > room) {
    return -1;
  }
  for (int v = v0; v < v1; v++) {
    const double *y = g->pos + 3 * v;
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
static void query_one(const struct gw_sim_vgrid *v, gw_sim_state *s, int i)
{
  enum { ROOM = 1024 };
  int found[ROOM];
  const gw_grid *g = &v->g;
  const double *x = g->pos + 3 * (size_t)g->slot[i];
  double r2 = v->r * v->r, cut = r2 * (1 + 1e-9); /* a gap is pruned only beyond rounding */
  int c[3], n = 0;
  gw_grid_cell(g, x, c);
  int cx = c[0], cy = c[1], cz = c[2];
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
      const uint32_t *row = g->cstart + (size_t)(jz * g->my + jy) * (size_t)g->mx;
      int dlo = gyz + gxlo <= cut ? -1 : 0, dhi = gyz + gxhi <= cut ? 1 : 0;
      int a = cx + dlo < 0 ? 0 : dlo, b = cx + dhi >= g->mx ? 0 : dhi; /* the unshifted run */
      if (dlo < a) { /* the cell left of column 0: the last one, one box to the left */
        n = scan_slots(g, x, i, (int)row[g->mx - 1], (int)row[g->mx], -s->box.lx, sy, r2, found, n,
                       ROOM);
      }
      if (n >= 0) {
        n = scan_slots(g, x, i, (int)row[cx + a], (int)row[cx + b + 1], 0, sy, r2, found, n, ROOM);
      }
      if (n >= 0 && dhi > b) { /* the cell right of the last column: column 0, shifted */
        n = scan_slots(g, x, i, (int)row[0], (int)row[1], s->box.lx, sy, r2, found, n, ROOM);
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
    s->rigid[i] =
        (unsigned char)(keep && s->rigid[i] && s->mobile[i] && (s->asleep[i] || s->nvl[i] >= 0));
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
  if (!s->vgrid && !(s->vgrid = calloc(1, sizeof *s->vgrid))) {
    return gw_error(GW_ERR_NOMEM, "out of memory for Verlet cells");
  }
  gw_status st = vgrid_fill(s->vgrid, s, r);
  if (st != GW_OK) {
    return st;
  }
  /* at least 3 cells per axis: the sweep is right with fewer, but then visits a cell
   * under several shifts, and one query per sphere costs less */
  int swept = s->vgrid->g.mx >= 3 && s->vgrid->g.my >= 3 && 4 * nawake >= s->n;
  if (swept) {
    keep_rigid(s, keep);
  }
  if ((st = vgrid_flags(s->vgrid, s)) != GW_OK) {
    return st;
  }
  s->vbuild++;
  if (swept) {
    sweep_ctx c = {s->vgrid, s, r * r};
    gw_grid_sweep(&s->vgrid->g, cell_pairs, &c);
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
