/* analyze/front.c -- the consolidation front in a layer profile, and its speed.
 *
 * The base layering (the first diameter or so is ordered by the flat base) and the free
 * surface (where phi falls to zero) are both steps of their own, so the fit window leaves
 * them out; what is left is the dense-below, loose-above profile of the front.  The fit is
 * the reusable smooth step of step.c; the model-free midpoint crossing is an independent
 * check.  A frame without a resolvable front is reported in the result, not as an error,
 * because early and late frames legitimately have none.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_fit.h>

#include "gw_analyze.h"

gw_front_params gw_front_params_default(void)
{
  gw_front_params p = {.step = gw_step_params_default(),
                       .base_skip = 1.0,
                       .top_skip = 1.5,
                       .smooth = 1.0,
                       .min_signif = 5.0,
                       .denser_below = 1};
  // a sphere spans one diameter of layers, so layer values correlate over that length
  p.step.corr_length = 1.0;
  return p;
}

/* first and one-past-last layer inside [zlo, zhi] */
static void front_window(size_t n, const double *z, double zlo, double zhi, size_t *i0, size_t *i1)
{
  *i0 = 0;
  while (*i0 < n && z[*i0] < zlo)
    (*i0)++;
  *i1 = *i0;
  while (*i1 < n && z[*i1] <= zhi)
    (*i1)++;
}

/* append a failure reason to the front's message */
static void front_note(gw_front *out, const char *what)
{
  size_t len = strlen(out->why);
  snprintf(out->why + len, sizeof out->why - len, "%s%s: %s", len ? "; " : "", what,
           gw_error_message());
  gw_error_clear();
}

/* a fitted step is a front only if it stands out of the noise, and goes the right way */
static int front_significant(const gw_front_params *par, gw_front *out)
{
  const gw_step_fit *f = &out->fit;
  double amp = f->lo - f->hi, err = hypot(f->lo_err, f->hi_err);
  if (par->denser_below && !(amp > 0.0)) {
    snprintf(out->why, sizeof out->why, "fit: the step is denser above (%g below, %g above)", f->lo,
             f->hi);
    return 0;
  }
  if (!(fabs(amp) >= par->min_signif * err)) {
    snprintf(out->why, sizeof out->why, "fit: step %g +- %g is below %g sigma", fabs(amp), err,
             par->min_signif);
    return 0;
  }
  return 1;
}

/* Cheap screen before the fit: the best split of the window into a lower and an upper
 * mean, in units of its standard error (residual scatter about the two levels, widened
 * for the layers' correlation).  A profile with no split standing half the required
 * significance out of its noise has no front, and the fit (which would wander for its
 * whole iteration budget on a flat profile) is not run. */
static double front_split_signif(const gw_front_params *par, size_t n, const double *z,
                                 const double *y)
{
  double tot = 0.0, tot2 = 0.0, below = 0.0, best = 0.0;
  for (size_t i = 0; i < n; i++) {
    tot += y[i];
    tot2 += y[i] * y[i];
  }
  double dx = (z[n - 1] - z[0]) / (double)(n - 1), infl = 1.0;
  for (int k = 1; k * dx < par->step.corr_length; k++)
    infl += 2.0 * (1.0 - k * dx / par->step.corr_length);
  for (size_t i = 1; i + 1 < n; i++) {
    below += y[i - 1];
    double nb = (double)i, na = (double)(n - i), mb = below / nb, ma = (tot - below) / na;
    // scatter about the two means from the total sum of squares
    double ss = tot2 - nb * mb * mb - na * ma * ma;
    double se = sqrt(fmax(ss, 0.0) / (double)(n - 2) * (1.0 / nb + 1.0 / na) * infl);
    double d = par->denser_below ? mb - ma : fabs(mb - ma);
    best = se > 0.0 ? fmax(best, d / se) : (d > 0.0 ? INFINITY : best);
  }
  return best;
}

gw_status gw_front_find(const gw_front_params *par, size_t n, const double *z, const double *y,
                        const double *sigma, double surface, gw_front *out)
{
  memset(out, 0, sizeof *out);
  out->h_mid = NAN;
  if (!(par->smooth >= 0.0) || !(par->base_skip >= 0.0) || !(par->top_skip >= 0.0))
    return gw_error(GW_ERR_ARG, "front window and smoothing lengths must be >= 0");
  size_t i0, i1;
  front_window(n, z, par->base_skip, surface - par->top_skip, &i0, &i1);
  out->npts = i1 - i0;
  out->z_lo = out->npts ? z[i0] : NAN;
  out->z_hi = out->npts ? z[i1 - 1] : NAN;
  if (out->npts < 5) {
    snprintf(out->why, sizeof out->why, "window [%g, %g] holds %zu layers, fewer than 5",
             par->base_skip, surface - par->top_skip, out->npts);
    return GW_OK;
  }
  const double *s = sigma ? sigma + i0 : NULL;
  double split = front_split_signif(par, out->npts, z + i0, y + i0);
  if (split < 0.5 * par->min_signif) {
    snprintf(out->why, sizeof out->why, "no step: the best two-level split is %.2g sigma", split);
  } else if (gw_step_fit_run(&par->step, out->npts, z + i0, y + i0, s, &out->fit) != GW_OK) {
    front_note(out, "fit");
  } else {
    out->fit_ok = front_significant(par, out);
  }
  double spacing = (out->z_hi - out->z_lo) / (double)(out->npts - 1);
  size_t half = (size_t)floor(0.5 * par->smooth / spacing + 0.5);
  out->mid_ok = gw_step_midpoint(out->npts, z + i0, y + i0, half, &out->h_mid) == GW_OK;
  if (!out->mid_ok)
    front_note(out, "midpoint");
  return GW_OK;
}

