/* tests/test_sim_bulk.c -- the simulator's own measurements against analyze's: the central
 * packing fraction the simulator logs (sim/state.c) and `analyze bulk` (analyze/bulk.c) are
 * two copies of the cap-volume sum and of the zone 0.2Z-1.8Z, so they must agree to round-off
 * on every frame; and the zone edges themselves, which neither copy may move. */
#include <math.h>

#include "gw_analyze.h"
#include "gw_sim.h"
#include "gw_test.h"

#define PI 3.14159265358979323846

/* The defaults are the zone of docs/RESULTS.md, exactly. */
static void test_zone_edges(void **st)
{
  (void)st;
  gw_bulk_params bp = gw_bulk_params_default();
  assert_true(bp.zone_lo == 0.2 && bp.zone_hi == 1.8 && bp.radius == 0.5);
  /* one layer of spheres on the base, Z = 0.5: the zone is [0.1, 0.9] */
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_frame_resize(f, 4), GW_OK);
  f->box.lx = f->box.ly = 2;
  for (int k = 0; k < 4; k++) {
    f->pos[3 * k] = 0.5 + (k % 2);
    f->pos[3 * k + 1] = 0.5 + (k / 2);
    f->pos[3 * k + 2] = 0.5;
  }
  gw_bulk b;
  assert_int_equal(gw_bulk_compute(&bp, f, &b), GW_OK);
  assert_true(b.Z == 0.5 && b.h0 == 0.2 * 0.5 && b.h1 == 1.8 * 0.5);
  /* four spheres, each with both caps above 0.9 and below 0.1 cut off (caps of height 0.1,
   * pi h^2 (3r - h) / 3 each), in a 2 x 2 x 0.8 zone */
  double cap = PI * 0.01 * (1.5 - 0.1) / 3, want = 4 * (PI / 6 - 2 * cap) / (4 * 0.8);
  assert_near(b.phi, want, 1e-15);
  gw_frame_free(f);
}

/* A bed through a deposit and shakes of three amplitudes: the simulator's Z, central phi and
 * slab fractions against analyze's on the frame it writes. */
static void test_sim_phi_is_analyze_bulk(void **st)
{
  (void)st;
  gw_sim_params p;
  gw_sim_params_default(&p);
  p.n = 300;
  p.box.lx = p.box.ly = 6;
  p.seed = 3;
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_deposit(&p, &s), GW_OK);
  gw_bulk_params bp = gw_bulk_params_default();
  const double amps[] = {0, 0.1, 0.4, 1.2};
  double worst = 0;
  for (int k = 0; k < 4; k++) {
    if (amps[k] > 0) {
      assert_int_equal(gw_sim_shake(&p, s, amps[k]), GW_OK);
    }
    gw_frame *f = gw_frame_alloc();
    assert_int_equal(gw_sim_to_frame(s, f), GW_OK);
    double Z = 0, phi = gw_sim_central_phi(s, &Z);
    gw_bulk b;
    assert_int_equal(gw_bulk_compute(&bp, f, &b), GW_OK);
    fprintf(stderr, "A %.1f: Z %.6f, sim phi %.15f, analyze phi %.15f\n", amps[k], Z, phi, b.phi);
    assert_near(Z, b.Z, 1e-12);
    assert_near(phi, b.phi, 1e-12);
    worst = fmax(worst, fabs(phi - b.phi));
    /* the simulator's zone is 0.2Z-1.8Z too, through its own slab function */
    assert_true(phi == gw_sim_slab_phi(s, 0.2 * Z, 1.8 * Z));
    /* slabs anywhere, cutting spheres at every height: the two cap-volume copies agree */
    for (double a = 0.0; a < 2 * Z; a += 0.37) {
      double ref;
      assert_int_equal(gw_phi_between(f, 0.5, a, a + 0.81, &ref), GW_OK);
      assert_near(gw_sim_slab_phi(s, a, a + 0.81), ref, 1e-12);
    }
    gw_frame_free(f);
  }
  fprintf(stderr, "largest |sim - analyze| central phi: %.3g\n", worst);
  gw_sim_state_free(s);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_zone_edges),
      cmocka_unit_test(test_sim_phi_is_analyze_bulk),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
