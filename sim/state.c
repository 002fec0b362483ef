/* sim/state.c -- parameters, the state of one realization, frames in and out, measurements
 * and the run-time invariants. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "internal.h"

void gw_sim_params_default(gw_sim_params *p)
{
  memset(p, 0, sizeof *p);
  p->box.lx = 10;
  p->box.ly = 10;
  p->box.lz = 40;
  p->box.pbc[0] = p->box.pbc[1] = 1;
  p->n = 1300;
  p->seed = 1;
  p->rng_name = "mt19937";
  p->mc_rule = GW_MC_REACH;
  p->n_sweeps = 1;
  p->mc_reach = 0.4;
  p->mc_accept = 0.2;
  p->mc_max_sweeps = 100;
  p->g_mc = 3;
  p->recomp = GW_RECOMP_COOPERATIVE;
  p->delta = 0.02;
  p->eps_c = 1e-6;
  p->eps_lat = 0.1;
  p->eps_f = 1e-12;
  p->wedged = 1;
  p->max_rounds = 10000;
  p->seg_max = 0.5;
  p->skin = 0.45;
  p->lockstep = 1;
  p->gas_phi = 0.20;
  p->deposit = GW_RECOMP_COOPERATIVE;
}

gw_status gw_sim_params_check(const gw_sim_params *p)
{
  if (!(p->box.lx >= 2.5 && p->box.ly >= 2.5)) {
    /* neighbour queries reach 1 + delta and must stay within half the box */
    return gw_error(GW_ERR_ARG,
                    "box %g x %g is too narrow: each side must be at least 2.5 diameters",
                    p->box.lx, p->box.ly);
  }
  if (!(p->delta > 0) || !(p->delta <= 0.2)) {
    return gw_error(GW_ERR_ARG, "recompression step delta = %g must be in (0, 0.2]", p->delta);
  }
  if (p->n_sweeps < 1 || !(p->g_mc >= 0) || !isfinite(p->g_mc)) {
    return gw_error(GW_ERR_ARG, "need sweeps >= 1 and a finite field g >= 0");
  }
  if (!(p->mc_reach > 0 && p->mc_reach <= 100) || !(p->mc_accept > 0 && p->mc_accept < 1) ||
      p->mc_max_sweeps < 1 || p->mc_max_sweeps > 100000) {
    return gw_error(GW_ERR_ARG, "need a reach in (0, 100], an acceptance target in (0, 1) and "
                                "1 to 100000 sweeps at most");
  }
  if (!(p->eps_c > 0 && p->eps_c < 1e-3) || !(p->eps_lat >= 0 && p->eps_lat < 1)) {
    return gw_error(GW_ERR_ARG, "contact tolerance must be in (0, 1e-3), eps_lat in [0, 1)");
  }
  if (!(p->gas_phi > 0 && p->gas_phi <= 0.3)) {
    return gw_error(GW_ERR_ARG, "gas packing fraction %g must be in (0, 0.3]", p->gas_phi);
  }
  if (p->max_rounds < 1 || !(p->seg_max > 0 && p->seg_max <= 0.5)) {
    return gw_error(GW_ERR_ARG, "need max_rounds >= 1 and seg_max in (0, 0.5]");
  }
  return GW_OK;
}

double gw_sim_memory_estimate(size_t n)
{
  /* measured: 540-553 B a sphere at 10^5 (bench/RESULTS.md); frames in and out, the
   * recompression's scratch and the sleepers' heaps on top make it about 1 KB.  The grids
   * are bounded by gw_grid_budget: what their empty cells may take besides. */
  return 1024.0 * (double)n + 128.0 * GW_GRID_MIN_CELLS + 8e6;
}

gw_status gw_sim_memory_check(size_t n, long long copies)
{
  double need = gw_sim_memory_estimate(n) * (double)(copies > 1 ? copies : 1);
  long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  double have = pages > 0 && size > 0 ? (double)pages * (double)size : INFINITY;
  if (need > have) {
    return gw_error(GW_ERR_NOMEM,
                    "%zu spheres%s need an estimated %.3g GB of memory, more than the %.3g GB "
                    "this machine has (about 1 KB a sphere)",
                    n, copies > 1 ? " in each of the realizations run at once" : "", need / 1e9,
                    have / 1e9);
  }
  return GW_OK;
}

