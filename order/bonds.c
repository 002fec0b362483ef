/* order/bonds.c -- neighbour bonds for bond-orientational order: the k nearest, all within
 * a cutoff (both by minimum image, through a cell grid sorted by cells), or the faces of the
 * Voronoi cells, unweighted above the relative face threshold or weighted by area (Mickel
 * et al.).
 *
 * Faces on the base and on the top cut plane are walls, not neighbours, so they never
 * become bonds; the area weights are normalised over the sphere faces only.  Distance
 * bonds are paired with the opposite bond of their neighbour when the two directions are
 * exact negatives (gw_bonds.rev), so q_lm evaluates the spherical harmonics once a pair.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gw_order.h"

gw_bond_params gw_bond_params_default(void)
{
  gw_bond_params p = {.mode = GW_NB_NEAREST, .nnn = 12, .cutoff = 1.4};
  return p;
}

gw_status gw_bond_mode_parse(const char *text, gw_bond_params *par)
{
  long long k;
  size_t len = strlen(text);
  if (!strcmp(text, "voronoi")) {
    par->mode = GW_NB_VORONOI;
  } else if (!strcmp(text, "voronoi-weighted")) {
    par->mode = GW_NB_VORONOI_WEIGHTED;
  } else if (!strncmp(text, "cutoff:", 7)) {
    if (gw_parse_double(text + 7, &par->cutoff) != GW_OK || !(par->cutoff > 0.0))
      return gw_error(GW_ERR_ARG, "neighbour mode '%s': the cutoff must be a positive number",
                      text);
    par->mode = GW_NB_CUTOFF;
  } else if (len > 2 && !strcmp(text + len - 2, "nn")) {
    char digits[32];
    snprintf(digits, sizeof digits, "%.*s", (int)(len - 2), text);
    if (len - 2 >= sizeof digits || gw_parse_ll(digits, &k) != GW_OK || k < 1 || k > 1000)
      return gw_error(GW_ERR_ARG, "neighbour mode '%s': want 1nn .. 1000nn", text);
    par->mode = GW_NB_NEAREST;
    par->nnn = (int)k;
  } else {
    return gw_error(GW_ERR_ARG,
                    "unknown neighbour mode '%s' (want 12nn, cutoff:R, voronoi or "
                    "voronoi-weighted)",
                    text);
  }
  gw_error_clear();
  return GW_OK;
}

const char *gw_bond_mode_name(const gw_bond_params *par, char *buf, size_t size)
{
  switch (par->mode) {
    case GW_NB_NEAREST:
      snprintf(buf, size, "%dnn", par->nnn);
      break;
    case GW_NB_CUTOFF:
      snprintf(buf, size, "cutoff:%g", par->cutoff);
      break;
    case GW_NB_VORONOI:
      snprintf(buf, size, "voronoi");
      break;
    default:
      snprintf(buf, size, "voronoi-weighted");
  }
  return buf;
}

int gw_bond_needs_voronoi(const gw_bond_params *par)
{
  return par->mode == GW_NB_VORONOI || par->mode == GW_NB_VORONOI_WEIGHTED;
}

void gw_bonds_free(gw_bonds *b)
{
  if (!b)
    return;
  free(b->start);
  free(b->nb);
  free(b->dir);
  free(b->w);
  free(b->rev);
  free(b);
}

/* Allocate bonds for n spheres with room for cap bonds. */
static gw_bonds *bonds_alloc(size_t n, size_t cap)
{
  gw_bonds *b = calloc(1, sizeof *b);
  if (!b)
    return NULL;
  b->n = n;
  cap = cap ? cap : 1;
  b->start = gw_big_alloc((n + 1) * sizeof *b->start);
  if (b->start)
    memset(b->start, 0, (n + 1) * sizeof *b->start);
  b->nb = gw_big_alloc(cap * sizeof *b->nb);
  b->dir = gw_big_alloc(3 * cap * sizeof *b->dir);
  b->w = gw_big_alloc(cap * sizeof *b->w);
  if (!b->start || !b->nb || !b->dir || !b->w) {
    gw_bonds_free(b);
    return NULL;
  }
  return b;
}

/* A copy of the first keep elements of size bytes of old in a new big array of cap. */
static void *big_regrow(void *old, size_t keep, size_t cap, size_t size)
{
  void *p = gw_big_alloc(cap * size);
  if (p && keep)
    memcpy(p, old, keep * size);
  if (p)
    free(old);
  return p;
}

