/* tests/test_voronoi.c -- Voronoi cells of x-y periodic beds with a base and a cut top
 * (order/gw_order.h): exact lattice cells, volume conservation, periodic edges, small and
 * flat inputs, bad input, and an independent cross-check against voro++'s library. */
#include "gw_test.h"

#include <limits.h>
#include <math.h>

#include <gsl/gsl_rng.h>

#include "gw_lattices.h"
#include "gw_order.h"

#define GW_PI_TEST 3.14159265358979323846

#ifdef GW_HAVE_VORO
int gw_test_voro_volumes(size_t n, const double *pos, double lx, double ly, double ztop,
                         double *vol);
#endif

/* cells with slabs of at most slab spheres (-1: the default) */
static gw_voronoi *cells_slabs(const gw_frame *f, long slab)
{
  gw_voronoi_params par = gw_voronoi_params_default();
  if (slab >= 0)
    par.slab_spheres = slab;
  gw_voronoi *v = NULL;
  gw_status st = gw_voronoi_compute(&par, f, &v);
  if (st != GW_OK)
    fail_msg("voronoi failed: %s", gw_error_message());
  return v;
}

static gw_voronoi *cells_of(const gw_frame *f)
{
  return cells_slabs(f, -1);
}

static double volume_sum(const gw_voronoi *v)
{
  double s = 0.0;
  for (size_t i = 0; i < v->n; i++)
    s += v->volume[i];
  return s;
}

/* the sum of the cells is the cut box lx * ly * ztop */
static void assert_volume_conserved(const gw_voronoi *v, double tol)
{
  double box = v->lx * v->ly * v->ztop, s = volume_sum(v);
  if (fabs(s - box) > tol * box)
    fail_msg("volume sum %.15g against cut box %.15g (rel %.3g)", s, box, fabs(s - box) / box);
}

/* Interior cells of a close-packed stack: volume sqrt(2)/2, 12 kept faces of equal area
 * (rhombic dodecahedron for fcc, trapezo-rhombic for hcp), no wall faces. */
static void check_stack(const char *seq, long slab)
{
  const int nlayer = 10;
  gw_frame *f = gw_lat_stack(seq, nlayer, 10, 10, 0.0, 0.0);
  gw_voronoi *v = cells_slabs(f, slab);
  assert_volume_conserved(v, 1e-9);
  size_t ninterior = 0;
  double rel =
      0.0; // largest relative error of an interior volume (14 digits of --digits are signal)
  for (size_t i = 0; i < f->n; i++) {
    int layer = (int)(i / 100);
    if (layer == nlayer - 1)
      assert_true(v->surface[i]); // the top layer touches the cut plane
    if (layer < 1 || layer > nlayer - 3)
      continue;
    ninterior++;
    assert_false(v->surface[i]);
    assert_near(v->volume[i], sqrt(2.0) / 2.0, 1e-9);
    rel = fmax(rel, fabs(v->volume[i] / (sqrt(2.0) / 2.0) - 1.0));
    assert_near(v->phi[i], GW_PI_TEST / (3.0 * sqrt(2.0)), 1e-9);
    assert_int_equal(v->nface[i], 12);
    double fa = -1.0;
    for (size_t k = v->face_start[i]; k < v->face_start[i + 1]; k++) {
      const gw_vface *fc = &v->face[k];
      if (!gw_voronoi_kept(v, i, fc))
        continue;
      assert_true(fc->nb >= 0);
      if (fa < 0)
        fa = fc->area;
      assert_near(fc->area, fa, 1e-9);
      // the face normal is the bond to a touching neighbour
      double n[3];
      gw_voronoi_normal(v, i, fc, n);
      const double *a = v->pos + 3 * i, *b = v->pos + 3 * (size_t)fc->nb;
      double d[3] = {b[0] + fc->sx * v->lx - a[0], b[1] + fc->sy * v->ly - a[1], b[2] - a[2]};
      assert_near(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 1.0, 1e-12);
    }
    assert_near(12.0 * fa, v->area[i], 1e-9);
  }
  assert_int_equal(ninterior, 700);
  print_message("%s stack: largest relative error of an interior volume %.3g\n", seq, rel);
  assert_true(rel < 1e-14);
  gw_voronoi_free(v);
  gw_frame_free(f);
}

