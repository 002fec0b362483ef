/* tests/test_sim_mc.c -- stage (b), the Monte Carlo rearrangement in a field: the
 * Metropolis drift of a free gas against its exact expectation, the barometric height
 * distribution a dilute gas on the base relaxes to under either rule, the free random walk's
 * r.m.s. displacement, the reach rule's sweeps and acceptance, and the first wave's fixed
 * rule bit for bit. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "gw_sim.h"

/* positions after the fixed-rule run below, from the simulator before the reach rule */
#define GW_FIRST_WAVE_HASH 0x8d7b29b5686d5bd0ULL

/* A gas of non-interacting spheres: a side x side grid of spacing 3 at height z0 (high
 * above the base: no trial move meets a neighbour or the base). */
static gw_sim_state *gas_at(const gw_sim_params *p0, int side, double z0, gw_sim_params *p)
{
  *p = *p0;
  p->box.lx = p->box.ly = 3.0 * side;
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_frame_resize(f, (size_t)(side * side)), GW_OK);
  f->box = p->box;
  f->box.lz = 200;
  for (int k = 0; k < side * side; k++) {
    f->pos[3 * k] = 3.0 * (k % side) + 1.5;
    f->pos[3 * k + 1] = 3.0 * (k / side) + 1.5;
    f->pos[3 * k + 2] = z0;
    f->id[k] = k;
  }
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_from_frame(p, f, &s), GW_OK);
  assert_int_equal(gw_sim_rebuild_cells(s), GW_OK);
  gw_frame_free(f);
  return s;
}

static gw_sim_state *free_gas(const gw_sim_params *p0, int side, gw_sim_params *p)
{
  return gas_at(p0, side, 100, p);
}

/* Default parameters for a bed of n spheres in an l x l box. */
static gw_sim_params bed_params(size_t n, double l, unsigned long long seed)
{
  gw_sim_params p;
  gw_sim_params_default(&p);
  p.n = n;
  p.box.lx = p.box.ly = l;
  p.seed = seed;
  return p;
}

/* Expected accepted dz of one trial: dz uniform on [-h, h], rises kept with exp(-c dz). */
static double metropolis_drift(double h, double c)
{
  double up = (1 - exp(-c * h) * (1 + c * h)) / (c * c); /* integral of u exp(-c u) on [0, h] */
  return (-h * h / 2 + up) / (2 * h);
}

/* Probability that one such trial is accepted. */
static double metropolis_accept(double h, double c)
{
  return 0.5 + (1 - exp(-c * h)) / (2 * c * h);
}

static void test_field_drift_is_metropolis(void **st)
{
  (void)st;
  gw_sim_params p0, p;
  gw_sim_params_default(&p0);
  p0.mc_rule = GW_MC_FIXED;
  p0.n_sweeps = 20;
  p0.g_mc = 2;
  const double A = 0.4, h = A / sqrt(20.0), c = p0.g_mc / A;
  gw_sim_state *s = free_gas(&p0, 30, &p);
  assert_int_equal(gw_sim_mc(&p, s, A), GW_OK);
  double dz = 0, xy2 = 0, n = (double)s->n;
  for (size_t i = 0; i < s->n; i++) {
    dz += s->disp[3 * i + 2] / n;
    xy2 += (s->disp[3 * i] * s->disp[3 * i] + s->disp[3 * i + 1] * s->disp[3 * i + 1]) / n;
  }
  double want = 20 * metropolis_drift(h, c), sigma = h * sqrt(20 / 3.0) / sqrt(n);
  fprintf(stderr, "mean dz %.4f, Metropolis %.4f +- %.4f\n", dz, want, sigma);
  assert_true(fabs(dz - want) < 4 * sigma); /* exp(+g dz/A) or exp(-g dz A) are 7-14 sigma off */
  assert_true(want < -10 * sigma);
  double acc = metropolis_accept(h, c);
  assert_true(fabs((double)s->mc.accepted / (double)s->mc.tried - acc) < 0.01);
  /* lateral moves are free: the r.m.s. lateral walk is sqrt(accepted * 2 h^2 / 3) */
  double xy_want = 20 * acc * 2 * h * h / 3;
  assert_true(fabs(xy2 / xy_want - 1) < 0.1);
  assert_true(fabs(s->mc.rms_xy - sqrt(xy2)) < 1e-12);
  assert_true(s->mc.rms_z > 0);
  gw_sim_state_free(s);
}

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Kolmogorov's limiting P(sqrt(n) D > t), the KS false-alarm rate of threshold t. */
static double kolmogorov_tail(double t)
{
  double q = 0;
  for (int k = 1; k <= 100; k++) {
    q += 2 * ((k % 2) ? 1 : -1) * exp(-2.0 * k * k * t * t);
  }
  return q;
}

