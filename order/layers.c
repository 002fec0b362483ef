/* order/layers.c -- horizontal layers of a bed: fixed slabs from the base, or cuts at the
 * minima of the centre-height profile.  Near a hard base the centres pile up in layers
 * 0.816 apart (close packing), which 1-diameter slabs alias: some slabs hold two physical
 * layers, others parts of one.  Cutting where the profile is emptiest keeps each physical
 * layer whole. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gw_order.h"

gw_layer_params gw_layer_params_default(void)
{
  gw_layer_params p = {.dz = 0.0, .bin = 0.05, .smooth = 0.1, .depth = 0.5, .max_thick = 1.2};
  return p;
}

/* zero members take their defaults, so a zeroed struct is the default cut */
static gw_layer_params params_fill(const gw_layer_params *par)
{
  gw_layer_params d = gw_layer_params_default(), p = *par;
  p.bin = p.bin != 0.0 ? p.bin : d.bin;
  p.smooth = p.smooth != 0.0 ? p.smooth : d.smooth;
  p.depth = p.depth != 0.0 ? p.depth : d.depth;
  p.max_thick = p.max_thick != 0.0 ? p.max_thick : d.max_thick;
  return p;
}

static gw_status params_check(const gw_layer_params *p)
{
  if (!(p->dz >= 0.0) || !isfinite(p->dz))
    return gw_error(GW_ERR_ARG, "layer thickness must be positive (or 0: automatic), got %g",
                    p->dz);
  if (!(p->bin > 0.0 && p->smooth > 0.0 && p->max_thick > 0.0) || !isfinite(p->bin) ||
      !isfinite(p->smooth) || !isfinite(p->max_thick))
    return gw_error(GW_ERR_ARG,
                    "layer cut: bin, smoothing and largest thickness must be "
                    "positive, got %g, %g, %g",
                    p->bin, p->smooth, p->max_thick);
  if (!(p->depth > 0.0 && p->depth <= 1.0))
    return gw_error(GW_ERR_ARG, "layer cut: minimum depth must be in (0, 1], got %g", p->depth);
  return GW_OK;
}

void gw_layers_free(gw_layers *L)
{
  free(L->z);
  memset(L, 0, sizeof *L);
}

static gw_status layers_alloc(gw_layers *L, size_t n)
{
  L->n = n;
  L->z = malloc((n + 1) * sizeof *L->z);
  return L->z ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory for %zu layers", n);
}

/* slabs from 0 up to the highest centre, as gw_class_layers cuts them */
static gw_status cut_slabs(double dz, double zmax, gw_layers *L)
{
  double nl = floor(zmax / dz) + 1.0;
  if (nl > 1e8)
    return gw_error(GW_ERR_ARG, "%g layers of thickness %g are too many", nl, dz);
  gw_status st = layers_alloc(L, (size_t)nl);
  for (size_t k = 0; st == GW_OK && k <= L->n; k++)
    L->z[k] = k * dz;
  L->dz = dz;
  return st;
}

/* The smoothed histogram of centre heights: bin b covers [h0 + b bin, h0 + (b + 1) bin),
 * padded by the kernel's reach at both ends so the profile starts and ends at zero. */
typedef struct profile {
  size_t nb;
  double h0, bin;
  double *s;
} profile;

static gw_status profile_build(const gw_layer_params *p, size_t n, const double *z, double lo,
                               double hi, profile *pr)
{
  int reach = (int)ceil(3.0 * p->smooth / p->bin);
  double nb = ceil((hi - lo) / p->bin) + 1.0 + 2.0 * reach;
  if (nb > 1e8)
    return gw_error(GW_ERR_ARG, "a centre profile of %g bins is too long", nb);
  pr->nb = (size_t)nb;
  pr->bin = p->bin;
  pr->h0 = lo - reach * p->bin;
  double *h = calloc(pr->nb, sizeof *h), *w = malloc((2 * (size_t)reach + 1) * sizeof *w);
  pr->s = calloc(pr->nb, sizeof *pr->s);
  gw_status st = h && w && pr->s ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory for a profile");
  for (size_t i = 0; st == GW_OK && i < n; i++)
    if (isfinite(z[i])) {
      double b = floor((z[i] - pr->h0) / pr->bin);
      h[b < 0 ? 0 : (b >= nb ? pr->nb - 1 : (size_t)b)] += 1.0;
    }
  double wsum = 0.0;
  for (int k = -reach; st == GW_OK && k <= reach; k++) {
    double u = k * p->bin / p->smooth;
    wsum += w[k + reach] = exp(-0.5 * u * u);
  }
  // the kernel is truncated, so bins farther than its reach from every centre stay exactly 0
  for (size_t b = 0; st == GW_OK && b < pr->nb; b++)
    for (int k = -reach; k <= reach; k++) {
      long a = (long)b + k;
      if (a >= 0 && a < (long)pr->nb && h[a] != 0.0)
        pr->s[b] += w[k + reach] * h[a] / wsum;
    }
  free(h);
  free(w);
  return st;
}

/* Peaks of the profile (maximal runs of equal values above both neighbours) and, between
 * each two, the middle of the lowest run: value pv / position of each peak, mv / cut height
 * of each valley.  Returns the number of peaks. */