static void test_fcc_cells(void **state)
{
  (void)state;
  check_stack("ABC", -1);
}

static void test_hcp_cells(void **state)
{
  (void)state;
  check_stack("AB", -1);
}

/* Slabs of 2.5 layers (about 2 diameters), boundaries on whole layers of equal height,
 * leave every cell of the stack exact and the volumes summing to the cut box. */
static void test_stack_slabs(void **state)
{
  (void)state;
  check_stack("ABC", 250);
  check_stack("AB", 250);
  check_stack("ABC", 100); // a slab per layer
}

/* A lattice moved across the periodic edges keeps every cell whole and unchanged. */
static void test_periodic_edges(void **state)
{
  (void)state;
  gw_frame *f0 = gw_lat_stack("ABC", 6, 10, 10, 0.0, 0.0);
  gw_frame *f1 = gw_lat_stack("ABC", 6, 10, 10, 0.37, 0.61);
  // and one copy given with centres outside [0, L): they are wrapped, not rejected
  gw_frame *f2 = gw_lat_stack("ABC", 6, 10, 10, 0.0, 0.0);
  for (size_t i = 0; i < f2->n; i++) {
    f2->pos[3 * i] += (i % 3 == 0 ? -1.0 : 2.0) * f2->box.lx;
    f2->pos[3 * i + 1] -= (i % 2 ? 3.0 : 0.0) * f2->box.ly;
  }
  gw_voronoi *v0 = cells_of(f0), *v1 = cells_of(f1), *v2 = cells_of(f2);
  for (size_t i = 0; i < f0->n; i++) {
    assert_near(v1->volume[i], v0->volume[i], 1e-9);
    assert_near(v2->volume[i], v0->volume[i], 1e-9);
    assert_int_equal(v1->nface[i], v0->nface[i]);
  }
  // sphere 300 sits on the corner x = y = 0 of the unshifted lattice: a whole interior cell
  assert_near(v0->pos[3 * 300], 0.0, 1e-15);
  assert_near(v0->pos[3 * 300 + 1], 0.0, 1e-15);
  assert_near(v0->volume[300], sqrt(2.0) / 2.0, 1e-9);
  assert_int_equal(v0->nface[300], 12);
  gw_voronoi_free(v0);
  gw_voronoi_free(v1);
  gw_voronoi_free(v2);
  gw_frame_free(f0);
  gw_frame_free(f1);
  gw_frame_free(f2);
}

/* A single layer on the base: hexagonal prisms from z = 0 to the cut plane, all surface. */
static void test_monolayer(void **state)
{
  (void)state;
  gw_frame *f = gw_lat_stack("A", 1, 10, 10, 0.0, 0.0);
  gw_voronoi *v = cells_of(f);
  assert_near(v->ztop, 1.0, 1e-15);
  for (size_t i = 0; i < f->n; i++) {
    assert_near(v->volume[i], sqrt(3.0) / 2.0, 1e-9);
    assert_true(v->surface[i]);
    assert_int_equal(v->nface[i], 6);
  }
  assert_volume_conserved(v, 1e-9);
  gw_voronoi_free(v);
  gw_frame_free(f);
}

/* N = 1, 2 and 5 in a box: cells still partition the cut box; N = 2 by hand. */
static void test_few_spheres(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  f->box.lx = 4.0;
  f->box.ly = 3.0;
  double p[5][3] = {{1, 1, 0.5}, {3, 1, 0.5}, {2.2, 2.5, 1.7}, {0.1, 2.9, 3.0}, {3.9, 0.2, 2.2}};
  for (size_t n = 1; n <= 5; n++) {
    gw_frame_resize(f, n);
    memcpy(f->pos, p, n * sizeof p[0]);
    gw_voronoi *v = cells_of(f);
    assert_volume_conserved(v, 1e-9);
    for (size_t i = 0; i < n; i++)
      assert_true(v->volume[i] > 0.0);
    if (n == 2) {
      // two spheres 2 apart in a 4-wide box: each owns half the slab, 2 x 3 x 1
      assert_near(v->volume[0], 6.0, 1e-9);
      assert_near(v->volume[1], 6.0, 1e-9);
    }
    gw_voronoi_free(v);
  }
  gw_frame_free(f);
}

