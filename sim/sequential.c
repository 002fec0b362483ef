/* sim/sequential.c -- stage (c) as the control: sequential recompression.
 *
 * Lowest first, each sphere falls and rolls all the way to rest among the spheres already
 * at rest only (those not yet processed are out of its way, as in a deposition one sphere
 * at a time), so no sphere is ever supported by one still moving and no arches can form.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

#define GW_SETTLE_MAX 100000 /* advances of one sphere */

/* Gather the neighbours within reach of a move of at most budget, then move. */
static gw_status advance_sphere(const gw_sim_params *p, gw_sim_state *s, const gw_sim_view *v,
                                size_t i, double budget, long long k, gw_advance *info)
{
  int m;
  gw_status st = gw_sim_gather_cells(s, v, s->pos + 3 * i, 1 + budget + 2 * p->eps_c, i, &m);
  return st == GW_OK ? gw_sim_move(p, s, i, budget, m, k, 0, info) : st;
}

/* Record the contacts of sphere i (centres within 1 + eps_c) in s->cont. */
static gw_status find_contacts(const gw_sim_params *p, gw_sim_state *s, const gw_sim_view *v,
                               size_t i)
{
  int m;
  gw_status st = gw_sim_gather_cells(s, v, s->pos + 3 * i, 1 + p->eps_c, i, &m);
  if (st != GW_OK) {
    return st;
  }
  int nc = 0;
  for (int k = 0; k < m && nc < GW_MAX_CONTACTS; k++) {
    s->cont[i * GW_MAX_CONTACTS + (size_t)nc++] = s->qidx[k];
  }
  s->ncont[i] = nc;
  return GW_OK;
}

/* Sequential mode: let sphere i fall and roll until it cannot descend. */
static gw_status settle(const gw_sim_params *p, gw_sim_state *s, const gw_sim_view *v, size_t i,
                        gw_recomp_stats *st)
{
  for (int it = 0; it < GW_SETTLE_MAX; it++) {
    gw_advance info;
    gw_status rc = advance_sphere(p, s, v, i, p->seg_max, it, &info);
    st->moves++;
    st->overlap_rejects += info.overlap_rejects;
    st->stuck_moves += info.stuck;
    if (rc != GW_OK) {
      return rc;
    }
    if (info.mode == GW_MODE_BLOCKED || info.mode == GW_MODE_BASE || info.moved == 0 ||
        info.stuck) {
      return GW_OK;
    }
  }
  return GW_OK;
}

/* Sequential mode: settle sphere i among the spheres of v (all STABLE) and keep it if it
 * rests on them or the base; otherwise it is frozen where it stopped (counted). */
static gw_status settle_and_keep(const gw_sim_params *p, gw_sim_state *s, const gw_sim_view *v,
                                 size_t i, gw_recomp_stats *st)
{
  gw_status rc = settle(p, s, v, i, st);
  if (rc == GW_OK) {
    rc = find_contacts(p, s, v, i);
  }
  if (rc == GW_OK && !gw_sim_passes(p, s, i, GW_ALLOW_STABLE, s->sup + 3 * i)) {
    st->frozen++;
  }
  s->mobile[i] = 0;
  return rc;
}

/* Sequential mode: raise sphere i straight up until it clears every sphere of v. */
static gw_status lift_clear(gw_sim_state *s, const gw_sim_view *v, size_t i)
{
  double *x = s->pos + 3 * i;
  for (int it = 0; it < 10000; it++) {
    int m;
    gw_status rc = gw_sim_gather_cells(s, v, x, 1, i, &m);
    if (rc != GW_OK) {
      return rc;
    }
    double need = x[2];
    for (int k = 0; k < m; k++) {
      const double *q = s->qbuf + 3 * k;
      double dx = x[0] - q[0], dy = x[1] - q[1], dz = x[2] - q[2];
      if (dx * dx + dy * dy + dz * dz < 1) {
        double h = q[2] + sqrt(fmax(0, 1 - dx * dx - dy * dy));
        need = h > need ? h : need;
      }
    }
    if (need == x[2]) {
      return gw_cells_update(s->cells, i);
    }
    x[2] = need;
  }
  return gw_error(GW_ERR_NUMERIC, "sequential recompression: cannot clear sphere %zu", i);
}

/* Sequential mode, the control (after Jullien-Meakin): lowest first, each sphere is dropped
 * among the spheres already at rest only -- those not yet processed are out of the way, as
 * in a deposition one sphere at a time -- so none can rest on a moving one. */
gw_status gw_sim_recompress_seq(const gw_sim_params *p, gw_sim_state *s, gw_recomp_stats *st)
{
  gw_sim_start_recompression(p, s);
  size_t n = s->n ? s->n : 1, k = 0;
  gw_sim_zkey *keys = malloc(n * sizeof *keys);
  double *cpos = malloc(3 * n * sizeof *cpos);
  int *cmap = malloc(n * sizeof *cmap);
  gw_cells *cc = gw_cells_alloc_n(&s->box, s->cell_h, s->n); /* as s->cells: the same order */
  gw_status rc =
      keys && cpos && cmap && cc ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory in recompression");
  for (size_t i = 0; i < s->n && rc == GW_OK; i++) {
    if (!s->mobile[i]) {
      memcpy(cpos + 3 * k, s->pos + 3 * i, 3 * sizeof *cpos);
      cmap[k++] = (int)i;
    }
  }
  rc = rc == GW_OK ? gw_cells_build(cc, k, cpos) : rc;
  gw_sim_view rest = {cc, cmap, 0};
  size_t m = rc == GW_OK ? gw_sim_mobile_by_height(s, keys) : 0;
  for (size_t a = 0; a < m && rc == GW_OK; a++) {
    size_t i = (size_t)keys[a].i;
    rc = lift_clear(s, &rest, i);
    if (rc == GW_OK) {
      rc = settle_and_keep(p, s, &rest, i, st);
    }
    if (rc == GW_OK) {
      memcpy(cpos + 3 * k, s->pos + 3 * i, 3 * sizeof *cpos);
      cmap[k++] = (int)i;
      rc = gw_cells_append(cc, k, cpos);
    }
  }
  st->rounds = 1;
  gw_cells_free(cc);
  free(keys);
  free(cpos);
  free(cmap);
  return rc;
}

gw_status gw_sim_settle_one(const gw_sim_params *p, gw_sim_state *s, size_t i, gw_recomp_stats *st)
{
  gw_sim_view all = {s->cells, NULL, 0};
  return settle_and_keep(p, s, &all, i, st);
}