/* Grow the bond arrays to hold at least need bonds (the first have bonds kept). */
static gw_status bonds_grow(gw_bonds *b, size_t *cap, size_t need, size_t have)
{
  if (need <= *cap)
    return GW_OK;
  size_t c = *cap * 2 > need ? *cap * 2 : need;
  int32_t *nb = big_regrow(b->nb, have, c, sizeof *nb);
  if (nb)
    b->nb = nb;
  double *dir = nb ? big_regrow(b->dir, 3 * have, 3 * c, sizeof *dir) : NULL;
  if (dir)
    b->dir = dir;
  double *w = dir ? big_regrow(b->w, have, c, sizeof *w) : NULL;
  if (!w)
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu bonds", c);
  b->w = w;
  *cap = c;
  return GW_OK;
}

/* Append bond i -> j along d (not yet unit) with weight w. */
static void bond_push(gw_bonds *b, size_t k, size_t j, const double d[3], double w)
{
  double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  b->nb[k] = (int32_t)j;
  for (int c = 0; c < 3; c++)
    b->dir[3 * k + c] = d[c] / len;
  b->w[k] = w;
}

/* ------------------------------------------------------------ distance bonds */

/* A first search radius for the nnn nearest: 1.2 times the radius holding nnn spheres at
 * the frame's mean density, so one query usually suffices. */
static double nearest_radius(const gw_bond_params *par, const gw_frame *f)
{
  double zlo = INFINITY, zhi = -INFINITY;
  for (size_t i = 0; i < f->n; i++) {
    zlo = fmin(zlo, f->pos[3 * i + 2]);
    zhi = fmax(zhi, f->pos[3 * i + 2]);
  }
  double vol = f->box.lx * f->box.ly * fmax(zhi - zlo + 1.0, 1.0);
  double rho = (double)f->n / vol;
  return fmax(1.0, 1.2 * cbrt(par->nnn / (4.0 / 3.0 * GW_PI * rho)));
}

/* Neighbours of the sphere at grid entry t into s, sorted by (distance, index): all within
 * the cutoff, or the nnn nearest (growing the radius up to half the box, and taking what
 * there is if that holds fewer).  The result depends only on the final radius. */
static gw_status near_one(const gw_bond_params *par, const gw_grid *g, uint32_t t, double r0,
                          double q[3], gw_hits *s, gw_gridspan *sp)
{
  double rmax = 0.5 * fmin(g->box.lx, g->box.ly);
  double r = par->mode == GW_NB_CUTOFF ? par->cutoff : fmin(r0, rmax);
  memcpy(q, g->pos + 3 * (size_t)t, 3 * sizeof *q);
  gw_box_wrap(&g->box, q);
  for (;;) {
    gw_status st = gw_grid_query(g, q, r, g->idx[t], s, sp);
    if (st != GW_OK)
      return st;
    if (par->mode == GW_NB_CUTOFF || s->found >= (size_t)par->nnn || r >= rmax)
      break;
    r = fmin(1.5 * r, rmax);
  }
  if (!s->keep && s->n > 1)
    qsort(s->h, s->n, sizeof *s->h, gw_hit_cmp);
  return GW_OK;
}

/* Neighbour lists in grid order, as grid entries: rows of consecutive entries sit side by
 * side, so pairing them stays in cache, unlike rows in sphere order. */
typedef struct ranked {
  size_t *start; /* n + 1 */
  uint32_t *nb;  /* start[n], grid entries of the neighbours */
  int32_t *rev;  /* start[n], position of the opposite bond in the neighbour's row, or -1 */
  size_t cap;
} ranked;

static void ranked_free(ranked *r)
{
  free(r->start);
  free(r->nb);
  free(r->rev);
}

/* Room for need entries, the first have kept. */
static gw_status ranked_grow(ranked *r, size_t need, size_t have)
{
  if (need <= r->cap)
    return GW_OK;
  size_t c = r->cap * 2 > need ? r->cap * 2 : need;
  uint32_t *nb = big_regrow(r->nb, have, c, sizeof *nb);
  if (nb)
    r->nb = nb;
  int32_t *rev = nb ? big_regrow(r->rev, have, c, sizeof *rev) : NULL;
  if (!rev)
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu neighbours", c);
  r->rev = rev;
  r->cap = c;
  return GW_OK;
}

