/* tests/test_model.c -- the consolidation-wave model: its limits, the continuity of eq. 4
 * at the zone edges, eq. 8 with its first term squared, the phimax -> phi0 limit, and the
 * product's dip and overshoot against an independent evaluation of eqs. 1-5 (docs/MODEL.md,
 * 'The dip and the overshoot'), and the front
 * speed fitted back from noisy phi(t). */
#include <math.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "gw_analyze.h"
#include "gw_test.h"

/* t -> 0 (front at the base) and t -> infinity (front at the surface) */
static void test_limits(void **state)
{
  (void)state;
  gw_wave_params p = gw_wave_params_make(0.54, 0.60, 14.0);
  assert_int_equal(gw_wave_check(&p), GW_OK);
  gw_wave_state s;
  gw_wave_eval(&p, 0.0, &s);
  assert_true(fabs(s.Z - 7.0) < 1e-14 && fabs(s.z0 - 14.0) < 1e-14);
  assert_true(fabs(s.phi - 0.54) < 1e-15 && fabs(s.product - 1.0) < 1e-14);
  assert_int_equal(s.regime, 0);
  // the front reaches the surface at zfinal = phi0 z00 / phimax, and stays there (eq. 6, 7)
  double zf = gw_wave_zfinal(&p);
  assert_true(fabs(zf - 0.54 * 14.0 / 0.60) < 1e-14);
  for (double zm = zf; zm < 3 * zf; zm += 0.5 * zf) {
    gw_wave_eval(&p, zm, &s);
    assert_true(fabs(s.zmax - zf) < 1e-14 && fabs(s.z0 - zf) < 1e-13);
    assert_true(fabs(s.Z - 0.5 * zf) < 1e-13);          // z_max = z0 = 2Z
    assert_true(fabs(0.60 * s.Z - 0.54 * 7.0) < 1e-13); // phimax Z(inf) = phi(0) Z(0)
    assert_true(fabs(s.phi - 0.60) < 1e-14 && fabs(s.product - 1.0) < 1e-13);
    assert_int_equal(s.regime, 2);
  }
  // mass is conserved everywhere (eq. 1)
  for (double zm = 0.0; zm <= zf; zm += 0.1) {
    gw_wave_eval(&p, zm, &s);
    assert_true(fabs(0.60 * s.zmax + 0.54 * (s.z0 - s.zmax) - 0.54 * 14.0) < 1e-12);
  }
}

