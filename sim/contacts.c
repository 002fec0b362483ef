/* sim/contacts.c -- what a moving sphere sees and touches, for both recompressions.
 *
 * Neighbours come as unwrapped images in s->qbuf (their indices in s->qidx), from a cell
 * list or, in the cooperative rounds, from a Verlet list (recompress.c).  A move records
 * the contacts it ends with and tells the spheres it touched that moved earlier in the
 * round, so no second search is needed; the stability test reads those contact lists.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* Make room for m neighbour images. */
static gw_status reserve_q(gw_sim_state *s, size_t m)
{
  if (m <= s->qcap) {
    return GW_OK;
  }
  size_t cap = 2 * m;
  double *q = realloc(s->qbuf, 3 * cap * sizeof *q);
  if (q) {
    s->qbuf = q;
  }
  int *ix = q ? realloc(s->qidx, cap * sizeof *ix) : NULL;
  if (!ix) {
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu neighbours", m);
  }
  s->qidx = ix;
  s->qcap = cap;
  return GW_OK;
}

/* x wrapped into [0, l) (a move never takes a centre further than one box away). */
static double wrap_into(double x, double l)
{
  if (x >= l) {
    x -= l;
  } else if (x < 0) {
    x += l;
  }
  return x >= l || x < 0 ? x - l * floor(x / l) : x;
}

/* Sort the m gathered neighbours by sphere index (insertion sort: a few tens). */
static void sort_by_index(gw_sim_state *s, int m)
{
  for (int k = 1; k < m; k++) {
    int j = s->qidx[k], b = k;
    double q[3] = {s->qbuf[3 * k], s->qbuf[3 * k + 1], s->qbuf[3 * k + 2]};
    while (b > 0 && s->qidx[b - 1] > j) {
      s->qidx[b] = s->qidx[b - 1];
      memcpy(s->qbuf + 3 * b, s->qbuf + 3 * (b - 1), sizeof q);
      b--;
    }
    s->qidx[b] = j;
    memcpy(s->qbuf + 3 * b, q, sizeof q);
  }
}

gw_status gw_sim_gather_cells(gw_sim_state *s, const gw_sim_view *v, const double x[3], double r,
                              size_t skip, int *m)
{
  gw_status st = v->cells == s->cells ? gw_sim_fresh_cells(s) : GW_OK;
  if (st != GW_OK) {
    return st;
  }
  st = gw_cells_query(v->cells, x, r, v->map ? (size_t)-1 : skip, &s->nb);
  if (st == GW_OK) {
    st = reserve_q(s, s->nb.n);
  }
  if (st != GW_OK) {
    return st;
  }
  for (size_t k = 0; k < s->nb.n; k++) {
    for (int c = 0; c < 3; c++) {
      s->qbuf[3 * k + c] = x[c] + s->nb.d[3 * k + c];
    }
    s->qidx[k] = v->map ? v->map[s->nb.idx[k]] : (int)s->nb.idx[k];
  }
  *m = (int)s->nb.n;
  if (v->sorted) {
    sort_by_index(s, *m); /* the order a Verlet list gives, so lists change nothing */
  }
  return GW_OK;
}

/* A reproducible horizontal angle for the rare sphere balanced exactly on top: a hash of
 * the shake, the step k (the round, or the advance of a sphere in the sequential mode)
 * and the sphere, so it does not depend on which other spheres were advanced before. */
static double tie_angle(const gw_sim_state *s, size_t i, long long k)
{
  uint64_t h = (uint64_t)s->shake * 0x9E3779B97F4A7C15ULL ^ (uint64_t)k * 0xC2B2AE3D27D4EB4FULL ^
               (uint64_t)i * 0x165667B19E3779F9ULL;
  h ^= h >> 31; /* splitmix64's finaliser */
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBULL;
  h ^= h >> 31;
  return 2 * GW_PI * (double)(h >> 11) / 9007199254740992.0;
}

void gw_sim_add_contact(gw_sim_state *s, size_t j, int i)
{
  int *c = s->cont + j * GW_MAX_CONTACTS;
  for (int k = 0; k < s->ncont[j]; k++) {
    if (c[k] == i) {
      return;
    }
  }
  if (s->ncont[j] < GW_MAX_CONTACTS) {
    c[s->ncont[j]++] = i;
  }
}

/* Contacts of sphere i at its new position x among the neighbours just gathered; spheres
 * that already moved this round learn of i too, so no second search is needed.  Lists may
 * keep a contact that later moved away: passes() checks distances. */
