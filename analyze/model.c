/* analyze/model.c -- the consolidation-wave model of the seed (its eqs. 1-8).
 *
 * A front at zmax separates a bed at phimax below from the initial density phi0 above.
 * Mass conservation (eq. 1) gives the surface z0 = z00 - (phimax - phi0) zmax / phi0, the
 * mean height follows from eq. 2, and the central-zone density is the exact average of
 * the two-density profile over [0.2Z, 1.8Z], which is eqs. 3-5 whenever the zone lies
 * inside the bed (it does here: 1.8Z <= z0 for a front below the surface).
 *
 * Everything is written in terms of the front, never of the surface's progress
 * s = 1 - z0/z00: eq. 8's coefficient phi0/(phimax - phi0) always multiplies
 * s = (phimax - phi0) zmax / (phi0 z00), and the product c s = zmax / z00 is taken
 * directly, so phimax -> phi0 (and phimax = phi0 exactly) is finite and continuous.
 */
#include <math.h>
#include <stdlib.h>

#include "gw_analyze.h"

gw_wave_params gw_wave_params_make(double phi0, double phimax, double z00)
{
  gw_wave_params p = {.phi0 = phi0, .phimax = phimax, .z00 = z00, .zone_lo = 0.2, .zone_hi = 1.8};
  return p;
}

gw_status gw_wave_check(const gw_wave_params *par)
{
  if (!(par->phi0 > 0.0 && par->phi0 < 1.0) || !(par->phimax > 0.0 && par->phimax < 1.0))
    return gw_error(GW_ERR_ARG, "model densities must lie in (0, 1): phi0 %g, phimax %g", par->phi0,
                    par->phimax);
  if (!(par->z00 > 0.0) || !isfinite(par->z00))
    return gw_error(GW_ERR_ARG, "initial surface height must be positive, got %g", par->z00);
  if (!(par->zone_lo >= 0.0 && par->zone_hi > par->zone_lo && par->zone_hi <= 2.0))
    return gw_error(GW_ERR_ARG, "central zone %gZ-%gZ must lie inside [0, 2Z]", par->zone_lo,
                    par->zone_hi);
  return GW_OK;
}

double gw_wave_zfinal(const gw_wave_params *par)
{
  return par->phi0 * par->z00 / par->phimax;
}

/* length of the overlap of [a, b] and [c, d] */
static double overlap(double a, double b, double c, double d)
{
  return fmax(0.0, fmin(b, d) - fmax(a, c));
}

void gw_wave_eval(const gw_wave_params *par, double zmax, gw_wave_state *out)
{
  double dphi = par->phimax - par->phi0, zf = gw_wave_zfinal(par);
  double zm = fmin(fmax(zmax, 0.0), zf);

  // eq. 1 (mass conservation) and eq. 2 (mean height), with phi0(t) = phi0(0) = phi0
  double z0 = par->z00 - dphi * zm / par->phi0;
  double Z = (dphi * zm * zm + par->phi0 * z0 * z0) / (2.0 * par->phi0 * par->z00);

  // eqs. 3-5: the zone average of phimax below the front and phi0 between front and top
  double h0 = par->zone_lo * Z, h1 = par->zone_hi * Z;
  double mass = par->phimax * overlap(h0, h1, 0.0, zm) + par->phi0 * overlap(h0, h1, zm, z0);
  out->zmax = zm;
  out->z0 = z0;
  out->Z = Z;
  out->h0 = h0;
  out->h1 = h1;
  out->phi = mass / (h1 - h0);
  out->regime = zm < h0 ? 0 : (zm < h1 ? 1 : 2);

  // phimax Z(inf) = phi0 Z(0) (eq. 7) with Z(0) = z00 / 2 (eq. 6)
  out->product = out->phi * Z / (par->phi0 * 0.5 * par->z00);
}

