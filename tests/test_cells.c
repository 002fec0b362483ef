/* tests/test_cells.c -- the cell list against brute force over all pairs.
 *
 * Random configurations come from a fixed-seed generator of the test's own, so the test
 * does not depend on GSL and is the same on every run.  Each query's result is compared
 * with gw_box_delta over every sphere: the same set of indices exactly, each once, and
 * the same minimum-image separations to 1e-12.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gw_test.h"

#define TOL 1e-12

/* ------------------------------------------------------------ test's own RNG */

static uint64_t g_rng;

static uint64_t next_u64(void)
{
  uint64_t z = (g_rng += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

static double uni(void)
{
  return (double)(next_u64() >> 11) * 0x1.0p-53;
} /* [0, 1) */

static double uni_in(double a, double b)
{
  return a + (b - a) * uni();
}

static size_t below(size_t n)
{
  return (size_t)(next_u64() % n);
}

/* ------------------------------------------------------------ configurations */

typedef struct config {
  double lx, ly, h;
  size_t n;
  double ztop; /* most spheres in [0, ztop) */
} config;

/* tiny boxes (mx or my of 1 or 2, i.e. fewer than 3 cells across) and ordinary ones */
static const config CONFIGS[] = {
    {10.0, 8.0, 1.0, 400, 6.0}, /* 10 x 8 cells */
    {3.5, 2.2, 1.0, 120, 4.0},  /* 3 x 2 */
    {1.7, 5.0, 1.0, 80, 5.0},   /* 1 x 5 */
    {2.0, 2.0, 1.0, 60, 4.0},   /* 2 x 2 */
    {0.9, 0.9, 1.0, 30, 3.0},   /* box smaller than one cell: 1 x 1 */
    {2.9, 1.3, 1.0, 60, 3.0},   /* 2 x 1 */
    {25.0, 3.0, 1.2, 300, 4.0}, /* 20 x 2 */
    {6.0, 6.0, 0.7, 300, 5.0},  /* 8 x 8 with small cells */
};

/* a random position, often on or past the periodic edges, sometimes below 0 or high up */
static void random_pos(const config *cf, double p[3])
{
  const double L[2] = {cf->lx, cf->ly};
  for (int k = 0; k < 2; k++) {
    double l = L[k];
    switch (below(14)) {
      case 0:
        p[k] = 0.0;
        break;
      case 1:
        p[k] = l - 1e-15;
        break;
      case 2:
        p[k] = l * (1.0 - DBL_EPSILON);
        break;
      case 3:
        p[k] = nextafter(l, 0.0);
        break;
      case 4:
        p[k] = -1e-17;
        break; /* wraps to l - 1e-17, which rounds to l */
      case 5:
        p[k] = l;
        break; /* exactly l is the image of 0 */
      case 6:
        p[k] = uni_in(-l, 0.0);
        break; /* negative */
      case 7:
        p[k] = uni_in(l, 3.0 * l);
        break; /* beyond l */
      case 8:
        p[k] = -2.0 * l + uni() * 1e-3;
        break;
      default:
        p[k] = uni_in(0.0, l);
        break;
    }
  }
  switch (below(12)) {
    case 0:
      p[2] = uni_in(-3.0, 0.0);
      break; /* below the base */
    case 1:
      p[2] = uni_in(20.0, 60.0);
      break; /* high above */
    case 2:
      p[2] = 0.0;
      break;
    default:
      p[2] = uni_in(0.0, cf->ztop);
      break;
  }
}

/* ------------------------------------------------------------ brute force */

typedef struct hit {
  size_t j;
  double d[3];
  double r2;
} hit;

static int cmp_hit(const void *a, const void *b)
{
  size_t x = ((const hit *)a)->j, y = ((const hit *)b)->j;
  return (x > y) - (x < y);
}

typedef struct stats {
  long queries, hits, borderline;
} stats;

/* The answer gw_cells_any_closer must give bit for bit (the Monte Carlo trajectory rests on
 * it): the point wrapped by gw_box_wrap, each sphere's minimum image as the lists measure it
 * (nearbyint only past half the box; squares summed z, x, y), strictly below r^2. */
static int closer_exact(const gw_box *box, size_t n, const double *pos, const double p[3], double r,
                        size_t skip)
{
  double q[3] = {p[0], p[1], p[2]};
  gw_box_wrap(box, q);
  for (size_t j = 0; j < n; j++) {
    const double *b = pos + 3 * j;
    double dz = b[2] - q[2], dx = b[0] - q[0], dy = b[1] - q[1];
    if (fabs(dx) > 0.5 * box->lx) {
      dx -= box->lx * nearbyint(dx / box->lx);
    }
    if (fabs(dy) > 0.5 * box->ly) {
      dy -= box->ly * nearbyint(dy / box->ly);
    }
    double r2 = dz * dz;
    r2 += dx * dx;
    if (j != skip && r2 + dy * dy < r * r) {
      return 1;
    }
  }
  return 0;
}

/* gw_cells_any_closer against brute force: some j != skip strictly closer than r?  Exactly
 * the answer of closer_exact; geometrically, pairs within rounding of r may go either way
 * but a clearly closer one must be found. */
static void check_closer(gw_cells *c, const gw_box *box, size_t n, const double *pos,
                         const double p[3], double r, size_t skip)
{
  int found = -1;
  assert_int_equal(gw_cells_any_closer(c, p, r, skip, &found), GW_OK);
  assert_int_equal(found, closer_exact(box, n, pos, p, r, skip));
  double r2max = r * r, band = 1e-9 * (1.0 + r2max);
  int clearly = 0, borderline = 0;
  for (size_t j = 0; j < n; j++) {
    double d[3];
    double r2 = gw_box_delta(box, p, pos + 3 * j, d);
    if (j != skip) {
      clearly |= r2 < r2max - band;
      borderline |= fabs(r2 - r2max) <= band;
    }
  }
  if (clearly || !borderline) {
    assert_int_equal(found, clearly);
  }
}

/* compare one query of the cell list with brute force */
static void check_query(gw_cells *c, const gw_box *box, size_t n, const double *pos,
                        const double p[3], double r, size_t skip, stats *s)
{
  gw_nblist nb = {0};
  gw_status st = gw_cells_query(c, p, r, skip, &nb);
  if (st != GW_OK) {
    print_error("query failed: %s\n", gw_error_message());
  }
  assert_int_equal(st, GW_OK);

  hit *got = malloc((nb.n + 1) * sizeof *got);
  hit *want = malloc((n + 1) * sizeof *want);
  assert_non_null(got);
  assert_non_null(want);
  for (size_t k = 0; k < nb.n; k++) {
    got[k].j = nb.idx[k];
    memcpy(got[k].d, nb.d + 3 * k, sizeof got[k].d);
    got[k].r2 = nb.r2[k];
  }
  qsort(got, nb.n, sizeof *got, cmp_hit);

  size_t nw = 0;
  double r2max = r * r;
  /* A query point inside [0, lx) x [0, ly) is compared exactly, pairs at exactly r
   * included.  One outside differs from its image by rounding, so a pair within rounding
   * of the radius may fall either way: such pairs are left out of both sides. */
  int inside = p[0] >= 0.0 && p[0] < box->lx && p[1] >= 0.0 && p[1] < box->ly;
  double band = inside ? -1.0 : 1e-9 * (1.0 + r2max);
  for (size_t j = 0; j < n; j++) {
    double d[3];
    double r2 = gw_box_delta(box, p, pos + 3 * j, d);
    if (j == skip) {
      continue;
    }
    if (fabs(r2 - r2max) <= band) {
      s->borderline++;
      continue;
    }
    if (r2 <= r2max) {
      want[nw].j = j;
      memcpy(want[nw].d, d, sizeof d);
      want[nw].r2 = r2;
      nw++;
    }
  }
  /* drop borderline pairs from the cell list's answer too */
  size_t ng = 0;
  for (size_t k = 0; k < nb.n; k++) {
    double d[3];
    assert_true(got[k].j < n);
    assert_true(got[k].j != skip);
    if (k > 0) {
      assert_true(got[k].j != got[k - 1].j); /* each neighbour once */
    }
    double r2 = gw_box_delta(box, p, pos + 3 * got[k].j, d);
    assert_true(r2 <= r2max * (1.0 + 1e-9) + 1e-9);
    if (fabs(r2 - r2max) <= band) {
      continue;
    }
    got[ng++] = got[k];
  }
  if (ng != nw) {
    print_error("query p = (%.17g %.17g %.17g) r = %g box %g x %g: cells %zu, brute force %zu\n",
                p[0], p[1], p[2], r, box->lx, box->ly, ng, nw);
  }
  assert_int_equal(ng, nw);
  for (size_t k = 0; k < nw; k++) {
    assert_int_equal(got[k].j, want[k].j);
    for (int a = 0; a < 3; a++) {
      assert_near(got[k].d[a], want[k].d[a], TOL);
    }
    assert_near(got[k].r2, want[k].r2, TOL);
    const double *d = got[k].d;
    assert_near(got[k].r2, d[0] * d[0] + d[1] * d[1] + d[2] * d[2], TOL);
    /* the separation is a minimum image: within half the box along x and y */
    assert_true(fabs(d[0]) <= 0.5 * box->lx + TOL);
    assert_true(fabs(d[1]) <= 0.5 * box->ly + TOL);
  }
  check_closer(c, box, n, pos, p, r, skip);
  s->queries++;
  s->hits += (long)nw;
  free(got);
  free(want);
  gw_nblist_free(&nb);
}

/* a batch of queries of every size from small to half the box, around random points,
 * around the spheres themselves (skipping them), and on the periodic edges */
static void check_many(gw_cells *c, const config *cf, const gw_box *box, size_t n,
                       const double *pos, stats *s)
{
  double half = 0.5 * fmin(cf->lx, cf->ly);
  const double radii[] = {0.05, 0.3, 0.5 * cf->h, cf->h, 1.01 * cf->h, 1.7 * cf->h, 2.5, half};
  for (size_t a = 0; a < sizeof radii / sizeof radii[0]; a++) {
    double r = fmin(radii[a], half);
    for (int q = 0; q < 12; q++) {
      double p[3];
      random_pos(cf, p);
      check_query(c, box, n, pos, p, r, SIZE_MAX, s);
    }
    for (int q = 0; q < 6; q++) {
      size_t i = below(n);
      check_query(c, box, n, pos, pos + 3 * i, r, i, s);
    }
    const double edge[][3] = {{0.0, 0.0, 0.5},
                              {cf->lx - 1e-15, 0.5 * cf->ly, 1.0},
                              {0.5 * cf->lx, cf->ly * (1.0 - DBL_EPSILON), 0.0},
                              {-1e-17, -1e-17, -0.5},
                              {cf->lx, cf->ly, 2.0},
                              {-3.3 * cf->lx, 4.6 * cf->ly, 45.0}};
    for (size_t e = 0; e < sizeof edge / sizeof edge[0]; e++) {
      check_query(c, box, n, pos, edge[e], r, SIZE_MAX, s);
    }
  }
}

static void run_config(const config *cf, uint64_t seed, stats *s)
{
  g_rng = seed;
  gw_box box = {cf->lx, cf->ly, 10.0, {1, 1, 0}};
  gw_cells *c = gw_cells_alloc(&box, cf->h);
  assert_non_null(c);

  size_t n = cf->n;
  double *pos = malloc(3 * n * sizeof *pos);
  assert_non_null(pos);
  for (size_t i = 0; i < n; i++) {
    random_pos(cf, pos + 3 * i);
  }
  /* a few spheres exactly on the periodic edges, whatever the draw */
  const double fixed[][3] = {{0.0, 0.0, 0.5},
                             {cf->lx - 1e-15, 0.3 * cf->ly, 0.5},
                             {0.4 * cf->lx, cf->ly * (1.0 - DBL_EPSILON), 0.5},
                             {cf->lx - 1e-15, cf->ly * (1.0 - DBL_EPSILON), 0.0},
                             {-0.25, cf->ly + 0.25, -1.0},
                             {0.0, 0.0, 35.0}};
  for (size_t k = 0; k < sizeof fixed / sizeof fixed[0] && k < n; k++) {
    memcpy(pos + 3 * k, fixed[k], sizeof fixed[k]);
  }
  assert_int_equal(gw_cells_build(c, n, pos), GW_OK);
  check_many(c, cf, &box, n, pos, s);

  /* moves: small steps, jumps across the edges, dives below the base, flights up high */
  for (int round = 0; round < 3; round++) {
    for (int m = 0; m < (int)n / 2; m++) {
      size_t i = below(n);
      double *p = pos + 3 * i;
      switch (below(4)) {
        case 0:
          for (int k = 0; k < 3; k++) {
            p[k] += uni_in(-0.3, 0.3);
          }
          break;
        case 1:
          random_pos(cf, p);
          break;
        case 2:
          p[0] = below(2) ? 0.0 : cf->lx - 1e-15;
          p[2] = uni_in(-1.0, 1.0);
          break;
        default:
          p[2] = below(2) ? uni_in(-5.0, 0.0) : uni_in(50.0, 90.0);
          break;
      }
      assert_int_equal(gw_cells_update(c, i), GW_OK);
    }
    check_many(c, cf, &box, n, pos, s);
  }

  /* append: the array moves in memory and grows */
  size_t n2 = n + n / 2 + 7;
  double *pos2 = malloc(3 * n2 * sizeof *pos2);
  assert_non_null(pos2);
  memcpy(pos2, pos, 3 * n * sizeof *pos);
  memset(pos, 0xff, 3 * n * sizeof *pos); /* the old array must no longer be read */
  free(pos);
  pos = pos2;
  for (size_t i = n; i < n2; i++) {
    random_pos(cf, pos + 3 * i);
  }
  pos[3 * n] = 0.0;
  pos[3 * n + 1] = cf->ly * (1.0 - DBL_EPSILON);
  assert_int_equal(gw_cells_append(c, n2, pos), GW_OK);
  check_many(c, cf, &box, n2, pos, s);

  /* append in two pieces, then more moves */
  size_t n3 = n2 + 20;
  pos = realloc(pos, 3 * n3 * sizeof *pos);
  assert_non_null(pos);
  for (size_t i = n2; i < n3; i++) {
    random_pos(cf, pos + 3 * i);
  }
  assert_int_equal(gw_cells_append(c, n2 + 5, pos), GW_OK);
  check_many(c, cf, &box, n2 + 5, pos, s);
  assert_int_equal(gw_cells_append(c, n3, pos), GW_OK);
  for (int m = 0; m < 40; m++) {
    size_t i = below(n3);
    random_pos(cf, pos + 3 * i);
    assert_int_equal(gw_cells_update(c, i), GW_OK);
  }
  check_many(c, cf, &box, n3, pos, s);

  /* a rebuild from scratch of the same list gives the same answers */
  assert_int_equal(gw_cells_build(c, n3, pos), GW_OK);
  check_many(c, cf, &box, n3, pos, s);

  free(pos);
  gw_cells_free(c);
}

static void test_brute_force(void **state)
{
  (void)state;
  stats s = {0, 0, 0};
  for (size_t k = 0; k < sizeof CONFIGS / sizeof CONFIGS[0]; k++) {
    run_config(&CONFIGS[k], 0x5eed0000ULL + k, &s);
  }
  print_message("%ld queries, %ld neighbours compared, %ld borderline pairs left out\n", s.queries,
                s.hits, s.borderline);
  /* the comparison must have compared something, and borderline pairs must be rare */
  assert_true(s.queries > 10000);
  assert_true(s.hits > 100000);
  assert_true(s.borderline * 1000 < s.hits);
}

/* ------------------------------------------------------------ Monte Carlo beds */

/* A simple cubic stack of spacing exactly 1 (every neighbour touches at exactly 1) in an
 * lx x ly box, nz layers from z = 0.5, plus two spheres far above; returns the count. */
static size_t cubic_bed(double lx, double ly, int nz, double *pos)
{
  size_t n = 0;
  for (int k = 0; k < nz; k++) {
    for (int j = 0; j < (int)ly; j++) {
      for (int i = 0; i < (int)lx; i++, n++) {
        pos[3 * n] = i + 0.5;
        pos[3 * n + 1] = j + 0.5;
        pos[3 * n + 2] = k + 0.5;
      }
    }
  }
  const double high[2][3] = {{0.0, 0.0, 40.0}, {nextafter(lx, 0.0), 0.5, 41.0}};
  memcpy(pos + 3 * n, high, sizeof high);
  return n + 2;
}

/* Trials as gw_sim_mc makes them: a displacement, the query, and on acceptance the wrap
 * and the update; every answer must equal closer_exact's. */
static void mc_trials(gw_cells *c, const gw_box *box, size_t n, double *pos, double step,
                      int trials, long *accepted)
{
  for (int t = 0; t < trials; t++) {
    size_t i = below(n);
    double y[3];
    for (int k = 0; k < 3; k++) {
      y[k] = pos[3 * i + k] + uni_in(-step, step);
    }
    int found = -1;
    assert_int_equal(gw_cells_any_closer(c, y, 1.0, i, &found), GW_OK);
    assert_int_equal(found, closer_exact(box, n, pos, y, 1.0, i));
    if (!found && y[2] >= 0.5) {
      gw_box_wrap(box, y);
      memcpy(pos + 3 * i, y, sizeof y);
      assert_int_equal(gw_cells_update(c, i), GW_OK);
      (*accepted)++;
    }
  }
}

/* Points at and a rounding step either side of exactly touching, on the periodic edges,
 * and far above the bed. */
static void touching_queries(gw_cells *c, const gw_box *box, size_t n, const double *pos)
{
  for (size_t i = 0; i < n; i += 7) {
    const double *x = pos + 3 * i;
    for (int k = 0; k < 3; k++) {
      double y[3] = {x[0], x[1], x[2]};
      check_closer(c, box, n, pos, y, 1.0, i); /* its neighbours touch: not closer */
      y[k] = nextafter(x[k], 1e9);
      check_closer(c, box, n, pos, y, 1.0, i);
      y[k] = nextafter(x[k], -1e9);
      check_closer(c, box, n, pos, y, 1.0, i);
      y[k] = x[k] + 1.0; /* exactly on a neighbour's centre, or on an empty site above */
      check_closer(c, box, n, pos, y, 1.0, SIZE_MAX);
    }
  }
  const double lx = box->lx, ly = box->ly;
  const double edge[][3] = {{0.0, 0.5, 0.5},
                            {nextafter(lx, 0.0), 0.5, 0.5},
                            {-1e-17, ly - 0.5, 1.5},
                            {lx, ly, 2.5},
                            {lx - 0.5, nextafter(ly, 0.0), 0.5},
                            {-0.5, -0.5, 1.0},
                            {0.0, 0.0, 39.0},  /* exactly 1 below the high sphere */
                            {0.0, 0.0, 39.01}, /* inside it */
                            {lx + 1e-12, 0.5, 40.5},
                            {0.5, 0.5, 25.0},  /* nothing near */
                            {0.5, 0.5, -3.0}}; /* below the base */
  for (size_t e = 0; e < sizeof edge / sizeof edge[0]; e++) {
    check_closer(c, box, n, pos, edge[e], 1.0, SIZE_MAX);
    check_closer(c, box, n, pos, edge[e], 0.999, SIZE_MAX);
  }
}

/* The Monte Carlo query on beds of touching spheres, exact against brute force: as
 * sim/state.c sizes the cells (1.02 + 1e-5), in a box of 9 cells across and one of 2. */
static void test_any_closer_beds(void **state)
{
  (void)state;
  const double sizes[][2] = {{10.0, 10.0}, {10.0, 7.0}, {3.0, 2.5}};
  for (size_t b = 0; b < sizeof sizes / sizeof sizes[0]; b++) {
    g_rng = 0xbed0ULL + b;
    gw_box box = {sizes[b][0], sizes[b][1], 10.0, {1, 1, 0}};
    gw_cells *c = gw_cells_alloc(&box, 1.02001);
    assert_non_null(c);
    double *pos = malloc(3 * (10 * 10 * 5 + 2) * sizeof *pos);
    assert_non_null(pos);
    size_t n = cubic_bed(box.lx, box.ly, 5, pos);
    assert_int_equal(gw_cells_build(c, n, pos), GW_OK);
    touching_queries(c, &box, n, pos);
    /* every other site emptied (room to move) and the rest dilated as a shake does, then
     * trials that move spheres between cells and layers */
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
      const double *x = pos + 3 * i;
      if (i + 2 >= n || (long)(x[0] + x[1] + x[2] - 1.5) % 2 == 0) {
        memmove(pos + 3 * m, x, 3 * sizeof *pos);
        pos[3 * m + 2] = 0.5 + 1.3 * (pos[3 * m + 2] - 0.5);
        m++;
      }
    }
    n = m;
    assert_int_equal(gw_cells_build(c, n, pos), GW_OK);
    long accepted = 0;
    mc_trials(c, &box, n, pos, 0.3, 4000, &accepted);
    mc_trials(c, &box, n, pos, 1.5, 2000, &accepted); /* long jumps, up and across edges */
    assert_true(accepted > 300);
    /* a rebuild of the moved bed answers the same */
    assert_int_equal(gw_cells_build(c, n, pos), GW_OK);
    mc_trials(c, &box, n, pos, 0.3, 1000, &accepted);
    free(pos);
    gw_cells_free(c);
  }
}

/* a hand-made case: four spheres around the corner of a 4 x 4 box */
static void test_corner_by_hand(void **state)
{
  (void)state;
  gw_box box = {4.0, 4.0, 4.0, {1, 1, 0}};
  gw_cells *c = gw_cells_alloc(&box, 1.0);
  assert_non_null(c);
  double pos[] = {0.25, 0.25, 0.5,   /* 0 */
                  3.75, 0.25, 0.5,   /* 1: across x */
                  0.25, 3.75, 0.5,   /* 2: across y */
                  3.75, 3.75, 0.5,   /* 3: across both */
                  2.0,  2.0,  0.5,   /* 4: far */
                  0.25, 0.25, -0.5}; /* 5: below the base */
  assert_int_equal(gw_cells_build(c, 6, pos), GW_OK);
  gw_nblist nb = {0};
  const double q[3] = {0.0, 0.0, 0.5};
  assert_int_equal(gw_cells_query(c, q, 0.75, SIZE_MAX, &nb), GW_OK);
  assert_int_equal(nb.n, 4);
  int seen[6] = {0};
  for (size_t k = 0; k < nb.n; k++) {
    size_t j = nb.idx[k];
    assert_true(j < 4);
    seen[j]++;
    double ex = j == 1 || j == 3 ? -0.25 : 0.25, ey = j == 2 || j == 3 ? -0.25 : 0.25;
    assert_near(nb.d[3 * k], ex, TOL);
    assert_near(nb.d[3 * k + 1], ey, TOL);
    assert_near(nb.d[3 * k + 2], 0.0, TOL);
    assert_near(nb.r2[k], 0.125, TOL);
  }
  assert_int_equal(seen[0] + seen[1] + seen[2] + seen[3], 4);
  /* the sphere below the base is found from above */
  const double q2[3] = {0.25, 0.25, 0.0};
  assert_int_equal(gw_cells_query(c, q2, 0.5, 0, &nb), GW_OK);
  assert_int_equal(nb.n, 1);
  assert_int_equal(nb.idx[0], 5);
  assert_near(nb.d[2], -0.5, TOL);
  /* r = half the box exactly is allowed: from (0, 2, 0.5) sphere 4 is exactly 2 away along x */
  const double q3[3] = {0.0, 2.0, 0.5};
  assert_int_equal(gw_cells_query(c, q3, 2.0, SIZE_MAX, &nb), GW_OK);
  int found4 = 0;
  for (size_t k = 0; k < nb.n; k++) {
    found4 += nb.idx[k] == 4;
  }
  assert_int_equal(found4, 1);
  gw_nblist_free(&nb);
  gw_cells_free(c);
}

static void test_errors(void **state)
{
  (void)state;
  gw_box box = {6.0, 4.0, 5.0, {1, 1, 0}};
  gw_cells *c = gw_cells_alloc(&box, 1.0);
  assert_non_null(c);
  double pos[] = {1.0, 1.0, 1.0, 2.0, 2.0, 2.0};
  assert_int_equal(gw_cells_build(c, 2, pos), GW_OK);
  gw_nblist nb = {0};
  const double q[3] = {1.0, 1.0, 1.0};
  /* half the box is min(6, 4) / 2 = 2 */
  assert_int_equal(gw_cells_query(c, q, 2.0, SIZE_MAX, &nb), GW_OK);
  assert_int_equal(nb.n, 2);
  gw_error_clear();
  assert_int_equal(gw_cells_query(c, q, 2.0 + 1e-9, SIZE_MAX, &nb), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "half the box"));
  assert_int_equal(nb.n, 0);
  assert_int_equal(gw_cells_query(c, q, 2.5, SIZE_MAX, &nb), GW_ERR_ARG);
  assert_int_equal(gw_cells_query(c, q, -0.1, SIZE_MAX, &nb), GW_ERR_ARG);
  assert_int_equal(gw_cells_query(c, q, NAN, SIZE_MAX, &nb), GW_ERR_ARG);
  /* fewer spheres than filed, and a non-finite position */
  assert_int_equal(gw_cells_append(c, 1, pos), GW_ERR_ARG);
  pos[3] = NAN;
  assert_int_equal(gw_cells_update(c, 1), GW_ERR_ARG);
  pos[3] = 2.0;
  double bad[] = {1.0, INFINITY, 0.0};
  gw_cells *c2 = gw_cells_alloc(&box, 1.0);
  assert_non_null(c2);
  assert_int_equal(gw_cells_build(c2, 1, bad), GW_ERR_ARG);
  gw_cells_free(c2);
  /* a bad box or cell size */
  gw_box flat = {0.0, 4.0, 1.0, {1, 1, 0}};
  assert_null(gw_cells_alloc(&flat, 1.0));
  assert_null(gw_cells_alloc(&box, 0.0));
  assert_null(gw_cells_alloc(&box, INFINITY));
  gw_nblist_free(&nb);
  gw_cells_free(c);
  gw_cells_free(NULL);
}

