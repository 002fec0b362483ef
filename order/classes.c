/* order/classes.c -- ten Wolde solid bonds, fcc / hcp / bcc / icosahedral classes by the
 * nearest reference in (q4, q6, w4, w6), class fractions per layer and the crystalline
 * front.
 *
 * The references are the ideal shells (docs/ORDER.md, 'Reference shells') for the neighbour
 * set in use: 12 nearest for fcc, hcp and the icosahedron; bcc with its 14 neighbours
 * (8 + 6), since 12 nearest are not a standard bcc shell; the Minkowski row for area
 * weights.  The distance is Euclidean in the four numbers, which are all of order 0.1-0.6.
 * Solid bond parameters differ between sources (docs/ORDER.md, 'Solid bonds'), so both are
 * parameters.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gw_analyze.h"
#include "gw_order.h"

gw_solid_params gw_solid_params_default(void)
{
  gw_solid_params p = {.d_c = 0.7, .xi_c = 7};
  return p;
}

gw_status gw_solid_bonds(const gw_solid_params *par, const gw_qlm *q6, const gw_bonds *b, int *xi,
                         int *solid)
{
  if (q6->l != 6 || q6->n != b->n)
    return gw_error(GW_ERR_ARG, "solid bonds need q_6 of the same %zu spheres", b->n);
  for (size_t i = 0; i < b->n; i++) {
    int cnt = 0;
    for (size_t k = b->start[i]; k < b->start[i + 1]; k++)
      cnt += b->w[k] >= b->wmin && gw_qlm_dot(q6, i, (size_t)b->nb[k]) > par->d_c;
    xi[i] = cnt;
    if (solid)
      solid[i] = cnt >= par->xi_c;
  }
  return GW_OK;
}

const char *gw_class_name(gw_class c)
{
  return gw_class_label((int)c);
}

void gw_class_reference(gw_class c, gw_nbmode mode, double ref[4])
{
  // (q4, q6, w4, w6) of docs/ORDER.md, 'Reference shells'; ico's w4 is undefined, unused
  static const double table[GW_NCLASS][4] = {{0, 0, 0, 0},
                                             {0.19094, 0.57452, -0.15932, -0.01316},
                                             {0.09722, 0.48476, 0.13410, -0.01244},
                                             {0.03637, 0.51069, 0.15932, 0.01316},
                                             {0.0, 0.66332, 0.0, -0.16975}};
  static const double bcc_weighted[4] = {0.22403, 0.56694, -0.15932, 0.01316};
  const double *r = (c == GW_CLASS_BCC && mode == GW_NB_VORONOI_WEIGHTED) ? bcc_weighted : table[c];
  memcpy(ref, r, 4 * sizeof *ref);
}

gw_class gw_class_nearest(gw_nbmode mode, double q4, double q6, double w4, double w6)
{
  gw_class best = GW_CLASS_DISORDERED;
  double dbest = INFINITY, x[4] = {q4, q6, w4, w6};
  for (int c = GW_CLASS_FCC; c < GW_NCLASS; c++) {
    double ref[4], d = 0.0;
    gw_class_reference((gw_class)c, mode, ref);
    for (int k = 0; k < 4; k++)
      d += (k == 2 && c == GW_CLASS_ICO) ? 0.0 : (x[k] - ref[k]) * (x[k] - ref[k]);
    if (d < dbest) {
      dbest = d;
      best = (gw_class)c;
    }
  }
  return best;
}

gw_status gw_class_layers(const gw_frame *f, const int *cls, const int *skip, double dz,
                          size_t *nlayer, long **count, double **frac)
{
  *count = NULL;
  *frac = NULL;
  *nlayer = 0;
  if (!(dz > 0.0) || !isfinite(dz))
    return gw_error(GW_ERR_ARG, "layer thickness must be positive, got %g", dz);
  double zmax = 0.0;
  for (size_t i = 0; i < f->n; i++)
    if (!(skip && skip[i]) && isfinite(f->pos[3 * i + 2]))
      zmax = fmax(zmax, f->pos[3 * i + 2]);
  size_t nl = (size_t)floor(zmax / dz) + 1;
  long *cnt = calloc(nl, sizeof *cnt);
  double *fr = calloc(nl * GW_NCLASS, sizeof *fr);
  if (!cnt || !fr) {
    free(cnt);
    free(fr);
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu layers", nl);
  }
  for (size_t i = 0; i < f->n; i++) {
    double z = f->pos[3 * i + 2];
    if ((skip && skip[i]) || !(z >= 0.0) || cls[i] < 0 || cls[i] >= GW_NCLASS)
      continue;
    size_t k = (size_t)floor(z / dz);
    k = k < nl ? k : nl - 1;
    cnt[k]++;
    fr[k * GW_NCLASS + (size_t)cls[i]] += 1.0;
  }
  for (size_t k = 0; k < nl; k++)
    for (int c = 0; c < GW_NCLASS; c++)
      fr[k * GW_NCLASS + c] = cnt[k] ? fr[k * GW_NCLASS + c] / (double)cnt[k] : NAN;
  *nlayer = nl;
  *count = cnt;
  *frac = fr;
  return GW_OK;
}

/* the smooth-step fit of the crystalline fraction y at the m layer heights z */
static gw_status crystal_fit(size_t m, const double *z, const double *y, double surface,
                             gw_crystal_front *out)
{
  gw_front_params fp = gw_front_params_default();
  gw_front fr;
  gw_status st = gw_front_find(&fp, m, z, y, NULL, surface, &fr);
  if (st != GW_OK)
    return st;
  out->fit_ok = fr.fit_ok;
  if (fr.fit_ok) {
    out->h = fr.fit.h;
    out->h_err = fr.fit.h_err;
    out->w = fr.fit.w;
    out->w_err = fr.fit.w_err;
  }
  out->h_mid = fr.mid_ok ? fr.h_mid : NAN;
  memcpy(out->why, fr.why, sizeof out->why);
  return GW_OK;
}