static size_t profile_extrema(const profile *pr, double *pv, double *mv, double *mc)
{
  size_t m = 0, last = 0;
  const double *s = pr->s;
  for (size_t a = 1; a + 1 < pr->nb;) {
    size_t b = a;
    while (b + 1 < pr->nb && s[b + 1] == s[a])
      b++;
    if (b + 1 < pr->nb && s[a] > s[a - 1] && s[a] > s[b + 1]) {
      if (m > 0) {
        // between two peaks the profile falls then rises: its lowest values are one run
        size_t lo = last, hi;
        for (size_t i = last; i < a; i++)
          lo = s[i] < s[lo] ? i : lo;
        for (hi = lo; hi + 1 < a && s[hi + 1] == s[lo]; hi++)
          ;
        mv[m - 1] = s[lo];
        mc[m - 1] = pr->h0 + (0.5 * (double)(lo + hi) + 0.5) * pr->bin;
      }
      pv[m++] = s[a];
      last = b + 1;
    }
    a = b + 1;
  }
  return m;
}

/* Merge the two peaks beside the shallowest valley while it is shallower than depth
 * (relative to the lower peak): noise in a disordered region makes small dips, layers
 * make deep ones.  Returns the peaks left; valleys m - 1 of mv, mc stay. */
static size_t merge_shallow(size_t m, double *pv, double *mv, double *mc, double depth)
{
  while (m > 1) {
    size_t best = 0;
    double rbest = INFINITY;
    for (size_t i = 0; i + 1 < m; i++) {
      double low = fmin(pv[i], pv[i + 1]), r = (low - mv[i]) / low;
      if (r < rbest) {
        rbest = r;
        best = i;
      }
    }
    if (rbest >= depth)
      break;
    pv[best] = fmax(pv[best], pv[best + 1]);
    memmove(pv + best + 1, pv + best + 2, (m - best - 2) * sizeof *pv);
    memmove(mv + best, mv + best + 1, (m - best - 2) * sizeof *mv);
    memmove(mc + best, mc + best + 1, (m - best - 2) * sizeof *mc);
    m--;
  }
  return m;
}

/* Boundaries lo, the cuts, hi, with stretches thicker than max_thick split evenly (a
 * profile with no clear layering, e.g. a loose top, still gets layers about a diameter
 * thick rather than one slab of everything). */
static gw_status bounds_split(double lo, double hi, size_t nc, const double *cut, double max_thick,
                              gw_layers *L)
{
  size_t nl = 0;
  for (size_t k = 0; k <= nc; k++) {
    double a = k ? cut[k - 1] : lo, b = k < nc ? cut[k] : hi;
    nl += (size_t)fmax(1.0, ceil((b - a) / max_thick));
  }
  gw_status st = layers_alloc(L, nl);
  size_t j = 0;
  for (size_t k = 0; st == GW_OK && k <= nc; k++) {
    double a = k ? cut[k - 1] : lo, b = k < nc ? cut[k] : hi;
    size_t parts = (size_t)fmax(1.0, ceil((b - a) / max_thick));
    for (size_t q = 0; q < parts; q++)
      L->z[j++] = a + (b - a) * (double)q / (double)parts;
  }
  if (st == GW_OK)
    L->z[nl] = hi;
  L->dz = 0.0;
  return st;
}

/* the automatic cut between lo and hi at the deep minima of the smoothed profile */
static gw_status cut_auto(const gw_layer_params *p, size_t n, const double *z, double lo, double hi,
                          gw_layers *L)
{
  profile pr = {0};
  gw_status st = profile_build(p, n, z, lo, hi, &pr);
  size_t cap = pr.nb / 2 + 2;
  double *pv = malloc(3 * cap * sizeof *pv), *mv = pv + cap, *mc = mv + cap;
  if (st == GW_OK && !pv)
    st = gw_error(GW_ERR_NOMEM, "out of memory for a profile's extrema");
  if (st == GW_OK) {
    size_t m = merge_shallow(profile_extrema(&pr, pv, mv, mc), pv, mv, mc, p->depth);
    st = bounds_split(lo, hi, m > 1 ? m - 1 : 0, mc, p->max_thick, L);
  }
  free(pv);
  free(pr.s);
  return st;
}

gw_status gw_layers_cut(const gw_layer_params *par, size_t n, const double *z, gw_layers *out)
{
  memset(out, 0, sizeof *out);
  gw_layer_params p = params_fill(par);
  gw_status st = params_check(&p);
  if (st != GW_OK)
    return st;
  double zmin = INFINITY, zmax = -INFINITY;
  for (size_t i = 0; i < n; i++)
    if (isfinite(z[i])) {
      zmin = fmin(zmin, z[i]);
      zmax = fmax(zmax, z[i]);
    }
  if (p.dz > 0.0)
    return cut_slabs(p.dz, fmax(zmax, 0.0), out);
  if (!(zmax >= zmin))
    zmin = zmax = 0.5; // no centres: one empty base layer
  double lo = fmin(0.5, zmin), hi = nextafter(zmax, INFINITY);
  return cut_auto(&p, n, z, lo, hi, out);
}

long gw_layers_index(const gw_layers *L, double z)
{
  if (L->n == 0 || !(z >= L->z[0]) || !(z < L->z[L->n]))
    return -1;
  if (L->dz > 0.0) {
    // the slab rule of gw_class_layers, bit for bit
    size_t k = (size_t)floor(z / L->dz);
    return (long)(k < L->n ? k : L->n - 1);
  }
  size_t a = 0, b = L->n; // z[a] <= z < z[b]
  while (b - a > 1) {
    size_t c = a + (b - a) / 2;
    if (z < L->z[c])
      b = c;
    else
      a = c;
  }
  return (long)a;
}
