/* order/layer_order.c -- order layer by layer: areal density, the in-plane bond order
 * psi_4 and psi_6, solid and class fractions, and the ordered front (the top of the run of
 * ordered layers from the base), with which the crystal-like order spreading up from the
 * hard base of a shaken bed is followed frame by frame. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "gw_order.h"

#define CLOSE_PACKED_AREAL 1.1547005383792515 /* 2 / sqrt 3: touching triangular layer */
#define BOOT_DRAWS 200                        /* bootstrap draws of the front's error */

gw_layer_order_params gw_layer_order_params_default(void)
{
  gw_layer_order_params p = {
      .cut = gw_layer_params_default(), .cutoff = 1.4, .by = GW_FRONT_CRYSTAL, .level = 0.5};
  return p;
}

/* zero members take their defaults; then check what is left */
static gw_status params_ready(const gw_layer_order_params *par, const gw_box *box,
                              gw_layer_order_params *p)
{
  *p = *par;
  p->cutoff = p->cutoff != 0.0 ? p->cutoff : 1.4;
  p->level = p->level != 0.0 ? p->level : 0.5;
  if (!(p->cutoff > 0.0) || !isfinite(p->cutoff))
    return gw_error(GW_ERR_ARG, "the lateral cutoff must be positive, got %g", p->cutoff);
  if (!(p->cutoff <= 0.5 * fmin(box->lx, box->ly)))
    return gw_error(GW_ERR_ARG, "the lateral cutoff %g exceeds half the box side %g", p->cutoff,
                    0.5 * fmin(box->lx, box->ly));
  if (!(p->level > 0.0 && p->level < 1.0))
    return gw_error(GW_ERR_ARG, "the ordered level must be in (0, 1), got %g", p->level);
  if (p->by != GW_FRONT_CRYSTAL && p->by != GW_FRONT_SOLID)
    return gw_error(GW_ERR_ARG, "unknown ordered-front fraction %d", (int)p->by);
  return GW_OK;
}

void gw_layer_order_free(gw_layer_order *lo)
{
  if (!lo)
    return;
  gw_layers_free(&lo->cut);
  free(lo->stats);
  free(lo->layer);
  free(lo->psi6);
  free(lo->psi4);
  free(lo);
}

/* the layers of every sphere, cut on all centres */
static gw_status assign_layers(const gw_layer_params *cut, const gw_frame *f, gw_layer_order *lo)
{
  double *z = malloc((f->n ? f->n : 1) * sizeof *z);
  if (!z)
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu heights", f->n);
  for (size_t i = 0; i < f->n; i++)
    z[i] = f->pos[3 * i + 2];
  gw_status st = gw_layers_cut(cut, f->n, z, &lo->cut);
  for (size_t i = 0; st == GW_OK && i < f->n; i++)
    lo->layer[i] = gw_layers_index(&lo->cut, z[i]);
  free(z);
  return st;
}

/* Complex psi_4 and psi_6 sums of one sphere over the grid's hits (bond directions from
 * the lateral minimum image; a neighbour straight above or below has no angle and is
 * left out).  Returns the neighbours used. */
static long psi_sums(const gw_grid *g, const double q[3], const gw_hits *s, double c4[2],
                     double c6[2])
{
  long used = 0;
  c4[0] = c4[1] = c6[0] = c6[1] = 0.0;
  for (size_t a = 0; a < s->n; a++) {
    double d[3], r2 = gw_grid_delta(&g->box, q, g->pos + 3 * (size_t)s->h[a].t, d);
    if (!(r2 > 0.0))
      continue;
    double r = sqrt(r2), x = d[0] / r, y = d[1] / r;
    // exp(i n theta) as powers of the unit bond (x + iy): exact for the lattice angles
    double x2 = x * x - y * y, y2 = 2.0 * x * y;
    double x4 = x2 * x2 - y2 * y2, y4 = 2.0 * x2 * y2;
    c4[0] += x4;
    c4[1] += y4;
    c6[0] += x4 * x2 - y4 * y2;
    c6[1] += x4 * y2 + y4 * x2;
    used++;
  }
  return used;
}

/* Grid positions: the layers stacked 2 cutoffs apart in z (spheres without a layer below
 * them all), so that one query within the cutoff finds exactly the same-layer spheres at
 * their lateral distances, with the grid the distance bonds use. */