/* Heights of a dilute gas released on the base: stage (b) alone, called `calls` times
 * with amplitude A.  Metropolis with symmetric moves, rises kept with exp(-g dz / A) and
 * the base refusing z < 1/2, has the barometric law as its stationary distribution:
 * z - 1/2 exponential of scale A / g, the same for every sphere (they never meet, 3 apart
 * with moves of at most A).  Returns the KS distance of the n heights from that law and
 * their mean height above the base in units of A / g. */
static double barometric_ks(gw_sim_params *p0, double A, int calls, double *mean)
{
  gw_sim_params p;
  const int side = 50;
  gw_sim_state *s = gas_at(p0, side, 0.5, &p);
  for (int c = 0; c < calls; c++) {
    assert_int_equal(gw_sim_mc(&p, s, A), GW_OK);
  }
  size_t n = s->n;
  double *u = malloc(n * sizeof *u), lambda = A / p.g_mc, d = 0;
  *mean = 0;
  for (size_t i = 0; i < n; i++) {
    u[i] = (s->pos[3 * i + 2] - 0.5) / lambda;
    assert_true(u[i] >= 0);
    *mean += u[i] / (double)n;
  }
  qsort(u, n, sizeof *u, cmp_double);
  for (size_t i = 0; i < n; i++) {
    double F = 1 - exp(-u[i]);
    d = fmax(d, fmax(F - (double)i / (double)n, (double)(i + 1) / (double)n - F));
  }
  free(u);
  gw_sim_state_free(s);
  return d;
}

/* The field of stage (b) is the barometric law of scale A/g, under both rules: n = 2500
 * heights, KS at a false-alarm rate of 1.25e-4 (sqrt(n) D < 2.2) and the mean at 4 sigma
 * (the exponential's sigma is its mean: 1 / sqrt(n) = 2 %).  The burn-in (60 calls) is
 * many relaxation times: a call moves a sphere by ~0.15 vertically, the scale is 0.1.
 * exp(+g dz/A) or a field on falls lets the gas rise without bound (D ~ 1), and
 * exp(-g dz A) makes the scale 1/A^2 = 11 times too long. */
static void test_field_is_barometric(void **st)
{
  (void)st;
  const double tcrit = 2.2; /* kolmogorov_tail(2.2) = 1.25e-4 */
  assert_true(kolmogorov_tail(tcrit) < 1.3e-4 && kolmogorov_tail(tcrit) > 1.2e-4);
  for (int rule = 0; rule < 2; rule++) {
    gw_sim_params p0;
    gw_sim_params_default(&p0);
    p0.g_mc = 3;
    p0.seed = 11;
    if (rule == 0) {
      p0.mc_rule = GW_MC_FIXED;
      p0.n_sweeps = 20;
    }
    double mean = 0, d = barometric_ks(&p0, 0.3, 60, &mean);
    double t = d * sqrt(50.0 * 50.0);
    fprintf(stderr, "%s rule: KS sqrt(n) D = %.3f (false alarm at %.2f), mean / (A/g) = %.4f\n",
            rule ? "reach" : "fixed", t, tcrit, mean);
    assert_true(t < tcrit);
    assert_true(fabs(mean - 1) < 4 / 50.0);
  }
}

