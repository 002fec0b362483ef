/* tests/test_front.c -- smooth-step fits, the model-free midpoint, planted consolidation
 * fronts with error-bar coverage, front speeds, and fits that must fail. */
#include <math.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "gw_analyze.h"
#include "gw_packings.h"
#include "gw_test.h"

/* noisy tanh and erf steps: parameters recovered within a few error bars */
static void test_step_fit_recovers_parameters(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 11);
  enum { N = 60 };
  double x[N], y[N], sig[N];
  for (int shape = 0; shape < 2; shape++) {
    gw_step_params par = gw_step_params_default();
    par.shape = (gw_step_shape)shape;
    for (int i = 0; i < N; i++) {
      x[i] = 1.0 + 0.25 * i;
      sig[i] = 0.01;
      y[i] = gw_step_eval(par.shape, x[i], 7.3, 1.2, 0.62, 0.55) + gsl_ran_gaussian(rng, sig[i]);
    }
    gw_step_fit fit;
    assert_int_equal(gw_step_fit_run(&par, N, x, y, sig, &fit), GW_OK);
    assert_true(fabs(fit.h - 7.3) < 4 * fit.h_err);
    assert_true(fabs(fit.w - 1.2) < 4 * fit.w_err);
    assert_true(fabs(fit.lo - 0.62) < 4 * fit.lo_err);
    assert_true(fabs(fit.hi - 0.55) < 4 * fit.hi_err);
    assert_true(fit.h_err > 0.0 && fit.h_err < 0.3);
    assert_int_equal(fit.dof, N - 4);
    assert_true(fit.chi2_red > 0.5 && fit.chi2_red < 1.6);
    // the model-free midpoint agrees within a layer or so
    double hm;
    assert_int_equal(gw_step_midpoint(N, x, y, 2, &hm), GW_OK);
    assert_true(fabs(hm - 7.3) < 0.5);
  }
  gsl_rng_free(rng);
}

/* the front of one planted bed, found in its exact layer profile */
static int planted_front(gsl_rng *rng, double h, double dz, gw_front *fr)
{
  gw_frame *f = gw_pack_front(rng, 10.0, 10.0, h, 20.0, 0.60, 0.30);
  gw_profile_params pp = gw_profile_params_default();
  pp.dz = dz;
  gw_profile *pr;
  assert_int_equal(gw_profile_alloc(&pp, &pr), GW_OK);
  assert_int_equal(gw_profile_compute(pr, f), GW_OK);
  double z[200];
  for (size_t k = 0; k < pr->nlayer; k++)
    z[k] = gw_profile_zlo(pr, k) + 0.5 * dz;
  gw_front_params fp = gw_front_params_default();
  assert_int_equal(gw_front_find(&fp, pr->nlayer, z, pr->phi, NULL, 20.0, fr), GW_OK);
  gw_profile_free(pr);
  gw_frame_free(f);
  return fr->fit_ok;
}

/* a dense lower part under a loose upper part: the front is recovered within its error
 * bar, and over many beds the 1- and 2-sigma bars cover the truth at about 68 % and 95 %
 * (binomial scatter of a rate over 300 trials: 2.7 % and 1.3 %) for three layer
 * thicknesses; the model-free midpoint lands within a diameter */
static void test_planted_front_coverage(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 5);
  const double dzs[] = {0.25, 0.5, 1.0};
  for (size_t d = 0; d < 3; d++) {
    int trials = 300, ok = 0, cover = 0, cover2 = 0, midclose = 0;
    for (int t = 0; t < trials; t++) {
      double h = 6.0 + 6.0 * gsl_rng_uniform(rng);
      gw_front fr;
      if (!planted_front(rng, h, dzs[d], &fr))
        continue;
      ok++;
      double dev = fabs(fr.fit.h - h);
      assert_true(dev < 5.0 * fr.fit.h_err);
      assert_true(fr.fit.lo > 0.5 && fr.fit.hi < 0.4);
      cover += dev <= fr.fit.h_err;
      cover2 += dev <= 2.0 * fr.fit.h_err;
      midclose += fr.mid_ok && fabs(fr.h_mid - h) < 1.0;
    }
    double c1 = (double)cover / ok, c2 = (double)cover2 / ok;
    print_message("dz %g: %d/%d fits, 1-sigma coverage %.3f, 2-sigma %.3f\n", dzs[d], ok, trials,
                  c1, c2);
    assert_true(ok >= trials - 3);
    assert_true(c1 > 0.58 && c1 < 0.78);
    assert_true(c2 > 0.88 && c2 < 0.99);
    assert_true(midclose >= ok - 5);
  }
  gsl_rng_free(rng);
}

