/* tests/test_layers.c -- layer-resolved order (order/gw_order.h, gw_layer_order_compute):
 * psi_6, psi_4 and areal density of perfect triangular and square layers, a random layer
 * against independent phases and a brute-force psi, the automatic layer cut of an fcc(111)
 * stack against the slabs that alias it, a planted crystal's ordered front, and bad
 * parameters. */
#include "gw_test.h"

#include <math.h>

#include <gsl/gsl_rng.h>

#include "gw_lattices.h"
#include "gw_order.h"

#define CP_AREAL 1.1547005383792515 /* 2 / sqrt 3 */
#define PI 3.14159265358979323846

/* layer order of f with the default parameters except the cut's slab thickness dz */
static gw_layer_order *layer_order(const gw_frame *f, double dz, const int *solid, const int *cls)
{
  gw_layer_order_params p = gw_layer_order_params_default();
  p.cut.dz = dz;
  gw_layer_order *lo = NULL;
  assert_int_equal(gw_layer_order_compute(&p, f, solid, cls, NULL, &lo), GW_OK);
  assert_non_null(lo);
  return lo;
}

/* A perfect triangular layer: psi_6 = 1 for every sphere, locally and globally, psi_4 = 0,
 * the close-packed areal density; the same with slabs and with the automatic cut. */
static void test_triangular_layer(void **state)
{
  (void)state;
  gw_frame *f = gw_lat_stack("A", 1, 20, 20, 0.13, 0.29);
  for (int auto_cut = 0; auto_cut < 2; auto_cut++) {
    gw_layer_order *lo = layer_order(f, auto_cut ? 0.0 : 1.0, NULL, NULL);
    assert_int_equal(lo->nlayer, 1);
    const gw_layer_stats *s = &lo->stats[0];
    assert_int_equal(s->count, 400);
    assert_int_equal(s->psi_count, 400);
    assert_near(s->psi6_local, 1.0, 1e-12);
    assert_near(s->psi6_global, 1.0, 1e-12);
    assert_near(s->psi4_global, 0.0, 1e-12);
    assert_near(s->areal, CP_AREAL, 1e-12);
    assert_near(s->areal_rel, 1.0, 1e-12);
    assert_true(isnan(s->solid) && isnan(s->frac[GW_CLASS_FCC]));
    for (size_t i = 0; i < f->n; i++) {
      assert_near(lo->psi6[i], 1.0, 1e-12);
      assert_near(lo->psi4[i], 0.0, 1e-12);
    }
    // no classes, no front
    assert_true(isnan(lo->front.h));
    assert_true(strstr(lo->front.why, "classes") != NULL);
    gw_layer_order_free(lo);
  }
  gw_frame_free(f);
}

/* A perfect square layer of unit spacing: psi_4 = 1, psi_6 = 0, areal density 1. */
static void test_square_layer(void **state)
{
  (void)state;
  const int m = 16;
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, (size_t)m * m);
  f->box.lx = f->box.ly = m;
  f->box.lz = 2.0;
  for (int r = 0; r < m; r++)
    for (int c = 0; c < m; c++) {
      double *p = f->pos + 3 * (size_t)(r * m + c);
      p[0] = c + 0.25;
      p[1] = r + 0.4;
      p[2] = 0.5;
    }
  gw_layer_order *lo = layer_order(f, 0.0, NULL, NULL);
  assert_int_equal(lo->nlayer, 1);
  const gw_layer_stats *s = &lo->stats[0];
  assert_near(s->psi4_local, 1.0, 1e-12);
  assert_near(s->psi4_global, 1.0, 1e-12);
  assert_near(s->psi6_local, 0.0, 1e-12);
  assert_near(s->areal, 1.0, 1e-12);
  assert_near(s->areal_rel, sqrt(3.0) / 2.0, 1e-12);
  gw_layer_order_free(lo);
  gw_frame_free(f);
}

/* psi_4 and psi_6 of sphere i by brute force (atan2, every sphere of the same height
 * within rc laterally); returns the neighbour count */
static int brute_psi(const gw_frame *f, size_t i, double rc, double *p4, double *p6)
{
  double c4 = 0, s4 = 0, c6 = 0, s6 = 0;
  int nb = 0;
  for (size_t j = 0; j < f->n; j++) {
    if (j == i || f->pos[3 * j + 2] != f->pos[3 * i + 2])
      continue;
    double d[3];
    gw_box_delta(&f->box, f->pos + 3 * i, f->pos + 3 * j, d);
    double r = hypot(d[0], d[1]);
    if (r > rc || r == 0.0)
      continue;
    double t = atan2(d[1], d[0]);
    c4 += cos(4 * t);
    s4 += sin(4 * t);
    c6 += cos(6 * t);
    s6 += sin(6 * t);
    nb++;
  }
  *p4 = nb ? hypot(c4, s4) / nb : 0.0;
  *p6 = nb ? hypot(c6, s6) / nb : 0.0;
  return nb;
}