static void record_contacts(const gw_sim_params *p, gw_sim_state *s, size_t i, const double x[3],
                            int m)
{
  double lim = (1 + p->eps_c) * (1 + p->eps_c);
  int nc = 0;
  for (int k = 0; k < m && nc < GW_MAX_CONTACTS; k++) {
    const double *q = s->qbuf + 3 * k;
    double dx = x[0] - q[0], dy = x[1] - q[1], dz = x[2] - q[2];
    if (dx * dx + dy * dy + dz * dz <= lim) {
      int j = s->qidx[k];
      s->cont[i * GW_MAX_CONTACTS + (size_t)nc++] = j;
      if (s->mobile[j] && s->stamp[j] == s->round) {
        gw_sim_add_contact(s, (size_t)j, (int)i);
      }
    }
  }
  s->ncont[i] = nc;
  s->stamp[i] = s->round;
}

gw_status gw_sim_move(const gw_sim_params *p, gw_sim_state *s, size_t i, double budget, int m,
                      long long k, int lazy, gw_advance *info)
{
  double *x = s->pos + 3 * i;
  gw_status st = GW_OK;
  double out[3];
  gw_geom_advance(x, s->qbuf, m, budget, p->eps_c, tie_angle(s, i, k), out, info);
  record_contacts(p, s, i, out, m);
  if (info->moved > 0) {
    x[0] = wrap_into(out[0], s->box.lx);
    x[1] = wrap_into(out[1], s->box.ly);
    x[2] = out[2];
    if (lazy) {
      s->cells_stale = 1; /* re-filed wholesale when the cells are next needed */
    } else if (i < s->filed) {
      st = gw_cells_update(s->cells, i);
    }
  }
  return st;
}

int gw_sim_passes(const gw_sim_params *p, const gw_sim_state *s, size_t i, int allow, int tri[3])
{
  const double *x = s->pos + 3 * i;
  if (x[2] <= 0.5 + p->eps_c) {
    tri[0] = GW_SUP_BASE;
    tri[1] = tri[2] = GW_SUP_NONE;
    return 1;
  }
  int nc = s->ncont[i], ok[GW_MAX_CONTACTS], loc[3];
  if (nc < 3) {
    return 0; /* most moving spheres: nothing to test */
  }
  const int *c = s->cont + i * GW_MAX_CONTACTS;
  double nrm[3 * GW_MAX_CONTACTS];
  int usable = 0;
  for (int k = 0; k < nc; k++) {
    int j = c[k];
    const double *y = s->pos + 3 * (size_t)j; /* contacts: far inside half the box */
    double d[3] = {gw_box_near(x[0] - y[0], s->box.lx, 0.5 * s->box.lx),
                   gw_box_near(x[1] - y[1], s->box.ly, 0.5 * s->box.ly), x[2] - y[2]};
    double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int a = 0; a < 3; a++) {
      nrm[3 * k + a] = d[a] / r;
    }
    ok[k] = r <= 1 + p->eps_c &&
            (allow == GW_ALLOW_ANY || !s->mobile[j] || (allow == GW_ALLOW_S && s->in_s[j]));
    usable += ok[k];
  }
  if (usable < 3) {
    return 0;
  }
  /* supports from below or the side first; a sphere wedged under others (its cone needs a
   * contact above -eps_lat) may use any contact when p->wedged allows it */
  if (!gw_geom_stable_triple(nrm, nc, ok, p->eps_lat, p->eps_f, loc) &&
      !(p->wedged && gw_geom_stable_triple(nrm, nc, ok, 1.0, p->eps_f, loc))) {
    return 0;
  }
  for (int k = 0; k < 3; k++) {
    tri[k] = c[loc[k]];
  }
  return 1;
}

int gw_sim_cmp_zkey(const void *a, const void *b)
{
  const gw_sim_zkey *x = a, *y = b;
  if (x->z != y->z) {
    return x->z < y->z ? -1 : 1;
  }
  return (x->i > y->i) - (x->i < y->i);
}

size_t gw_sim_mobile_by_height(const gw_sim_state *s, gw_sim_zkey *keys)
{
  size_t m = 0;
  for (size_t i = 0; i < s->n; i++) {
    if (s->mobile[i]) {
      keys[m].z = s->pos[3 * i + 2];
      keys[m].i = (int)i;
      m++;
    }
  }
  qsort(keys, m, sizeof *keys, gw_sim_cmp_zkey);
  return m;
}

size_t gw_sim_start_recompression(const gw_sim_params *p, gw_sim_state *s)
{
  size_t nmob = 0;
  for (size_t i = 0; i < s->n; i++) {
    int *t = s->sup + 3 * i;
    s->in_s[i] = 0;
    s->fell[i] = 0;
    s->rigid[i] = 0; /* no list yet to keep */
    if (s->pos[3 * i + 2] <= 0.5 + p->eps_c) {
      s->pos[3 * i + 2] = 0.5; /* within contact of the base: on it */
      s->mobile[i] = 0;
      t[0] = GW_SUP_BASE;
      t[1] = t[2] = GW_SUP_NONE;
    } else {
      s->mobile[i] = 1;
      t[0] = t[1] = t[2] = GW_SUP_NONE;
      nmob++;
    }
  }
  return nmob;
}
