/* tests/test_grid.c -- core's neighbourhood pieces against brute force: the static grid's
 * cell-pair sweep and run queries over all pairs (random periodic boxes, spheres on the
 * periodic edges, boxes of fewer than 3 cells per side, one sphere), the minimum images,
 * the sphere-slab volume against numerical integration, and the thread pool.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "gw_test.h"

static uint64_t g_rng = 12345;

static double uni(void)
{
  uint64_t z = (g_rng += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

/* n spheres in lx x ly x lz; every fifth on a periodic edge (x or y exactly 0, or just
 * below l) */
static double *random_pos(size_t n, double lx, double ly, double lz)
{
  double *p = malloc(3 * n * sizeof *p + 1);
  for (size_t i = 0; i < n; i++) {
    p[3 * i] = lx * uni();
    p[3 * i + 1] = ly * uni();
    p[3 * i + 2] = lz * uni();
    if (i % 5 == 1)
      p[3 * i] = i % 2 ? 0.0 : nextafter(lx, 0);
    if (i % 5 == 3)
      p[3 * i + 1] = i % 2 ? 0.0 : nextafter(ly, 0);
  }
  return p;
}

/* brute-force minimum image: the nearest of the 9 lateral images */
static double brute_r2(double lx, double ly, const double *a, const double *b)
{
  double best = INFINITY;
  for (int sx = -1; sx <= 1; sx++)
    for (int sy = -1; sy <= 1; sy++) {
      double dx = b[0] - a[0] + sx * lx, dy = b[1] - a[1] + sy * ly, dz = b[2] - a[2];
      best = fmin(best, dx * dx + dy * dy + dz * dz);
    }
  return best;
}

typedef struct pairs {
  size_t n;
  int *count; /* n x n: times the sweep met pair (i, j), i < j */
  double r2;
} pairs;

static void count_pairs(void *ctx, const gw_grid *g, size_t a, const gw_cellnb *nb, int nnb)
{
  pairs *p = ctx;
  for (int k = 0; k < nnb; k++)
    for (uint32_t u = g->cstart[a]; u < g->cstart[a + 1]; u++)
      for (uint32_t v = nb[k].same ? u + 1 : g->cstart[nb[k].b]; v < g->cstart[nb[k].b + 1]; v++) {
        const double *x = g->pos + 3 * u, *y = g->pos + 3 * v;
        double dx = y[0] + nb[k].sx - x[0], dy = y[1] + nb[k].sy - x[1], dz = y[2] - x[2];
        if (g->idx[u] != g->idx[v] && dx * dx + dy * dy + dz * dz <= p->r2) {
          size_t i = (size_t)g->idx[u], j = (size_t)g->idx[v];
          p->count[i < j ? i * p->n + j : j * p->n + i]++;
        }
      }
}

/* the sweep meets each pair within r once and no other; the queries find the same sets */
static void check_grid(size_t n, double lx, double ly, double lz, double r, double h)
{
  gw_box box = {lx, ly, lz, {1, 1, 0}};
  double *pos = random_pos(n, lx, ly, lz);
  gw_grid g = {0};
  assert_int_equal(gw_grid_build(&g, &box, n, pos, h), GW_OK);
  pairs p = {n, calloc(n * n + 1, sizeof(int)), r * r};
  gw_grid_sweep(&g, count_pairs, &p);
  gw_hits hits = {0};
  gw_gridspan *sp = malloc(sizeof *sp);
  for (size_t i = 0; i < n; i++) {
    // the query of sphere i: exactly the spheres within r, each once
    assert_int_equal(gw_grid_query(&g, pos + 3 * i, r, (int32_t)i, &hits, sp), GW_OK);
    int *seen = calloc(n + 1, sizeof *seen);
    for (size_t k = 0; k < hits.n; k++)
      seen[hits.h[k].idx]++;
    for (size_t j = 0; j < n; j++) {
      int near = j != i && brute_r2(lx, ly, pos + 3 * i, pos + 3 * j) <= r * r;
      assert_int_equal(seen[j], near);
      if (j > i)
        assert_int_equal(p.count[i * n + j], near);
    }
    free(seen);
  }
  // entries are a permutation, and slot inverts idx
  for (size_t i = 0; i < n; i++)
    assert_int_equal(g.idx[g.slot[i]], (int32_t)i);
  free(hits.h);
  free(sp);
  free(p.count);
  gw_grid_free(&g);
  free(pos);
}

static void test_grid_random(void **st)
{
  (void)st;
  check_grid(400, 7.3, 5.1, 9.0, 1.1, 1.1);   /* dense enough, >= 3 cells per side */
  check_grid(300, 12.0, 12.0, 3.0, 1.0, 1.0); /* a thin bed */
  check_grid(200, 6.0, 6.0, 6.0, 2.9, 2.9);   /* 2 cells per side, r just below half the box */
  check_grid(100, 2.5, 2.5, 4.0, 1.0, 1.0);   /* 2 cells per side */
  check_grid(60, 1.5, 4.0, 3.0, 0.7, 0.8);    /* 1 cell along x (cells wider than r) */
  check_grid(40, 1.5, 1.7, 3.0, 0.7, 0.9);    /* 1 x 1 columns */
  check_grid(1, 3.0, 3.0, 3.0, 1.0, 1.0);     /* one sphere */
  check_grid(0, 3.0, 3.0, 3.0, 1.0, 1.0);     /* none */
}