/* A narrow starting halo is widened until the cells are exact. */
static void test_halo_grows(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 7);
  gw_frame *f = gw_frame_alloc();
  f->box.lx = f->box.ly = 5.0;
  gw_lat_rsa(f, rng, 60, 0.5, 6.0);
  gw_voronoi_params par = gw_voronoi_params_default();
  gw_voronoi *a = cells_of(f), *b = NULL;
  par.halo = 0.05;
  assert_int_equal(gw_voronoi_compute(&par, f, &b), GW_OK);
  assert_true(b->widenings > 0);
  for (size_t i = 0; i < f->n; i++)
    assert_near(b->volume[i], a->volume[i], 1e-10);
  gw_voronoi_free(b);
  // and between slabs of 15 spheres, each margin widened on its own
  par.slab_spheres = 15;
  assert_int_equal(gw_voronoi_compute(&par, f, &b), GW_OK);
  assert_true(b->widenings > 0);
  for (size_t i = 0; i < f->n; i++)
    assert_near(b->volume[i], a->volume[i], 1e-10);
  gw_voronoi_free(a);
  gw_voronoi_free(b);
  gw_frame_free(f);
  gsl_rng_free(rng);
}

/* A cell with more faces than the per-cell accumulator holds (a centre inside a shell of
 * 60 spheres) takes the edge-circulation path and still matches the rest. */
static void test_many_faces(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  f->box.lx = f->box.ly = 8.0;
  gw_frame_resize(f, 61);
  const double c[3] = {4.0, 4.0, 4.0}, golden = 3.14159265358979323846 * (3.0 - sqrt(5.0));
  memcpy(f->pos, c, sizeof c);
  for (int k = 0; k < 60; k++) {
    // a Fibonacci sphere of radius 1.5 around the centre
    double z = 1.0 - (k + 0.5) / 30.0, r = sqrt(1.0 - z * z);
    double p[3] = {c[0] + 1.5 * r * cos(golden * k), c[1] + 1.5 * r * sin(golden * k),
                   c[2] + 1.5 * z};
    memcpy(f->pos + 3 * (k + 1), p, sizeof p);
  }
  gw_voronoi *v = cells_of(f);
  assert_int_equal(v->nface[0], 60);
  assert_volume_conserved(v, 1e-10);
  // the cell is the polyhedron of 60 bisector planes at distance 0.75
  double sum = 0.0;
  for (size_t k = v->face_start[0]; k < v->face_start[1]; k++)
    sum += v->face[k].area * 0.75 / 3.0;
  assert_near(v->volume[0], sum, 1e-12);
#ifdef GW_HAVE_VORO
  double *ref = malloc(f->n * sizeof *ref);
  assert_int_equal(gw_test_voro_volumes(f->n, v->pos, v->lx, v->ly, v->ztop, ref), (int)f->n);
  for (size_t i = 0; i < f->n; i++)
    assert_near(v->volume[i], ref[i], 1e-8 * ref[i]);
  free(ref);
#endif
  gw_voronoi_free(v);
  gw_frame_free(f);
}

/* order faces of one cell by neighbour, shift and area, for comparing face sets */
static int face_cmp(const void *pa, const void *pb)
{
  const gw_vface *a = pa, *b = pb;
  if (a->nb != b->nb)
    return a->nb < b->nb ? -1 : 1;
  if (a->sx != b->sx)
    return a->sx < b->sx ? -1 : 1;
  if (a->sy != b->sy)
    return a->sy < b->sy ? -1 : 1;
  return (a->area > b->area) - (a->area < b->area);
}

