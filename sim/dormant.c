/* sim/dormant.c -- spheres that sleep through the lockstep of a falling bed.
 *
 * Most of a dilated bed falls back in lockstep: every sphere within reach of a sphere fell
 * by exactly delta touching nothing, so its own advance repeats as a pure fall (see
 * in_lockstep in recompress.c).  A sphere in that state may sleep: the rounds skip it and
 * its height is brought up to date, one subtraction of delta per round missed (the same
 * arithmetic as a visit), only when something reads it.  It is woken when it could stop
 * falling purely, which needs a sphere within reach that did not just fall purely:
 *  - a moving sphere whose advance was anything but a pure fall: it looks through its
 *    Verlet list and wakes the sleepers within reach + 2 delta (recompress.c);
 *  - a STABLE sphere, fixed while the bed falls onto it: here, the sleepers wait in
 *    columns of side >= reach, lowest first, and a column's lowest sleepers are woken when
 *    they come within reach (+ delta) of the highest STABLE centre in the 3 x 3 columns
 *    around (the base counts as a STABLE layer at 0.5).  In a box too wide for
 *    gw_grid_budget(n) columns they are wider: a wider column only wakes earlier.
 * Either way the woken sphere is visited and tests its neighbours again, so sleeping only
 * skips advances whose outcome is known; the trajectory is the same bit for bit.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

typedef struct dent {
  double key; /* height + delta * round of its latest fall: constant while it sleeps */
  int j;      /* the sphere */
  int gen;    /* its sleep count when filed (an older entry is stale) */
} dent;

typedef struct dcol {
  dent *a; /* binary min-heap on key */
  int n, cap;
} dcol;

struct gw_sim_dgrid {
  int mx, my;         /* columns along x and y: side >= reach, at most gw_grid_budget(n) */
  gw_box box;         /* the box they cover */
  double hx, hy;      /* their sides */
  double ihx, ihy;    /* and inverses */
  double reach;       /* how far an advance looks */
  double delta;       /* the fall of one round */
  double *hs;         /* per column: highest STABLE centre (0.5: the base) */
  double *top;        /* per column: highest of hs over the 3 x 3 columns around */
  dcol *col;          /* per column: its sleepers */
  int *gen;           /* n: times each sphere fell asleep */
  long long *nosleep; /* n: a round in which the sphere must not fall asleep */
  size_t n, ncol;
};

void gw_sim_dorm_free(struct gw_sim_dgrid *g)
{
  if (g) {
    for (size_t c = 0; g->col && c < g->ncol; c++) {
      free(g->col[c].a);
    }
    free(g->col);
    free(g->hs);
    free(g->top);
    free(g->gen);
    free(g->nosleep);
    free(g);
  }
}

/* the column of a centre, by the grids' filing rule */
static int column_of(const struct gw_sim_dgrid *g, const double *x)
{
  return gw_column_of(x[1], g->box.ly, g->hy, g->ihy, g->my) * g->mx +
         gw_column_of(x[0], g->box.lx, g->hx, g->ihx, g->mx);
}

/* top = highest hs over the 3 x 3 columns around each column (periodic); afterwards
 * gw_sim_dorm_landed keeps it so. */
static void refresh_top(struct gw_sim_dgrid *g)
{
  for (int cy = 0; cy < g->my; cy++) {
    for (int cx = 0; cx < g->mx; cx++) {
      double t = 0.5;
      for (int dy = -1; dy <= 1; dy++) {
        int y = (cy + dy + g->my) % g->my;
        for (int dx = -1; dx <= 1; dx++) {
          int x = (cx + dx + g->mx) % g->mx;
          t = fmax(t, g->hs[y * g->mx + x]);
        }
      }
      g->top[cy * g->mx + cx] = t;
    }
  }
}

/* The columns for n spheres: side >= reach; in a box too wide for the budget, wider ones
 * (a wider column's top is higher, so spheres only sleep less: the bytes do not change). */
static gw_status dgrid_alloc(struct gw_sim_dgrid **out, const gw_box *box, double reach, size_t n)
{
  int mx, my;
  gw_grid_columns(box->lx, box->ly, reach * (1 + 1e-9), 1e9, gw_grid_budget(n), &mx, &my);
  struct gw_sim_dgrid *g = *out;
  if (g && g->mx == mx && g->my == my && g->n == n) {
    return GW_OK;
  }
  gw_sim_dorm_free(g);
  *out = g = calloc(1, sizeof *g);
  size_t nc = (size_t)mx * (size_t)my, m = n ? n : 1;
  if (g) {
    g->mx = mx;
    g->my = my;
    g->n = n;
    g->col = calloc(nc, sizeof *g->col);
    g->ncol = g->col ? nc : 0; /* the free walks only columns that exist */
    g->hs = malloc(nc * sizeof *g->hs);
    g->top = malloc(nc * sizeof *g->top);
    g->gen = calloc(m, sizeof *g->gen);
    g->nosleep = malloc(m * sizeof *g->nosleep);
  }
  if (!g || !g->col || !g->hs || !g->top || !g->gen || !g->nosleep) {
    gw_sim_dorm_free(g);
    *out = NULL;
    return gw_error(GW_ERR_NOMEM, "out of memory for the sleepers of %zu spheres (%zu columns)", n,
                    nc);
  }
  return GW_OK;
}