static double *stacked_positions(const gw_frame *f, const long *layer, double rc)
{
  double *p = malloc((3 * f->n + 3) * sizeof *p);
  for (size_t i = 0; p && i < f->n; i++) {
    p[3 * i] = f->pos[3 * i];
    p[3 * i + 1] = f->pos[3 * i + 1];
    p[3 * i + 2] = layer[i] >= 0 ? 2.0 * rc * (double)layer[i] : -4.0 * rc;
  }
  return p;
}

/* psi_4 and psi_6 of every sphere: complex values into c (n x 4: re4 im4 re6 im6) and
 * neighbour counts into nb; magnitudes into lo (0 without neighbours) */
static gw_status psi_all(const gw_frame *f, double rc, gw_layer_order *lo, double *c, long *nb)
{
  double *p = stacked_positions(f, lo->layer, rc);
  gw_gridspan *sp = malloc(sizeof *sp);
  gw_hits s = {0};
  gw_grid g = {0};
  gw_status st = p && sp ? gw_grid_build(&g, &f->box, f->n, p, rc)
                         : gw_error(GW_ERR_NOMEM, "out of memory for lateral neighbours");
  for (size_t i = 0; st == GW_OK && i < f->n; i++) {
    double *ci = c + 4 * i;
    nb[i] = 0;
    ci[0] = ci[1] = ci[2] = ci[3] = 0.0;
    if (lo->layer[i] >= 0 && (st = gw_grid_query(&g, p + 3 * i, rc, (int32_t)i, &s, sp)) == GW_OK)
      nb[i] = psi_sums(&g, p + 3 * i, &s, ci, ci + 2);
    for (int k = 0; nb[i] > 0 && k < 4; k++)
      ci[k] /= (double)nb[i];
    lo->psi4[i] = hypot(ci[0], ci[1]);
    lo->psi6[i] = hypot(ci[2], ci[3]);
  }
  gw_grid_free(&g);
  free(s.h);
  free(sp);
  free(p);
  return st;
}

/* Sums over the counted spheres of each layer. */
typedef struct layer_sums {
  double zsum, solid, cls[GW_NCLASS];
  double m4, m6, c[4]; /* sums of |psi|, of complex psi */
} layer_sums;

/* the layers up to the highest counted sphere (at least one, as gw_class_layers has) */
static size_t counted_layers(const gw_frame *f, const int *skip, const gw_layer_order *lo)
{
  size_t nl = lo->cut.n ? 1 : 0;
  for (size_t i = 0; i < f->n; i++)
    if (!(skip && skip[i]) && lo->layer[i] >= 0)
      nl = lo->layer[i] + 1 > (long)nl ? (size_t)lo->layer[i] + 1 : nl;
  return nl;
}

/* add sphere i to the sums of its layer */
static void layer_add(gw_layer_stats *st, layer_sums *su, const gw_frame *f, size_t i,
                      const int *solid, const int *cls, const double *c, const long *nb,
                      const gw_layer_order *lo)
{
  st->count++;
  su->zsum += f->pos[3 * i + 2];
  su->solid += solid ? solid[i] != 0 : 0.0;
  if (cls && cls[i] >= 0 && cls[i] < GW_NCLASS)
    su->cls[cls[i]] += 1.0;
  if (nb[i] == 0)
    return;
  st->psi_count++;
  su->m4 += lo->psi4[i];
  su->m6 += lo->psi6[i];
  for (int k = 0; k < 4; k++)
    su->c[k] += c[4 * i + k];
}

/* the means of one layer from its sums */
static void layer_finish(gw_layer_stats *st, const layer_sums *su, double area, int has_solid,
                         int has_cls, int slabs)
{
  double n = (double)st->count, m = (double)st->psi_count;
  st->areal = n / area;
  st->areal_rel = st->areal / CLOSE_PACKED_AREAL;
  if (!slabs && st->count > 0)
    st->z = su->zsum / n; // the physical layer's height, not its cut's middle
  st->solid = has_solid && st->count ? su->solid / n : NAN;
  for (int k = 0; k < GW_NCLASS; k++)
    st->frac[k] = has_cls && st->count ? su->cls[k] / n : NAN;
  st->psi4_local = m > 0 ? su->m4 / m : NAN;
  st->psi6_local = m > 0 ? su->m6 / m : NAN;
  st->psi4_global = m > 0 ? hypot(su->c[0], su->c[1]) / m : NAN;
  st->psi6_global = m > 0 ? hypot(su->c[2], su->c[3]) / m : NAN;
}

