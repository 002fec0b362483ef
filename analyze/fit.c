/* analyze/fit.c -- compaction laws: the inverse-logarithmic law of Knight et al. (1995)
 * and the stretched exponential, fitted with parameter errors and compared.
 *
 * Both laws are linear in their two densities once the time parameters are fixed, so the
 * start comes from a grid over (ln tau, ln B) or (ln tau, beta) with the densities solved
 * exactly at each node; the full fit then runs from the best node.  Internally tau, B and
 * beta are fitted as logarithms (they must stay positive, and Knight's B and tau are
 * strongly correlated on a linear scale); their errors are mapped back to natural units.
 */
#include <math.h>
#include <string.h>

#include "gw_analyze.h"
#include "nls.h"

enum { LAW_A, LAW_B, LAW_LN1, LAW_LN2 }; /* two densities, then two log parameters */

const char *gw_law_name(gw_law law)
{
  return law == GW_LAW_KNIGHT ? "knight" : "kww";
}

const char *gw_law_param_name(gw_law law, int k)
{
  static const char *const knight[GW_LAW_NP] = {"phi_f", "dphi", "B", "tau"};
  static const char *const kww[GW_LAW_NP] = {"phi_inf", "phi_0", "tau", "beta"};
  if (k < 0 || k >= GW_LAW_NP)
    return "";
  return law == GW_LAW_KNIGHT ? knight[k] : kww[k];
}

/* Knight law in fit parameters q = (phi_f, dphi, ln B, ln tau) */
static void knight_model(const double *q, double t, double *val, double *grad, const void *user)
{
  (void)user;
  double B = exp(q[LAW_LN1]), tau = exp(q[LAW_LN2]);
  double L = log1p(t / tau), D = 1.0 + B * L, dphi = q[LAW_B];
  *val = q[LAW_A] - dphi / D;
  grad[LAW_A] = 1.0;
  grad[LAW_B] = -1.0 / D;
  grad[LAW_LN1] = dphi * B * L / (D * D);
  grad[LAW_LN2] = -dphi * B / (D * D) * t / (tau + t);
}

/* stretched exponential in q = (phi_inf, phi_0, ln tau, ln beta) */
static void kww_model(const double *q, double t, double *val, double *grad, const void *user)
{
  (void)user;
  double tau = exp(q[LAW_LN1]), beta = exp(q[LAW_LN2]), x = t / tau;
  double g = x > 0.0 ? pow(x, beta) : 0.0, E = exp(-g), A = q[LAW_A] - q[LAW_B];
  *val = q[LAW_A] - A * E;
  grad[LAW_A] = 1.0 - E;
  grad[LAW_B] = E;
  grad[LAW_LN1] = -A * E * beta * g;
  grad[LAW_LN2] = x > 0.0 ? A * E * beta * g * log(x) : 0.0;
}

/* fit parameters to natural ones: the two log parameters are exponentiated */
static void law_natural(gw_law law, const double *q, double *p)
{
  p[LAW_A] = q[LAW_A];
  p[LAW_B] = q[LAW_B];
  if (law == GW_LAW_KNIGHT) {
    p[2] = exp(q[LAW_LN1]); // B
    p[3] = exp(q[LAW_LN2]); // tau
  } else {
    p[2] = exp(q[LAW_LN1]); // tau
    p[3] = exp(q[LAW_LN2]); // beta
  }
}

/* names of the fit parameters (the log ones as fitted), for messages */
static const char *const *law_fit_names(gw_law law)
{
  static const char *const knight[GW_LAW_NP] = {"phi_f", "dphi", "ln B", "ln tau"};
  static const char *const kww[GW_LAW_NP] = {"phi_inf", "phi_0", "ln tau", "ln beta"};
  return law == GW_LAW_KNIGHT ? knight : kww;
}

double gw_law_eval(gw_law law, const double *p, double t)
{
  if (law == GW_LAW_KNIGHT)
    return p[0] - p[1] / (1.0 + p[2] * log1p(t / p[3]));
  double g = t > 0.0 ? pow(t / p[2], p[3]) : 0.0;
  return p[0] - (p[0] - p[1]) * exp(-g);
}

/* the two basis functions multiplying the densities at fixed log parameters */
static void law_basis(gw_law law, double l1, double l2, double t, double *b0, double *b1)
{
  double q[GW_LAW_NP] = {1.0, 0.0, l1, l2}, g[GW_LAW_NP], v;
  (law == GW_LAW_KNIGHT ? knight_model : kww_model)(q, t, &v, g, NULL);
  *b0 = g[LAW_A];
  *b1 = g[LAW_B];
}

/* best densities and chi2 at fixed log parameters (weighted 2x2 normal equations) */
static double law_linear(const gw_nls_problem *pb, gw_law law, double l1, double l2, double *a,
                         double *b)
{
  double s00 = 0, s01 = 0, s11 = 0, r0 = 0, r1 = 0;
  for (size_t i = 0; i < pb->n; i++) {
    double b0, b1, w = pb->sigma ? 1.0 / (pb->sigma[i] * pb->sigma[i]) : 1.0;
    law_basis(law, l1, l2, pb->x[i], &b0, &b1);
    s00 += w * b0 * b0;
    s01 += w * b0 * b1;
    s11 += w * b1 * b1;
    r0 += w * b0 * pb->y[i];
    r1 += w * b1 * pb->y[i];
  }
  double det = s00 * s11 - s01 * s01;
  if (!(fabs(det) > 1e-12 * fabs(s00 * s11)))
    return INFINITY;
  *a = (r0 * s11 - r1 * s01) / det;
  *b = (s00 * r1 - s01 * r0) / det;
  double q[GW_LAW_NP] = {*a, *b, l1, l2};
  return gw_nls_chi2(pb, q);
}