/* E |mean of k independent uniform unit phases|, by Monte Carlo */
static double random_phase_mean(gsl_rng *rng, int k)
{
  const int draws = 4000;
  double sum = 0.0;
  for (int d = 0; d < draws; d++) {
    double c = 0, s = 0;
    for (int a = 0; a < k; a++) {
      double t = 2.0 * PI * gsl_rng_uniform(rng);
      c += cos(t);
      s += sin(t);
    }
    sum += hypot(c, s) / k;
  }
  return sum / draws;
}

/* An ideal random layer (centres uniform, so every bond angle is uniform and independent
 * of the others around a sphere): the global |<psi_6>| is small, the local mean is what
 * independent phases give for the same neighbour counts, and every sphere's psi matches
 * the brute force. */
static void test_random_layer(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 2026);
  const size_t n = 400;
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, n);
  f->box.lx = f->box.ly = sqrt(n / 0.9);
  f->box.lz = 2.0;
  for (size_t i = 0; i < n; i++) {
    f->pos[3 * i] = f->box.lx * gsl_rng_uniform(rng);
    f->pos[3 * i + 1] = f->box.ly * gsl_rng_uniform(rng);
    f->pos[3 * i + 2] = 0.5;
  }
  gw_layer_order *lo = layer_order(f, 0.0, NULL, NULL);
  assert_int_equal(lo->nlayer, 1);
  double expect[64] = {0}, want = 0.0;
  long used = 0;
  for (size_t i = 0; i < n; i++) {
    double p4, p6;
    int k = brute_psi(f, i, 1.4, &p4, &p6);
    assert_near(lo->psi6[i], p6, 1e-12);
    assert_near(lo->psi4[i], p4, 1e-12);
    if (k == 0)
      continue;
    assert_true(k < 64);
    if (expect[k] == 0.0)
      expect[k] = random_phase_mean(rng, k);
    want += expect[k];
    used++;
  }
  const gw_layer_stats *s = &lo->stats[0];
  want /= (double)used;
  print_message("random layer: |<psi6>| = %.4f, <|psi6|> = %.4f (independent phases %.4f), "
                "%ld of %zu with neighbours\n",
                s->psi6_global, s->psi6_local, want, used, n);
  assert_int_equal(s->psi_count, used);
  assert_true(s->psi6_global < 0.1);
  assert_true(s->psi4_global < 0.1);
  assert_near(s->psi6_local, want, 0.04);
  gw_layer_order_free(lo);
  gw_frame_free(f);
  gsl_rng_free(rng);
}

/* The automatic cut of an fcc(111) stack finds every close-packed layer, 0.816 apart,
 * each whole and perfectly ordered; 1-diameter slabs alias it (some hold two layers, whose
 * psi_6 then cancels); with noise the cut still finds the layers. */
static void test_auto_fcc(void **state)
{
  (void)state;
  const int nl = 12;
  gw_frame *f = gw_lat_stack("ABC", nl, 10, 10, 0.0, 0.0);
  gw_layer_order *lo = layer_order(f, 0.0, NULL, NULL);
  assert_int_equal(lo->nlayer, nl);
  assert_near(lo->spacing, GW_CP_SPACING, 1e-9);
  assert_near(lo->stats[0].z_lo, 0.5, 0.0);
  for (int k = 0; k < nl; k++) {
    const gw_layer_stats *s = &lo->stats[k];
    assert_int_equal(s->count, 100);
    assert_near(s->z, 0.5 + k * GW_CP_SPACING, 1e-9);
    assert_near(s->psi6_local, 1.0, 1e-12);
    assert_near(s->areal_rel, 1.0, 1e-12);
    if (k > 0) // the cuts lie halfway between layers, to a bin
      assert_near(s->z_lo, 0.5 + (k - 0.5) * GW_CP_SPACING, 0.05);
  }
  gw_layer_order_free(lo);

  lo = layer_order(f, 1.0, NULL, NULL);
  int doubled = 0;
  for (size_t k = 0; k < lo->nlayer; k++)
    if (lo->stats[k].count == 200) {
      doubled++;
      assert_true(lo->stats[k].psi6_local < 0.5);
    }
  assert_true(doubled > 0);
  gw_layer_order_free(lo);

  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 5);
  gw_lat_noise(f, rng, 0.04);
  lo = layer_order(f, 0.0, NULL, NULL);
  assert_int_equal(lo->nlayer, nl);
  assert_near(lo->spacing, GW_CP_SPACING, 0.01);
  for (int k = 0; k < nl; k++) {
    assert_int_equal(lo->stats[k].count, 100);
    assert_true(lo->stats[k].psi6_local > 0.8);
  }
  gw_layer_order_free(lo);
  gsl_rng_free(rng);
  gw_frame_free(f);
}