/* per-layer statistics of the counted spheres */
static gw_status layer_stats(const gw_frame *f, const int *solid, const int *cls, const int *skip,
                             const double *c, const long *nb, gw_layer_order *lo)
{
  lo->nlayer = counted_layers(f, skip, lo);
  lo->stats = calloc(lo->nlayer ? lo->nlayer : 1, sizeof *lo->stats);
  layer_sums *su = calloc(lo->nlayer ? lo->nlayer : 1, sizeof *su);
  if (!lo->stats || !su) {
    free(su);
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu layers", lo->nlayer);
  }
  for (size_t k = 0; k < lo->nlayer; k++) {
    lo->stats[k].z_lo = lo->cut.z[k];
    lo->stats[k].z_hi = lo->cut.z[k + 1];
    // a slab's middle as gw_crystal_front_find computes it, so slab fronts stay the same
    lo->stats[k].z =
        lo->cut.dz > 0.0 ? (k + 0.5) * lo->cut.dz : 0.5 * (lo->cut.z[k] + lo->cut.z[k + 1]);
  }
  for (size_t i = 0; i < f->n; i++) {
    long k = lo->layer[i];
    if (!(skip && skip[i]) && k >= 0)
      layer_add(&lo->stats[k], &su[k], f, i, solid, cls, c, nb, lo);
  }
  for (size_t k = 0; k < lo->nlayer; k++)
    layer_finish(&lo->stats[k], &su[k], f->box.lx * f->box.ly, solid != NULL, cls != NULL,
                 lo->cut.dz > 0.0);
  free(su);
  return GW_OK;
}

/* mean distance between the heights of the first and last non-empty layers per step */
static double layer_spacing(const gw_layer_order *lo)
{
  double first = NAN, last = NAN;
  size_t m = 0;
  for (size_t k = 0; k < lo->nlayer; k++)
    if (lo->stats[k].count > 0) {
      first = m++ ? first : lo->stats[k].z;
      last = lo->stats[k].z;
    }
  return m > 1 ? (last - first) / (double)(m - 1) : NAN;
}

/* The ordered front of fractions y (NaN: an empty layer, passed over): the crossing of
 * the level after the run of ordered layers from the base; *gap gets the distance between
 * the heights it is interpolated between (the top layer's thickness at the top). */
static double run_front(const gw_layer_stats *s, size_t nl, const double *y, double level,
                        int *nordered, double *gap)
{
  long last = -1;
  *nordered = 0;
  *gap = NAN;
  for (size_t k = 0; k < nl; k++) {
    if (isnan(y[k]))
      continue;
    if (!(y[k] > level)) {
      if (last < 0)
        return NAN;
      *gap = s[k].z - s[last].z;
      return s[last].z + (y[last] - level) / (y[last] - y[k]) * *gap;
    }
    last = (long)k;
    (*nordered)++;
  }
  if (last < 0)
    return NAN;
  *gap = s[last].z_hi - s[last].z_lo;
  return s[last].z_hi;
}

/* Bootstrap spread of the front: each layer's fraction redrawn as binomial over its
 * spheres (fixed seed: the same frame gives the same error).  Neighbouring spheres'
 * classes are correlated, so this is a lower bound; the resolution term usually rules. */
static double front_boot(const gw_layer_stats *s, size_t nl, const double *y, double level,
                         double *ys)
{
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  if (!rng)
    return NAN;
  gsl_rng_set(rng, 1);
  double sum = 0.0, sum2 = 0.0, gap;
  int m = 0, nord;
  for (int b = 0; b < BOOT_DRAWS; b++) {
    for (size_t k = 0; k < nl; k++)
      ys[k] = isnan(y[k]) ? NAN
                          : gsl_ran_binomial(rng, y[k], (unsigned)s[k].count) / (double)s[k].count;
    double h = run_front(s, nl, ys, level, &nord, &gap);
    if (isfinite(h)) {
      sum += h;
      sum2 += h * h;
      m++;
    }
  }
  gsl_rng_free(rng);
  return m > 1 ? sqrt(fmax(0.0, (sum2 - sum * sum / m) / (m - 1))) : 0.0;
}