gw_status gw_sim_dorm_start(gw_sim_state *s, double reach, double delta)
{
  gw_status st = dgrid_alloc(&s->dgrid, &s->box, reach, s->n);
  if (st != GW_OK) {
    return st;
  }
  struct gw_sim_dgrid *g = s->dgrid;
  g->box = s->box;
  g->hx = s->box.lx / g->mx;
  g->hy = s->box.ly / g->my;
  g->ihx = 1 / g->hx;
  g->ihy = 1 / g->hy;
  g->reach = reach;
  g->delta = delta;
  for (size_t c = 0; c < g->ncol; c++) {
    g->col[c].n = 0;
    g->hs[c] = 0.5;
  }
  refresh_top(g);
  for (size_t i = 0; i < s->n; i++) {
    s->asleep[i] = 0;
    g->nosleep[i] = -1;
    if (!s->mobile[i]) {
      gw_sim_dorm_landed(s, i);
    }
  }
  return GW_OK;
}

void gw_sim_dorm_landed(gw_sim_state *s, size_t i)
{
  struct gw_sim_dgrid *g = s->dgrid;
  const double *x = s->pos + 3 * i;
  int c = column_of(g, x), cx = c % g->mx, cy = c / g->mx;
  if (x[2] <= g->hs[c]) {
    return;
  }
  g->hs[c] = x[2];
  for (int dy = -1; dy <= 1; dy++) {
    int y = (cy + dy + g->my) % g->my;
    for (int dx = -1; dx <= 1; dx++) {
      int t = y * g->mx + (cx + dx + g->mx) % g->mx;
      g->top[t] = x[2] > g->top[t] ? x[2] : g->top[t];
    }
  }
}

void gw_sim_dorm_warn(gw_sim_state *s, size_t i, long long round)
{
  s->dgrid->nosleep[i] = round;
}

int gw_sim_dorm_may_sleep(const gw_sim_state *s, size_t i, long long round)
{
  const struct gw_sim_dgrid *g = s->dgrid;
  const double *x = s->pos + 3 * i;
  /* three rounds of fall ahead of the STABLE spheres, or it would be woken at once */
  return g->nosleep[i] != round && x[2] - g->reach > g->top[column_of(g, x)] + 3 * g->delta;
}

static int dent_less(const dent *a, const dent *b)
{
  return a->key < b->key || (a->key == b->key && a->j < b->j);
}

static void sift_down(dent *a, int n, int k)
{
  for (;;) {
    int c = 2 * k + 1;
    if (c >= n) {
      return;
    }
    if (c + 1 < n && dent_less(&a[c + 1], &a[c])) {
      c++;
    }
    if (!dent_less(&a[c], &a[k])) {
      return;
    }
    dent t = a[c];
    a[c] = a[k];
    a[k] = t;
    k = c;
  }
}

gw_status gw_sim_dorm_sleep(gw_sim_state *s, size_t i, long long round)
{
  struct gw_sim_dgrid *g = s->dgrid;
  dcol *c = &g->col[column_of(g, s->pos + 3 * i)];
  if (c->n == c->cap) {
    int cap = c->cap ? 2 * c->cap : 16;
    dent *a = realloc(c->a, (size_t)cap * sizeof *a);
    if (!a) {
      return gw_error(GW_ERR_NOMEM, "out of memory for sleeping spheres");
    }
    c->a = a;
    c->cap = cap;
  }
  dent e = {s->pos[3 * i + 2] + g->delta * (double)round, (int)i, ++g->gen[i]};
  int k = c->n++;
  while (k > 0 && dent_less(&e, &c->a[(k - 1) / 2])) {
    c->a[k] = c->a[(k - 1) / 2];
    k = (k - 1) / 2;
  }
  c->a[k] = e;
  s->asleep[i] = 1;
  return GW_OK;
}

/* Is this entry the sphere's current sleep? */
static int live(const struct gw_sim_dgrid *g, const gw_sim_state *s, const dent *e)
{
  return s->asleep[e->j] && g->gen[e->j] == e->gen;
}

size_t gw_sim_dorm_wake_low(gw_sim_state *s, long long done, int *out)
{
  struct gw_sim_dgrid *g = s->dgrid;
  size_t nw = 0;
  for (size_t ci = 0; ci < g->ncol; ci++) {
    dcol *c = &g->col[ci];
    /* height now ~ key - delta * done; wake with a round to spare */
    double lim = g->top[ci] + g->reach + g->delta + g->delta * (double)done;
    lim += 1e-12 * fabs(lim);
    while (c->n > 0 && (c->a[0].key <= lim || !live(g, s, &c->a[0]))) {
      if (live(g, s, &c->a[0])) {
        s->asleep[c->a[0].j] = 0;
        out[nw++] = c->a[0].j;
      }
      c->a[0] = c->a[--c->n];
      sift_down(c->a, c->n, 0);
    }
  }
  return nw;
}

void gw_sim_dorm_compact(gw_sim_state *s)
{
  struct gw_sim_dgrid *g = s->dgrid;
  for (size_t ci = 0; ci < g->ncol; ci++) {
    dcol *c = &g->col[ci];
    int k = 0;
    for (int a = 0; a < c->n; a++) {
      if (live(g, s, &c->a[a])) {
        c->a[k++] = c->a[a];
      }
    }
    c->n = k;
    for (int a = k / 2 - 1; a >= 0; a--) {
      sift_down(c->a, k, a);
    }
  }
}