/* cells a and b equal to rel: volumes, areas, flags, counts and face sets */
static void assert_same_cells(const gw_voronoi *a, const gw_voronoi *b, double rel)
{
  assert_int_equal(a->n, b->n);
  for (size_t i = 0; i < a->n; i++) {
    assert_near(a->volume[i], b->volume[i], rel * b->volume[i]);
    assert_near(a->area[i], b->area[i], rel * b->area[i]);
    assert_int_equal(a->surface[i], b->surface[i]);
    assert_int_equal(a->nface[i], b->nface[i]);
    assert_memory_equal(a->pos + 3 * i, b->pos + 3 * i, 3 * sizeof(double));
    size_t m = a->face_start[i + 1] - a->face_start[i];
    assert_int_equal(m, b->face_start[i + 1] - b->face_start[i]);
    if (!a->face || !b->face)
      continue;
    gw_vface *fa = malloc((m + 1) * sizeof *fa), *fb = malloc((m + 1) * sizeof *fb);
    memcpy(fa, a->face + a->face_start[i], m * sizeof *fa);
    memcpy(fb, b->face + b->face_start[i], m * sizeof *fb);
    qsort(fa, m, sizeof *fa, face_cmp);
    qsort(fb, m, sizeof *fb, face_cmp);
    for (size_t k = 0; k < m; k++) {
      assert_int_equal(fa[k].nb, fb[k].nb);
      assert_int_equal(fa[k].sx, fb[k].sx);
      assert_int_equal(fa[k].sy, fb[k].sy);
      // zero-area faces (cospherical points) are only rounding: compare to the cell
      assert_near(fa[k].area, fb[k].area, rel * b->area[i]);
    }
    free(fa);
    free(fb);
  }
}

/* A loose random bed cut into many thin slabs (forced) has exactly the cells of the bed
 * triangulated at once: centres on slab boundaries (tied heights), on the periodic edges
 * and corner, and with the faces dropped. */
static void test_random_slabs(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 11);
  gw_frame *f = gw_frame_alloc();
  f->box.lx = 14.0;
  f->box.ly = 13.0;
  size_t n = gw_lat_rsa(f, rng, 2500, 0.5, 25.0);
  assert_int_equal(n, 2500);
  for (size_t i = 0; i < n; i += 7) {
    // ties: heights on a grid of 0.25, so slab boundaries (quantiles of the heights) fall
    // on groups of equal heights; overlaps of a few hundredths are a valid point set
    f->pos[3 * i + 2] = fmax(0.25, 0.25 * round(f->pos[3 * i + 2] / 0.25));
  }
  for (size_t i = 3; i < n; i += 97) {
    f->pos[3 * i] = (i % 2) ? 0.0 : f->box.lx; // on the periodic edges (lx wraps to 0)
    if (i % 3 == 0)
      f->pos[3 * i + 1] = 0.0;
  }
  gw_voronoi *one = cells_slabs(f, LONG_MAX); // one slab
  assert_volume_conserved(one, 1e-10);
  const long slabs[] = {260, 60, 2499, 25};
  for (int k = 0; k < 4; k++) {
    // 260 spheres: slabs about 2.6 diameters high; 60: about 0.6; 25: a quarter
    gw_voronoi *v = cells_slabs(f, slabs[k]);
    assert_same_cells(v, one, 1e-12);
    assert_volume_conserved(v, 1e-10);
    gw_voronoi_free(v);
  }
  gw_voronoi_params par = gw_voronoi_params_default();
  par.slab_spheres = 260;
  par.keep_faces = 0;
  gw_voronoi *nf = NULL;
  assert_int_equal(gw_voronoi_compute(&par, f, &nf), GW_OK);
  assert_null(nf->face);
  assert_same_cells(nf, one, 1e-12);
  gw_voronoi_free(nf);
  // slabs on threads at once: the same cells, whatever thread took which slab
  for (int t = 0; t < 3; t++) {
    par = gw_voronoi_params_default();
    par.slab_spheres = t == 2 ? 0 : 60;
    par.threads = t == 0 ? 2 : (t == 1 ? 3 : 0);
    gw_voronoi *th = NULL;
    assert_int_equal(gw_voronoi_compute(&par, f, &th), GW_OK);
    assert_same_cells(th, one, 1e-12);
    assert_volume_conserved(th, 1e-10);
    gw_voronoi_free(th);
  }
  gw_voronoi_free(one);
  gw_frame_free(f);
  gsl_rng_free(rng);
}

/* cells of f with the given slab size, axis (-1: automatic) and threads */
static gw_voronoi *cells_cut(const gw_frame *f, long slab, int axis, int threads)
{
  gw_voronoi_params par = gw_voronoi_params_default();
  par.slab_spheres = slab;
  par.slab_axis = axis;
  par.threads = threads;
  gw_voronoi *v = NULL;
  if (gw_voronoi_compute(&par, f, &v) != GW_OK)
    fail_msg("voronoi failed: %s", gw_error_message());
  return v;
}

