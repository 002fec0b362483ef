/* tests/test_sim_mem.c -- memory follows the spheres, not the box (issue #14): a deposit
 * and shakes of 10 spheres in a 10^6 x 10^6 box in a few MB and well under a second, a
 * 1e9 x 10 box without a crash, a sphere far above a bounded cell list still found, the
 * grid budget's shapes, and a run too large for the machine refused with its estimate.
 * The two tests that measure the peak resident memory run first: ru_maxrss is the
 * process's peak so far. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include <cmocka.h>

#include "gw_sim.h"

#define MAX_RSS_MB 64.0 /* the whole test program, with the heap of the runs below */
#define MAX_SECONDS 2.0

static double peak_rss_mb(void)
{
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return (double)ru.ru_maxrss / 1024.0; /* KB on Linux */
}

static gw_sim_params params(size_t n, double lx, double ly)
{
  gw_sim_params p;
  gw_sim_params_default(&p);
  p.n = n;
  p.box.lx = lx;
  p.box.ly = ly;
  p.seed = 7;
  p.check = 1;
  return p;
}

/* Two spheres stacked 1e6 above the base in a bounded list of a 10 x 10 box: filed in its
 * top layer, they still find each other (query and overlap test) and nothing else does. */
static void test_cells_far_above_the_top_layer(void **st)
{
  (void)st;
  gw_box box = {10, 10, 40, {1, 1, 0}};
  double pos[9] = {5, 5, 1e6, 5.3, 5, 1e6 + 0.9, 5, 5, 0.5};
  gw_cells *c = gw_cells_alloc_n(&box, 1.02, 3);
  assert_non_null(c);
  assert_int_equal(gw_cells_build(c, 3, pos), GW_OK);
  gw_nblist nb = {0};
  assert_int_equal(gw_cells_query(c, pos, 1.0, 0, &nb), GW_OK);
  assert_int_equal(nb.n, 1);
  assert_int_equal(nb.idx[0], 1);
  int found = 0;
  assert_int_equal(gw_cells_any_closer(c, pos + 3, 1.0, 1, &found), GW_OK);
  assert_int_equal(found, 1);
  const double mid[3] = {5, 5, 5e5}; /* above the top layer's floor, far from both */
  assert_int_equal(gw_cells_query(c, mid, 1.0, (size_t)-1, &nb), GW_OK);
  assert_int_equal(nb.n, 0);
  assert_int_equal(gw_cells_any_closer(c, mid, 1.0, (size_t)-1, &found), GW_OK);
  assert_int_equal(found, 0);
  /* moved down next to the third sphere and back: the lists and records follow */
  pos[2] = 1.2;
  assert_int_equal(gw_cells_update(c, 0), GW_OK);
  assert_int_equal(gw_cells_any_closer(c, pos + 6, 1.0, 2, &found), GW_OK);
  assert_int_equal(found, 1);
  pos[2] = 2e6;
  assert_int_equal(gw_cells_update(c, 0), GW_OK);
  assert_int_equal(gw_cells_any_closer(c, pos + 6, 1.0, 2, &found), GW_OK);
  assert_int_equal(found, 0);
  gw_nblist_free(&nb);
  gw_cells_free(c);
  /* an unbounded list would have made 10^6 layers of 81 cells: 650 MB */
  assert_true(peak_rss_mb() < MAX_RSS_MB);
}

/* The reported failure: 10 spheres in a 10^6 x 10^6 box (dense grids of 10^12 cells). */
static void test_deposit_and_shake_in_a_huge_box(void **st)
{
  (void)st;
  gw_sim_params p = params(10, 1e6, 1e6);
  double t0 = gw_clock();
  gw_sim_state *s = NULL;
  gw_status rc = gw_sim_deposit(&p, &s);
  if (rc != GW_OK) {
    fprintf(stderr, "deposit: %s\n", gw_error_message());
  }
  assert_int_equal(rc, GW_OK);
  for (int k = 0; k < 3; k++) {
    assert_int_equal(gw_sim_shake(&p, s, 0.5), GW_OK);
    assert_int_equal(s->last.frozen, 0);
  }
  assert_int_equal(gw_sim_check(&p, s, 10, 1e-9), GW_OK);
  double secs = gw_clock() - t0, mb = peak_rss_mb();
  fprintf(stderr, "10 spheres in 1e6 x 1e6: deposit + 3 shakes %.3f s, peak RSS %.1f MB\n", secs,
          mb);
  assert_true(secs < MAX_SECONDS);
  assert_true(mb < MAX_RSS_MB);
  gw_sim_state_free(s);
}

/* A bed read from a frame whose box is 10^6 wide (the shake path), and the 1e9 x 10 box:
 * each runs or fails with a message, never crashes. */
