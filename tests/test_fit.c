/* tests/test_fit.c -- the Knight inverse-log law and the stretched exponential: planted
 * parameters recovered from noisy data with honest errors, model comparison, and fits
 * that must fail. */
#include <math.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "gw_analyze.h"
#include "gw_test.h"

enum { NPT = 120 };

/* times spread over decades, as compaction is logarithmically slow */
static void make_times(double *t)
{
  t[0] = 0.0;
  for (int i = 1; i < NPT; i++)
    t[i] = pow(10.0, 4.0 * (i - 1) / (NPT - 2)); // 1 .. 1e4 shakes
}

/* noisy data from a law */
static void make_data(gsl_rng *rng, gw_law law, const double *p, const double *t, double sigma,
                      double *y)
{
  for (int i = 0; i < NPT; i++)
    y[i] = gw_law_eval(law, p, t[i]) + gsl_ran_gaussian(rng, sigma);
}

/* each law recovers its planted parameters within a few errors, over many noisy sets,
 * and the 1-sigma errors cover the truth at about 68 % */
static void test_laws_recover_parameters(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 17);
  const double truth[2][GW_LAW_NP] = {{0.62, 0.08, 0.9, 30.0}, {0.61, 0.54, 200.0, 0.5}};
  double t[NPT], y[NPT], sig[NPT];
  make_times(t);
  for (int law = 0; law < 2; law++) {
    int trials = 100, cover[GW_LAW_NP] = {0};
    for (int k = 0; k < trials; k++) {
      double sigma = 0.002;
      make_data(rng, (gw_law)law, truth[law], t, sigma, y);
      for (int i = 0; i < NPT; i++)
        sig[i] = sigma;
      gw_law_fit fit;
      // alternate weighted and unweighted fits: both scale by chi2/dof
      assert_int_equal(gw_law_fit_run((gw_law)law, NPT, t, y, k % 2 ? sig : NULL, &fit), GW_OK);
      assert_int_equal(fit.dof, NPT - 4);
      assert_true(fit.chi2_red > (k % 2 ? 0.6 : 0.6 * sigma * sigma));
      for (int j = 0; j < GW_LAW_NP; j++) {
        double dev = fabs(fit.p[j] - truth[law][j]);
        assert_true(dev < 5.0 * fit.err[j]);
        cover[j] += dev <= fit.err[j];
      }
    }
    for (int j = 0; j < GW_LAW_NP; j++) {
      double c = (double)cover[j] / trials;
      print_message("%s %s: 1-sigma coverage %.3f\n", gw_law_name((gw_law)law),
                    gw_law_param_name((gw_law)law, j), c);
      assert_true(c > 0.55 && c < 0.80);
    }
  }
  gsl_rng_free(rng);
}

/* data from one law is better described by that law (Akaike weights) */
static void test_model_comparison(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 23);
  double t[NPT], y[NPT];
  make_times(t);
  const double knight[GW_LAW_NP] = {0.64, 0.10, 0.5, 5.0};
  const double kww[GW_LAW_NP] = {0.61, 0.54, 300.0, 0.6};
  for (int law = 0; law < 2; law++) {
    make_data(rng, (gw_law)law, law == 0 ? knight : kww, t, 0.001, y);
    gw_law_fit fits[2];
    gw_status st = gw_law_fit_run(GW_LAW_KNIGHT, NPT, t, y, NULL, &fits[0]);
    assert_int_equal(st, GW_OK);
    assert_int_equal(gw_law_fit_run(GW_LAW_KWW, NPT, t, y, NULL, &fits[1]), GW_OK);
    double w[2];
    gw_law_akaike_weights(2, fits, w);
    assert_true(fabs(w[0] + w[1] - 1.0) < 1e-12);
    assert_true(w[law] > 0.99);
    assert_true(fits[law].chi2 < fits[1 - law].chi2);
  }
  gsl_rng_free(rng);
}

/* too few points, negative times, and data that determines no time scale */
static void test_law_fit_errors(void **state)
{
  (void)state;
  double t[NPT], y[NPT];
  make_times(t);
  for (int i = 0; i < NPT; i++)
    y[i] = 0.58;
  gw_law_fit fit;
  assert_int_equal(gw_law_fit_run(GW_LAW_KNIGHT, 4, t, y, NULL, &fit), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "needs more than 4 points"));
  t[3] = -1.0;
  assert_int_equal(gw_law_fit_run(GW_LAW_KWW, NPT, t, y, NULL, &fit), GW_ERR_ARG);
  make_times(t);
  // constant data: the amplitude vanishes and tau, B are not determined
  assert_int_equal(gw_law_fit_run(GW_LAW_KNIGHT, NPT, t, y, NULL, &fit), GW_ERR_NUMERIC);
  assert_non_null(strstr(gw_error_message(), "knight law fit"));
  assert_int_equal(gw_law_fit_run(GW_LAW_KWW, NPT, t, y, NULL, &fit), GW_ERR_NUMERIC);
}

/* the laws' own limits: phi_f - dphi at t = 0, phi_f as t -> infinity */
static void test_law_values(void **state)
{
  (void)state;
  const double k[GW_LAW_NP] = {0.62, 0.08, 0.9, 30.0}, s[GW_LAW_NP] = {0.61, 0.54, 200, 0.5};
  assert_true(fabs(gw_law_eval(GW_LAW_KNIGHT, k, 0.0) - 0.54) < 1e-15);
  assert_true(fabs(gw_law_eval(GW_LAW_KNIGHT, k, 1e300) - 0.62) < 1e-3);
  assert_true(fabs(gw_law_eval(GW_LAW_KWW, s, 0.0) - 0.54) < 1e-15);
  assert_true(fabs(gw_law_eval(GW_LAW_KWW, s, 1e12) - 0.61) < 1e-15);
  assert_true(fabs(gw_law_eval(GW_LAW_KWW, s, 200.0) - (0.61 - 0.07 * exp(-1.0))) < 1e-15);
  assert_string_equal(gw_law_param_name(GW_LAW_KNIGHT, 3), "tau");
  assert_string_equal(gw_law_param_name(GW_LAW_KWW, 3), "beta");
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_laws_recover_parameters),
      cmocka_unit_test(test_model_comparison),
      cmocka_unit_test(test_law_fit_errors),
      cmocka_unit_test(test_law_values),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