/* front height where it crosses the zone plane c Z(zmax), by bisection */
static double crossing(const gw_wave_params *p, double c)
{
  double lo = 0.0, hi = gw_wave_zfinal(p);
  for (int i = 0; i < 200; i++) {
    double mid = 0.5 * (lo + hi);
    gw_wave_state s;
    gw_wave_eval(p, mid, &s);
    if (mid < c * s.Z)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

/* eq. 4 joins eqs. 3 and 5 continuously, and inside the zone equals its printed form */
static void test_zone_edges(void **state)
{
  (void)state;
  const double pm[] = {0.55, 0.58, 0.62, 0.70};
  for (size_t k = 0; k < 4; k++) {
    gw_wave_params p = gw_wave_params_make(0.54, pm[k], 14.0);
    double e0 = crossing(&p, 0.2), e1 = crossing(&p, 1.8), eps = 1e-9;
    gw_wave_state a, b;
    gw_wave_eval(&p, e0 - eps, &a);
    gw_wave_eval(&p, e0 + eps, &b);
    assert_int_equal(a.regime, 0);
    assert_int_equal(b.regime, 1);
    assert_true(fabs(a.phi - b.phi) < 1e-8 && fabs(a.phi - 0.54) < 1e-12);
    gw_wave_eval(&p, e1 - eps, &a);
    gw_wave_eval(&p, e1 + eps, &b);
    assert_int_equal(a.regime, 1);
    assert_int_equal(b.regime, 2);
    assert_true(fabs(a.phi - b.phi) < 1e-8 && fabs(b.phi - pm[k]) < 1e-12);
    // the seed's eq. 4: [(phimax - phi0) zmax + (1.8 phi0 - 0.2 phimax) Z] / 1.6 Z
    for (double zm = e0 + 0.01; zm < e1; zm += 0.05) {
      gw_wave_eval(&p, zm, &a);
      double eq4 = ((pm[k] - 0.54) * zm + (1.8 * 0.54 - 0.2 * pm[k]) * a.Z) / (1.6 * a.Z);
      assert_true(fabs(a.phi - eq4) < 1e-14);
      assert_true(a.h1 <= a.z0); // the zone stays inside the bed
    }
  }
}

/* eq. 8 (first term squared) is Z/Z(0) = phi Z / (phimax Z(inf)) while zmax < h0 */
static void test_eq8(void **state)
{
  (void)state;
  gw_wave_params p = gw_wave_params_make(0.54, 0.60, 14.0);
  double e0 = crossing(&p, 0.2);
  for (double zm = 0.0; zm < e0; zm += 0.01) {
    gw_wave_state s;
    gw_wave_eval(&p, zm, &s);
    assert_true(fabs(gw_wave_eq8(&p, zm) - s.Z / 7.0) < 1e-14);
    assert_true(fabs(s.product - s.Z / 7.0) < 1e-14);
    // its two terms as printed: (z0/z0(0))^2 + c [(z0(0) - z0)/z0(0)]^2
    double c = 0.54 / (0.60 - 0.54), sfrac = (14.0 - s.z0) / 14.0;
    assert_true(fabs(gw_wave_eq8(&p, zm) - (pow(s.z0 / 14.0, 2) + c * sfrac * sfrac)) < 1e-13);
  }
}

/* phimax -> phi0: the coefficient phi0/(phimax - phi0) diverges, the model does not */
static void test_equal_densities(void **state)
{
  (void)state;
  const double dphi[] = {0.0, 1e-300, 1e-17, 1e-12, 1e-8};
  for (size_t k = 0; k < 5; k++) {
    gw_wave_params p = gw_wave_params_make(0.54, 0.54 + dphi[k], 14.0);
    assert_int_equal(gw_wave_check(&p), GW_OK);
    for (double zm = 0.0; zm <= 16.0; zm += 0.25) {
      gw_wave_state s;
      gw_wave_eval(&p, zm, &s);
      assert_true(isfinite(s.Z) && isfinite(s.phi) && isfinite(s.product));
      assert_true(isfinite(gw_wave_eq8(&p, zm)));
      // the bed cannot change: everything stays at its t = 0 value to O(dphi)
      assert_true(fabs(s.product - 1.0) < 1e-6 && fabs(s.Z - 7.0) < 1e-6);
      assert_true(fabs(s.phi - 0.54) < 1e-7);
    }
  }
  // continuity: the product at small dphi approaches dphi = 0 linearly
  gw_wave_params p0 = gw_wave_params_make(0.54, 0.54, 14.0);
  gw_wave_params p1 = gw_wave_params_make(0.54, 0.54 + 1e-6, 14.0);
  gw_wave_state a, b;
  gw_wave_eval(&p0, 4.0, &a);
  gw_wave_eval(&p1, 4.0, &b);
  assert_true(fabs(a.product - b.product) < 1e-5);
}

/* The dip and the overshoot of the normalised product, phi0 = 0.54, z00 = 1.  The table is
 * an independent evaluation of the equations in analyze/model.c's header, in plain Python
 * on the same 20001 front heights 0..zf (ov(a,b,c,d) = max(0, min(b,d) - max(a,c))):
 *   z0 = z00 - (pm - p0) zm / p0;  Z = ((pm - p0) zm^2 + p0 z0^2) / (2 p0 z00)
 *   phi = (pm ov(0.2Z, 1.8Z, 0, zm) + p0 ov(0.2Z, 1.8Z, zm, z0)) / (1.6 Z)
 *   product = phi Z / (p0 z00 / 2)
 * which gives 0.99515 / 1.00018, 0.99045 / 1.00037, 0.98143 / 1.00073, 0.97289 / 1.00109,
 * 0.96477 / 1.00144 (rounded below to four decimals, hence the 5e-5 tolerance).
 * docs/MODEL.md, 'The dip and the overshoot', derives the same table. */
static void test_product_table(void **state)
{
  (void)state;
  const double pm[] = {0.55, 0.56, 0.58, 0.60, 0.62};
  const double pmin[] = {0.9952, 0.9904, 0.9814, 0.9729, 0.9648};
  const double pmax[] = {1.0002, 1.0004, 1.0007, 1.0011, 1.0014};
  for (int k = 0; k < 5; k++) {
    gw_wave_params p = gw_wave_params_make(0.54, pm[k], 1.0);
    double lo = INFINITY, hi = -INFINITY, zlo = 0, zf = gw_wave_zfinal(&p);
    for (int i = 0; i <= 20000; i++) {
      gw_wave_state s;
      gw_wave_eval(&p, zf * i / 20000.0, &s);
      if (s.product < lo) {
        lo = s.product;
        zlo = s.zmax / s.z0;
      }
      hi = fmax(hi, s.product);
    }
    assert_true(fabs(lo - pmin[k]) < 0.00005);
    assert_true(fabs(hi - pmax[k]) < 0.00005);
    assert_true(zlo > 0.32 && zlo < 0.38); // minimum near z_max/z0 = 0.35
  }
}

/* parameters outside their domain are rejected */
static void test_bad_parameters(void **state)
{
  (void)state;
  gw_wave_params p = gw_wave_params_make(0.54, 1.2, 14.0);
  assert_int_equal(gw_wave_check(&p), GW_ERR_ARG);
  p = gw_wave_params_make(0.0, 0.6, 14.0);
  assert_int_equal(gw_wave_check(&p), GW_ERR_ARG);
  p = gw_wave_params_make(0.54, 0.6, -1.0);
  assert_int_equal(gw_wave_check(&p), GW_ERR_ARG);
  p = gw_wave_params_make(0.54, 0.6, 14.0);
  p.zone_hi = 2.5;
  assert_int_equal(gw_wave_check(&p), GW_ERR_ARG);
}

/* a constant front speed is recovered from noisy phi(t), with honest errors */
static void test_fit_speed(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 31);
  gw_wave_params p = gw_wave_params_make(0.55, 0.60, 14.0);
  enum { N = 80 };
  double t[N], phi[N], sig[N];
  int trials = 200, cover = 0;
  for (int k = 0; k < trials; k++) {
    for (int i = 0; i < N; i++) {
      gw_wave_state s;
      t[i] = 25.0 * i;
      gw_wave_eval(&p, 0.01 * t[i], &s);
      sig[i] = 0.003;
      phi[i] = s.phi + gsl_ran_gaussian(rng, sig[i]);
    }
    gw_wave_speed_fit f;
    assert_int_equal(gw_wave_fit_speed(&p, N, t, phi, k % 2 ? sig : NULL, &f), GW_OK);
    assert_true(fabs(f.v - 0.01) < 5.0 * f.v_err);
    assert_true(f.v_err > 0.0 && f.v_err < 0.002);
    cover += fabs(f.v - 0.01) <= f.v_err;
  }
  double c = (double)cover / trials;
  print_message("front speed: 1-sigma coverage %.3f\n", c);
  assert_true(c > 0.58 && c < 0.78);
  // equal densities leave no trace of the front: an error, not a number
  gw_wave_params q = gw_wave_params_make(0.55, 0.55, 14.0);
  gw_wave_speed_fit f;
  assert_int_equal(gw_wave_fit_speed(&q, N, t, phi, NULL, &f), GW_ERR_NUMERIC);
  assert_int_equal(gw_wave_fit_speed(&p, 1, t, phi, NULL, &f), GW_ERR_ARG);
  gsl_rng_free(rng);
}

/* a measured front path: heights averaged per shake, linear between them, from 0 before
 * the first, continued at the last third's mean speed; no usable row, no points */
static void test_front_path(void **state)
{
  (void)state;
  const double t[] = {10, 10, 20, NAN, 30, 40, 50, 60, 70};
  const double h[] = {1.0, 2.0, 2.5, 9.0, 3.0, NAN, 4.0, 5.0, 5.5};
  gw_wave_path p = {.speed = 0.0};
  assert_int_equal(gw_wave_path_points(9, t, h, &p), GW_OK);
  assert_int_equal(p.n, 6); // shakes 10, 20, 30, 50, 60, 70
  assert_true(p.t[0] == 10.0 && p.h[0] == 1.5 && p.t[3] == 50.0);
  assert_true(fabs(gw_wave_path_at(&p, 5.0) - 0.75) < 1e-15);
  assert_true(fabs(gw_wave_path_at(&p, 40.0) - 3.5) < 1e-15);
  // the last third: from shake 50 (4.0) to 70 (5.5)
  assert_true(fabs(p.tail_speed - 0.075) < 1e-15);
  assert_true(fabs(gw_wave_path_at(&p, 80.0) - 6.25) < 1e-12);
  gw_wave_path_free(&p);
  assert_true(p.n == 0 && p.t == NULL);
  const double none[] = {NAN, NAN};
  gw_wave_path q = {.speed = 0.02};
  assert_int_equal(gw_wave_path_points(2, t, none, &q), GW_OK);
  assert_int_equal(q.n, 0);
  assert_true(gw_wave_path_at(&q, 50.0) == 1.0 && gw_wave_path_at(&q, -5.0) == 0.0);
  gw_wave_path_free(&q);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_limits),        cmocka_unit_test(test_zone_edges),
      cmocka_unit_test(test_eq8),           cmocka_unit_test(test_equal_densities),
      cmocka_unit_test(test_product_table), cmocka_unit_test(test_bad_parameters),
      cmocka_unit_test(test_fit_speed),     cmocka_unit_test(test_front_path),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