gw_status gw_sim_state_alloc(const gw_sim_params *p, size_t n, gw_sim_state **out)
{
  *out = NULL;
  gw_status mem = gw_sim_memory_check(n, 1);
  if (mem != GW_OK) {
    return mem;
  }
  gw_sim_state *s = calloc(1, sizeof *s);
  if (!s) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a simulation state");
  }
  size_t m = n ? n : 1;
  s->n = n;
  s->box = p->box;
  s->pos = calloc(3 * m, sizeof *s->pos);
  s->id = calloc(m, sizeof *s->id);
  s->sup = malloc(3 * m * sizeof *s->sup);
  s->mobile = calloc(m, 1);
  s->in_s = calloc(m, 1);
  s->order = calloc(m, sizeof *s->order);
  s->ncont = calloc(m, sizeof *s->ncont);
  s->cont = calloc(m * GW_MAX_CONTACTS, sizeof *s->cont);
  s->stamp = calloc(m, sizeof *s->stamp);
  s->vl = malloc(m * GW_VERLET_CAP * sizeof *s->vl);
  s->nvl = calloc(m, sizeof *s->nvl);
  s->rigid = calloc(m, 1);
  s->cand = calloc(m, sizeof *s->cand);
  s->fell = calloc(m, 1);
  s->asleep = calloc(m, 1);
  s->vat = calloc(m, sizeof *s->vat);
  s->disp = calloc(3 * m, sizeof *s->disp);
  s->pos0 = calloc(3 * m, sizeof *s->pos0);
  s->qcap = GW_QBUF_MIN;
  s->qbuf = malloc(3 * s->qcap * sizeof *s->qbuf);
  s->qidx = malloc(s->qcap * sizeof *s->qidx);
  s->cell_h = 1 + p->delta + 1e-5; /* the reach of one round's neighbour search */
  s->cells = gw_cells_alloc_n(&p->box, s->cell_h, n);
  gw_status st = GW_OK;
  if (!s->pos || !s->id || !s->sup || !s->mobile || !s->in_s || !s->order || !s->ncont ||
      !s->cont || !s->stamp || !s->vl || !s->nvl || !s->rigid || !s->cand || !s->fell ||
      !s->asleep || !s->vat || !s->disp || !s->pos0 || !s->qbuf || !s->qidx || !s->cells) {
    st = gw_error(GW_ERR_NOMEM, "out of memory for %zu spheres", n);
  } else {
    st = gw_rng_alloc(p->rng_name, p->seed, &s->rng);
  }
  if (st != GW_OK) {
    gw_sim_state_free(s);
    return st;
  }
  for (size_t i = 0; i < n; i++) {
    s->id[i] = (long long)i;
    s->sup[3 * i] = s->sup[3 * i + 1] = s->sup[3 * i + 2] = GW_SUP_NONE;
  }
  *out = s;
  return GW_OK;
}

void gw_sim_state_free(gw_sim_state *s)
{
  if (!s) {
    return;
  }
  free(s->pos);
  free(s->id);
  free(s->sup);
  free(s->mobile);
  free(s->in_s);
  free(s->order);
  free(s->ncont);
  free(s->cont);
  free(s->stamp);
  free(s->vl);
  free(s->nvl);
  free(s->rigid);
  free(s->cand);
  gw_sim_verlet_free(s->vgrid);
  free(s->fell);
  free(s->asleep);
  free(s->vat);
  free(s->disp);
  free(s->pos0);
  gw_sim_dorm_free(s->dgrid);
  free(s->qbuf);
  free(s->qidx);
  gw_cells_free(s->cells);
  gw_nblist_free(&s->nb);
  gw_rng_free(s->rng);
  free(s);
}

gw_status gw_sim_fresh_cells(gw_sim_state *s)
{
  if (!s->cells_stale) {
    return GW_OK;
  }
  s->cells_stale = 0;
  return gw_sim_rebuild_cells(s);
}

gw_status gw_sim_rebuild_cells(gw_sim_state *s)
{
  s->filed = s->n;
  return gw_cells_build(s->cells, s->n, s->pos);
}

/* Index of the sphere with id v (ids are usually 0..n-1 in order, so look there first). */
static long index_of_id(const gw_sim_state *s, long long v)
{
  if (v >= 0 && (size_t)v < s->n && s->id[v] == v) {
    return (long)v;
  }
  for (size_t i = 0; i < s->n; i++) {
    if (s->id[i] == v) {
      return (long)i;
    }
  }
  return -1;
}