/* slope of the points of one window, weighted when errors are given */
static void speed_window(size_t m, const double *t, const double *h, const double *w, double *slope,
                         double *slope_err)
{
  double c0, c1, cov00, cov01, cov11, sumsq;
  if (w) {
    gsl_fit_wlinear(t, 1, w, 1, h, 1, m, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
    // errors from the fits are a floor: scatter beyond them widens the slope's error
    cov11 *= fmax(1.0, sumsq / (double)(m - 2));
  } else {
    gsl_fit_linear(t, 1, h, 1, m, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  }
  *slope = c1;
  *slope_err = sqrt(cov11);
}

gw_status gw_front_speed(size_t n, const double *t, const double *h, const double *err,
                         double half_window, double *speed, double *speed_err)
{
  if (!(half_window > 0.0))
    return gw_error(GW_ERR_ARG, "speed window must be positive, got %g", half_window);
  double *buf = malloc(3 * (n ? n : 1) * sizeof *buf);
  if (!buf)
    return gw_error(GW_ERR_NOMEM, "out of memory for a speed fit of %zu points", n);
  double *wt = buf, *wh = buf + n, *ww = buf + 2 * n;
  for (size_t i = 0; i < n; i++) {
    size_t m = 0;
    for (size_t j = 0; j < n; j++) {
      int ok = isfinite(h[j]) && fabs(t[j] - t[i]) <= half_window;
      if (err)
        ok = ok && err[j] > 0.0 && isfinite(err[j]);
      if (!ok)
        continue;
      wt[m] = t[j];
      wh[m] = h[j];
      ww[m++] = err ? 1.0 / (err[j] * err[j]) : 1.0;
    }
    speed[i] = speed_err[i] = NAN;
    if (m >= 3)
      speed_window(m, wt, wh, err ? ww : NULL, &speed[i], &speed_err[i]);
  }
  free(buf);
  return GW_OK;
}

gw_status gw_front_speeds(size_t n, const long long *realization, const double *t, const double *h,
                          const double *err, double half_window, double *speed, double *speed_err)
{
  double *buf = malloc(5 * (n ? n : 1) * sizeof *buf);
  size_t *which = malloc((n ? n : 1) * sizeof *which);
  char *done = calloc(n ? n : 1, 1);
  gw_status st = buf && which && done ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory for speeds");
  // one series per realization, in the rows' order (rows of several may interleave)
  for (size_t i = 0; st == GW_OK && i < n; i++) {
    if (done[i])
      continue;
    size_t m = 0;
    for (size_t j = i; j < n; j++) {
      if (!done[j] && realization[j] == realization[i]) {
        which[m] = j;
        done[j] = 1;
        buf[m] = t[j];
        buf[n + m] = h[j];
        buf[2 * n + m++] = err[j];
      }
    }
    st = gw_front_speed(m, buf, buf + n, buf + 2 * n, half_window, buf + 3 * n, buf + 4 * n);
    for (size_t k = 0; st == GW_OK && k < m; k++) {
      speed[which[k]] = buf[3 * n + k];
      speed_err[which[k]] = buf[4 * n + k];
    }
  }
  free(buf);
  free(which);
  free(done);
  return st;
}

gw_status gw_front_find_mean(const gw_front_params *par, const gw_ensemble *e, size_t g, int v0,
                             size_t n, const double *z, double surface, gw_front *out)
{
  double *y = malloc(2 * (n ? n : 1) * sizeof *y), *s = y + (n ? n : 1);
  if (!y)
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu layers", n);
  int weighted = e->count[g] >= 2;
  for (size_t k = 0; k < n; k++) {
    y[k] = gw_ensemble_mean(e, g, v0 + (int)k);
    s[k] = gw_ensemble_stderr(e, g, v0 + (int)k);
    weighted = weighted && isfinite(s[k]);
  }
  // an empty layer has no scatter; give it the smallest error seen, not zero
  double smin = INFINITY;
  for (size_t k = 0; weighted && k < n; k++)
    smin = s[k] > 0.0 ? fmin(smin, s[k]) : smin;
  for (size_t k = 0; weighted && k < n; k++)
    s[k] = s[k] > 0.0 ? s[k] : smin;
  weighted = weighted && isfinite(smin);
  gw_status st = gw_front_find(par, n, z, y, weighted ? s : NULL, surface, out);
  free(y);
  return st;
}