/* from an empty build, spheres appended one at a time (as a deposition does), each
 * query made before the sphere is filed */
static void test_incremental_from_empty(void **state)
{
  (void)state;
  const config cf = {7.0, 5.0, 1.0, 250, 6.0};
  g_rng = 0xfeedULL;
  gw_box box = {cf.lx, cf.ly, 10.0, {1, 1, 0}};
  gw_cells *c = gw_cells_alloc(&box, cf.h);
  assert_non_null(c);
  size_t cap = 4;
  double *pos = malloc(3 * cap * sizeof *pos);
  assert_non_null(pos);
  assert_int_equal(gw_cells_build(c, 0, pos), GW_OK);
  stats s = {0, 0, 0};
  gw_nblist nb = {0};
  const double q[3] = {1.0, 1.0, 1.0};
  assert_int_equal(gw_cells_query(c, q, 2.5, SIZE_MAX, &nb), GW_OK);
  assert_int_equal(nb.n, 0);
  for (size_t i = 0; i < cf.n; i++) {
    int moved = 0;
    if (i == cap) {
      cap *= 2;
      pos = realloc(pos, 3 * cap * sizeof *pos);
      assert_non_null(pos);
      moved = 1;
    }
    random_pos(&cf, pos + 3 * i);
    if (!moved) { /* the list reads pos through its old pointer until the next append */
      check_query(c, &box, i, pos, pos + 3 * i, 1.0, SIZE_MAX, &s);
      check_query(c, &box, i, pos, pos + 3 * i, 2.5, SIZE_MAX, &s);
    }
    assert_int_equal(gw_cells_append(c, i + 1, pos), GW_OK);
    check_query(c, &box, i + 1, pos, pos + 3 * i, 1.0, i, &s);
  }
  check_many(c, &cf, &box, cf.n, pos, &s);
  /* a second empty build forgets everything */
  assert_int_equal(gw_cells_build(c, 0, pos), GW_OK);
  assert_int_equal(gw_cells_query(c, pos, 2.5, SIZE_MAX, &nb), GW_OK);
  assert_int_equal(nb.n, 0);
  assert_true(s.hits > 1000);
  gw_nblist_free(&nb);
  free(pos);
  gw_cells_free(c);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_corner_by_hand),         cmocka_unit_test(test_brute_force),
      cmocka_unit_test(test_incremental_from_empty), cmocka_unit_test(test_errors),
      cmocka_unit_test(test_any_closer_beds),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
