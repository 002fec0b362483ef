/* core/box.c -- periodic wrapping and minimum-image separations. */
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