/* A layer's crystalline (fcc + hcp + bcc) fraction from its class fractions. */
static double crystalline(const double *frac)
{
  return frac[GW_CLASS_FCC] + frac[GW_CLASS_HCP] + frac[GW_CLASS_BCC];
}

/* Fit on the layers holding spheres at heights zc with crystalline fractions y (both
 * nlayer, overwritten): empty layers carry no fraction and are left out. */
static gw_status crystal_front_run(size_t nlayer, const long *count, double *zc, double *y,
                                   double surface, gw_crystal_front *out)
{
  memset(out, 0, sizeof *out);
  out->h = out->h_err = out->w = out->w_err = out->h_mid = NAN;
  size_t m = 0;
  for (size_t k = 0; k < nlayer; k++)
    if (count[k] != 0) {
      zc[m] = zc[k];
      y[m++] = y[k];
    }
  return crystal_fit(m, zc, y, surface, out);
}

gw_status gw_crystal_front_find(size_t nlayer, double dz, const long *count, const double *frac,
                                double surface, gw_crystal_front *out)
{
  double *zc = malloc(2 * (nlayer ? nlayer : 1) * sizeof *zc);
  if (!zc)
    return gw_error(GW_ERR_NOMEM, "out of memory for a front of %zu layers", nlayer);
  double *y = zc + nlayer;
  for (size_t k = 0; k < nlayer; k++) {
    zc[k] = (k + 0.5) * dz;
    y[k] = crystalline(frac + k * GW_NCLASS);
  }
  gw_status st = crystal_front_run(nlayer, count, zc, y, surface, out);
  free(zc);
  return st;
}

gw_status gw_crystal_front_layers(const gw_layer_order *lo, double surface, gw_crystal_front *out)
{
  size_t nl = lo->nlayer;
  double *zc = malloc(2 * (nl ? nl : 1) * sizeof *zc);
  long *count = malloc((nl ? nl : 1) * sizeof *count);
  gw_status st = zc && count ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory for a front");
  double *y = st == GW_OK ? zc + nl : NULL;
  int classes = 1;
  for (size_t k = 0; st == GW_OK && k < nl; k++) {
    zc[k] = lo->stats[k].z;
    y[k] = crystalline(lo->stats[k].frac);
    count[k] = lo->stats[k].count;
    classes &= count[k] == 0 || !isnan(y[k]);
  }
  if (st == GW_OK && !classes)
    st = gw_error(GW_ERR_ARG, "the crystalline front needs the classes of the layers");
  if (st == GW_OK)
    st = crystal_front_run(nl, count, zc, y, surface, out);
  free(zc);
  free(count);
  return st;
}
