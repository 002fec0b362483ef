/* sim/shake.c -- one shake cycle: (a) dilation, (b) Monte Carlo rearrangement in a field,
 * (c) cooperative recompression (sim/README.md, "The algorithm as built"). */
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

/* One trial move of sphere i; returns 1 if accepted, adds the move to s->disp and its
 * squared lateral length to *path2. */
static int trial_move(const gw_sim_params *p, gw_sim_state *s, size_t i, double step, double A,
                      double *path2, gw_status *rc)
{
  double *x = s->pos + 3 * i, y[3], d[3];
  for (int k = 0; k < 3; k++) {
    d[k] = step * (2 * gw_rng_uniform(s->rng) - 1);
    y[k] = x[k] + d[k];
  }
  if (y[2] < 0.5) {
    return 0;
  }
  if (d[2] > 0 && gw_rng_uniform(s->rng) >= exp(-p->g_mc * d[2] / A)) {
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
  for (int k = 0; k < 3; k++) {
    s->disp[3 * i + k] += d[k];
  }
  *path2 += d[0] * d[0] + d[1] * d[1];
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

/* One sweep in a fresh permutation; returns the accepted moves and adds their squared
 * lateral lengths to *path2. */
static long sweep(const gw_sim_params *p, gw_sim_state *s, double step, double A, double *path2,
                  gw_status *rc)
{
  long acc = 0;
  permute(s, s->order);
  for (size_t k = 0; k < s->n && *rc == GW_OK; k++) {
    acc += trial_move(p, s, (size_t)s->order[k], step, A, path2, rc);
  }
  s->mc.tried += (long)s->n;
  s->mc.accepted += acc;
  s->mc.sweeps++;
  return acc;
}

/* The next sweep's step: scaled by the ratio of the last acceptance to the target (at most
 * halved or doubled per sweep) and never above A, the largest move the amplitude allows. */
static double adapt_step(const gw_sim_params *p, double step, double acc, double A)
{
  double f = acc / p->mc_accept;
  f = f < 0.5 ? 0.5 : f > 2 ? 2 : f;
  step *= f;
  return step > A ? A : step < 1e-9 * A ? 1e-9 * A : step;
}

/* r.m.s. of the unwrapped stage-(b) displacements, lateral and vertical. */
static void mc_rms(gw_sim_state *s)
{
  double xy = 0, z = 0;
  for (size_t i = 0; i < s->n; i++) {
    const double *d = s->disp + 3 * i;
    xy += d[0] * d[0] + d[1] * d[1];
    z += d[2] * d[2];
  }
  double n = s->n ? (double)s->n : 1;
  s->mc.rms_xy = sqrt(xy / n);
  s->mc.rms_z = sqrt(z / n);
}

gw_status gw_sim_mc(const gw_sim_params *p, gw_sim_state *s, double A)
{
  memset(&s->mc, 0, sizeof s->mc);
  memset(s->disp, 0, 3 * s->n * sizeof *s->disp);
  if (!(A > 0) || s->n == 0) {
    return GW_OK; /* no free volume, no moves */
  }
  double t0 = gw_clock();
  gw_status rc = GW_OK;
  double path2 = 0; /* summed squared lateral lengths of accepted moves */
  if (p->mc_rule == GW_MC_FIXED) {
    s->mc.step = A / sqrt((double)p->n_sweeps);
    for (int sw = 0; sw < p->n_sweeps && rc == GW_OK; sw++) {
      sweep(p, s, s->mc.step, A, &path2, &rc);
    }
  } else {
    /* a random walk of free flights: sweeps go on until a sphere's accepted lateral steps
     * add up, in quadrature, to mc_reach * A, the distance the seed says a shake of
     * amplitude A lets it travel; cages then decide how much of that is real displacement */
    double goal = p->mc_reach * A, n = (double)s->n, step = A;
    while (rc == GW_OK && s->mc.sweeps < p->mc_max_sweeps && path2 < goal * goal * n) {
      s->mc.step = step;
      long acc = sweep(p, s, step, A, &path2, &rc);
      step = adapt_step(p, step, (double)acc / n, A);
    }
  }
  s->mc.reach = sqrt(path2 / (double)s->n);
  mc_rms(s);
  s->mc.seconds = gw_clock() - t0;
  return rc;
}

/* r.m.s. displacement over the whole shake: stage (b)'s unwrapped moves plus the minimum
 * image of what dilation and recompression added. */
static void shake_rms(gw_sim_state *s)
{
  double xy = 0, z = 0;
  for (size_t i = 0; i < s->n; i++) {
    const double *d = s->disp + 3 * i;
    double a[3], r[3];
    for (int k = 0; k < 3; k++) {
      a[k] = s->pos0[3 * i + k] + d[k]; /* where stage (b) left it, unwrapped */
    }
    gw_box_delta(&s->box, a, s->pos + 3 * i, r);
    double dx = d[0] + r[0], dy = d[1] + r[1], dz = d[2] + r[2];
    xy += dx * dx + dy * dy;
    z += dz * dz;
  }
  double n = s->n ? (double)s->n : 1;
  s->rms_xy = sqrt(xy / n);
  s->rms_z = sqrt(z / n);
}

gw_status gw_sim_shake(const gw_sim_params *p, gw_sim_state *s, double A)
{
  if (!(A >= 0) || !isfinite(A)) {
    return gw_error(GW_ERR_ARG, "amplitude A = %g must be finite and >= 0", A);
  }
  memcpy(s->pos0, s->pos, 3 * s->n * sizeof *s->pos);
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
  if (rc == GW_OK) {
    shake_rms(s);
  }
  if (rc == GW_OK && p->check) {
    rc = gw_sim_check(p, s, s->n, 1e-9);
  }
  s->shake++;
  return rc;
}
