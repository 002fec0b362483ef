/* analyze/stats.c -- ensemble means and standard errors grouped by shake.
 *
 * Frames arrive in any order (one realization after another, or interleaved); each sample
 * updates its group's running mean and sum of squared deviations (Welford), so memory
 * follows the number of distinct shakes, not the number of frames.  Groups stay sorted by
 * key: a new key is found by binary search and inserted in place, which costs O(groups)
 * only the first time a key is seen.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gw_analyze.h"

gw_status gw_ensemble_alloc(int nvar, gw_ensemble **out)
{
  *out = NULL;
  if (nvar <= 0)
    return gw_error(GW_ERR_ARG, "an ensemble needs at least one observable");
  gw_ensemble *e = calloc(1, sizeof *e);
  if (!e)
    return gw_error(GW_ERR_NOMEM, "out of memory allocating an ensemble");
  e->nvar = nvar;
  *out = e;
  return GW_OK;
}

void gw_ensemble_free(gw_ensemble *e)
{
  if (!e)
    return;
  free(e->key);
  free(e->count);
  free(e->mean);
  free(e->m2);
  free(e->tag);
  free(e);
}

/* grow every per-group array to hold n groups */
static gw_status ensemble_reserve(gw_ensemble *e, size_t n)
{
  if (n <= e->cap)
    return GW_OK;
  size_t cap = e->cap ? 2 * e->cap : 64, nv = (size_t)e->nvar;
  size_t tagsz = (size_t)GW_ENS_TAGS * GW_KEY_MAX;
  long long *key = realloc(e->key, cap * sizeof *key);
  if (key)
    e->key = key;
  long *count = realloc(e->count, cap * sizeof *count);
  if (count)
    e->count = count;
  double *mean = realloc(e->mean, cap * nv * sizeof *mean);
  if (mean)
    e->mean = mean;
  double *m2 = realloc(e->m2, cap * nv * sizeof *m2);
  if (m2)
    e->m2 = m2;
  char *tag = realloc(e->tag, cap * tagsz);
  if (tag)
    e->tag = tag;
  if (!key || !count || !mean || !m2 || !tag)
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu ensemble groups", n);
  e->cap = cap;
  return GW_OK;
}

/* index of the first group with key >= k */
static size_t ensemble_lower_bound(const gw_ensemble *e, long long k)
{
  size_t lo = 0, hi = e->ngroup;
  while (lo < hi) {
    size_t mid = lo + (hi - lo) / 2;
    if (e->key[mid] < k)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

/* open an empty group for key k at position g, moving later groups up */
static gw_status ensemble_insert(gw_ensemble *e, size_t g, long long k, const char *const *tags)
{
  gw_status st = ensemble_reserve(e, e->ngroup + 1);
  if (st != GW_OK)
    return st;
  size_t nv = (size_t)e->nvar, tagsz = (size_t)GW_ENS_TAGS * GW_KEY_MAX;
  size_t later = e->ngroup - g;
  memmove(e->key + g + 1, e->key + g, later * sizeof *e->key);
  memmove(e->count + g + 1, e->count + g, later * sizeof *e->count);
  memmove(e->mean + (g + 1) * nv, e->mean + g * nv, later * nv * sizeof *e->mean);
  memmove(e->m2 + (g + 1) * nv, e->m2 + g * nv, later * nv * sizeof *e->m2);
  memmove(e->tag + (g + 1) * tagsz, e->tag + g * tagsz, later * tagsz);
  e->key[g] = k;
  e->count[g] = 0;
  for (size_t v = 0; v < nv; v++)
    e->mean[g * nv + v] = e->m2[g * nv + v] = 0.0;
  memset(e->tag + g * tagsz, 0, tagsz);
  for (int j = 0; tags && j < GW_ENS_TAGS; j++)
    if (tags[j])
      strncpy(e->tag + g * tagsz + (size_t)j * GW_KEY_MAX, tags[j], GW_KEY_MAX - 1);
  e->ngroup++;
  return GW_OK;
}

gw_status gw_ensemble_add(gw_ensemble *e, long long key, const double *x, const char *const *tags)
{
  size_t g = ensemble_lower_bound(e, key);
  if (g == e->ngroup || e->key[g] != key) {
    gw_status st = ensemble_insert(e, g, key, tags);
    if (st != GW_OK)
      return st;
  }
  size_t nv = (size_t)e->nvar;
  long c = ++e->count[g];
  for (size_t v = 0; v < nv; v++) {
    double *m = &e->mean[g * nv + v], d = x[v] - *m;
    *m += d / (double)c;
    e->m2[g * nv + v] += d * (x[v] - *m);
  }
  return GW_OK;
}

gw_status gw_ensemble_require_n(gw_ensemble *e, size_t n, long frame)
{
  if (e->nref == 0) {
    e->nref = n;
    return GW_OK;
  }
  if (n != e->nref)
    return gw_error(GW_ERR_FORMAT,
                    "frame %ld has %zu spheres but earlier frames have %zu; an ensemble "
                    "needs equal N in every realization",
                    frame, n, e->nref);
  return GW_OK;
}

double gw_ensemble_mean(const gw_ensemble *e, size_t g, int v)
{
  return e->mean[g * (size_t)e->nvar + (size_t)v];
}

double gw_ensemble_stderr(const gw_ensemble *e, size_t g, int v)
{
  long c = e->count[g];
  if (c < 2)
    return NAN;
  double var = e->m2[g * (size_t)e->nvar + (size_t)v] / (double)(c - 1);
  return sqrt(fmax(var, 0.0) / (double)c);
}

const char *gw_ensemble_tag(const gw_ensemble *e, size_t g, int j)
{
  return e->tag + (g * GW_ENS_TAGS + (size_t)j) * GW_KEY_MAX;
}

/* The late-time value averages the group means of the last k groups.  Its error combines
 * the groups' standard errors as if independent; with one realization (no standard errors)
 * it falls back to the scatter of the k means, which also measures residual drift. */
gw_status gw_ensemble_late(const gw_ensemble *e, int v, size_t k, double *mean, double *err)
{
  if (k == 0 || k > e->ngroup)
    return gw_error(GW_ERR_ARG, "late-time window of %zu groups but the ensemble has %zu", k,
                    e->ngroup);
  double sum = 0.0, se2 = 0.0;
  int have_se = 1;
  for (size_t g = e->ngroup - k; g < e->ngroup; g++) {
    sum += gw_ensemble_mean(e, g, v);
    double se = gw_ensemble_stderr(e, g, v);
    have_se = have_se && isfinite(se);
    se2 += have_se ? se * se : 0.0;
  }
  *mean = sum / (double)k;
  if (have_se) {
    *err = sqrt(se2) / (double)k;
    return GW_OK;
  }
  double ss = 0.0;
  for (size_t g = e->ngroup - k; g < e->ngroup; g++) {
    double d = gw_ensemble_mean(e, g, v) - *mean;
    ss += d * d;
  }
  *err = k > 1 ? sqrt(ss / (double)(k - 1) / (double)k) : NAN;
  return GW_OK;
}