/* The full order of a frame (12 nearest, classes) with the layer parameters lp. */
static void order_of(const gw_frame *f, const gw_layer_order_params *lp, gw_order_frame *o)
{
  gw_order_plan p;
  memset(&p, 0, sizeof p);
  p.bp = gw_bond_params_default();
  p.sp = gw_solid_params_default();
  p.vp = gw_voronoi_params_default();
  p.lop = *lp;
  assert_int_equal(gw_order_plan_add(&p, "psi6"), GW_OK);
  gw_order_plan_finish(&p, 1);
  assert_int_equal(gw_order_frame_compute(&p, f, o), GW_OK);
  assert_non_null(o->lay);
}

/* A planted crystal: fcc layers from the base up to the centre height h, random
 * non-overlapping spheres above.  The ordered front (fcc + hcp, and solid-like) lies
 * within one layer spacing of h, with a finite error, reproducibly; the psi6 field is
 * the layer order's; the smooth-step front runs on the same layers. */
static void test_planted_front(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 17);
  const int ncryst = 8;
  gw_frame *f = gw_lat_stack("ABC", ncryst, 10, 10, 0.0, 0.0);
  double h = 0.5 + (ncryst - 1) * GW_CP_SPACING;
  gw_lat_rsa(f, rng, 400, h + 1.0, h + 9.0);
  for (int by = 0; by < 2; by++)
    for (int auto_cut = 1; auto_cut >= 0; auto_cut--) {
      gw_layer_order_params lp = gw_layer_order_params_default();
      lp.by = by ? GW_FRONT_SOLID : GW_FRONT_CRYSTAL;
      lp.cut.dz = auto_cut ? 0.0 : 1.0;
      gw_order_frame o;
      order_of(f, &lp, &o);
      const gw_ordered_front *fr = &o.lay->front;
      print_message("planted crystal to h = %.3f (%s, %s): front %.3f +- %.3f over %d layers%s%s\n",
                    h, by ? "solid" : "fcc+hcp", auto_cut ? "auto" : "slabs 1", fr->h, fr->h_err,
                    fr->nordered, *fr->why ? ": " : "", fr->why);
      assert_true(fabs(fr->h - h) < GW_CP_SPACING);
      assert_true(fr->h_err > 0.0 && fr->h_err < GW_CP_SPACING);
      assert_string_equal(fr->why, "");
      if (auto_cut) {
        assert_true(fr->nordered >= ncryst - 2 && fr->nordered <= ncryst);
        // the crystal's inside is a perfect layer, the gas above is not
        assert_near(o.lay->stats[2].psi6_local, 1.0, 1e-12);
        assert_true(o.lay->stats[o.lay->nlayer - 3].psi6_local < 0.8);
      }
      gw_order_field fd;
      assert_true(gw_order_field_parse("psi6", &fd));
      for (size_t i = 0; i < f->n; i += 37)
        assert_near(gw_order_field_value(&fd, &o, i), o.lay->psi6[i], 0.0);
      gw_crystal_front cf;
      assert_int_equal(gw_crystal_front_layers(o.lay, h + 9.0, &cf), GW_OK);
      // the same frame gives the same front and error (fixed bootstrap seed)
      gw_layer_order *again = NULL;
      assert_int_equal(gw_layer_order_compute(&lp, f, o.solid, o.cls, NULL, &again), GW_OK);
      assert_near(again->front.h, fr->h, 0.0);
      assert_near(again->front.h_err, fr->h_err, 0.0);
      gw_layer_order_free(again);
      gw_order_frame_release(&o);
    }
  gw_frame_free(f);
  gsl_rng_free(rng);
}

/* The --summary of a frame: fcc (ABC) and hcp (AB) stacks count every sphere but the
 * surface cells, their class fractions add up to one with the stack's own class the
 * majority, and Q6 of the counted spheres is near the crystal's (0.5745 fcc, 0.4848 hcp;
 * the base layer, with no neighbours below, pulls it away: 0.529 and 0.456); Q_l outside
 * the plan is NaN. */