double gw_wave_eq8(const gw_wave_params *par, double zmax)
{
  double dphi = par->phimax - par->phi0;
  double s = dphi * zmax / (par->phi0 * par->z00); // 1 - z0(t)/z0(0)
  double cs = zmax / par->z00;                     // phi0/(phimax - phi0) * s, exactly
  double first = 1.0 - s;
  return first * first + cs * s;
}

/* chi2 of the model with front speed v against phi(t) */
static double speed_chi2(const gw_wave_params *par, size_t n, const double *t, const double *phi,
                         const double *sigma, double v)
{
  double c = 0.0;
  for (size_t i = 0; i < n; i++) {
    gw_wave_state s;
    gw_wave_eval(par, v * t[i], &s);
    double r = (s.phi - phi[i]) / (sigma ? sigma[i] : 1.0);
    c += r * r;
  }
  return c;
}

/* golden-section refinement of a bracketed minimum of chi2 in ln v */
static double speed_golden(const gw_wave_params *par, size_t n, const double *t, const double *phi,
                           const double *sigma, double a, double b)
{
  const double g = 0.618033988749895;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = speed_chi2(par, n, t, phi, sigma, exp(c));
  double fd = speed_chi2(par, n, t, phi, sigma, exp(d));
  for (int it = 0; it < 100 && b - a > 1e-10; it++) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = speed_chi2(par, n, t, phi, sigma, exp(c));
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = speed_chi2(par, n, t, phi, sigma, exp(d));
    }
  }
  return exp(0.5 * (a + b));
}

/* the speed on one side of v where chi2 has risen by dchi (bisection, v stays positive) */
static double speed_edge(const gw_wave_params *par, size_t n, const double *t, const double *phi,
                         const double *sigma, double v, double target, double dir)
{
  double lo = 0.0, hi = 1.0;
  // grow the step (in ln v) until chi2 passes the target, then bisect
  while (hi < 50.0 && speed_chi2(par, n, t, phi, sigma, v * exp(dir * hi)) < target)
    hi *= 2.0;
  for (int it = 0; it < 60; it++) {
    double mid = 0.5 * (lo + hi);
    if (speed_chi2(par, n, t, phi, sigma, v * exp(dir * mid)) < target)
      lo = mid;
    else
      hi = mid;
  }
  return v * exp(dir * 0.5 * (lo + hi));
}

/* The model is piecewise in the front position, so chi2(v) has kinks: a grid in ln v
 * brackets the minimum, golden sections refine it, and the error is read off where chi2
 * has risen by chi2/dof on each side (half the distance between them), not from a
 * derivative. */