static void test_reach_rule_in_free_space(void **st)
{
  (void)st;
  gw_sim_params p0, p;
  gw_sim_params_default(&p0);
  p0.g_mc = 0; /* every move accepted: the step grows to its cap, A */
  p0.mc_reach = 1;
  const double A = 0.3;
  gw_sim_state *s = free_gas(&p0, 20, &p);
  assert_int_equal(gw_sim_mc(&p, s, A), GW_OK);
  /* each sweep of steps A adds 2 A^2 / 3 to the mean squared path: two reach A */
  assert_int_equal(s->mc.sweeps, 2);
  assert_int_equal(s->mc.accepted, s->mc.tried);
  assert_true(s->mc.step == A);
  assert_true(s->mc.reach >= p.mc_reach * A);
  assert_true(fabs(s->mc.reach / (A * sqrt(4 / 3.0)) - 1) < 0.05);
  /* a free walk's r.m.s. displacement is its reach, within sampling error */
  assert_true(fabs(s->mc.rms_xy / s->mc.reach - 1) < 0.1);
  gw_sim_state_free(s);
}

static void test_reach_rule_in_a_bed(void **st)
{
  (void)st;
  gw_sim_params p = bed_params(400, 6, 21);
  p.mc_accept = 0.3;
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_deposit(&p, &s), GW_OK);
  const double amps[] = {0.02, 0.3, 1.5};
  for (int k = 0; k < 3; k++) {
    assert_int_equal(gw_sim_shake(&p, s, amps[k]), GW_OK);
    const gw_mc_stats *m = &s->mc;
    double acc = (double)m->accepted / (double)m->tried;
    fprintf(stderr, "A %.2f: sweeps %d, step %.4f, acceptance %.3f, reach %.4f, rms %.4f\n",
            amps[k], m->sweeps, m->step, acc, m->reach, m->rms_xy);
    assert_true(m->sweeps < p.mc_max_sweeps);
    assert_true(m->reach >= p.mc_reach * amps[k]);
    assert_true(m->step <= amps[k]);
    assert_true(fabs(acc - p.mc_accept) < 0.1); /* the step adapts to the target */
    assert_true(m->rms_xy > 0.3 * amps[k] && m->rms_xy <= 1.2 * m->reach);
    assert_true(s->rms_xy > 0 && isfinite(s->rms_z));
  }
  /* no amplitude, no moves, no displacement */
  assert_int_equal(gw_sim_shake(&p, s, 0), GW_OK);
  assert_true(s->mc.tried == 0 && s->mc.sweeps == 0 && s->mc.rms_xy == 0 && s->rms_xy == 0);
  gw_sim_state_free(s);
}

/* FNV-1a over the exact bits of the positions. */
static uint64_t positions_hash(const gw_sim_state *s)
{
  uint64_t h = 0xcbf29ce484222325ULL;
  const unsigned char *b = (const unsigned char *)s->pos;
  for (size_t k = 0; k < 3 * s->n * sizeof *s->pos; k++) {
    h = (h ^ b[k]) * 0x100000001b3ULL;
  }
  return h;
}

static void test_fixed_rule_is_the_first_wave(void **st)
{
  (void)st;
  /* --mc-rule fixed --sweeps 1 --field 1 is the first wave's stage (b): the same trial
   * moves in the same order from the same random numbers.  The hash was taken with the
   * simulator before the reach rule existed (commit 0d660c1). */
  gw_sim_params p = bed_params(300, 6, 5);
  p.mc_rule = GW_MC_FIXED;
  p.n_sweeps = 1;
  p.g_mc = 1;
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_deposit(&p, &s), GW_OK);
  for (int k = 0; k < 5; k++) {
    assert_int_equal(gw_sim_shake(&p, s, 0.3), GW_OK);
  }
  fprintf(stderr, "positions hash %016llx\n", (unsigned long long)positions_hash(s));
  assert_true(positions_hash(s) == GW_FIRST_WAVE_HASH);
  gw_sim_state_free(s);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_field_drift_is_metropolis),
      cmocka_unit_test(test_field_is_barometric),
      cmocka_unit_test(test_reach_rule_in_free_space),
      cmocka_unit_test(test_reach_rule_in_a_bed),
      cmocka_unit_test(test_fixed_rule_is_the_first_wave),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