static void test_frame_summary(void **state)
{
  (void)state;
  const char *stacks[2] = {"ABC", "AB"};
  const int own[2] = {GW_CLASS_FCC, GW_CLASS_HCP};
  const double q6[2] = {0.57452, 0.48476};
  for (int k = 0; k < 2; k++) {
    gw_frame *f = gw_lat_stack(stacks[k], 6, 10, 10, 0.0, 0.0);
    gw_order_plan p;
    memset(&p, 0, sizeof p);
    p.bp = gw_bond_params_default();
    p.sp = gw_solid_params_default();
    p.vp = gw_voronoi_params_default();
    p.lop = gw_layer_order_params_default();
    assert_int_equal(gw_order_plan_add(&p, "q4,q6,phi"), GW_OK); // phi: cells, so surface flags
    gw_order_plan_finish(&p, 1);
    gw_order_frame o;
    assert_int_equal(gw_order_frame_compute(&p, f, &o), GW_OK);
    assert_true((p.lmode & (1u << 6)) && o.vor);
    assert_false(p.lmode & (1u << 8));
    gw_order_summary s;
    assert_int_equal(gw_order_frame_summary(&p, f, &o, &s), GW_OK);
    size_t surface = 0;
    for (size_t i = 0; i < f->n; i++)
      surface += o.vor->surface[i] != 0;
    assert_true(surface > 0 && surface < f->n);
    assert_int_equal(s.n, f->n - surface);
    double sum = 0.0;
    for (int c = 0; c < GW_NCLASS; c++)
      sum += s.frac[c];
    assert_near(sum, 1.0, 1e-12);
    assert_true(s.frac[own[k]] > 0.5);
    print_message("%s stack: counted %zu of %zu, Q6 %.4f, Q4 %.4f, own class %.3f\n", stacks[k],
                  s.n, f->n, s.Q[6], s.Q[4], s.frac[own[k]]);
    assert_true(fabs(s.Q[6] - q6[k]) < 0.06);
    assert_true(isnan(s.Q[8]) && isnan(s.W[8]));
    gw_order_frame_release(&o);
    gw_frame_free(f);
  }
}

/* Bad parameters fail with GW_ERR_ARG and nothing allocated; odd frames work. */
static void test_layer_errors(void **state)
{
  (void)state;
  gw_frame *f = gw_lat_stack("AB", 2, 6, 6, 0.0, 0.0);
  gw_layer_order_params bad[5];
  for (int k = 0; k < 5; k++)
    bad[k] = gw_layer_order_params_default();
  bad[0].cutoff = -1.0;
  bad[1].cutoff = 3.1; // over half of ly = 6 sqrt(3)/2
  bad[2].cut.dz = -0.5;
  bad[3].level = 1.5;
  bad[4].cut.bin = -0.05;
  for (int k = 0; k < 5; k++) {
    gw_layer_order *lo = (gw_layer_order *)1;
    assert_int_equal(gw_layer_order_compute(&bad[k], f, NULL, NULL, NULL, &lo), GW_ERR_ARG);
    assert_null(lo);
  }
  // a zeroed struct is the defaults
  gw_layer_order_params zero;
  memset(&zero, 0, sizeof zero);
  gw_layer_order *lo = NULL;
  assert_int_equal(gw_layer_order_compute(&zero, f, NULL, NULL, NULL, &lo), GW_OK);
  assert_int_equal(lo->nlayer, 2);
  gw_layer_order_free(lo);
  // layers of heights outside them
  double z[3] = {0.5, 1.3, 2.0};
  gw_layers L;
  gw_layer_params lp = gw_layer_params_default();
  assert_int_equal(gw_layers_cut(&lp, 3, z, &L), GW_OK);
  assert_int_equal(gw_layers_index(&L, 0.4), -1);
  assert_int_equal(gw_layers_index(&L, 2.5), -1);
  assert_int_equal(gw_layers_index(&L, 0.5), 0);
  gw_layers_free(&L);
  // an empty frame: one empty layer, no front
  gw_frame_resize(f, 0);
  assert_int_equal(gw_layer_order_compute(&zero, f, NULL, NULL, NULL, &lo), GW_OK);
  assert_int_equal(lo->nlayer, 1);
  assert_int_equal(lo->stats[0].count, 0);
  assert_true(isnan(lo->front.h));
  gw_layer_order_free(lo);
  gw_frame_free(f);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_triangular_layer), cmocka_unit_test(test_square_layer),
      cmocka_unit_test(test_random_layer),     cmocka_unit_test(test_auto_fcc),
      cmocka_unit_test(test_planted_front),    cmocka_unit_test(test_layer_errors),
      cmocka_unit_test(test_frame_summary),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