/* First overlapping pair of the loaded bed, as a user-facing error. */
static gw_status check_overlaps(gw_sim_state *s, const char *what)
{
  for (size_t i = 0; i < s->n; i++) {
    gw_status st = gw_cells_query(s->cells, s->pos + 3 * i, 1 - 1e-9, i, &s->nb);
    if (st != GW_OK) {
      return st;
    }
    for (size_t k = 0; k < s->nb.n; k++) {
      size_t j = s->nb.idx[k];
      if (j > i) {
        return gw_error(GW_ERR_FORMAT, "%s: spheres %lld and %lld overlap (distance %.12g < 1)",
                        what, s->id[i], s->id[j], sqrt(s->nb.r2[k]));
      }
    }
  }
  return GW_OK;
}

static gw_status read_supports(gw_sim_state *s, const gw_frame *f)
{
  int k = gw_frame_find_column(f, "supports");
  if (k < 0 || f->col[k].type != GW_COL_INT || f->col[k].width != 3) {
    return GW_OK;
  }
  for (size_t i = 0; i < s->n; i++) {
    for (int c = 0; c < 3; c++) {
      long long v = f->col[k].integer[3 * i + c];
      long j = v >= 0 ? index_of_id(s, v) : (v == -1 ? GW_SUP_BASE : GW_SUP_NONE);
      if (v >= 0 && j < 0) {
        return gw_error(GW_ERR_FORMAT, "sphere %lld is supported by unknown sphere id %lld",
                        s->id[i], v);
      }
      s->sup[3 * i + c] = (int)j;
    }
  }
  return GW_OK;
}

gw_status gw_sim_from_frame(const gw_sim_params *p, const gw_frame *f, gw_sim_state **out)
{
  *out = NULL;
  if (f->n == 0) {
    return gw_error(GW_ERR_FORMAT, "the input bed has no spheres");
  }
  gw_sim_params q = *p;
  q.box.lx = f->box.lx;
  q.box.ly = f->box.ly;
  q.box.lz = f->box.lz;
  gw_status st = gw_sim_params_check(&q);
  gw_sim_state *s = NULL;
  if (st == GW_OK) {
    st = gw_sim_state_alloc(&q, f->n, &s);
  }
  if (st != GW_OK) {
    return st;
  }
  for (size_t i = 0; i < f->n && st == GW_OK; i++) {
    memcpy(s->pos + 3 * i, f->pos + 3 * i, 3 * sizeof(double));
    s->id[i] = f->id[i];
    if (!(s->pos[3 * i + 2] >= 0.5 - 1e-9)) {
      st = gw_error(GW_ERR_FORMAT, "sphere %lld is below the base (centre height %.12g < 0.5)",
                    s->id[i], s->pos[3 * i + 2]);
    } else if (s->pos[3 * i + 2] < 0.5) {
      s->pos[3 * i + 2] = 0.5; /* within rounding of the base: put it on it */
    }
    gw_box_wrap(&s->box, s->pos + 3 * i);
  }
  if (st == GW_OK) {
    st = gw_sim_rebuild_cells(s);
  }
  if (st == GW_OK) {
    st = check_overlaps(s, "input");
  }
  if (st == GW_OK) {
    st = read_supports(s, f);
  }
  if (st != GW_OK) {
    gw_sim_state_free(s);
    return st;
  }
  *out = s;
  return GW_OK;
}

gw_status gw_sim_to_frame(const gw_sim_state *s, gw_frame *f)
{
  gw_status st = gw_frame_resize(f, s->n);
  if (st != GW_OK) {
    return st;
  }
  f->box = s->box;
  memcpy(f->pos, s->pos, 3 * s->n * sizeof(double));
  memcpy(f->id, s->id, s->n * sizeof(long long));
  int k = gw_frame_find_column(f, "supports");
  if (k < 0) {
    k = gw_frame_add_column(f, "supports", GW_COL_INT, 3);
    if (k < 0) {
      return (gw_status)k;
    }
  }
  for (size_t i = 0; i < 3 * s->n; i++) {
    int v = s->sup[i];
    f->col[k].integer[i] = v >= 0 ? s->id[v] : (v == GW_SUP_BASE ? -1 : -2);
  }
  return GW_OK;
}

/* ---------------------------------------------------------------- measurements */

double gw_sim_slab_phi(const gw_sim_state *s, double z0, double z1)
{
  return gw_slab_phi(s->pos, s->n, s->box.lx, s->box.ly, 0.5, z0, z1);
}