/* a profile with no step fails visibly, with a reason, instead of giving a number */
static void test_flat_profile_has_no_front(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 9);
  enum { N = 40 };
  double z[N], y[N];
  for (int i = 0; i < N; i++) {
    z[i] = 0.25 + 0.5 * i;
    y[i] = 0.58 + gsl_ran_gaussian(rng, 0.01);
  }
  gw_front fr;
  gw_front_params fp = gw_front_params_default();
  assert_int_equal(gw_front_find(&fp, N, z, y, NULL, 20.0, &fr), GW_OK);
  assert_false(fr.fit_ok);
  assert_true(strlen(fr.why) > 0);
  // a window too small to fit four parameters
  assert_int_equal(gw_front_find(&fp, N, z, y, NULL, 4.0, &fr), GW_OK);
  assert_false(fr.fit_ok);
  assert_non_null(strstr(fr.why, "fewer than 5"));
  gsl_rng_free(rng);
}

/* fewer points than parameters, bad abscissae, and an iteration budget too small */
static void test_step_fit_errors(void **state)
{
  (void)state;
  double x[8] = {0, 1, 2, 3, 4, 5, 6, 7}, y[8] = {1, 1, 1, 0.9, 0.1, 0, 0, 0};
  gw_step_params par = gw_step_params_default();
  gw_step_fit fit;
  assert_int_equal(gw_step_fit_run(&par, 4, x, y, NULL, &fit), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "needs more than 4 points"));
  double xr[8] = {0, 1, 2, 2, 4, 5, 6, 7};
  assert_int_equal(gw_step_fit_run(&par, 8, xr, y, NULL, &fit), GW_ERR_ARG);
  par.max_iter = 1;
  par.w0 = 20.0; // far from the answer, so one iteration cannot finish
  assert_int_equal(gw_step_fit_run(&par, 8, x, y, NULL, &fit), GW_ERR_NUMERIC);
  assert_non_null(strstr(gw_error_message(), "did not converge"));
  double sig[8] = {1, 1, 1, 0, 1, 1, 1, 1};
  par = gw_step_params_default();
  assert_int_equal(gw_step_fit_run(&par, 8, x, y, sig, &fit), GW_ERR_ARG);
  // a sharp step is resolved with its width held at half the spacing
  assert_int_equal(gw_step_fit_run(&par, 8, x, y, NULL, &fit), GW_OK);
  assert_true(fit.h > 3.0 && fit.h < 4.0);
}

/* a front moving at constant speed: the windowed fits recover it within their errors */
static void test_front_speed(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 21);
  enum { N = 300 };
  double t[N], h[N], e[N], v[N], ve[N];
  int cover = 0, n = 0;
  for (int i = 0; i < N; i++) {
    t[i] = 5.0 * i;
    e[i] = 0.05 + 0.05 * gsl_rng_uniform(rng);
    h[i] = 2.0 + 0.004 * t[i] + gsl_ran_gaussian(rng, e[i]);
  }
  h[17] = NAN; // a frame without a front is skipped
  assert_int_equal(gw_front_speed(N, t, h, e, 100.0, v, ve), GW_OK);
  for (int i = 0; i < N; i++) {
    assert_true(isfinite(v[i]) && ve[i] > 0.0);
    cover += fabs(v[i] - 0.004) <= ve[i];
    n++;
  }
  // windows overlap, so the coverage rate is loose; the errors are of the right size
  assert_true((double)cover / n > 0.5 && (double)cover / n < 0.9);
  assert_int_equal(gw_front_speed(N, t, h, NULL, 100.0, v, ve), GW_OK);
  assert_true(fabs(v[150] - 0.004) < 5 * ve[150]);
  // a window holding fewer than three points gives no speed
  assert_int_equal(gw_front_speed(N, t, h, e, 4.0, v, ve), GW_OK);
  assert_true(isnan(v[10]));
  assert_int_equal(gw_front_speed(N, t, h, e, 0.0, v, ve), GW_ERR_ARG);
  gsl_rng_free(rng);
}

