/* analyze/order.c -- Steinhardt q_lm from bonds, q_l, normalised w_l, the Lechner-Dellago
 * average, the normalised bond product and frame-global Q_l.
 *
 * GSL pitfalls (reference/analysis.md §6): the Legendre array is asked for with the
 * Condon-Shortley phase (csphase = -1), which q_l ignores but w_l does not (freud #369);
 * its buffer is gsl_sf_legendre_array_n(lmax) long, not nlm; cos(theta) is clamped to
 * [-1, 1] because a bond along z can round to 1 + 1e-16, which GSL treats as a domain
 * error; the 3j arguments are twice the angular momenta.  One Legendre call per bond
 * serves every l requested, and e^{i m phi} comes from powers of e^{i phi}, not from
 * atan2 and 2l trigonometric calls.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_coupling.h>
#include <gsl/gsl_sf_legendre.h>

#include "order.h"

#define ORDER_PI 3.14159265358979323846

/* The non-zero Wigner 3j symbols (l l l; m1 m2 m3) with m1 + m2 + m3 = 0. */
struct gw_w3j {
  int n;
  int (*m)[3];    /* n x 3 */
  double *coef;   /* n */
};

static void w3j_free(struct gw_w3j *t)
{
  if (t) {
    free(t->m);
    free(t->coef);
    free(t);
  }
}

static struct gw_w3j *w3j_alloc(int l)
{
  struct gw_w3j *t = calloc(1, sizeof *t);
  size_t cap = (size_t)(2 * l + 1) * (size_t)(2 * l + 1);
  if (!t || !(t->m = malloc(cap * sizeof *t->m)) || !(t->coef = malloc(cap * sizeof *t->coef))) {
    w3j_free(t);
    return NULL;
  }
  for (int m1 = -l; m1 <= l; m1++) {
    for (int m2 = -l; m2 <= l; m2++) {
      int m3 = -m1 - m2;
      if (m3 < -l || m3 > l)
        continue;
      double c = gsl_sf_coupling_3j(2 * l, 2 * l, 2 * l, 2 * m1, 2 * m2, 2 * m3);
      if (fabs(c) < 1e-300)
        continue;
      t->m[t->n][0] = m1;
      t->m[t->n][1] = m2;
      t->m[t->n][2] = m3;
      t->coef[t->n++] = c;
    }
  }
  return t;
}

void gw_qlm_free(gw_qlm *q)
{
  if (q) {
    free(q->re);
    free(q->im);
    w3j_free(q->w3j);
    free(q);
  }
}

/* Allocate zeroed q_lm of one l for n spheres. */
static gw_qlm *qlm_alloc(int l, size_t n)
{
  gw_qlm *q = calloc(1, sizeof *q);
  if (!q)
    return NULL;
  q->l = l;
  q->n = n;
  size_t len = (n ? n : 1) * (size_t)(l + 1);
  q->re = calloc(len, sizeof *q->re);
  q->im = calloc(len, sizeof *q->im);
  q->w3j = w3j_alloc(l);
  if (!q->re || !q->im || !q->w3j) {
    gw_qlm_free(q);
    return NULL;
  }
  return q;
}

/* Add w Y_lm(dir) for m = 0..l of every l wanted to the rows of sphere i. */
static gw_status add_bond(const double dir[3], double w, double *plm, int lmax, int nl,
                          gw_qlm **q, size_t i)
{
  double x = fmax(-1.0, fmin(1.0, dir[2]));
  int st = gsl_sf_legendre_array_e(GSL_SF_LEGENDRE_SPHARM, (size_t)lmax, x, -1.0, plm);
  if (st != GSL_SUCCESS)
    return gw_error(GW_ERR_NUMERIC, "Legendre functions failed at cos theta = %g: %s", x,
                    gsl_strerror(st));
  // e^{i m phi} by powers of e^{i phi} = (x + i y) / rho; a bond along z has phi = 0
  double rho = hypot(dir[0], dir[1]), c1 = rho > 0.0 ? dir[0] / rho : 1.0;
  double s1 = rho > 0.0 ? dir[1] / rho : 0.0, cm[GW_LMAX + 1], sm[GW_LMAX + 1];
  cm[0] = 1.0;
  sm[0] = 0.0;
  for (int m = 1; m <= lmax; m++) {
    cm[m] = cm[m - 1] * c1 - sm[m - 1] * s1;
    sm[m] = sm[m - 1] * c1 + cm[m - 1] * s1;
  }
  for (int k = 0; k < nl; k++) {
    int l = q[k]->l;
    double *re = q[k]->re + i * (size_t)(l + 1), *im = q[k]->im + i * (size_t)(l + 1);
    for (int m = 0; m <= l; m++) {
      double p = w * plm[gsl_sf_legendre_array_index((size_t)l, (size_t)m)];
      re[m] += p * cm[m];
      im[m] += p * sm[m];
    }
  }
  return GW_OK;
}

