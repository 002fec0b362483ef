/* analyze/step.c -- smooth-step fits y = lo + (hi - lo) S((x - h) / w), used for the
 * consolidation front here and for the crystalline front of order/ (gw_order.h).
 *
 * The fit (docs/ORDER.md, 'Fitting a front: the smooth step'): starting values from the
 * data (plateaus from the outer quarters, height from the model-free midpoint, a width
 * well above the point spacing because Levenberg-Marquardt stalls on a too-sharp tanh),
 * parameters of order one in natural units, covariance scaled by chi2/dof.  A negative
 * width is the same step with the plateaus swapped and is folded back; a step whose height
 * leaves the data range or whose width exceeds it is a failure, not a number.
 */
#include <math.h>
#include <stdlib.h>

#include "gw_analyze.h"
#include "nls.h"

enum { STEP_H, STEP_W, STEP_LO, STEP_HI, STEP_NP };
static const char *const step_names[STEP_NP] = {"height h", "width w", "lower plateau",
                                                "upper plateau"};
static const char *const step_names_wfixed[3] = {"height h", "lower plateau", "upper plateau"};

gw_step_params gw_step_params_default(void)
{
  gw_step_params p = {.shape = GW_STEP_TANH,
                      .w0 = 0.0,
                      .max_iter = 200,
                      .xtol = 1e-8,
                      .gtol = 1e-8,
                      .ftol = 1e-10,
                      .scale_cov = 1,
                      .correlated = 1,
                      .corr_length = 0.0,
                      .w_min = 0.0};
  return p;
}

/* S(u) and its derivative */
static void step_shape(gw_step_shape shape, double u, double *s, double *ds)
{
  if (shape == GW_STEP_ERF) {
    *s = 0.5 * (1.0 + erf(u));
    *ds = exp(-u * u) / sqrt(GW_PI);
    return;
  }
  double t = tanh(u);
  *s = 0.5 * (1.0 + t);
  *ds = 0.5 * (1.0 - t * t);
}

double gw_step_eval(gw_step_shape shape, double x, double h, double w, double lo, double hi)
{
  double s, ds;
  step_shape(shape, (x - h) / w, &s, &ds);
  return lo + (hi - lo) * s;
}

/* what the model callbacks need: the shape, and the width when it is held fixed */
typedef struct step_user {
  gw_step_shape shape;
  double wfix;
} step_user;

/* the model for gw_nls_solve: p = (h, w, lo, hi) */
static void step_model(const double *p, double x, double *val, double *grad, const void *user)
{
  const step_user *su = user;
  double w = p[STEP_W], u = (x - p[STEP_H]) / w, s, ds;
  step_shape(su->shape, u, &s, &ds);
  double amp = p[STEP_HI] - p[STEP_LO];
  *val = p[STEP_LO] + amp * s;
  grad[STEP_H] = -amp * ds / w;
  grad[STEP_W] = -amp * ds * u / w;
  grad[STEP_LO] = 1.0 - s;
  grad[STEP_HI] = s;
}

/* the same with the width held at su->wfix: p = (h, lo, hi) */
static void step_model_wfixed(const double *p, double x, double *val, double *grad,
                              const void *user)
{
  const step_user *su = user;
  double q[STEP_NP] = {p[0], su->wfix, p[1], p[2]}, g[STEP_NP];
  step_model(q, x, val, g, user);
  grad[0] = g[STEP_H];
  grad[1] = g[STEP_LO];
  grad[2] = g[STEP_HI];
}

/* mean of y over points [i0, i1) */
static double mean_range(const double *y, size_t i0, size_t i1)
{
  double s = 0.0;
  for (size_t i = i0; i < i1; i++)
    s += y[i];
  return s / (double)(i1 - i0);
}

/* moving average over 2*half+1 points, shrinking at the ends */
static void smooth_moving(size_t n, const double *y, size_t half, double *out)
{
  for (size_t i = 0; i < n; i++) {
    size_t i0 = i > half ? i - half : 0, i1 = i + half + 1 < n ? i + half + 1 : n;
    out[i] = mean_range(y, i0, i1);
  }
}

/* crossings of level by s[] (a change of side), linearly interpolated, into c[] */
static size_t level_crossings(size_t n, const double *x, const double *s, double level, double *c)
{
  size_t m = 0;
  for (size_t i = 0; i + 1 < n; i++) {
    double a = s[i] - level, b = s[i + 1] - level;
    if ((a < 0.0) != (b < 0.0))
      c[m++] = x[i] + (x[i + 1] - x[i]) * a / (a - b);
  }
  return m;
}

