/* analyze/profile.c -- layer profiles from exact sphere-slab intersection volumes.
 *
 * The part of a sphere of radius r between two horizontal planes is a difference of
 * spherical caps: with u the height above the centre, the cross-section is pi (r^2 - u^2),
 * so the volume from u1 to u2 is F(u2) - F(u1) with F(u) = pi (r^2 u - u^3 / 3) (core's
 * gw_slab_volume and gw_cap_primitive).  A layer profile walks each sphere over the few
 * layers it touches, so its cost is O(N) and independent of the layer thickness once dz
 * is below the diameter.
 */
#include <math.h>
#include <stdlib.h>

#include "gw_analyze.h"

gw_profile_params gw_profile_params_default(void)
{
  gw_profile_params p = {.dz = 0.5, .zbase = 0.0, .radius = 0.5, .nfixed = 0};
  return p;
}

gw_status gw_profile_alloc(const gw_profile_params *par, gw_profile **out)
{
  *out = NULL;
  if (!(par->dz > 0.0) || !isfinite(par->dz))
    return gw_error(GW_ERR_ARG, "layer thickness must be positive, got %g", par->dz);
  if (!(par->radius > 0.0) || !isfinite(par->radius))
    return gw_error(GW_ERR_ARG, "sphere radius must be positive, got %g", par->radius);
  if (!isfinite(par->zbase))
    return gw_error(GW_ERR_ARG, "profile base height must be finite");
  gw_profile *pr = calloc(1, sizeof *pr);
  if (!pr)
    return gw_error(GW_ERR_NOMEM, "out of memory allocating a profile");
  pr->par = *par;
  *out = pr;
  return GW_OK;
}

void gw_profile_free(gw_profile *pr)
{
  if (!pr)
    return;
  free(pr->phi);
  free(pr->count);
  free(pr);
}

double gw_profile_zlo(const gw_profile *pr, size_t k)
{
  return pr->par.zbase + (double)k * pr->par.dz;
}

/* grow the layer arrays to hold n layers */
static gw_status profile_reserve(gw_profile *pr, size_t n)
{
  if (n <= pr->cap)
    return GW_OK;
  size_t cap = pr->cap ? pr->cap : 64;
  while (cap < n)
    cap *= 2;
  double *phi = realloc(pr->phi, cap * sizeof *phi);
  if (!phi)
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu layers", n);
  pr->phi = phi;
  long *count = realloc(pr->count, cap * sizeof *count);
  if (!count)
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu layers", n);
  pr->count = count;
  pr->cap = cap;
  return GW_OK;
}

/* number of layers needed to hold the highest sphere top */
static size_t profile_layers_needed(const gw_profile *pr, const gw_frame *f)
{
  double top = pr->par.zbase;
  for (size_t i = 0; i < f->n; i++)
    top = fmax(top, f->pos[3 * i + 2] + pr->par.radius);
  return (size_t)ceil((top - pr->par.zbase) / pr->par.dz);
}

/* add the slab volumes of one sphere to vol[], which holds nl layers */
static int profile_add_sphere(const gw_profile *pr, double z, double *vol, size_t nl)
{
  const double dz = pr->par.dz, r = pr->par.radius, zb = pr->par.zbase;
  double klo = floor((z - r - zb) / dz), khi = floor((z + r - zb) / dz);
  // a sphere touching the range's ends (to round-off) is inside
  double eps = 1e-9 * dz;
  int outside = z - r < zb - eps || z + r > zb + (double)nl * dz + eps;
  long k0 = klo < 0.0 ? 0 : (long)klo;
  long k1 = khi >= (double)nl ? (long)nl - 1 : (long)khi;

  // walk the layers the sphere touches, sharing each plane's primitive between two layers
  double fprev = gw_cap_primitive(fmax(zb + (double)k0 * dz - z, -r), r);
  for (long k = k0; k <= k1; k++) {
    double fnext = gw_cap_primitive(fmin(zb + (double)(k + 1) * dz - z, r), r);
    if (fnext > fprev)
      vol[k] += fnext - fprev;
    fprev = fnext;
  }
  return outside;
}

gw_status gw_profile_compute(gw_profile *pr, const gw_frame *f)
{
  double area = f->box.lx * f->box.ly;
  if (!(area > 0.0) || !isfinite(area))
    return gw_error(GW_ERR_ARG, "frame box has no lateral area (lx %g, ly %g)", f->box.lx,
                    f->box.ly);
  size_t nl = pr->par.nfixed ? pr->par.nfixed : profile_layers_needed(pr, f);
  gw_status st = profile_reserve(pr, nl ? nl : 1);
  if (st != GW_OK)
    return st;
  for (size_t k = 0; k < nl; k++) {
    pr->phi[k] = 0.0;
    pr->count[k] = 0;
  }
  pr->nlayer = nl;
  pr->area = area;
  pr->lost = 0;
  if (nl == 0)
    return GW_OK;

  // volumes first, then counts of centres, then normalise by the layer volume
  for (size_t i = 0; i < f->n; i++) {
    double z = f->pos[3 * i + 2];
    pr->lost += (size_t)profile_add_sphere(pr, z, pr->phi, nl);
    double kc = floor((z - pr->par.zbase) / pr->par.dz);
    if (kc >= 0.0 && kc < (double)nl)
      pr->count[(size_t)kc]++;
  }
  double layer_volume = area * pr->par.dz;
  for (size_t k = 0; k < nl; k++)
    pr->phi[k] /= layer_volume;
  return GW_OK;
}