/* two interleaved series: each realization's speeds are those of its own series */
static void test_front_speeds_per_realization(void **state)
{
  (void)state;
  enum { N = 40 };
  double t[N], h[N], e[N], v[N], ve[N], t1[N / 2], h1[N / 2], e1[N / 2], v1[N / 2], ve1[N / 2];
  long long r[N];
  for (int i = 0; i < N; i++) {
    r[i] = i % 2;
    t[i] = 10.0 * (i / 2);
    h[i] = (r[i] ? 0.03 : 0.01) * t[i] + 0.1 * sin(i);
    e[i] = 0.05;
  }
  h[7] = e[7] = NAN; // a row without a front: left out of its series' fits
  assert_int_equal(gw_front_speeds(N, r, t, h, e, 35.0, v, ve), GW_OK);
  for (int i = 0; i < N / 2; i++) {
    t1[i] = t[2 * i + 1];
    h1[i] = h[2 * i + 1];
    e1[i] = e[2 * i + 1];
  }
  assert_int_equal(gw_front_speed(N / 2, t1, h1, e1, 35.0, v1, ve1), GW_OK);
  for (int i = 0; i < N / 2; i++) {
    assert_true(v[2 * i + 1] == v1[i] && ve[2 * i + 1] == ve1[i]);
  }
  assert_true(fabs(v[20] - 0.01) < 0.01 && fabs(v[21] - 0.03) < 0.01);
  assert_int_equal(gw_front_speeds(0, r, t, h, e, 35.0, v, ve), GW_OK);
  assert_int_equal(gw_front_speeds(N, r, t, h, e, 0.0, v, ve), GW_ERR_ARG);
}

/* the mean profile of an ensemble: weighted by its standard errors from two samples on,
 * an empty layer taking the smallest error, and the same front as its plain fit */
static void test_front_find_mean(void **state)
{
  (void)state;
  enum { NL = 40 };
  double z[NL], x[NL + 1], y[NL], s[NL];
  gw_ensemble *e;
  assert_int_equal(gw_ensemble_alloc(NL + 1, &e), GW_OK);
  for (int r = 0; r < 4; r++) {
    x[0] = 5.0;
    for (int k = 0; k < NL; k++) {
      z[k] = 0.25 + 0.5 * k;
      x[k + 1] = gw_step_eval(GW_STEP_TANH, z[k], 4.0, 0.6, 0.63, 0.55) + 0.004 * ((k + r) % 3 - 1);
    }
    x[NL] = 0.0; // the top layer is empty in every sample: no scatter
    assert_int_equal(gw_ensemble_add(e, 100, x, NULL), GW_OK);
  }
  gw_front_params par = gw_front_params_default();
  gw_front mean, plain;
  assert_int_equal(gw_front_find_mean(&par, e, 0, 1, NL, z, 10.0, &mean), GW_OK);
  double smin = INFINITY;
  for (int k = 0; k < NL; k++) {
    y[k] = gw_ensemble_mean(e, 0, k + 1);
    s[k] = gw_ensemble_stderr(e, 0, k + 1);
    smin = s[k] > 0.0 ? fmin(smin, s[k]) : smin;
  }
  for (int k = 0; k < NL; k++) {
    s[k] = s[k] > 0.0 ? s[k] : smin;
  }
  assert_int_equal(gw_front_find(&par, NL, z, y, s, 10.0, &plain), GW_OK);
  assert_true(mean.fit_ok && mean.fit.h == plain.fit.h && mean.fit.h_err == plain.fit.h_err);
  assert_true(fabs(mean.fit.h - 4.0) < 0.2);
  // one sample: no errors, an unweighted fit
  gw_ensemble *one;
  assert_int_equal(gw_ensemble_alloc(NL + 1, &one), GW_OK);
  assert_int_equal(gw_ensemble_add(one, 0, x, NULL), GW_OK);
  assert_int_equal(gw_front_find_mean(&par, one, 0, 1, NL, z, 10.0, &mean), GW_OK);
  assert_int_equal(gw_front_find(&par, NL, z, x + 1, NULL, 10.0, &plain), GW_OK);
  assert_true(mean.fit_ok == plain.fit_ok && (!mean.fit_ok || mean.fit.h == plain.fit.h));
  gw_ensemble_free(one);
  gw_ensemble_free(e);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_step_fit_recovers_parameters),
      cmocka_unit_test(test_planted_front_coverage),
      cmocka_unit_test(test_flat_profile_has_no_front),
      cmocka_unit_test(test_step_fit_errors),
      cmocka_unit_test(test_front_speed),
      cmocka_unit_test(test_front_speeds_per_realization),
      cmocka_unit_test(test_front_find_mean),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