/* grid search for the log parameters; the densities are exact at every node */
static void law_start(const gw_nls_problem *pb, gw_law law, double *q0)
{
  double tpos = INFINITY, tmax = 0.0;
  for (size_t i = 0; i < pb->n; i++) {
    if (pb->x[i] > 0.0)
      tpos = fmin(tpos, pb->x[i]);
    tmax = fmax(tmax, pb->x[i]);
  }
  if (!isfinite(tpos))
    tpos = 1.0;
  double lt0 = log(tpos) - 2.0, lt1 = log(fmax(tmax, tpos)) + 1.0, best = INFINITY;
  const int nt = 30, nb = 16;
  for (int i = 0; i < nt; i++) {
    double lt = lt0 + (lt1 - lt0) * i / (nt - 1);
    for (int j = 0; j < nb; j++) {
      // Knight: ln B over [-5, 5]; KWW: beta over [0.15, 2]
      double other =
          law == GW_LAW_KNIGHT ? -5.0 + 10.0 * j / (nb - 1) : log(0.15 + 1.85 * j / (nb - 1));
      double l1 = law == GW_LAW_KNIGHT ? other : lt, l2 = law == GW_LAW_KNIGHT ? lt : other;
      double a = 0.0, b = 0.0, c = law_linear(pb, law, l1, l2, &a, &b);
      if (c < best) {
        best = c;
        q0[LAW_A] = a;
        q0[LAW_B] = b;
        q0[LAW_LN1] = l1;
        q0[LAW_LN2] = l2;
      }
    }
  }
}

/* information criteria: from chi2 with known errors, from the residual sum otherwise */
static void law_criteria(gw_law_fit *out)
{
  double n = (double)out->n, k = GW_LAW_NP;
  double base = out->weighted ? out->chi2 : n * log(fmax(out->chi2, 1e-300) / n);
  double corr = n - k - 1.0 > 0.0 ? 2.0 * k * (k + 1.0) / (n - k - 1.0) : INFINITY;
  out->aic = base + 2.0 * k + corr;
  out->bic = base + k * log(n);
}

/* copy the fit out, mapping the covariance through d p / d q */
static void law_store(gw_law law, const gw_nls_problem *pb, const gw_nls_result *r, gw_law_fit *out)
{
  double jac[GW_LAW_NP];
  law_natural(law, r->p, out->p);
  jac[0] = jac[1] = 1.0;
  jac[2] = out->p[2];
  jac[3] = out->p[3];
  for (int a = 0; a < GW_LAW_NP; a++) {
    for (int b = 0; b < GW_LAW_NP; b++)
      out->cov[a * GW_LAW_NP + b] = jac[a] * jac[b] * r->cov[a * GW_LAW_NP + b];
    out->err[a] = sqrt(out->cov[a * GW_LAW_NP + a]);
  }
  out->law = law;
  out->n = pb->n;
  out->chi2 = r->chi2;
  out->dof = r->dof;
  out->chi2_red = r->chi2 / r->dof;
  out->weighted = pb->sigma != NULL;
  out->iter = r->iter;
  law_criteria(out);
}

gw_status gw_law_fit_run(gw_law law, size_t n, const double *t, const double *y,
                         const double *sigma, gw_law_fit *out)
{
  memset(out, 0, sizeof *out);
  if (n <= GW_LAW_NP)
    return gw_error(GW_ERR_ARG,
                    "the %s law has %d parameters and needs more than %d points, "
                    "got %zu",
                    gw_law_name(law), GW_LAW_NP, GW_LAW_NP, n);
  for (size_t i = 0; i < n; i++)
    if (!(t[i] >= 0.0))
      return gw_error(GW_ERR_ARG, "compaction-law times must be >= 0 (point %zu is %g)", i, t[i]);
  gw_nls_problem pb = {.n = n,
                       .np = GW_LAW_NP,
                       .x = t,
                       .y = y,
                       .sigma = sigma,
                       .model = law == GW_LAW_KNIGHT ? knight_model : kww_model,
                       .max_iter = 500,
                       .xtol = 1e-10,
                       .gtol = 1e-10,
                       .ftol = 1e-12,
                       .scale_cov = 1,
                       .names = law_fit_names(law)};
  double q0[GW_LAW_NP] = {0};
  law_start(&pb, law, q0);
  gw_nls_result r;
  gw_status st = gw_nls_solve(&pb, q0, &r);
  if (st != GW_OK) {
    char why[256];
    snprintf(why, sizeof why, "%s", gw_error_message());
    return gw_error(st, "%s law fit: %s", gw_law_name(law), why);
  }
  law_store(law, &pb, &r, out);
  return GW_OK;
}

void gw_law_akaike_weights(int m, const gw_law_fit *fits, double *w)
{
  double best = INFINITY, sum = 0.0;
  for (int i = 0; i < m; i++)
    best = fmin(best, fits[i].aic);
  for (int i = 0; i < m; i++)
    sum += w[i] = exp(-0.5 * (fits[i].aic - best));
  for (int i = 0; i < m; i++)
    w[i] /= sum;
}