/* contrast of a split at height c: mean of y below minus mean above */
static double split_contrast(size_t n, const double *x, const double *y, double c)
{
  double sb = 0.0, sa = 0.0;
  size_t nb = 0;
  for (size_t i = 0; i < n; i++) {
    if (x[i] < c) {
      sb += y[i];
      nb++;
    } else {
      sa += y[i];
    }
  }
  if (nb == 0 || nb == n)
    return 0.0;
  return sb / (double)nb - sa / (double)(n - nb);
}

/* Noise makes the smoothed profile cross its midpoint more than once; of all the
 * crossings the front is the one that best splits the data into a low and a high part,
 * i.e. with the largest contrast between the means on its two sides (in the direction of
 * the plateaus). */
gw_status gw_step_midpoint(size_t n, const double *x, const double *y, size_t half, double *h)
{
  if (n < 4)
    return gw_error(GW_ERR_ARG, "a step midpoint needs at least 4 points, got %zu", n);
  double *s = malloc(2 * n * sizeof *s);
  if (!s)
    return gw_error(GW_ERR_NOMEM, "out of memory smoothing %zu points", n);
  double *c = s + n;
  smooth_moving(n, y, half, s);
  size_t q = n / 4 ? n / 4 : 1;
  double lo = mean_range(s, 0, q), hi = mean_range(s, n - q, n), dir = lo > hi ? 1.0 : -1.0;
  size_t m = level_crossings(n, x, s, 0.5 * (lo + hi), c);
  gw_status st = GW_OK;
  if (!(fabs(hi - lo) > 0.0) || m == 0) {
    st = gw_error(GW_ERR_NUMERIC, "no step: the smoothed profile never crosses its midpoint");
  } else {
    size_t best = 0;
    for (size_t k = 1; k < m; k++)
      if (dir * split_contrast(n, x, y, c[k]) > dir * split_contrast(n, x, y, c[best]))
        best = k;
    *h = c[best];
  }
  free(s);
  return st;
}

/* starting point: plateaus from the outer quarters, h from the midpoint, a broad width */
static void step_start(const gw_step_params *par, size_t n, const double *x, const double *y,
                       double *p0)
{
  size_t q = n / 4 ? n / 4 : 1;
  double range = x[n - 1] - x[0], spacing = range / (double)(n - 1);
  p0[STEP_LO] = mean_range(y, 0, q);
  p0[STEP_HI] = mean_range(y, n - q, n);
  if (gw_step_midpoint(n, x, y, 1, &p0[STEP_H]) != GW_OK)
    p0[STEP_H] = 0.5 * (x[0] + x[n - 1]);
  p0[STEP_W] = par->w0 > 0.0 ? par->w0 : fmax(0.1 * range, 2.0 * spacing);
  gw_error_clear();
}

/* fold a negative width into swapped plateaus and copy the result out */
static void step_store(const gw_nls_result *r, gw_step_fit *out)
{
  int sw = r->p[STEP_W] < 0.0;
  int ilo = sw ? STEP_HI : STEP_LO, ihi = sw ? STEP_LO : STEP_HI;
  out->h = r->p[STEP_H];
  out->w = fabs(r->p[STEP_W]);
  out->lo = r->p[ilo];
  out->hi = r->p[ihi];
  out->h_err = sqrt(r->cov[STEP_H * STEP_NP + STEP_H]);
  out->w_err = sqrt(r->cov[STEP_W * STEP_NP + STEP_W]);
  out->lo_err = sqrt(r->cov[ilo * STEP_NP + ilo]);
  out->hi_err = sqrt(r->cov[ihi * STEP_NP + ihi]);
  out->w_fixed = 0;
  out->chi2 = r->chi2;
  out->dof = r->dof;
  out->chi2_red = r->chi2 / r->dof;
  out->iter = r->iter;
}

/* copy a fixed-width result (p = h, lo, hi) out */
static void step_store_wfixed(const gw_nls_result *r, double w, gw_step_fit *out)
{
  out->h = r->p[0];
  out->w = w;
  out->lo = r->p[1];
  out->hi = r->p[2];
  out->h_err = sqrt(r->cov[0]);
  out->w_err = NAN;
  out->lo_err = sqrt(r->cov[4]);
  out->hi_err = sqrt(r->cov[8]);
  out->w_fixed = 1;
  out->chi2 = r->chi2;
  out->dof = r->dof;
  out->chi2_red = r->chi2 / r->dof;
  out->iter += r->iter;
}

/* autocorrelation of residuals r[] at lag k */
static double autocorr(size_t n, const double *r, size_t k)
{
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < n; i++) {
    den += r[i] * r[i];
    num += i >= k ? r[i] * r[i - k] : 0.0;
  }
  return den > 0.0 ? num / den : 0.0;
}

