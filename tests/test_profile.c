/* tests/test_profile.c -- exact slab volumes, layer profiles, bulk measures and ensemble
 * statistics on packings with known answers. */
#include <math.h>

#include <gsl/gsl_integration.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include "gw_analyze.h"
#include "gw_packings.h"
#include "gw_test.h"

#define PI 3.14159265358979323846
#define FCC_PHI 0.7404804896930610 /* pi / (3 sqrt 2) */

/* cross-section of a sphere (centre zc, radius r) at height z, for the quadrature */
typedef struct disc_par {
  double zc, r;
} disc_par;

static double disc_area(double z, void *p)
{
  const disc_par *d = p;
  double u = z - d->zc, s = d->r * d->r - u * u;
  return s > 0.0 ? PI * s : 0.0;
}

/* the cap formula against adaptive Gauss-Kronrod quadrature of the cross-section */
static void test_slab_volume_matches_quadrature(void **state)
{
  (void)state;
  gsl_integration_workspace *w = gsl_integration_workspace_alloc(1000);
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 1);
  for (int t = 0; t < 500; t++) {
    disc_par d = {.zc = 3.0 * gsl_rng_uniform(rng), .r = 0.1 + gsl_rng_uniform(rng)};
    double a = 3.0 * gsl_rng_uniform(rng) - 0.5, b = a + 2.0 * gsl_rng_uniform(rng);
    gsl_function fn = {.function = disc_area, .params = &d};
    double q, qerr;
    // integrate only where the integrand is smooth, so QAG converges to round-off
    double lo = fmax(a, d.zc - d.r), hi = fmin(b, d.zc + d.r);
    q = qerr = 0.0;
    if (hi > lo)
      gsl_integration_qag(&fn, lo, hi, 1e-14, 1e-13, 1000, GSL_INTEG_GAUSS61, w, &q, &qerr);
    double v = gw_slab_volume(d.zc, d.r, a, b);
    assert_true(fabs(v - q) <= 1e-12 * fmax(1.0, q));
  }
  // limits: whole sphere, half sphere, nothing, and a plane through the centre
  assert_true(fabs(gw_slab_volume(1.0, 0.5, -5, 5) - PI / 6.0) < 1e-15);
  assert_true(fabs(gw_slab_volume(1.0, 0.5, 1.0, 9) - PI / 12.0) < 1e-15);
  assert_true(gw_slab_volume(1.0, 0.5, 1.6, 9) == 0.0);
  assert_true(gw_slab_volume(1.0, 0.5, 0.2, 0.4) == 0.0);
  assert_true(gw_slab_volume(1.0, 0.5, 1.0, 1.0) == 0.0);
  gsl_rng_free(rng);
  gsl_integration_workspace_free(w);
}

/* one sphere in a unit box: the profile integrates to pi/6 for any layer thickness */
static void test_single_sphere_integrates(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, 1);
  f->box.lx = f->box.ly = 1.0;
  const double dzs[] = {0.05, 0.13, 0.5, 1.0, 1.7, 3.0};
  const double zs[] = {0.5, 0.77, 2.25, 10.001};
  for (size_t a = 0; a < sizeof dzs / sizeof *dzs; a++) {
    for (size_t b = 0; b < sizeof zs / sizeof *zs; b++) {
      f->pos[2] = zs[b];
      gw_profile_params par = gw_profile_params_default();
      par.dz = dzs[a];
      gw_profile *pr;
      assert_int_equal(gw_profile_alloc(&par, &pr), GW_OK);
      assert_int_equal(gw_profile_compute(pr, f), GW_OK);
      double vol = 0.0;
      long count = 0;
      for (size_t k = 0; k < pr->nlayer; k++) {
        vol += pr->phi[k] * pr->area * par.dz;
        count += pr->count[k];
      }
      assert_true(fabs(vol - PI / 6.0) < 1e-14);
      assert_int_equal(count, 1);
      assert_int_equal(pr->lost, 0);
      // the top layer holds the sphere's top
      assert_true(gw_profile_zlo(pr, pr->nlayer) >= zs[b] + 0.5 - 1e-12);
      gw_profile_free(pr);
    }
  }
  gw_frame_free(f);
}