static void test_huge_boxes_never_crash(void **st)
{
  (void)st;
  gw_frame *f = gw_frame_alloc();
  assert_non_null(f);
  assert_int_equal(gw_frame_resize(f, 10), GW_OK);
  f->box.lx = f->box.ly = 1e6;
  f->box.lz = 10;
  for (size_t i = 0; i < 10; i++) {
    f->pos[3 * i] = 1e5 * (double)i + 3;
    f->pos[3 * i + 1] = 7e4 * (double)i + 2;
    f->pos[3 * i + 2] = 0.5 + (double)(i % 2); /* every other one falls */
    f->id[i] = (long long)i;
  }
  gw_sim_params p = params(10, 1e6, 1e6);
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_OK);
  assert_int_equal(gw_sim_shake(&p, s, 1.0), GW_OK);
  assert_int_equal(gw_sim_check(&p, s, 10, 1e-9), GW_OK);
  gw_sim_state_free(s);
  gw_frame_free(f);

  const double sides[][2] = {{1e9, 10}, {10, 1e9}, {1e15, 1e15}};
  for (int k = 0; k < 3; k++) {
    p = params(10, sides[k][0], sides[k][1]);
    s = NULL;
    gw_status rc = gw_sim_deposit(&p, &s);
    if (rc == GW_OK) {
      assert_int_equal(gw_sim_shake(&p, s, 0.5), GW_OK);
    } else {
      assert_true(strlen(gw_error_message()) > 0);
    }
    gw_sim_state_free(s);
  }
}

/* In a normal box the bounded list is the dense one: same neighbours in the same order
 * (the sequential recompression reads them in that order). */
static void test_bounded_cells_equal_dense_ones_in_a_normal_box(void **st)
{
  (void)st;
  gw_box box = {10, 10, 40, {1, 1, 0}};
  enum { N = 1300 };
  static double pos[3 * N];
  uint64_t h = 88172645463325252ULL;
  for (int i = 0; i < 3 * N; i++) {
    h ^= h << 13, h ^= h >> 7, h ^= h << 17; /* xorshift64 */
    pos[i] = (double)(h >> 11) / 9007199254740992.0 * (i % 3 == 2 ? 60.0 : 10.0);
  }
  gw_cells *a = gw_cells_alloc(&box, 1.02001), *b = gw_cells_alloc_n(&box, 1.02001, N);
  assert_int_equal(gw_cells_build(a, N, pos), GW_OK);
  assert_int_equal(gw_cells_build(b, N, pos), GW_OK);
  gw_nblist la = {0}, lb = {0};
  for (size_t i = 0; i < N; i++) {
    assert_int_equal(gw_cells_query(a, pos + 3 * i, 1.6, i, &la), GW_OK);
    assert_int_equal(gw_cells_query(b, pos + 3 * i, 1.6, i, &lb), GW_OK);
    assert_int_equal(la.n, lb.n);
    for (size_t k = 0; k < la.n; k++) {
      assert_int_equal(la.idx[k], lb.idx[k]);
    }
  }
  gw_nblist_free(&la);
  gw_nblist_free(&lb);
  gw_cells_free(a);
  gw_cells_free(b);
}

/* gw_grid_columns: the dense grid when it fits, otherwise at most the budget, every cell
 * at least h wide. */
static void test_grid_columns(void **st)
{
  (void)st;
  int mx, my;
  gw_grid_columns(10, 10, 1.02, 1024, gw_grid_budget(1300), &mx, &my);
  assert_int_equal(mx, 9);
  assert_int_equal(my, 9);
  gw_grid_columns(5000, 3000, 1.0, 1024, gw_grid_budget(1), &mx, &my);
  assert_int_equal(mx, 128); /* the per-axis cap (1024 x 1024), then the budget */
  assert_int_equal(my, 128);
  gw_grid_columns(1e9, 10, 1.02, 1e9, gw_grid_budget(10), &mx, &my);
  assert_int_equal(my, 1); /* both shrink alike, the thin one to 1, the wide takes the rest */
  assert_int_equal(mx, (int)gw_grid_budget(10));
  const double boxes[][2] = {{1e6, 1e6}, {1e9, 10}, {10, 1e9}, {1e300, 2.5}, {3, 3}, {1e5, 7e4}};
  for (int k = 0; k < 6; k++) {
    for (size_t n = 1; n <= 1000000; n *= 100) {
      gw_grid_columns(boxes[k][0], boxes[k][1], 1.47, 1e9, gw_grid_budget(n), &mx, &my);
      assert_true(mx >= 1 && my >= 1);
      assert_true((size_t)mx * (size_t)my <= gw_grid_budget(n));
      assert_true(boxes[k][0] / mx >= 1.47 && boxes[k][1] / my >= 1.47);
    }
  }
  assert_int_equal(gw_grid_budget(0), GW_GRID_MIN_CELLS);
  assert_true(gw_grid_budget((size_t)-1) == (size_t)1 << 30);
}

/* A run the machine cannot hold is refused before anything is allocated. */
static void test_refused_with_an_estimate(void **st)
{
  (void)st;
  size_t n = (size_t)1 << 50; /* 10^15 spheres: a petabyte */
  assert_int_equal(gw_sim_memory_check(n, 1), GW_ERR_NOMEM);
  assert_non_null(strstr(gw_error_message(), "estimated"));
  assert_int_equal(gw_sim_memory_check(1300, 4), GW_OK);
  gw_sim_params p = params(1300, 10, 10);
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_state_alloc(&p, n, &s), GW_ERR_NOMEM);
  assert_null(s);
  assert_true(gw_sim_memory_estimate(100000) > 5e7);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_cells_far_above_the_top_layer),
      cmocka_unit_test(test_deposit_and_shake_in_a_huge_box),
      cmocka_unit_test(test_huge_boxes_never_crash),
      cmocka_unit_test(test_bounded_cells_equal_dense_ones_in_a_normal_box),
      cmocka_unit_test(test_grid_columns),
      cmocka_unit_test(test_refused_with_an_estimate),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
