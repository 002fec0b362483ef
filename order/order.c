/* order/order.c -- Steinhardt q_lm from bonds, q_l, normalised w_l, the Lechner-Dellago
 * average, the normalised bond product and frame-global Q_l.
 *
 * GSL pitfalls (docs/ORDER.md, 'How the spherical harmonics are computed'): the Legendre
 * array is asked for with the Condon-Shortley phase (csphase = -1), which q_l ignores but
 * w_l does not (freud #369); its buffer is gsl_sf_legendre_array_n(lmax) long, not nlm;
 * cos(theta) is clamped to [-1, 1] because a bond along z can round to 1 + 1e-16, which
 * GSL treats as a domain error; the 3j arguments are twice the angular momenta.  One
 * Legendre call per bond serves every l requested, and e^{i m phi} comes from powers of
 * e^{i phi}, not from atan2 and 2l trigonometric calls.  A bond paired with its exact
 * opposite (gw_bonds.rev) shares that call: Y_lm(-r) = (-1)^l Y_lm(r), with the same bits
 * (checked on 10^6 arguments of GSL 2.7), so only the order of each row's sum changes (by
 * rounding).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_coupling.h>
#include <gsl/gsl_sf_legendre.h>

#include "gw_order.h"

/* The non-zero Wigner 3j symbols (l l l; m1 m2 m3) with m1 + m2 + m3 = 0. */
struct gw_w3j {
  int n;
  int (*m)[3];  /* n x 3 */
  double *coef; /* n */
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

/* Zeroed room for a large array (gw_big_alloc: huge pages where Linux offers them, since a
 * first touch of each 4 KiB page is dear on a VM).  Freed with free(). */
static void *big_zalloc(size_t size)
{
  void *p = gw_big_alloc(size);
  if (p) {
    memset(p, 0, size ? size : 1);
  }
  return p;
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
  q->re = big_zalloc(len * sizeof *q->re);
  q->im = big_zalloc(len * sizeof *q->im);
  q->w3j = w3j_alloc(l);
  if (!q->re || !q->im || !q->w3j) {
    gw_qlm_free(q);
    return NULL;
  }
  return q;
}

/* Y_lm(dir) / e^{i m phi} (the Legendre part) and e^{i m phi} of one bond direction. */
typedef struct ylm {
  double *plm; /* gsl_sf_legendre_array_n(lmax) */
  double cm[GW_LMAX + 1], sm[GW_LMAX + 1];
  size_t index[GW_LMAX + 1][GW_LMAX + 1]; /* where (l, m) sits in plm */
} ylm;

/* The Legendre functions and phase powers of dir into y. */
static gw_status ylm_eval(const double dir[3], int lmax, ylm *y)
{
  double x = fmax(-1.0, fmin(1.0, dir[2]));
  int st = gsl_sf_legendre_array_e(GSL_SF_LEGENDRE_SPHARM, (size_t)lmax, x, -1.0, y->plm);
  if (st != GSL_SUCCESS)
    return gw_error(GW_ERR_NUMERIC, "Legendre functions failed at cos theta = %g: %s", x,
                    gsl_strerror(st));
  // e^{i m phi} by powers of e^{i phi} = (x + i y) / rho; a bond along z has phi = 0
  double rho = hypot(dir[0], dir[1]), c1 = rho > 0.0 ? dir[0] / rho : 1.0;
  double s1 = rho > 0.0 ? dir[1] / rho : 0.0;
  y->cm[0] = 1.0;
  y->sm[0] = 0.0;
  for (int m = 1; m <= lmax; m++) {
    y->cm[m] = y->cm[m - 1] * c1 - y->sm[m - 1] * s1;
    y->sm[m] = y->sm[m - 1] * c1 + y->cm[m - 1] * s1;
  }
  return GW_OK;
}

/* Add w Y_lm for m = 0..l of every l wanted to the rows of sphere i; odd (nonzero) adds
 * Y_lm(-dir) = (-1)^l Y_lm(dir) instead: what evaluating -dir gives, since GSL's P_l^m(-x)
 * is (-1)^(l+m) P_l^m(x) bit for bit and sign flips round exactly. */
static void ylm_add(const ylm *y, double w, int odd, int nl, gw_qlm **q, size_t i)
{
  for (int k = 0; k < nl; k++) {
    int l = q[k]->l;
    double *re = q[k]->re + i * (size_t)(l + 1), *im = q[k]->im + i * (size_t)(l + 1);
    if (odd && (l & 1)) {
      for (int m = 0; m <= l; m++) {
        double p = w * y->plm[y->index[l][m]];
        re[m] -= p * y->cm[m];
        im[m] -= p * y->sm[m];
      }
    } else {
      for (int m = 0; m <= l; m++) {
        double p = w * y->plm[y->index[l][m]];
        re[m] += p * y->cm[m];
        im[m] += p * y->sm[m];
      }
    }
  }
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

/* The bonds of sphere i into the rows, each pair of opposite bonds evaluated once (by its
 * first bond, which also adds to the partner's row: that row is finished later), then row
 * i, now complete, normalised. */
static gw_status qlm_row(const gw_bonds *b, size_t i, int lmax, ylm *y, int nl, gw_qlm **q)
{
  double wsum = 0.0;
  for (size_t a = b->start[i]; a < b->start[i + 1]; a++) {
    wsum += b->w[a];
    size_t j = (size_t)b->nb[a], p = SIZE_MAX;
    if (b->rev && b->rev[a] >= 0) {
      p = b->start[j] + (size_t)b->rev[a];
      if (p < a)
        continue; /* added with its partner */
    }
    gw_status st = ylm_eval(b->dir + 3 * a, lmax, y);
    if (st != GW_OK)
      return st;
    ylm_add(y, b->w[a], 0, nl, q, i);
    if (p != SIZE_MAX)
      ylm_add(y, b->w[p], 1, nl, q, j);
  }
  normalise_row(nl, q, i, wsum);
  return GW_OK;
}

#if defined(__GNUC__)
#define QLM_PREFETCH(p) __builtin_prefetch(p)
#else
#define QLM_PREFETCH(p) ((void)(p))
#endif

/* Ask early for what the pairs of row i will read out of order (partner weights and
 * rows; the row starts they need one row earlier still): the rows of a random
 * numbering are far apart, and waiting for each miss cost more than the Legendre calls. */
static void qlm_prefetch(const gw_bonds *b, size_t i, size_t i2, int nl, gw_qlm **q)
{
  if (!b->rev || i2 >= b->n)
    return;
  for (size_t a = b->start[i2]; a < b->start[i2 + 1]; a++)
    QLM_PREFETCH(b->start + b->nb[a]);
  for (size_t a = b->start[i]; a < b->start[i + 1]; a++) {
    size_t j = (size_t)b->nb[a];
    if (b->rev[a] < 0 || j <= i)
      continue;
    QLM_PREFETCH(b->w + b->start[j] + (size_t)b->rev[a]);
    for (int k = 0; k < nl; k++) {
      QLM_PREFETCH(q[k]->re + j * (size_t)(q[k]->l + 1));
      QLM_PREFETCH(q[k]->im + j * (size_t)(q[k]->l + 1));
    }
  }
}

gw_status gw_qlm_compute(const gw_bonds *b, int nl, const int *l, gw_qlm **out)
{
  int lmax;
  ylm y;
  gw_status st = qlm_alloc_set(b->n, nl, l, out, &lmax);
  y.plm = st == GW_OK ? malloc(gsl_sf_legendre_array_n((size_t)lmax) * sizeof *y.plm) : NULL;
  if (st == GW_OK && !y.plm)
    st = gw_error(GW_ERR_NOMEM, "out of memory for Legendre functions");
  for (int a = 0; a <= lmax; a++)
    for (int m = 0; m <= a; m++)
      y.index[a][m] = gsl_sf_legendre_array_index((size_t)a, (size_t)m);
  // the default GSL handler aborts; errors are reported through the status instead
  gsl_error_handler_t *old = gsl_set_error_handler_off();
  for (size_t i = 0; st == GW_OK && i < b->n; i++) {
    qlm_prefetch(b, i + 1, i + 2, nl, out);
    st = qlm_row(b, i, lmax, &y, nl, out);
  }
  gsl_set_error_handler(old);
  free(y.plm);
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
  return sqrt(4.0 * GW_PI / (2.0 * q->l + 1.0) * s);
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
  const double *ri = q->re + i * w, *ii = q->im + i * w, *rj = q->re + j * w, *ij = q->im + j * w;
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
  *Ql = sqrt(4.0 * GW_PI / (2.0 * q->l + 1.0) * row_norm2(q->l, re, im));
  *Wl = row_wl(q->w3j, q->l, re, im);
}