/* a and b identical bit for bit: volumes, areas and every face */
static void assert_identical_cells(const gw_voronoi *a, const gw_voronoi *b)
{
  assert_int_equal(a->n, b->n);
  assert_memory_equal(a->volume, b->volume, a->n * sizeof(double));
  assert_memory_equal(a->area, b->area, a->n * sizeof(double));
  assert_memory_equal(a->nface, b->nface, a->n * sizeof(int));
  assert_memory_equal(a->face_start, b->face_start, (a->n + 1) * sizeof(size_t));
  for (size_t k = 0; k < a->face_start[a->n]; k++) {
    assert_int_equal(a->face[k].nb, b->face[k].nb);
    assert_memory_equal(&a->face[k].area, &b->face[k].area, sizeof(double));
  }
}

/* A wide bed whose base layer rests exactly at z = 0.5 (every centre and its mirror are
 * cospherical with every other such pair: CGAL's exact fallback and symbolic
 * perturbation), cut into columns across x (the automatic axis of a wide bed), across y
 * and across z: the cells of the whole bed, volumes summing to the box, identical bit for
 * bit on 1, 2 and 3 threads, and equal to voro++'s library. */
static void test_columns_threads(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 5);
  gw_frame *f = gw_frame_alloc();
  f->box.lx = 24.0;
  f->box.ly = 22.0;
  gw_frame_resize(f, 20 * 18);
  for (int i = 0; i < 20; i++) {
    for (int j = 0; j < 18; j++) {
      double *p = f->pos + 3 * (size_t)(i * 18 + j);
      p[0] = 1.2 * i + 0.1 * (gsl_rng_uniform(rng) - 0.5);
      p[1] = 22.0 / 18.0 * j + 0.1 * (gsl_rng_uniform(rng) - 0.5);
      p[2] = 0.5;
    }
  }
  size_t n = f->n + gw_lat_rsa(f, rng, 1400, 1.5, 6.0);
  assert_true(n > 1500);
  gw_voronoi *one = cells_cut(f, LONG_MAX, -1, 1);
  assert_volume_conserved(one, 1e-10);
  gw_voronoi *cols = cells_cut(f, (long)n / 5, -1, 1);
  assert_same_cells(cols, one, 1e-12);
  assert_volume_conserved(cols, 1e-10);
  for (int t = 2; t <= 3; t++) {
    gw_voronoi *th = cells_cut(f, (long)n / 5, -1, t);
    assert_identical_cells(th, cols);
    gw_voronoi_free(th);
  }
  for (int axis = 0; axis < 3; axis++) {
    gw_voronoi *v = cells_cut(f, (long)n / 4, axis, 2);
    assert_same_cells(v, one, 1e-12);
    assert_volume_conserved(v, 1e-10);
    gw_voronoi_free(v);
  }
  // the automatic count: at least a slab per thread from 10 000 spheres only, so one
  gw_voronoi *au = cells_cut(f, 0, -1, 0);
  assert_identical_cells(au, one);
  gw_voronoi_free(au);
#ifdef GW_HAVE_VORO
  double *ref = malloc(n * sizeof *ref), rel = 0.0;
  assert_int_equal(gw_test_voro_volumes(n, cols->pos, cols->lx, cols->ly, cols->ztop, ref), (int)n);
  for (size_t i = 0; i < n; i++)
    rel = fmax(rel, fabs(ref[i] - cols->volume[i]) / ref[i]);
  print_message("voro++ against CGAL columns, base at z = 0.5: largest relative volume "
                "difference %.3g\n",
                rel);
  assert_true(rel < 1e-12);
  free(ref);
#endif
  gw_voronoi_free(cols);
  gw_voronoi_free(one);
  gw_frame_free(f);
  gsl_rng_free(rng);
}

