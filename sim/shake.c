/* sim/shake.c -- one shake cycle: (a) dilation, (b) Monte Carlo rearrangement in a field,
 * (c) cooperative recompression (algorithm.md §3). */
#include <math.h>
#include <string.h>

#include "gw_sim.h"

void gw_sim_dilate(gw_sim_state *s, double A)
{
  /* every vertical separation grows by A times itself, so free volume scales with A and
   * spheres on the base stay there */
  for (size_t i = 0; i < s->n; i++) {
    double *z = s->pos + 3 * i + 2;
    *z = 0.5 + (1 + A) * (*z - 0.5);
  }
}

/* One trial move of sphere i; returns 1 if accepted. */
static int trial_move(const gw_sim_params *p, gw_sim_state *s, size_t i, double step, double A,
                      gw_status *rc)
{
  double *x = s->pos + 3 * i, y[3];
  for (int k = 0; k < 3; k++) {
    y[k] = x[k] + step * (2 * gw_rng_uniform(s->rng) - 1);
  }
  double dz = y[2] - x[2];
  if (y[2] < 0.5) {
    return 0;
  }
  if (dz > 0 && gw_rng_uniform(s->rng) >= exp(-p->g_mc * dz / A)) {
    return 0; /* the field: rising costs exp(-g dz / A) */
  }
  /* reject anything closer than exactly 1: a move that leaves two spheres a hair inside
   * contact would, at a horizontal distance just under 1, hold a falling sphere up by the
   * square root of that hair */
  int overlap = 0;
  *rc = gw_cells_any_closer(s->cells, y, 1, i, &overlap); /* most trials stop at the first */
  if (*rc != GW_OK || overlap) {
    return 0;
  }
  gw_box_wrap(&s->box, y);
  memcpy(x, y, sizeof y);
  *rc = gw_cells_update(s->cells, i);
  return 1;
}

/* A fresh random permutation of 0..n-1 (Fisher-Yates). */
static void permute(gw_sim_state *s, int *perm)
{
  for (size_t i = 0; i < s->n; i++) {
    perm[i] = (int)i;
  }
  for (size_t i = s->n; i > 1; i--) {
    size_t j = (size_t)(gw_rng_uniform(s->rng) * (double)i);
    j = j >= i ? i - 1 : j;
    int t = perm[i - 1];
    perm[i - 1] = perm[j];
    perm[j] = t;
  }
}

gw_status gw_sim_mc(const gw_sim_params *p, gw_sim_state *s, double A)
{
  s->mc_tried = s->mc_accepted = 0;
  if (!(A > 0)) {
    return GW_OK; /* no free volume, no moves */
  }
  double step = A / sqrt((double)p->n_sweeps);
  gw_status rc = GW_OK;
  for (int sw = 0; sw < p->n_sweeps && rc == GW_OK; sw++) {
    permute(s, s->order);
    for (size_t k = 0; k < s->n && rc == GW_OK; k++) {
      s->mc_accepted += trial_move(p, s, (size_t)s->order[k], step, A, &rc);
      s->mc_tried++;
    }
  }
  return rc;
}

gw_status gw_sim_shake(const gw_sim_params *p, gw_sim_state *s, double A)
{
  if (!(A >= 0) || !isfinite(A)) {
    return gw_error(GW_ERR_ARG, "amplitude A = %g must be finite and >= 0", A);
  }
  gw_sim_dilate(s, A);
  gw_status rc = gw_sim_rebuild_cells(s);
  if (rc == GW_OK) {
    rc = gw_sim_mc(p, s, A);
  }
  if (rc == GW_OK) {
    /* the round cap is a safety net, not a limit on large amplitudes: allow four times the
     * rounds the highest sphere needs to fall to the base */
    gw_sim_params q = *p;
    double top = 0.5;
    for (size_t i = 0; i < s->n; i++) {
      top = fmax(top, s->pos[3 * i + 2]);
    }
    double need = 4 * (top - 0.5) / p->delta + 10;
    q.max_rounds = need > (double)p->max_rounds ? (long)need : p->max_rounds;
    rc = gw_sim_recompress(&q, s, NULL);
  }
  if (rc == GW_OK && p->check) {
    rc = gw_sim_check(p, s, s->n, 1e-9);
  }
  s->shake++;
  return rc;
}
