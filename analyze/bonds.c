/* analyze/bonds.c -- neighbour bonds for bond-orientational order: the k nearest, all within
 * a cutoff (both by minimum image through the core cell list), or the faces of the Voronoi
 * cells, unweighted above the relative face threshold or weighted by area (Mickel et al.).
 *
 * Faces on the base and on the top cut plane are walls, not neighbours, so they never
 * become bonds; the area weights are normalised over the sphere faces only.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "order.h"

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
                    "voronoi-weighted)", text);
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
  b->start = calloc(n + 1, sizeof *b->start);
  b->nb = malloc(cap * sizeof *b->nb);
  b->dir = malloc(3 * cap * sizeof *b->dir);
  b->w = malloc(cap * sizeof *b->w);
  if (!b->start || !b->nb || !b->dir || !b->w) {
    gw_bonds_free(b);
    return NULL;
  }
  return b;
}

/* Grow the bond arrays to hold at least need bonds. */
static gw_status bonds_grow(gw_bonds *b, size_t *cap, size_t need)
{
  if (need <= *cap)
    return GW_OK;
  size_t c = *cap * 2 > need ? *cap * 2 : need;
  int32_t *nb = realloc(b->nb, c * sizeof *nb);
  if (nb)
    b->nb = nb;
  double *dir = nb ? realloc(b->dir, 3 * c * sizeof *dir) : NULL;
  if (dir)
    b->dir = dir;
  double *w = dir ? realloc(b->w, c * sizeof *w) : NULL;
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

/* order neighbour-list entries by distance */
typedef struct near_entry {
  double r2;
  size_t idx;
  double d[3];
} near_entry;

static int near_cmp(const void *a, const void *b)
{
  const near_entry *x = a, *y = b;
  if (x->r2 != y->r2)
    return (x->r2 > y->r2) - (x->r2 < y->r2);
  return (x->idx > y->idx) - (x->idx < y->idx);
}

/* Neighbours of sphere i: all within the cutoff, or the nnn nearest (growing the radius
 * up to half the box, and taking what there is if that holds fewer). */
static gw_status near_one(const gw_bond_params *par, const gw_cells *c, const gw_frame *f,
                          size_t i, double r0, gw_nblist *nl, near_entry **buf, size_t *bufcap)
{
  double rmax = 0.5 * fmin(f->box.lx, f->box.ly);
  double r = par->mode == GW_NB_CUTOFF ? par->cutoff : fmin(r0, rmax);
  for (;;) {
    gw_status st = gw_cells_query(c, f->pos + 3 * i, r, i, nl);
    if (st != GW_OK)
      return st;
    if (par->mode == GW_NB_CUTOFF || nl->n >= (size_t)par->nnn || r >= rmax)
      break;
    r = fmin(1.5 * r, rmax);
  }
  if (nl->n > *bufcap) {
    near_entry *nb = realloc(*buf, nl->n * sizeof *nb);
    if (!nb)
      return gw_error(GW_ERR_NOMEM, "out of memory for %zu neighbours", nl->n);
    *buf = nb;
    *bufcap = nl->n;
  }
  for (size_t k = 0; k < nl->n; k++) {
    (*buf)[k].r2 = nl->r2[k];
    (*buf)[k].idx = nl->idx[k];
    memcpy((*buf)[k].d, nl->d + 3 * k, sizeof(*buf)[k].d);
  }
  if (nl->n > 1)
    qsort(*buf, nl->n, sizeof **buf, near_cmp);
  return GW_OK;
}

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
  double rho = (double)f->n / vol, pi = 3.14159265358979323846;
  return fmax(1.0, 1.2 * cbrt(par->nnn / (4.0 / 3.0 * pi * rho)));
}

/* Bonds by distance (nearest or cutoff), through the core cell list. */
static gw_status bonds_near(const gw_bond_params *par, const gw_frame *f, gw_bonds *b,
                            size_t *cap)
{
  if (par->mode == GW_NB_CUTOFF && !(par->cutoff <= 0.5 * fmin(f->box.lx, f->box.ly)))
    return gw_error(GW_ERR_ARG, "cutoff %g exceeds half the box (%g x %g)", par->cutoff,
                    f->box.lx, f->box.ly);
  gw_cells *c = gw_cells_alloc(&f->box, 1.0);
  if (!c)
    return GW_ERR_NOMEM;
  gw_status st = gw_cells_build(c, f->n, f->pos);
  gw_nblist nl = {0};
  near_entry *buf = NULL;
  size_t bufcap = 0, k = 0;
  double r0 = par->mode == GW_NB_NEAREST ? nearest_radius(par, f) : par->cutoff;
  for (size_t i = 0; st == GW_OK && i < f->n; i++) {
    st = near_one(par, c, f, i, r0, &nl, &buf, &bufcap);
    size_t m = par->mode == GW_NB_CUTOFF || nl.n < (size_t)par->nnn ? nl.n : (size_t)par->nnn;
    if (st == GW_OK)
      st = bonds_grow(b, cap, k + m);
    for (size_t a = 0; st == GW_OK && a < m; a++)
      bond_push(b, k++, buf[a].idx, buf[a].d, 1.0);
    b->start[i + 1] = k;
  }
  free(buf);
  gw_nblist_free(&nl);
  gw_cells_free(c);
  return st;
}

/* Bonds from the Voronoi faces towards other spheres. */
static gw_status bonds_voronoi(const gw_bond_params *par, const gw_voronoi *v, gw_bonds *b,
                               size_t *cap)
{
  int weighted = par->mode == GW_NB_VORONOI_WEIGHTED;
  size_t k = 0;
  gw_status st = bonds_grow(b, cap, v->face_start[v->n]);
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