/* Divide the rows of sphere i by the weight sum (NaN without bonds). */
static void normalise_row(int nl, gw_qlm **q, size_t i, double wsum)
{
  for (int k = 0; k < nl; k++) {
    size_t w = (size_t)q[k]->l + 1;
    for (size_t m = 0; m < w; m++) {
      q[k]->re[i * w + m] = wsum > 0.0 ? q[k]->re[i * w + m] / wsum : NAN;
      q[k]->im[i * w + m] = wsum > 0.0 ? q[k]->im[i * w + m] / wsum : NAN;
    }
  }
}

/* Check the l values and allocate their q_lm; *lmax is the largest. */
static gw_status qlm_alloc_set(size_t n, int nl, const int *l, gw_qlm **out, int *lmax)
{
  *lmax = 0;
  for (int k = 0; k < nl; k++)
    out[k] = NULL;
  for (int k = 0; k < nl; k++) {
    if (l[k] < GW_LMIN || l[k] > GW_LMAX)
      return gw_error(GW_ERR_ARG, "l = %d is outside %d..%d", l[k], GW_LMIN, GW_LMAX);
    if (!(out[k] = qlm_alloc(l[k], n)))
      return gw_error(GW_ERR_NOMEM, "out of memory for q_%d of %zu spheres", l[k], n);
    *lmax = l[k] > *lmax ? l[k] : *lmax;
  }
  return GW_OK;
}

gw_status gw_qlm_compute(const gw_bonds *b, int nl, const int *l, gw_qlm **out)
{
  int lmax;
  gw_status st = qlm_alloc_set(b->n, nl, l, out, &lmax);
  double *plm = st == GW_OK ? malloc(gsl_sf_legendre_array_n((size_t)lmax) * sizeof *plm) : NULL;
  if (st == GW_OK && !plm)
    st = gw_error(GW_ERR_NOMEM, "out of memory for Legendre functions");
  // the default GSL handler aborts; errors are reported through the status instead
  gsl_error_handler_t *old = gsl_set_error_handler_off();
  for (size_t i = 0; st == GW_OK && i < b->n; i++) {
    double wsum = 0.0;
    for (size_t a = b->start[i]; st == GW_OK && a < b->start[i + 1]; a++) {
      st = add_bond(b->dir + 3 * a, b->w[a], plm, lmax, nl, out, i);
      wsum += b->w[a];
    }
    normalise_row(nl, out, i, wsum);
  }
  gsl_set_error_handler(old);
  free(plm);
  if (st != GW_OK)
    for (int k = 0; k < nl; k++) {
      gw_qlm_free(out[k]);
      out[k] = NULL;
    }
  return st;
}

gw_status gw_qlm_average(const gw_qlm *q, const gw_bonds *b, gw_qlm **out)
{
  *out = NULL;
  if (q->n != b->n)
    return gw_error(GW_ERR_ARG, "q_lm of %zu spheres against bonds of %zu", q->n, b->n);
  gw_qlm *a = qlm_alloc(q->l, q->n);
  if (!a)
    return gw_error(GW_ERR_NOMEM, "out of memory for averaged q_%d", q->l);
  size_t w = (size_t)q->l + 1;
  for (size_t i = 0; i < q->n; i++) {
    double cnt = 1.0;
    for (size_t m = 0; m < w; m++) {
      a->re[i * w + m] = q->re[i * w + m];
      a->im[i * w + m] = q->im[i * w + m];
    }
    for (size_t k = b->start[i]; k < b->start[i + 1]; k++) {
      if (b->w[k] < b->wmin)
        continue;
      size_t j = (size_t)b->nb[k];
      for (size_t m = 0; m < w; m++) {
        a->re[i * w + m] += q->re[j * w + m];
        a->im[i * w + m] += q->im[j * w + m];
      }
      cnt += 1.0;
    }
    for (size_t m = 0; m < w; m++) {
      a->re[i * w + m] /= cnt;
      a->im[i * w + m] /= cnt;
    }
  }
  *out = a;
  return GW_OK;
}

