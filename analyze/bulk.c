/* analyze/bulk.c -- per-frame bulk measures: the mean height Z, the top surface, and the
 * exact packing fraction of the central zone 0.2Z-1.8Z (the seed's "0.8Z" read as the zone
 * symmetric about Z that its "central 80 %" describes; docs/RESULTS.md).
 */
#include <math.h>

#include "gw_analyze.h"

gw_bulk_params gw_bulk_params_default(void)
{
  gw_bulk_params p = {.zone_lo = 0.2, .zone_hi = 1.8, .radius = 0.5};
  return p;
}

/* check a frame that a bulk measure is about to read */
static gw_status bulk_check_frame(const gw_frame *f, double r)
{
  if (f->n == 0)
    return gw_error(GW_ERR_ARG, "frame has no spheres");
  if (!(f->box.lx > 0.0) || !(f->box.ly > 0.0))
    return gw_error(GW_ERR_ARG, "frame box has no lateral area (lx %g, ly %g)", f->box.lx,
                    f->box.ly);
  if (!(r > 0.0))
    return gw_error(GW_ERR_ARG, "sphere radius must be positive, got %g", r);
  return GW_OK;
}

gw_status gw_phi_between(const gw_frame *f, double r, double a, double b, double *phi)
{
  gw_status st = bulk_check_frame(f, r);
  if (st != GW_OK)
    return st;
  if (!(b > a))
    return gw_error(GW_ERR_ARG, "zone [%g, %g] is empty", a, b);
  *phi = gw_slab_phi(f->pos, f->n, f->box.lx, f->box.ly, r, a, b);
  return GW_OK;
}

gw_status gw_bulk_compute(const gw_bulk_params *par, const gw_frame *f, gw_bulk *out)
{
  gw_status st = bulk_check_frame(f, par->radius);
  if (st != GW_OK)
    return st;
  if (!(par->zone_hi > par->zone_lo) || par->zone_lo < 0.0)
    return gw_error(GW_ERR_ARG, "central zone %gZ-%gZ is empty", par->zone_lo, par->zone_hi);

  // equal spheres: the volume-weighted mean height is the mean centre height
  double top = -INFINITY;
  for (size_t i = 0; i < f->n; i++)
    top = fmax(top, f->pos[3 * i + 2]);
  out->n = f->n;
  out->area = f->box.lx * f->box.ly;
  out->Z = gw_mean_height(f->pos, f->n);
  out->top = top + par->radius;
  out->h0 = par->zone_lo * out->Z;
  out->h1 = par->zone_hi * out->Z;
  if (!(out->Z > 0.0))
    return gw_error(GW_ERR_ARG, "mean height %g is not above the base", out->Z);
  st = gw_phi_between(f, par->radius, out->h0, out->h1, &out->phi);
  if (st != GW_OK)
    return st;
  out->phiZ = out->phi * out->Z;
  return GW_OK;
}