/* a box too wide for the spheres: at most gw_grid_budget(n) cells, and still right */
static void test_grid_budget(void **st)
{
  (void)st;
  gw_box box = {4000.0, 3000.0, 1.0, {1, 1, 0}};
  double *pos = random_pos(50, 4000.0, 3000.0, 1.0);
  gw_grid g = {0};
  assert_int_equal(gw_grid_build(&g, &box, 50, pos, 1.0), GW_OK);
  assert_true(g.ncell <= gw_grid_budget(50));
  assert_true(g.hx >= 1.0 && g.hy >= 1.0 && g.hz >= 1.0);
  // a rebuild of fewer spheres reuses the arrays
  assert_int_equal(gw_grid_build(&g, &box, 10, pos, 1.0), GW_OK);
  assert_int_equal(g.n, 10);
  gw_grid_free(&g);
  free(pos);
  check_grid(80, 600.0, 500.0, 2.0, 1.0, 1.0);
}

/* the inline minimum images against the nearest of the periodic images */
static void test_min_image(void **st)
{
  (void)st;
  gw_box box = {3.7, 2.9, 1.0, {1, 1, 0}};
  for (int k = 0; k < 20000; k++) {
    double a[3] = {box.lx * uni(), box.ly * uni(), uni()};
    double b[3] = {box.lx * uni(), box.ly * uni(), uni()};
    if (k % 7 == 0)
      b[0] = a[0] + 0.5 * box.lx; /* exactly half the box */
    double d[3], r2 = gw_grid_delta(&box, a, b, d), ref = brute_r2(box.lx, box.ly, a, b);
    assert_true(fabs(r2 - ref) <= 1e-12);
    assert_true(fabs(d[0]) <= 0.5 * box.lx && fabs(d[1]) <= 0.5 * box.ly);
    double e[3], r2b = gw_box_delta(&box, a, b, e);
    assert_true(fabs(r2b - ref) <= 1e-12);
    for (int ax = 0; ax < 2; ax++) {
      double l = ax ? box.ly : box.lx, x = b[ax] - a[ax];
      assert_true(gw_box_image(x, l) == d[ax]);
      double n = gw_box_near(x, l, 0.5 * l);
      assert_true(fabs(fabs(n) - fabs(d[ax])) <= 1e-12);
    }
  }
}

/* the slab volume against a midpoint rule over the cross-section pi (r^2 - u^2) */
static void test_slab_volume(void **st)
{
  (void)st;
  for (int k = 0; k < 200; k++) {
    double zc = 3 * uni(), r = 0.2 + uni(), a = 4 * uni() - 0.5, b = a + 2 * uni();
    double sum = 0;
    const int m = 20000;
    for (int q = 0; q < m; q++) {
      double z = a + (b - a) * (q + 0.5) / m, u = z - zc;
      sum += fabs(u) < r ? GW_PI * (r * r - u * u) : 0.0;
    }
    assert_true(fabs(gw_slab_volume(zc, r, a, b) - sum * (b - a) / m) < 1e-6);
  }
  assert_true(fabs(gw_slab_volume(1.0, 0.5, -5, 5) - GW_PI / 6.0) < 1e-15);
  assert_true(gw_slab_volume(1.0, 0.5, 2.0, 3.0) == 0.0);
  // a simple cubic bed of unit spheres, one per unit cell: phi = pi / 6 in any whole slab
  double pos[3 * 16];
  for (int i = 0; i < 16; i++) {
    pos[3 * i] = i % 2 + 0.5;
    pos[3 * i + 1] = (i / 2) % 2 + 0.5;
    pos[3 * i + 2] = i / 4 + 0.5;
  }
  assert_true(fabs(gw_slab_phi(pos, 16, 2.0, 2.0, 0.5, 1.0, 3.0) - GW_PI / 6.0) < 1e-14);
  assert_true(fabs(gw_mean_height(pos, 16) - 2.0) < 1e-15);
  assert_true(gw_mean_height(pos, 0) == 0.0);
  assert_string_equal(gw_class_label(1), "fcc");
  assert_string_equal(gw_class_label(GW_CLASS_COUNT), "unknown");
}

/* ------------------------------------------------------------------ the pool */

typedef struct tally {
  int *runs;
  int nthreads;
  int bad_worker;
  pthread_mutex_t lock;
} tally;

static void mark(void *ctx, size_t item, int worker)
{
  tally *t = ctx;
  pthread_mutex_lock(&t->lock);
  t->runs[item]++;
  t->bad_worker |= worker < 0 || worker >= t->nthreads;
  pthread_mutex_unlock(&t->lock);
}

static void test_pool(void **st)
{
  (void)st;
  const int threads[] = {1, 2, 7};
  const size_t items[] = {0, 1, 5, 1000};
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 4; b++) {
      tally t = {calloc(items[b] + 1, sizeof(int)), threads[a], 0, PTHREAD_MUTEX_INITIALIZER};
      gw_pool_run(threads[a], items[b], mark, &t);
      for (size_t k = 0; k < items[b]; k++)
        assert_int_equal(t.runs[k], 1);
      assert_int_equal(t.bad_worker, 0);
      free(t.runs);
    }
  assert_true(gw_core_count() >= 1);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_grid_random), cmocka_unit_test(test_grid_budget),
      cmocka_unit_test(test_min_image),   cmocka_unit_test(test_slab_volume),
      cmocka_unit_test(test_pool),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
