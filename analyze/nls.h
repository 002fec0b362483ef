/* analyze/nls.h -- internal: one weighted nonlinear least-squares fit with GSL's
 * gsl_multifit_nlinear (trust region, Levenberg-Marquardt), shared by the step fit and
 * the compaction laws.  Not part of the public API.
 */
#ifndef GW_ANALYZE_NLS_H
#define GW_ANALYZE_NLS_H

#include <stddef.h>

#include "gw_core.h"

#define GW_NLS_MAXP 6

/* Model value at x and its gradient with respect to the np parameters. */
typedef void (*gw_nls_model)(const double *p, double x, double *val, double *grad,
                             const void *user);

/* A fitting problem: n points (x, y, optional sigma) and a model of np parameters. */
typedef struct gw_nls_problem {
  size_t n;
  int np;
  const double *x, *y;
  const double *sigma; /* n, nullable: unweighted */
  gw_nls_model model;
  const void *user;
  int max_iter;
  double xtol, gtol, ftol;
  int scale_cov;            /* scale covariance by chi2/dof (forced when sigma is NULL) */
  const char *const *names; /* np parameter names for messages, nullable */
} gw_nls_problem;

/* The result of a fit. */
typedef struct gw_nls_result {
  double p[GW_NLS_MAXP];
  double cov[GW_NLS_MAXP * GW_NLS_MAXP]; /* np x np */
  double chi2;
  int dof;
  int iter;
  int info; /* GSL stopping reason (1 xtol, 2 gtol, 3 ftol) */
} gw_nls_result;

/* Fit from the starting point p0; GW_ERR_NUMERIC on no convergence or a singular fit. */
gw_status gw_nls_solve(const gw_nls_problem *pb, const double *p0, gw_nls_result *out);

/* Sum of squared (weighted) residuals of the model at p. */
double gw_nls_chi2(const gw_nls_problem *pb, const double *p);

#endif /* GW_ANALYZE_NLS_H */