/* thirteen close-packed layers: peaks one layer spacing apart, 0.74048 over a period */
static void test_fcc_stack(void **state)
{
  (void)state;
  gw_frame *f = gw_pack_fcc(13);
  gw_profile_params par = gw_profile_params_default();
  par.dz = GW_FCC_SPACING / 16.0;
  gw_profile *pr;
  assert_int_equal(gw_profile_alloc(&par, &pr), GW_OK);
  assert_int_equal(gw_profile_compute(pr, f), GW_OK);

  // every 16 consecutive interior layers make one period
  for (size_t k0 = 20; k0 + 16 < 12 * 16; k0 += 7) {
    double mean = 0.0;
    for (size_t k = k0; k < k0 + 16; k++)
      mean += pr->phi[k] / 16.0;
    assert_true(fabs(mean - FCC_PHI) < 1e-12);
  }
  // the main maxima sit at the layer centres, one spacing apart (the weaker maxima halfway
  // between layers, where caps of two layers overlap, stay below the mean)
  int peaks = 0;
  double last = NAN;
  for (size_t k = 1; k + 1 < pr->nlayer; k++) {
    if (pr->phi[k] > pr->phi[k - 1] && pr->phi[k] >= pr->phi[k + 1] && pr->phi[k] > FCC_PHI) {
      double zc = gw_profile_zlo(pr, k) + 0.5 * par.dz;
      double nearest = 0.5 + round((zc - 0.5) / GW_FCC_SPACING) * GW_FCC_SPACING;
      assert_true(fabs(zc - nearest) <= 0.5 * par.dz + 1e-12);
      if (isfinite(last))
        assert_true(fabs(zc - last - GW_FCC_SPACING) <= par.dz + 1e-12);
      last = zc;
      peaks++;
    }
  }
  assert_int_equal(peaks, 13);
  // any window one spacing long inside the stack, by the exact zone integral
  for (double a = 1.0; a < 9.0; a += 0.37) {
    double phi;
    assert_int_equal(gw_phi_between(f, 0.5, a, a + GW_FCC_SPACING, &phi), GW_OK);
    assert_true(fabs(phi - FCC_PHI) < 1e-12);
  }
  // the fully crystallised bed: 13 layers, Z = 0.5 + 6 layer spacings (docs/MODEL.md,
  // 'The fully crystallised bed')
  gw_bulk b;
  gw_bulk_params bp = gw_bulk_params_default();
  assert_int_equal(gw_bulk_compute(&bp, f, &b), GW_OK);
  assert_true(fabs(b.Z - (0.5 + 6 * GW_FCC_SPACING)) < 1e-12);
  assert_true(fabs(b.Z - 5.40) < 0.005);
  assert_true(fabs(b.top - 0.5 - (0.5 + 12 * GW_FCC_SPACING)) < 1e-12);
  assert_true(fabs(b.phiZ - b.phi * b.Z) < 1e-15);
  // the zone edges are 0.2Z and 1.8Z exactly
  assert_true(b.h0 == 0.2 * b.Z && b.h1 == 1.8 * b.Z);
  // phi of the zone exactly: 1.6 Z = 10.58 layer spacings, not a whole number, so the zone
  // holds 0.74589, not pi / (3 sqrt 2) = 0.74048.  Summed here layer by layer, 100 spheres
  // each, from the cap formula pi h^2 (3r - h) / 3 (another form than gw_slab_volume's)
  double want = 0.0;
  for (int k = 0; k < 13; k++) {
    double z = 0.5 + k * GW_FCC_SPACING, lo = b.h0 - (z - 0.5), hi = z + 0.5 - b.h1;
    double cut = 0.0;
    for (int e = 0; e < 2; e++) {
      double h = fmin(e ? hi : lo, 1.0);
      cut += h > 0.0 ? PI * h * h * (1.5 - h) / 3.0 : 0.0;
    }
    want += 100.0 * (PI / 6.0 - cut);
  }
  want /= b.area * (b.h1 - b.h0);
  assert_near(want, 0.7458878817559034, 1e-13);
  assert_near(b.phi, want, 1e-13);
  gw_profile_free(pr);
  gw_frame_free(f);
}