/* The neighbours of every sphere, visiting them in grid order, into r. */
static gw_status near_fill(const gw_bond_params *par, const gw_grid *g, size_t n, double r0,
                           ranked *r)
{
  gw_hits s = {0};
  size_t nnn = (size_t)par->nnn;
  if (par->mode == GW_NB_NEAREST) {
    s.keep = s.cap = nnn;
    s.h = malloc(nnn * sizeof *s.h);
  }
  gw_gridspan *sp = malloc(sizeof *sp);
  gw_status st = sp && (s.h || par->mode == GW_NB_CUTOFF)
                     ? GW_OK
                     : gw_error(GW_ERR_NOMEM, "out of memory for neighbour searches");
  r->start[0] = 0;
  for (size_t t = 0; st == GW_OK && t < n; t++) {
    double q[3];
    st = near_one(par, g, (uint32_t)t, r0, q, &s, sp);
    if (st == GW_OK)
      st = ranked_grow(r, r->start[t] + s.n, r->start[t]);
    for (size_t a = 0; st == GW_OK && a < s.n; a++) {
      r->nb[r->start[t] + a] = s.h[a].t;
      r->rev[r->start[t] + a] = -1;
    }
    r->start[t + 1] = r->start[t] + s.n;
  }
  free(s.h);
  free(sp);
  return st;
}

/* Pair each bond with the opposite one in its neighbour's row.  Both directions are then
 * exact negatives when both centres lie in the box (wrapping leaves them unchanged, and
 * the minimum image of -d is exactly -d), so the pairs need no comparison of directions. */
static void near_pair(const gw_grid *g, size_t n, ranked *r)
{
  uint8_t *out = gw_big_alloc(n + 1);
  if (!out)
    return; /* unpaired bonds are still right, only slower */
  for (size_t t = 0; t < n; t++) {
    const double *p = g->pos + 3 * t;
    double w[3] = {p[0], p[1], p[2]};
    gw_box_wrap(&g->box, w);
    out[t] = w[0] != p[0] || w[1] != p[1];
  }
  for (size_t t = 0; t < n; t++) {
    for (size_t a = r->start[t]; !out[t] && a < r->start[t + 1]; a++) {
      uint32_t u = r->nb[a];
      if (u <= t || out[u])
        continue;
      for (size_t c = r->start[u]; c < r->start[u + 1]; c++)
        if (r->nb[c] == t) {
          r->rev[a] = (int32_t)(c - r->start[u]);
          r->rev[c] = (int32_t)(a - r->start[t]);
          break;
        }
    }
  }
  free(out);
}

#if defined(__GNUC__)
#define BOND_PREFETCH(p) __builtin_prefetch(p)
#define BOND_PREFETCH_W(p) __builtin_prefetch(p, 1)
#else
#define BOND_PREFETCH(p) ((void)(p))
#define BOND_PREFETCH_W(p) ((void)(p))
#endif

/* Ask early for the rows grid order writes out of sphere order: the row start two spheres
 * ahead, the row itself one ahead (without, each row's stores wait on their misses). */
static void near_store_prefetch(const gw_grid *g, size_t n, const ranked *r, const gw_bonds *b,
                                size_t t)
{
  if (t + 2 < n)
    BOND_PREFETCH(b->start + g->idx[t + 2]);
  if (t + 1 >= n)
    return;
  size_t k = b->start[g->idx[t + 1]], m = r->start[t + 2] - r->start[t + 1];
  for (size_t c = 0; c < 3 * m; c += 8)
    BOND_PREFETCH_W(b->dir + 3 * k + c);
  for (size_t c = 0; c < m; c += 8) {
    BOND_PREFETCH_W(b->w + k + c);
    BOND_PREFETCH_W(b->nb + k + c);
    BOND_PREFETCH_W(b->rev + k + c);
  }
}

/* Rows in sphere order from the grid-order lists: directions, unit weights, partners. */
static gw_status near_store(const gw_grid *g, size_t n, const ranked *r, gw_bonds *b, size_t *cap)
{
  for (size_t t = 0; t < n; t++)
    b->start[(size_t)g->idx[t] + 1] = r->start[t + 1] - r->start[t];
  for (size_t i = 0; i < n; i++)
    b->start[i + 1] += b->start[i];
  gw_status st = bonds_grow(b, cap, b->start[n], 0);
  if (st == GW_OK && !(b->rev = gw_big_alloc((b->start[n] + 1) * sizeof *b->rev)))
    st = gw_error(GW_ERR_NOMEM, "out of memory for %zu bonds", b->start[n]);
  for (size_t t = 0; st == GW_OK && t < n; t++) {
    double q[3];
    near_store_prefetch(g, n, r, b, t);
    memcpy(q, g->pos + 3 * t, sizeof q);
    gw_box_wrap(&g->box, q);
    size_t k = b->start[g->idx[t]];
    for (size_t a = r->start[t]; a < r->start[t + 1]; a++, k++) {
      double d[3];
      gw_grid_delta(&g->box, q, g->pos + 3 * (size_t)r->nb[a], d);
      bond_push(b, k, (size_t)g->idx[r->nb[a]], d, 1.0);
      b->rev[k] = r->rev[a];
    }
  }
  return st;
}