gw_status gw_wave_fit_speed(const gw_wave_params *par, size_t n, const double *t, const double *phi,
                            const double *sigma, gw_wave_speed_fit *out)
{
  gw_status st = gw_wave_check(par);
  if (st != GW_OK)
    return st;
  if (n < 2)
    return gw_error(GW_ERR_ARG, "a speed fit needs at least 2 points, got %zu", n);
  double tmax = 0.0, tpos = INFINITY;
  for (size_t i = 0; i < n; i++) {
    if (!(t[i] >= 0.0) || !isfinite(phi[i]) || (sigma && !(sigma[i] > 0.0)))
      return gw_error(GW_ERR_ARG, "speed-fit point %zu is not usable", i);
    tmax = fmax(tmax, t[i]);
    tpos = t[i] > 0.0 ? fmin(tpos, t[i]) : tpos;
  }
  if (!(tmax > 0.0))
    return gw_error(GW_ERR_ARG, "a speed fit needs times after t = 0");
  if (!(fabs(par->phimax - par->phi0) > 0.0))
    return gw_error(GW_ERR_NUMERIC, "phimax = phi0: the front leaves no trace, its speed "
                                    "is not determined");
  // from a front that would take 100 runs to arrive to one that arrives at the first time
  double zf = gw_wave_zfinal(par), l0 = log(zf / (100.0 * tmax)), l1 = log(zf / tpos);
  enum { NG = 200 };
  int best = 0;
  double cbest = INFINITY;
  for (int k = 0; k < NG; k++) {
    double c = speed_chi2(par, n, t, phi, sigma, exp(l0 + (l1 - l0) * k / (NG - 1)));
    if (c < cbest) {
      cbest = c;
      best = k;
    }
  }
  double step = (l1 - l0) / (NG - 1);
  double a = l0 + step * (best > 0 ? best - 1 : 0);
  double b = l0 + step * (best < NG - 1 ? best + 1 : best);
  out->v = speed_golden(par, n, t, phi, sigma, a, b);
  out->chi2 = speed_chi2(par, n, t, phi, sigma, out->v);
  out->dof = (int)n - 1;
  out->chi2_red = out->chi2 / out->dof;
  double rise = out->chi2_red > 0.0 ? out->chi2_red : 1.0;
  double vlo = speed_edge(par, n, t, phi, sigma, out->v, out->chi2 + rise, -1.0);
  double vhi = speed_edge(par, n, t, phi, sigma, out->v, out->chi2 + rise, 1.0);
  out->v_err = 0.5 * (vhi - vlo);
  if (best == 0 || best == NG - 1)
    return gw_error(GW_ERR_NUMERIC,
                    "front speed not bracketed: the best speed %g lies at "
                    "the edge of [%g, %g]",
                    out->v, exp(l0), exp(l1));
  return GW_OK;
}

gw_status gw_wave_path_points(size_t n, const double *t, const double *h, gw_wave_path *out)
{
  out->n = 0;
  out->t = out->h = NULL;
  out->tail_speed = 0.0;
  gw_ensemble *e;
  gw_status st = gw_ensemble_alloc(1, &e);
  for (size_t r = 0; st == GW_OK && r < n; r++) {
    if (isfinite(h[r]) && isfinite(t[r]))
      st = gw_ensemble_add(e, (long long)t[r], &h[r], NULL);
  }
  if (st == GW_OK && e->ngroup > 0) {
    out->t = malloc(2 * e->ngroup * sizeof *out->t);
    if (!out->t)
      st = gw_error(GW_ERR_NOMEM, "out of memory for a front path of %zu points", e->ngroup);
  }
  if (st == GW_OK && out->t) {
    out->h = out->t + e->ngroup;
    out->n = e->ngroup;
    for (size_t g = 0; g < e->ngroup; g++) {
      out->t[g] = (double)e->key[g];
      out->h[g] = gw_ensemble_mean(e, g, 0);
    }
  }
  // continue past the data with the mean speed of the last third of the points
  if (st == GW_OK && out->n >= 2) {
    size_t i0 = out->n - 1 - (out->n - 1) / 3 - 1;
    double dt = out->t[out->n - 1] - out->t[i0];
    out->tail_speed = dt > 0.0 ? fmax(0.0, (out->h[out->n - 1] - out->h[i0]) / dt) : 0.0;
  }
  gw_ensemble_free(e);
  return st;
}

double gw_wave_path_at(const gw_wave_path *p, double t)
{
  if (p->n == 0)
    return p->speed * fmax(t, 0.0);
  if (t <= p->t[0])
    return p->t[0] > 0.0 ? p->h[0] * fmax(t, 0.0) / p->t[0] : p->h[0];
  for (size_t i = 1; i < p->n; i++) {
    if (t <= p->t[i]) {
      double a = (t - p->t[i - 1]) / (p->t[i] - p->t[i - 1]);
      return p->h[i - 1] + a * (p->h[i] - p->h[i - 1]);
    }
  }
  return p->h[p->n - 1] + p->tail_speed * (t - p->t[p->n - 1]);
}

void gw_wave_path_free(gw_wave_path *p)
{
  free(p->t);
  p->t = p->h = NULL;
  p->n = 0;
}