/* an ideal gas: the central-zone packing fraction averages N (pi/6) / V */
static void test_random_gas_central_phi(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 7);
  const int trials = 200;
  const size_t n = 1300;
  const double H = 24.0;
  double phis[200];
  gw_bulk_params bp = gw_bulk_params_default();
  for (int t = 0; t < trials; t++) {
    gw_frame *f = gw_frame_alloc();
    f->box.lx = 10.0;
    f->box.ly = 8.660254;
    gw_pack_gas_add(f, rng, n, 0.5, H - 0.5);
    gw_bulk b;
    assert_int_equal(gw_bulk_compute(&bp, f, &b), GW_OK);
    phis[t] = b.phi;
    gw_frame_free(f);
  }
  // centres are uniform on [0.5, H - 0.5]; the zone [0.2Z, 1.8Z] ~ [2.4, 21.6] sees the
  // full density there
  double expect = (double)n * PI / 6.0 / (10.0 * 8.660254 * (H - 1.0));
  double mean = gsl_stats_mean(phis, 1, trials), sd = gsl_stats_sd(phis, 1, trials);
  double se = sd / sqrt(trials);
  assert_true(fabs(mean - expect) < 4.0 * se);
  // N is fixed, so the zone's share p ~ 0.835 of the spheres is binomial:
  // relative scatter sqrt((1 - p) / (p N)) ~ 1.25 %
  double p = 19.2 / 23.0, rel = sqrt((1.0 - p) / (p * (double)n));
  assert_true(fabs(sd / expect - rel) < 0.25 * rel);
  gsl_rng_free(rng);
}

/* bad frames: no spheres, no box */
static void test_bulk_rejects_bad_frames(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  gw_bulk b;
  gw_bulk_params bp = gw_bulk_params_default();
  f->box.lx = f->box.ly = 5.0;
  assert_int_equal(gw_bulk_compute(&bp, f, &b), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "no spheres"));
  gw_frame_resize(f, 2);
  f->pos[2] = f->pos[5] = 0.5;
  f->box.lx = 0.0;
  assert_int_equal(gw_bulk_compute(&bp, f, &b), GW_ERR_ARG);
  gw_profile *pr;
  gw_profile_params pp = gw_profile_params_default();
  assert_int_equal(gw_profile_alloc(&pp, &pr), GW_OK);
  assert_int_equal(gw_profile_compute(pr, f), GW_ERR_ARG);
  gw_profile_free(pr);
  pp.dz = 0.0;
  assert_int_equal(gw_profile_alloc(&pp, &pr), GW_ERR_ARG);
  gw_frame_free(f);
}

/* a fixed layer range counts the spheres it cannot hold */
static void test_fixed_layers_report_lost(void **state)
{
  (void)state;
  gw_frame *f = gw_pack_fcc(4);
  gw_profile_params pp = gw_profile_params_default();
  pp.nfixed = 4; // [0, 2): the top layer (z = 2.95) is outside, the third straddles it
  gw_profile *pr;
  assert_int_equal(gw_profile_alloc(&pp, &pr), GW_OK);
  assert_int_equal(gw_profile_compute(pr, f), GW_OK);
  assert_int_equal(pr->nlayer, 4);
  assert_int_equal(pr->lost, 200);
  gw_profile_free(pr);
  gw_frame_free(f);
}

