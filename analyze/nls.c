/* analyze/nls.c -- weighted nonlinear least squares through gsl_multifit_nlinear.
 *
 * Residuals are (model - y) / sigma, so chi2 = |f|^2 and the covariance (J^T J)^-1 is in
 * the parameters' own units.  GSL's error handler is switched off for the duration of a fit
 * (its default aborts the program) and every failure becomes a gw_status with a message.
 */
#include <math.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "nls.h"

#define NLS_EPSREL 1e-10

/* residual vector for GSL */
static int nls_f(const gsl_vector *p, void *data, gsl_vector *f)
{
  const gw_nls_problem *pb = data;
  double val, grad[GW_NLS_MAXP];
  for (size_t i = 0; i < pb->n; i++) {
    pb->model(p->data, pb->x[i], &val, grad, pb->user);
    double s = pb->sigma ? pb->sigma[i] : 1.0;
    gsl_vector_set(f, i, (val - pb->y[i]) / s);
  }
  return GSL_SUCCESS;
}

/* Jacobian of the residuals for GSL */
static int nls_df(const gsl_vector *p, void *data, gsl_matrix *J)
{
  const gw_nls_problem *pb = data;
  double val, grad[GW_NLS_MAXP];
  for (size_t i = 0; i < pb->n; i++) {
    pb->model(p->data, pb->x[i], &val, grad, pb->user);
    double s = pb->sigma ? pb->sigma[i] : 1.0;
    for (int k = 0; k < pb->np; k++)
      gsl_matrix_set(J, i, (size_t)k, grad[k] / s);
  }
  return GSL_SUCCESS;
}

double gw_nls_chi2(const gw_nls_problem *pb, const double *p)
{
  double chi2 = 0.0, val, grad[GW_NLS_MAXP];
  for (size_t i = 0; i < pb->n; i++) {
    pb->model(p, pb->x[i], &val, grad, pb->user);
    double r = (val - pb->y[i]) / (pb->sigma ? pb->sigma[i] : 1.0);
    chi2 += r * r;
  }
  return chi2;
}

/* check the data before GSL sees it */
static gw_status nls_check(const gw_nls_problem *pb)
{
  if (pb->np < 1 || pb->np > GW_NLS_MAXP)
    return gw_error(GW_ERR_ARG, "a fit needs 1 to %d parameters, got %d", GW_NLS_MAXP, pb->np);
  if (pb->n <= (size_t)pb->np)
    return gw_error(GW_ERR_ARG, "a fit of %d parameters needs more than %d points, got %zu", pb->np,
                    pb->np, pb->n);
  for (size_t i = 0; i < pb->n; i++) {
    if (!isfinite(pb->x[i]) || !isfinite(pb->y[i]))
      return gw_error(GW_ERR_ARG, "fit point %zu is not finite", i);
    if (pb->sigma && !(pb->sigma[i] > 0.0 && isfinite(pb->sigma[i])))
      return gw_error(GW_ERR_ARG, "fit point %zu has error %g; errors must be positive", i,
                      pb->sigma[i]);
  }
  return GW_OK;
}

/* copy the covariance out, scaled, and check that every parameter is determined */
static gw_status nls_covariance(const gw_nls_problem *pb, gsl_multifit_nlinear_workspace *w,
                                gw_nls_result *out)
{
  size_t np = (size_t)pb->np;
  gsl_matrix *cov = gsl_matrix_alloc(np, np);
  if (!cov)
    return gw_error(GW_ERR_NOMEM, "out of memory for a covariance matrix");
  // columns of J below NLS_EPSREL of the largest count as dependent: GSL zeroes their
  // rows of the covariance, which marks a parameter the data do not determine
  int rc = gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), NLS_EPSREL, cov);
  double scale = (pb->scale_cov || !pb->sigma) ? out->chi2 / out->dof : 1.0;
  gw_status st = GW_OK;
  for (size_t a = 0; a < np && st == GW_OK; a++) {
    double d = rc == GSL_SUCCESS ? gsl_matrix_get(cov, a, a) : NAN;
    if (!isfinite(d) || !(d > 0.0))
      st = pb->names ? gw_error(GW_ERR_NUMERIC,
                                "fit covariance is singular: %s is not "
                                "determined by the data",
                                pb->names[a])
                     : gw_error(GW_ERR_NUMERIC,
                                "fit covariance is singular: parameter %zu "
                                "is not determined by the data",
                                a);
  }
  for (size_t a = 0; a < np && st == GW_OK; a++)
    for (size_t b = 0; b < np; b++)
      out->cov[a * np + b] = scale * gsl_matrix_get(cov, a, b);
  gsl_matrix_free(cov);
  return st;
}

/* run the driver and collect the result */
static gw_status nls_run(const gw_nls_problem *pb, gsl_multifit_nlinear_workspace *w,
                         const double *p0, gw_nls_result *out)
{
  gsl_vector_const_view p0v = gsl_vector_const_view_array(p0, (size_t)pb->np);
  gsl_multifit_nlinear_fdf fdf = {
      .f = nls_f, .df = nls_df, .fvv = NULL, .n = pb->n, .p = (size_t)pb->np, .params = (void *)pb};
  int info = 0;
  int rc = gsl_multifit_nlinear_init(&p0v.vector, &fdf, w);
  if (rc == GSL_SUCCESS)
    rc = gsl_multifit_nlinear_driver((size_t)pb->max_iter, pb->xtol, pb->gtol, pb->ftol, NULL, NULL,
                                     &info, w);
  out->iter = (int)gsl_multifit_nlinear_niter(w);
  out->info = info;
  // the last position is kept even on failure, so a caller can see where it went
  const gsl_vector *p = gsl_multifit_nlinear_position(w);
  for (int k = 0; k < pb->np; k++)
    out->p[k] = gsl_vector_get(p, (size_t)k);
  if (rc == GSL_EMAXITER)
    return gw_error(GW_ERR_NUMERIC, "fit did not converge in %d iterations", pb->max_iter);
  if (rc != GSL_SUCCESS)
    return gw_error(GW_ERR_NUMERIC, "fit failed: %s", gsl_strerror(rc));
  double chi2;
  gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &chi2);
  out->chi2 = chi2;
  out->dof = (int)(pb->n - (size_t)pb->np);
  for (int k = 0; k < pb->np; k++)
    if (!isfinite(out->p[k]))
      return gw_error(GW_ERR_NUMERIC, "fit diverged: parameter %d is not finite", k);
  return nls_covariance(pb, w, out);
}

gw_status gw_nls_solve(const gw_nls_problem *pb, const double *p0, gw_nls_result *out)
{
  gw_status st = nls_check(pb);
  if (st != GW_OK)
    return st;
  gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
  gsl_error_handler_t *old = gsl_set_error_handler_off();
  gsl_multifit_nlinear_workspace *w =
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, pb->n, (size_t)pb->np);
  if (!w) {
    gsl_set_error_handler(old);
    return gw_error(GW_ERR_NOMEM, "out of memory for a fit of %zu points", pb->n);
  }
  st = nls_run(pb, w, p0, out);
  gsl_multifit_nlinear_free(w);
  gsl_set_error_handler(old);
  return st;
}
