/* core/box.c -- box geometry: periodic wrapping, minimum-image separations (the inline
 * forms are in gw_core.h), sphere-slab volumes and packing fractions, class names. */
#include <math.h>

#include "gw_core.h"

static double wrap1(double x, double l)
{
  double w = x - l * floor(x / l);
  return w >= l ? 0.0 : w; /* floor rounding can land exactly on l */
}

void gw_box_wrap(const gw_box *box, double p[3])
{
  p[0] = wrap1(p[0], box->lx);
  p[1] = wrap1(p[1], box->ly);
}

double gw_box_delta(const gw_box *box, const double a[3], const double b[3], double d[3])
{
  d[0] = b[0] - a[0];
  d[1] = b[1] - a[1];
  d[2] = b[2] - a[2];
  d[0] -= box->lx * nearbyint(d[0] / box->lx);
  d[1] -= box->ly * nearbyint(d[1] / box->ly);
  return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

double gw_slab_volume(double zc, double r, double a, double b)
{
  double u1 = fmax(a - zc, -r);
  double u2 = fmin(b - zc, r);
  if (!(u2 > u1))
    return 0.0;
  return gw_cap_primitive(u2, r) - gw_cap_primitive(u1, r);
}

double gw_slab_phi(const double *pos, size_t n, double lx, double ly, double r, double a, double b)
{
  double vol = 0.0;
  for (size_t i = 0; i < n; i++)
    vol += gw_slab_volume(pos[3 * i + 2], r, a, b);
  return vol / (lx * ly * (b - a));
}

double gw_mean_height(const double *pos, size_t n)
{
  double sum = 0.0;
  for (size_t i = 0; i < n; i++)
    sum += pos[3 * i + 2];
  return n ? sum / (double)n : 0.0;
}

const char *gw_class_label(int k)
{
  static const char *const names[GW_CLASS_COUNT] = {"disordered", "fcc", "hcp", "bcc", "ico"};
  return k >= 0 && k < GW_CLASS_COUNT ? names[k] : "unknown";
}