/* streaming means and errors agree with GSL's batch statistics, in any order */
static void test_ensemble_matches_batch(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 3);
  enum { R = 17, S = 40 };
  static double data[S][R][2];
  gw_ensemble *e;
  assert_int_equal(gw_ensemble_alloc(2, &e), GW_OK);
  for (int r = 0; r < R; r++)
    for (int s = 0; s < S; s++) {
      data[s][r][0] = 0.55 + 0.01 * gsl_rng_uniform(rng) + 1e-4 * s;
      data[s][r][1] = 7.0 - 0.01 * s + gsl_rng_uniform(rng);
    }
  // interleave: shakes in a scrambled order, realizations one after another
  for (int r = 0; r < R; r++)
    for (int j = 0; j < S; j++) {
      int s = (j * 7 + r) % S;
      const char *tags[GW_ENS_TAGS] = {"irreversible", "up"};
      assert_int_equal(gw_ensemble_require_n(e, 1300, j), GW_OK);
      assert_int_equal(gw_ensemble_add(e, 10 * s, data[s][r], tags), GW_OK);
    }
  assert_int_equal(e->ngroup, S);
  for (int s = 0; s < S; s++) {
    assert_int_equal(e->key[s], 10 * s);
    assert_int_equal(e->count[s], R);
    for (int v = 0; v < 2; v++) {
      double col[R];
      for (int r = 0; r < R; r++)
        col[r] = data[s][r][v];
      double m = gsl_stats_mean(col, 1, R), se = gsl_stats_sd(col, 1, R) / sqrt(R);
      assert_true(fabs(gw_ensemble_mean(e, (size_t)s, v) - m) < 1e-13);
      assert_true(fabs(gw_ensemble_stderr(e, (size_t)s, v) - se) < 1e-13);
    }
  }
  assert_string_equal(gw_ensemble_tag(e, 3, 0), "irreversible");
  assert_string_equal(gw_ensemble_tag(e, 3, 1), "up");
  double late, lerr;
  assert_int_equal(gw_ensemble_late(e, 0, 5, &late, &lerr), GW_OK);
  double sum = 0.0;
  for (int s = S - 5; s < S; s++)
    sum += gw_ensemble_mean(e, (size_t)s, 0);
  assert_true(fabs(late - sum / 5) < 1e-14);
  assert_true(lerr > 0.0);
  assert_int_equal(gw_ensemble_late(e, 0, S + 1, &late, &lerr), GW_ERR_ARG);
  // unequal N is an error naming the frame
  assert_int_equal(gw_ensemble_require_n(e, 1299, 42), GW_ERR_FORMAT);
  assert_non_null(strstr(gw_error_message(), "frame 42 has 1299 spheres"));
  gw_ensemble_free(e);
  gsl_rng_free(rng);
}

/* one sample per group has a mean but no standard error */
static void test_ensemble_single_sample(void **state)
{
  (void)state;
  gw_ensemble *e;
  assert_int_equal(gw_ensemble_alloc(1, &e), GW_OK);
  double x = 0.6;
  assert_int_equal(gw_ensemble_add(e, 5, &x, NULL), GW_OK);
  assert_true(gw_ensemble_mean(e, 0, 0) == 0.6);
  assert_true(isnan(gw_ensemble_stderr(e, 0, 0)));
  assert_string_equal(gw_ensemble_tag(e, 0, 0), "");
  gw_ensemble_free(e);
  assert_int_equal(gw_ensemble_alloc(0, &e), GW_ERR_ARG);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_slab_volume_matches_quadrature),
      cmocka_unit_test(test_single_sphere_integrates),
      cmocka_unit_test(test_fcc_stack),
      cmocka_unit_test(test_random_gas_central_phi),
      cmocka_unit_test(test_bulk_rejects_bad_frames),
      cmocka_unit_test(test_fixed_layers_report_lost),
      cmocka_unit_test(test_ensemble_matches_batch),
      cmocka_unit_test(test_ensemble_single_sample),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