/* the ordered front of the layers from the chosen fraction (have: it was computed) */
static gw_status ordered_front(const gw_layer_order_params *p, int have, gw_layer_order *lo)
{
  gw_ordered_front *fr = &lo->front;
  fr->h = fr->h_err = NAN;
  if (!have) {
    snprintf(fr->why, sizeof fr->why, "no %s to find an ordered front with",
             p->by == GW_FRONT_SOLID ? "solid-like flags" : "classes");
    return GW_OK;
  }
  size_t nl = lo->nlayer;
  double *y = malloc(2 * (nl ? nl : 1) * sizeof *y), gap;
  if (!y)
    return gw_error(GW_ERR_NOMEM, "out of memory for the ordered front");
  for (size_t k = 0; k < nl; k++) {
    const gw_layer_stats *s = &lo->stats[k];
    y[k] = s->count == 0             ? NAN
           : p->by == GW_FRONT_SOLID ? s->solid
                                     : s->frac[GW_CLASS_FCC] + s->frac[GW_CLASS_HCP];
  }
  fr->h = run_front(lo->stats, nl, y, p->level, &fr->nordered, &gap);
  if (isfinite(fr->h))
    fr->h_err = hypot(gap / sqrt(12.0), front_boot(lo->stats, nl, y, p->level, y + nl));
  long nonempty = 0;
  for (size_t k = 0; k < nl; k++)
    nonempty += lo->stats[k].count > 0;
  if (!isfinite(fr->h))
    snprintf(fr->why, sizeof fr->why, "the base layer is not ordered");
  else if (fr->nordered == nonempty)
    snprintf(fr->why, sizeof fr->why, "every layer is ordered: the front is at the top");
  free(y);
  return GW_OK;
}

static gw_status check_centres(const gw_frame *f)
{
  if (f->n > INT32_MAX)
    return gw_error(GW_ERR_ARG, "too many spheres for layers: %zu", f->n);
  for (size_t i = 0; i < 3 * f->n; i++)
    if (!isfinite(f->pos[i]))
      return gw_error(GW_ERR_ARG, "sphere %zu has a non-finite centre", i / 3);
  return GW_OK;
}

gw_status gw_layer_order_compute(const gw_layer_order_params *par, const gw_frame *f,
                                 const int *solid, const int *cls, const int *skip,
                                 gw_layer_order **out)
{
  *out = NULL;
  gw_layer_order_params p;
  gw_status st = params_ready(par, &f->box, &p);
  if (st == GW_OK)
    st = check_centres(f);
  if (st != GW_OK)
    return st;
  size_t n1 = f->n ? f->n : 1;
  gw_layer_order *lo = calloc(1, sizeof *lo);
  double *c = malloc(4 * n1 * sizeof *c);
  long *nb = malloc(n1 * sizeof *nb);
  if (lo) {
    lo->n = f->n;
    lo->layer = malloc(n1 * sizeof *lo->layer);
    lo->psi4 = malloc(n1 * sizeof *lo->psi4);
    lo->psi6 = malloc(n1 * sizeof *lo->psi6);
  }
  if (!lo || !c || !nb || !lo->layer || !lo->psi4 || !lo->psi6)
    st = gw_error(GW_ERR_NOMEM, "out of memory for the layers of %zu spheres", f->n);
  if (st == GW_OK)
    st = assign_layers(&p.cut, f, lo);
  if (st == GW_OK)
    st = psi_all(f, p.cutoff, lo, c, nb);
  if (st == GW_OK)
    st = layer_stats(f, solid, cls, skip, c, nb, lo);
  if (st == GW_OK) {
    lo->spacing = layer_spacing(lo);
    st = ordered_front(&p, p.by == GW_FRONT_SOLID ? solid != NULL : cls != NULL, lo);
  }
  free(c);
  free(nb);
  if (st != GW_OK)
    gw_layer_order_free(lo);
  else
    *out = lo;
  return st;
}
