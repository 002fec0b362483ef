/* sim/deposit.c -- initial packings: random sequential addition into a tall gas followed by
 * one cooperative recompression (the default), or sequential deposition, in which each sphere
 * falls and rolls to rest before the next enters (the control). */
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* Random sequential addition of n spheres into a gas of packing fraction gas_phi. */
static gw_status gas(const gw_sim_params *p, gw_sim_state *s)
{
  double h = (double)s->n * (GW_PI / 6) / (p->gas_phi * p->box.lx * p->box.ly);
  h = h < 1 ? 1 : h;
  gw_status rc = gw_cells_build(s->cells, 0, s->pos);
  for (size_t i = 0; i < s->n && rc == GW_OK; i++) {
    double *x = s->pos + 3 * i;
    long tries = 0;
    for (;; tries++) {
      if (tries > 100000) {
        return gw_error(GW_ERR_NUMERIC, "random addition: no room for sphere %zu", i);
      }
      x[0] = p->box.lx * gw_rng_uniform(s->rng);
      x[1] = p->box.ly * gw_rng_uniform(s->rng);
      x[2] = 0.5 + h * gw_rng_uniform(s->rng);
      rc = gw_cells_query(s->cells, x, 1, (size_t)-1, &s->nb);
      if (rc != GW_OK || s->nb.n == 0) {
        break;
      }
    }
    if (rc == GW_OK) {
      rc = gw_cells_append(s->cells, i + 1, s->pos);
    }
  }
  s->filed = s->n;
  return rc;
}

/* Sequential deposition: each sphere enters above the bed and comes to rest before the next. */
static gw_status rain(const gw_sim_params *p, gw_sim_state *s, gw_recomp_stats *st)
{
  gw_status rc = gw_cells_build(s->cells, 0, s->pos);
  s->filed = 0;
  double top = 0.5;
  memset(s->mobile, 0, s->n);
  for (size_t i = 0; i < s->n && rc == GW_OK; i++) {
    double *x = s->pos + 3 * i;
    x[0] = p->box.lx * gw_rng_uniform(s->rng);
    x[1] = p->box.ly * gw_rng_uniform(s->rng);
    x[2] = top + 1.01;
    s->mobile[i] = 1; /* not filed in the cells while it falls, so it never meets itself */
    rc = gw_sim_settle_one(p, s, i, st);
    if (rc == GW_OK) {
      rc = gw_cells_append(s->cells, i + 1, s->pos);
      s->filed = i + 1;
    }
    top = x[2] > top ? x[2] : top;
  }
  st->rounds = 1;
  return rc;
}

gw_status gw_sim_deposit(const gw_sim_params *p, gw_sim_state **out)
{
  *out = NULL;
  gw_status rc = gw_sim_params_check(p);
  if (rc == GW_OK && p->n == 0) {
    rc = gw_error(GW_ERR_ARG, "need at least one sphere (N = 0)");
  }
  gw_sim_state *s = NULL;
  if (rc == GW_OK) {
    rc = gw_sim_state_alloc(p, p->n, &s);
  }
  if (rc != GW_OK) {
    return rc;
  }
  gw_recomp_stats st;
  memset(&st, 0, sizeof st);
  if (p->deposit == GW_RECOMP_SEQUENTIAL) {
    rc = rain(p, s, &st);
    s->last = st;
  } else {
    gw_sim_params coop = *p; /* the initial packing always lands cooperatively */
    coop.recomp = GW_RECOMP_COOPERATIVE;
    /* the gas is tall: allow enough rounds for its top to land */
    double h = (double)p->n * (GW_PI / 6) / (p->gas_phi * p->box.lx * p->box.ly);
    double rounds = 4 * (h + 2) / p->delta;
    long need = rounds < 1e15 ? (long)rounds : (long)1e15; /* no (long) of a huge double */
    coop.max_rounds = need > p->max_rounds ? need : p->max_rounds;
    rc = gas(p, s);
    if (rc == GW_OK) {
      rc = gw_sim_recompress(&coop, s, &st);
    }
  }
  if (rc == GW_OK && p->check) {
    rc = gw_sim_check(p, s, p->n, 1e-9);
  }
  if (rc != GW_OK) {
    gw_sim_state_free(s);
    return rc;
  }
  *out = s;
  return GW_OK;
}