/* Bad input: a clear error, no crash. */
static void test_bad_input(void **state)
{
  (void)state;
  gw_voronoi_params par = gw_voronoi_params_default();
  gw_voronoi *v = NULL;
  gw_frame *f = gw_frame_alloc();
  f->box.lx = f->box.ly = 4.0;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG); // no spheres
  assert_null(v);
  gw_frame_resize(f, 3);
  double p[3][3] = {{1, 1, 0.5}, {2, 2, 0.5}, {1, 1, 0.5}};
  memcpy(f->pos, p, sizeof p);
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "same centre"));
  par.slab_spheres = 1; // the coincident pair shares a slab of its own
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "same centre"));
  par.threads = 2; // found on a worker thread, reported by the caller's
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "same centre"));
  assert_null(v);
  par.threads = -1;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "threads"));
  par.threads = 1;
  assert_null(v);
  par = gw_voronoi_params_default();
  f->pos[6] = NAN;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "non-finite"));
  f->pos[6] = 3.0;
  f->pos[8] = -0.2;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "above the base"));
  f->pos[8] = 0.5;
  par.top_margin = 0.0;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  par = gw_voronoi_params_default();
  par.slab_spheres = -1;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "slab_spheres"));
  par = gw_voronoi_params_default();
  par.slab_axis = 3;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "slab_axis"));
  par = gw_voronoi_params_default();
  f->box.lx = 0.0;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_ERR_ARG);
  // overlapping (not coincident) spheres are a valid point set
  f->box.lx = 4.0;
  f->pos[6] = 1.3;
  f->pos[7] = 1.1;
  assert_int_equal(gw_voronoi_compute(&par, f, &v), GW_OK);
  assert_volume_conserved(v, 1e-9);
  gw_voronoi_free(v);
  gw_frame_free(f);
}

/* Against voro++ on a random packing with the same periodicity, base and top plane. */
static void test_against_voro(void **state)
{
  (void)state;
#ifdef GW_HAVE_VORO
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 42);
  gw_frame *f = gw_frame_alloc();
  f->box.lx = 7.0;
  f->box.ly = 6.0;
  size_t n = gw_lat_rsa(f, rng, 500, 0.5, 20.0);
  assert_int_equal(n, 500);
  gw_voronoi *v = cells_of(f);
  assert_volume_conserved(v, 1e-10);
  double *ref = malloc(n * sizeof *ref), worst = 0.0;
  assert_int_equal(gw_test_voro_volumes(n, v->pos, v->lx, v->ly, v->ztop, ref), (int)n);
  for (size_t i = 0; i < n; i++)
    worst = fmax(worst, fabs(ref[i] - v->volume[i]));
  print_message("voro++ against CGAL cells: largest volume difference %.3g\n", worst);
  // relative: below 1e-14, so the 14 digits of `analyze voronoi` are signal
  double rel = 0.0;
  for (size_t i = 0; i < n; i++)
    rel = fmax(rel, fabs(ref[i] - v->volume[i]) / ref[i]);
  print_message("voro++ against CGAL cells: largest relative volume difference %.3g\n", rel);
  assert_true(rel < 1e-14);
  assert_true(worst < 1e-8);
  gw_voronoi *vs = cells_slabs(f, 50); // ten slabs
  worst = 0.0;
  for (size_t i = 0; i < n; i++)
    worst = fmax(worst, fabs(ref[i] - vs->volume[i]));
  print_message("voro++ against CGAL cells in 10 slabs: largest volume difference %.3g\n", worst);
  assert_true(worst < 1e-8);
  gw_voronoi_free(vs);
  free(ref);
  gw_voronoi_free(v);
  gw_frame_free(f);
  gsl_rng_free(rng);
#else
  fail_msg("voro++ (Debian voro++-dev) was not found when this build was configured: the "
           "independent reference is required (make deps), so this comparison fails");
#endif
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fcc_cells),      cmocka_unit_test(test_hcp_cells),
      cmocka_unit_test(test_periodic_edges), cmocka_unit_test(test_monolayer),
      cmocka_unit_test(test_few_spheres),    cmocka_unit_test(test_halo_grows),
      cmocka_unit_test(test_many_faces),     cmocka_unit_test(test_bad_input),
      cmocka_unit_test(test_against_voro),   cmocka_unit_test(test_stack_slabs),
      cmocka_unit_test(test_random_slabs),   cmocka_unit_test(test_columns_threads),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