/* Bonds by distance (nearest or cutoff), through a grid sorted by cells: neighbours in
 * grid order, paired there, then written out in sphere order. */
static gw_status bonds_near(const gw_bond_params *par, const gw_frame *f, gw_bonds *b, size_t *cap)
{
  if (par->mode == GW_NB_CUTOFF && !(par->cutoff <= 0.5 * fmin(f->box.lx, f->box.ly)))
    return gw_error(GW_ERR_ARG, "cutoff %g exceeds half the box (%g x %g)", par->cutoff, f->box.lx,
                    f->box.ly);
  gw_grid g = {0};
  gw_status st = gw_grid_build(&g, &f->box, f->n, f->pos, 1.0);
  if (st != GW_OK)
    return st;
  size_t n = f->n;
  ranked r = {0};
  r.start = gw_big_alloc((n + 1) * sizeof *r.start);
  if (!r.start)
    st = gw_error(GW_ERR_NOMEM, "out of memory for the bonds of %zu spheres", n);
  if (st == GW_OK)
    st = ranked_grow(&r, par->mode == GW_NB_NEAREST ? n * (size_t)par->nnn : 16 * n, 0);
  double r0 = par->mode == GW_NB_NEAREST ? nearest_radius(par, f) : par->cutoff;
  if (st == GW_OK)
    st = near_fill(par, &g, n, r0, &r);
  if (st == GW_OK)
    near_pair(&g, n, &r);
  if (st == GW_OK)
    st = near_store(&g, n, &r, b, cap);
  ranked_free(&r);
  gw_grid_free(&g);
  return st;
}

/* Bonds from the Voronoi faces towards other spheres, unpaired: finding the opposite face
 * in the neighbour's row (far away in a random numbering) cost more at 10^6 spheres than
 * the Legendre calls it saved. */
static gw_status bonds_voronoi(const gw_bond_params *par, const gw_voronoi *v, gw_bonds *b,
                               size_t *cap)
{
  int weighted = par->mode == GW_NB_VORONOI_WEIGHTED;
  size_t k = 0;
  gw_status st = bonds_grow(b, cap, v->face_start[v->n], 0);
  for (size_t i = 0; st == GW_OK && i < v->n; i++) {
    double sum = 0.0;
    size_t k0 = k;
    for (size_t a = v->face_start[i]; a < v->face_start[i + 1]; a++) {
      const gw_vface *fc = &v->face[a];
      if (fc->nb < 0 || (!weighted && !gw_voronoi_kept(v, i, fc)))
        continue;
      double n[3];
      gw_voronoi_normal(v, i, fc, n);
      bond_push(b, k++, (size_t)fc->nb, n, weighted ? fc->area : 1.0);
      sum += weighted ? fc->area : 1.0;
    }
    for (size_t a = k0; a < k; a++)
      b->w[a] /= sum;
    b->start[i + 1] = k;
  }
  b->wmin = weighted ? v->face_threshold : 0.0;
  return st;
}

gw_status gw_bonds_build(const gw_bond_params *par, const gw_frame *f, const gw_voronoi *vor,
                         gw_bonds **out)
{
  *out = NULL;
  int voro = gw_bond_needs_voronoi(par);
  if (voro && (!vor || vor->n != f->n || !vor->face))
    return gw_error(GW_ERR_ARG, "Voronoi bonds need the faces of this frame's cells");
  if (par->mode == GW_NB_NEAREST && par->nnn < 1)
    return gw_error(GW_ERR_ARG, "nearest-neighbour count must be positive, got %d", par->nnn);
  if (f->n > INT32_MAX)
    return gw_error(GW_ERR_ARG, "too many spheres for bonds: %zu", f->n);
  for (size_t i = 0; i < 3 * f->n; i++)
    if (!isfinite(f->pos[i]))
      return gw_error(GW_ERR_ARG, "sphere %zu has a non-finite centre", i / 3);
  size_t cap = voro ? 0 : f->n * (par->mode == GW_NB_NEAREST ? (size_t)par->nnn : 16);
  gw_bonds *b = bonds_alloc(f->n, cap);
  if (!b)
    return gw_error(GW_ERR_NOMEM, "out of memory for the bonds of %zu spheres", f->n);
  gw_status st = voro ? bonds_voronoi(par, vor, b, &cap) : bonds_near(par, f, b, &cap);
  if (st != GW_OK) {
    gw_bonds_free(b);
    return st;
  }
  *out = b;
  return GW_OK;
}