double gw_sim_central_phi(const gw_sim_state *s, double *Z)
{
  double z = gw_mean_height(s->pos, s->n);
  if (Z) {
    *Z = z;
  }
  return z > 0 ? gw_sim_slab_phi(s, 0.2 * z, 1.8 * z) : 0;
}

long gw_sim_count_arches(const gw_sim_state *s)
{
  long count = 0;
  for (size_t i = 0; i < s->n; i++) {
    int mutual = 0;
    for (int a = 0; a < 3 && !mutual; a++) {
      int j = s->sup[3 * i + a];
      if (j >= 0) {
        for (int b = 0; b < 3; b++) {
          mutual |= s->sup[3 * j + b] == (int)i;
        }
      }
    }
    count += mutual;
  }
  return count;
}

double gw_sim_mean_contacts(const gw_sim_params *p, gw_sim_state *s)
{
  double total = 0;
  for (size_t i = 0; i < s->n; i++) {
    if (gw_cells_query(s->cells, s->pos + 3 * i, 1 + p->eps_c, i, &s->nb) != GW_OK) {
      return NAN;
    }
    total += (double)s->nb.n + (s->pos[3 * i + 2] <= 0.5 + p->eps_c);
  }
  return s->n ? total / (double)s->n : 0;
}

/* Unit normal from support j to sphere i (minimum image), and their distance. */
static double support_normal(const gw_sim_state *s, size_t i, int j, double n[3])
{
  double d[3];
  double r2 = gw_box_delta(&s->box, s->pos + 3 * (size_t)j, s->pos + 3 * i, d);
  double r = sqrt(r2);
  for (int k = 0; k < 3; k++) {
    n[k] = d[k] / r;
  }
  return r;
}

/* Is sphere i resting on its stored supports? */
static int rests(const gw_sim_params *p, const gw_sim_state *s, size_t i)
{
  const int *t = s->sup + 3 * i;
  if (t[0] == GW_SUP_BASE) {
    return s->pos[3 * i + 2] <= 0.5 + p->eps_c;
  }
  double n[9];
  for (int k = 0; k < 3; k++) {
    if (t[k] == GW_SUP_BASE) {
      n[3 * k] = n[3 * k + 1] = 0;
      n[3 * k + 2] = 1;
      if (s->pos[3 * i + 2] > 0.5 + p->eps_c) {
        return 0;
      }
      continue;
    }
    if (t[k] < 0 || (size_t)t[k] >= s->n || (size_t)t[k] == i) {
      return 0;
    }
    double lat = p->wedged ? 1.0 : p->eps_lat;
    if (support_normal(s, i, t[k], n + 3 * k) > 1 + p->eps_c || n[3 * k + 2] < -lat) {
      return 0;
    }
  }
  return gw_geom_cone(n, n + 3, n + 6, p->eps_f, NULL);
}

gw_status gw_sim_check(const gw_sim_params *p, gw_sim_state *s, size_t n, double tol)
{
  if (s->n != n) {
    return gw_error(GW_ERR_NUMERIC, "invariant: %zu spheres, expected %zu", s->n, n);
  }
  for (size_t i = 0; i < s->n; i++) {
    const double *x = s->pos + 3 * i;
    if (!(x[2] >= 0.5) || !isfinite(x[0]) || !isfinite(x[1])) {
      return gw_error(GW_ERR_NUMERIC, "invariant: sphere %lld at (%g, %g, %.17g) is below the base",
                      s->id[i], x[0], x[1], x[2]);
    }
    gw_status st = gw_cells_query(s->cells, x, 1 - tol, i, &s->nb);
    if (st != GW_OK) {
      return st;
    }
    if (s->nb.n > 0) {
      return gw_error(GW_ERR_NUMERIC, "invariant: spheres %lld and %lld at distance %.17g < 1 - %g",
                      s->id[i], s->id[s->nb.idx[0]], sqrt(s->nb.r2[0]), tol);
    }
    if (!rests(p, s, i)) {
      return gw_error(GW_ERR_NUMERIC,
                      "invariant: sphere %lld (z = %.12g) is not stable on its "
                      "supports %d %d %d",
                      s->id[i], x[2], s->sup[3 * i], s->sup[3 * i + 1], s->sup[3 * i + 2]);
    }
  }
  return GW_OK;
}