/* sum over m = -l..l of |v_m|^2 for a row stored for m >= 0 */
static double row_norm2(int l, const double *re, const double *im)
{
  double s = re[0] * re[0] + im[0] * im[0];
  for (int m = 1; m <= l; m++)
    s += 2.0 * (re[m] * re[m] + im[m] * im[m]);
  return s;
}

double gw_qlm_ql(const gw_qlm *q, size_t i)
{
  size_t w = (size_t)q->l + 1;
  double s = row_norm2(q->l, q->re + i * w, q->im + i * w);
  return sqrt(4.0 * ORDER_PI / (2.0 * q->l + 1.0) * s);
}

/* normalised w_l of one row (m >= 0 stored; negative m from the symmetry) */
static double row_wl(const struct gw_w3j *t, int l, const double *re, const double *im)
{
  double fr[2 * GW_LMAX + 1], fi[2 * GW_LMAX + 1];
  for (int m = 0; m <= l; m++) {
    double sign = (m % 2) ? -1.0 : 1.0;
    fr[l + m] = re[m];
    fi[l + m] = im[m];
    fr[l - m] = sign * re[m];
    fi[l - m] = -sign * im[m];
  }
  double sum = 0.0;
  for (int k = 0; k < t->n; k++) {
    int a = l + t->m[k][0], b = l + t->m[k][1], c = l + t->m[k][2];
    double abr = fr[a] * fr[b] - fi[a] * fi[b], abi = fr[a] * fi[b] + fi[a] * fr[b];
    sum += t->coef[k] * (abr * fr[c] - abi * fi[c]);
  }
  double n2 = row_norm2(l, re, im);
  return sum / (n2 * sqrt(n2));
}

double gw_qlm_wl(const gw_qlm *q, size_t i)
{
  size_t w = (size_t)q->l + 1;
  return row_wl(q->w3j, q->l, q->re + i * w, q->im + i * w);
}

double gw_qlm_dot(const gw_qlm *q, size_t i, size_t j)
{
  size_t w = (size_t)q->l + 1;
  const double *ri = q->re + i * w, *ii = q->im + i * w, *rj = q->re + j * w,
               *ij = q->im + j * w;
  double s = ri[0] * rj[0] + ii[0] * ij[0];
  for (int m = 1; m <= q->l; m++)
    s += 2.0 * (ri[m] * rj[m] + ii[m] * ij[m]);
  return s / sqrt(row_norm2(q->l, ri, ii) * row_norm2(q->l, rj, ij));
}

void gw_qlm_global(const gw_qlm *q, const int *mask, double *Ql, double *Wl)
{
  double re[GW_LMAX + 1] = {0}, im[GW_LMAX + 1] = {0};
  size_t w = (size_t)q->l + 1, cnt = 0;
  for (size_t i = 0; i < q->n; i++) {
    if ((mask && !mask[i]) || isnan(q->re[i * w]))
      continue;
    for (size_t m = 0; m < w; m++) {
      re[m] += q->re[i * w + m];
      im[m] += q->im[i * w + m];
    }
    cnt++;
  }
  for (size_t m = 0; m < w; m++) {
    re[m] = cnt ? re[m] / (double)cnt : NAN;
    im[m] = cnt ? im[m] / (double)cnt : NAN;
  }
  *Ql = sqrt(4.0 * ORDER_PI / (2.0 * q->l + 1.0) * row_norm2(q->l, re, im));
  *Wl = row_wl(q->w3j, q->l, re, im);
}