/* Widen the errors for correlated residuals: the variance of a mean of correlated values
 * grows by 1 + 2 sum_k rho_k, summed over the initial run of positive autocorrelations
 * (Geyer's initial positive sequence), which neither assumes a correlation shape nor
 * picks up the noise of long lags. */
static gw_status step_correlation(const gw_step_params *par, const gw_nls_problem *pb,
                                  gw_step_fit *out)
{
  double *r = malloc(pb->n * sizeof *r);
  if (!r)
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu residuals", pb->n);
  for (size_t i = 0; i < pb->n; i++)
    r[i] = (gw_step_eval(par->shape, pb->x[i], out->h, out->w, out->lo, out->hi) - pb->y[i]) /
           (pb->sigma ? pb->sigma[i] : 1.0);
  out->rho1 = autocorr(pb->n, r, 1);
  double sum = 0.0;
  for (size_t k = 1; k < pb->n / 4; k++) {
    double rho = autocorr(pb->n, r, k);
    if (!(rho > 0.0))
      break;
    sum += rho;
  }
  free(r);
  // values that are averages over overlapping windows L wide, dx apart, correlate as
  // 1 - k dx / L: the least correlation such data can have
  double dx = (pb->x[pb->n - 1] - pb->x[0]) / (double)(pb->n - 1), floor_sum = 0.0;
  for (int k = 1; k * dx < par->corr_length; k++)
    floor_sum += 1.0 - k * dx / par->corr_length;
  out->inflate = par->correlated ? sqrt(1.0 + 2.0 * fmax(sum, floor_sum)) : 1.0;
  out->h_err *= out->inflate;
  out->w_err *= out->inflate;
  out->lo_err *= out->inflate;
  out->hi_err *= out->inflate;
  return GW_OK;
}

/* the data must be increasing in x and long enough for four parameters */
static gw_status step_check(size_t n, const double *x)
{
  if (n <= STEP_NP)
    return gw_error(GW_ERR_ARG, "a step fit of 4 parameters needs more than 4 points, got %zu", n);
  for (size_t i = 0; i + 1 < n; i++)
    if (!(x[i + 1] > x[i]))
      return gw_error(GW_ERR_ARG, "step-fit abscissae must increase (point %zu)", i + 1);
  return GW_OK;
}

/* a step sharper than the data can show: hold the width at w_min and fit the rest */
static gw_status step_refit_wfixed(gw_nls_problem *pb, step_user *su, double wmin, gw_step_fit *out)
{
  double p0[3] = {out->h, out->lo, out->hi};
  su->wfix = wmin;
  pb->np = 3;
  pb->names = step_names_wfixed;
  pb->model = step_model_wfixed;
  gw_nls_result r;
  gw_status st = gw_nls_solve(pb, p0, &r);
  if (st == GW_OK)
    step_store_wfixed(&r, wmin, out);
  return st;
}

gw_status gw_step_fit_run(const gw_step_params *par, size_t n, const double *x, const double *y,
                          const double *sigma, gw_step_fit *out)
{
  gw_status st = step_check(n, x);
  if (st != GW_OK)
    return st;
  step_user su = {.shape = par->shape, .wfix = 0.0};
  gw_nls_problem pb = {.n = n,
                       .np = STEP_NP,
                       .x = x,
                       .y = y,
                       .sigma = sigma,
                       .model = step_model,
                       .user = &su,
                       .max_iter = par->max_iter,
                       .xtol = par->xtol,
                       .gtol = par->gtol,
                       .ftol = par->ftol,
                       .scale_cov = par->scale_cov,
                       .names = step_names};
  double p0[STEP_NP], range = x[n - 1] - x[0];
  double wmin = par->w_min > 0.0 ? par->w_min : 0.5 * range / (double)(n - 1);
  step_start(par, n, x, y, p0);
  gw_nls_result r = {.p = {0}};
  for (int k = 0; k < STEP_NP; k++)
    r.p[k] = p0[k];
  st = gw_nls_solve(&pb, p0, &r);
  if (st == GW_OK)
    step_store(&r, out);
  // a too-sharp step leaves h undetermined between two points: fix the width instead
  if ((st == GW_OK && out->w < wmin) || (st == GW_ERR_NUMERIC && fabs(r.p[STEP_W]) < wmin)) {
    if (st != GW_OK)
      step_store(&r, out);
    gw_error_clear();
    st = step_refit_wfixed(&pb, &su, wmin, out);
  }
  if (st != GW_OK)
    return st;
  if (!(out->h >= x[0] && out->h <= x[n - 1]) || !(out->w < range))
    return gw_error(GW_ERR_NUMERIC, "no step inside [%g, %g]: the fit put it at %g with width %g",
                    x[0], x[n - 1], out->h, out->w);
  return step_correlation(par, &pb, out);
}
