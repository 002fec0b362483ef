/* tests/test_render.c -- the renderer's geometry, depth, culling and golden images.
 *
 * Geometry is checked against the camera's own window (gw_render_stats.window),
 * which maps eye x in [x0, x1] onto pixel columns [0, W): a pixel's centre is
 * at x0 + (i + 0.5) (x1 - x0) / W.  Golden images are compared by the mean
 * absolute difference per channel (0..255 units), with tolerance GOLDEN_MAD.
 * A backend that cannot open fails the golden tests (make deps installs Mesa's).  The
 * golden image is rewritten by a separate command, tests/update_golden.sh (make golden),
 * never by this test.
 */
#include "gw_render.h"
#include "strip_internal.h"
#include "gw_test.h"
#include "scene.h"

/* largest mean absolute difference per channel accepted against a golden image.
 * llvmpipe is deterministic for one Mesa build (Debian 12 gives 0.000, OSMesa and EGL
 * alike); the slack is for rounding in other Mesa and FreeType versions.  Measured on
 * this strip, a real change is larger: outlines off 0.96, aa 1 instead of 2 1.08, AO
 * off 1.85. */
#define GOLDEN_MAD 0.4

static gw_renderer *open_backend(gw_backend b)
{
  gw_renderer *r = NULL;
  if (gw_renderer_alloc(b, &r) != GW_OK) {
    print_message("backend %s unavailable: %s\n", gw_backend_name(b), gw_error_message());
    return NULL;
  }
  return r;
}

/* plain drawing: no AA, AO or outlines, so every pixel is exactly in or out */
static void plain_params(gw_render_params *p, int w, int h)
{
  gw_render_params_default(p);
  p->width = w;
  p->height = h;
  p->aa = 1;
  p->ao = 0;
  p->outline = 0;
}

/* pixel column (or row from the bottom) of eye coordinate v in [a, b] over n pixels */
static double to_px(double v, double a, double b, int n)
{
  return (v - a) / (b - a) * n - 0.5;
}

static int is_background(const gw_image *img, int i, int j)
{
  const uint8_t *p = img->px + ((size_t)j * img->w + i) * 4;
  return p[0] > 250 && p[1] > 250 && p[2] > 250;
}

static void test_one_sphere_is_a_disc(void **state)
{
  (void)state;
  gw_renderer *r = open_backend(GW_BACKEND_OSMESA);
  assert_non_null(r);
  gw_render_params p;
  plain_params(&p, 300, 400);
  p.zmax = 10;
  gw_box box = {10, 10, 10, {1, 1, 0}};
  double pos[3] = {3.7, 5, 6.2};
  float rgb[3] = {0.8f, 0.1f, 0.1f};
  gw_image img;
  assert_int_equal(gw_render_spheres(r, &p, &box, 1, pos, rgb, &img), GW_OK);
  const double *w = gw_renderer_stats(r)->window;
  double scale = p.width / (w[1] - w[0]);
  assert_near(scale, p.height / (w[3] - w[2]), 1e-9); /* square pixels */
  double cx = to_px(pos[0], w[0], w[1], p.width);
  double cy = p.height - 1 - to_px(pos[2], w[2], w[3], p.height); /* rows run downwards */
  double rad = 0.5 * scale;
  long count = 0;
  double sx = 0, sy = 0;
  for (int j = 0; j < img.h; j++) {
    for (int i = 0; i < img.w; i++) {
      double d = hypot(i - cx, j - cy);
      int in = !is_background(&img, i, j);
      /* a pixel is drawn exactly when its centre is inside the projected disc */
      if (d < rad - 0.02) {
        assert_true(in);
      } else if (d > rad + 0.02) {
        assert_false(in);
      }
      count += in;
      sx += in * i;
      sy += in * j;
    }
  }
  assert_near(sqrt(count / 3.14159265358979323846), rad, 0.3); /* pixel radius from the area */
  assert_near(sx / count, cx, 0.2); /* centred where the camera puts it (pixelated) */
  assert_near(sy / count, cy, 0.2);
  gw_image_free(&img);
  gw_renderer_free(r);
}

/* perspective: a sphere at the camera's target is a disc at the image centre whose radius
 * is the silhouette cone's, (H/2) tan(asin(r/d)) / tan(fov/2), not the quad's */
static void test_perspective_silhouette(void **state)
{
  (void)state;
  gw_renderer *r = open_backend(GW_BACKEND_OSMESA);
  assert_non_null(r);
  gw_render_params p;
  plain_params(&p, 300, 300);
  p.view = GW_VIEW_PERSPECTIVE;
  p.azimuth = 0;
  p.elevation = 0;
  p.distance = 3; /* close, so the cone is much wider than the projected centre disc */
  p.fov = 40;
  p.zmax = 10;
  gw_box box = {10, 10, 10, {1, 1, 0}};
  double pos[3] = {5, 5, 5}; /* the centre of the framed extent: the camera's target */
  float rgb[3] = {0.8f, 0.1f, 0.1f};
  gw_image img;
  assert_int_equal(gw_render_spheres(r, &p, &box, 1, pos, rgb, &img), GW_OK);
  double rad = 150 * tan(asin(0.5 / 3)) / tan(20 * 3.14159265358979323846 / 180);
  long count = 0;
  for (int j = 0; j < img.h; j++) {
    for (int i = 0; i < img.w; i++) {
      double d = hypot(i - 149.5, j - 149.5);
      int in = !is_background(&img, i, j);
      if (d < rad - 0.6) {
        assert_true(in);
      } else if (d > rad + 0.6) {
        assert_false(in);
      }
      count += in;
    }
  }
  assert_near(sqrt(count / 3.14159265358979323846), rad, 0.3);
  gw_image_free(&img);
  gw_renderer_free(r);
}

/* which sphere's surface is nearer at eye point (x, z) in the side view (depth = y) */
static int nearer(const double *a, const double *b, double x, double z, double rr)
{
  double ra = rr * rr - (x - a[0]) * (x - a[0]) - (z - a[2]) * (z - a[2]);
  double rb = rr * rr - (x - b[0]) * (x - b[0]) - (z - b[2]) * (z - b[2]);
  if (ra < 0) {
    return rb < 0 ? -1 : 1;
  }
  if (rb < 0) {
    return 0;
  }
  return a[1] - sqrt(ra) <= b[1] - sqrt(rb) ? 0 : 1;
}

static void test_intersecting_spheres_exact_depth(void **state)
{
  (void)state;
  gw_renderer *r = open_backend(GW_BACKEND_OSMESA);
  assert_non_null(r);
  gw_render_params p;
  plain_params(&p, 400, 400);
  p.zmax = 10;
  p.cull = 0;
  gw_box box = {10, 10, 10, {1, 1, 0}};
  /* B is 0.1 nearer (smaller y) and offset 0.46 across: the spheres cut each other */
  double pos[6] = {5.0, 5.0, 5.0, 5.45, 4.9, 5.1};
  float rgb[6] = {0.9f, 0.1f, 0.1f, 0.1f, 0.1f, 0.9f};
  gw_image img;
  assert_int_equal(gw_render_spheres(r, &p, &box, 2, pos, rgb, &img), GW_OK);
  const double *w = gw_renderer_stats(r)->window;
  double h = (w[1] - w[0]) / p.width;
  long checked = 0, of_a_in_overlap = 0;
  for (int j = 0; j < img.h; j++) {
    for (int i = 0; i < img.w; i++) {
      double x = w[0] + (i + 0.5) * h, z = w[3] - (j + 0.5) * h;
      int want = nearer(pos, pos + 3, x, z, 0.5);
      /* skip pixels within 1.5 px of a silhouette or of the intersection curve */
      int edge = 0;
      for (int dj = -1; dj <= 1; dj++) {
        for (int di = -1; di <= 1; di++) {
          edge |= nearer(pos, pos + 3, x + 1.5 * di * h, z + 1.5 * dj * h, 0.5) != want;
        }
      }
      if (edge) {
        continue;
      }
      const uint8_t *px = img.px + ((size_t)j * img.w + i) * 4;
      int got = is_background(&img, i, j) ? -1 : px[0] > px[2] ? 0 : 1;
      assert_int_equal(got, want);
      checked++;
      double da = hypot(x - pos[0], z - pos[2]), db = hypot(x - pos[3], z - pos[5]);
      of_a_in_overlap += want == 0 && da < 0.5 && db < 0.5;
    }
  }
  assert_true(checked > 0.9 * img.w * img.h);
  /* the farther sphere A still wins part of the overlap: depth is per pixel, not per sphere */
  print_message("overlap pixels showing the farther sphere: %ld of %ld checked\n", of_a_in_overlap,
                checked);
  assert_true(of_a_in_overlap > 50);
  gw_image_free(&img);
  gw_renderer_free(r);
}

/* a loaded frame's centres and height colours */
static gw_frame *load(const char *rel, float **rgb)
{
  gw_reader *rd;
  gw_read_opts o = gw_read_opts_default();
  assert_int_equal(gw_reader_open(gw_test_data(rel), &o, &rd), GW_OK);
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_reader_next(rd, f), GW_OK);
  gw_reader_close(rd);
  *rgb = malloc(f->n * 3 * sizeof **rgb);
  double *v = malloc(f->n * sizeof *v);
  gw_field z;
  assert_int_equal(gw_field_resolve(f, "z", &z), GW_OK);
  assert_int_equal(gw_field_values(f, &z, NULL, v), GW_OK);
  gw_cmap_apply(GW_CMAP_VIRIDIS, NULL, 0.5, 5, f->n, v, *rgb);
  free(v);
  return f;
}

static void check_cull_keeps_pixels(gw_renderer *r, gw_render_params *p, const gw_box *box,
                                    size_t n, const double *pos, const float *rgb)
{
  gw_image on, off;
  p->cull = 1;
  assert_int_equal(gw_render_spheres(r, p, box, n, pos, rgb, &on), GW_OK);
  gw_render_stats s = *gw_renderer_stats(r);
  p->cull = 0;
  assert_int_equal(gw_render_spheres(r, p, box, n, pos, rgb, &off), GW_OK);
  print_message("view %s aa %d: drew %zu of %zu spheres\n", gw_view_name(p->view), p->aa, s.n_drawn,
                s.n_kept);
  assert_true(s.n_drawn < s.n_kept);
  assert_int_equal(on.w, off.w);
  assert_memory_equal(on.px, off.px, (size_t)on.w * on.h * 4); /* not one pixel differs */
  gw_image_free(&on);
  gw_image_free(&off);
}

static void test_culling_changes_no_pixel(void **state)
{
  (void)state;
  gw_renderer *r = open_backend(GW_BACKEND_OSMESA);
  assert_non_null(r);
  float *rgb;
  gw_frame *f = load("../../samples/lammps/fcc-bed.dump", &rgb);
  gw_render_params p;
  gw_render_params_default(&p); /* AO, outlines, aa 2: everything that reads neighbours */
  p.width = 240;
  p.height = 160;
  check_cull_keeps_pixels(r, &p, &f->box, f->n, f->pos, rgb);
  p.view = GW_VIEW_TOP;
  p.aa = 3;
  check_cull_keeps_pixels(r, &p, &f->box, f->n, f->pos, rgb);
  /* large spheres on screen: the occlusion grid skips samples (k = 5), so its margins count */
  p.view = GW_VIEW_SIDE;
  p.aa = 2;
  p.width = 1000;
  p.height = 500;
  check_cull_keeps_pixels(r, &p, &f->box, f->n, f->pos, rgb);
  /* a random overlapping bed: gaps of every shape between the front spheres; over 20000
   * spheres, so the occlusion grid and AO are computed on several threads */
  size_t n = 24000;
  double *pos = malloc(n * 3 * sizeof *pos);
  float *col = malloc(n * 3 * sizeof *col);
  gw_rng *g;
  assert_int_equal(gw_rng_alloc(NULL, 5, &g), GW_OK);
  for (size_t i = 0; i < n; i++) {
    pos[3 * i] = 16 * gw_rng_uniform(g);
    pos[3 * i + 1] = 16 * gw_rng_uniform(g);
    pos[3 * i + 2] = 0.5 + 30 * gw_rng_uniform(g);
    for (int c = 0; c < 3; c++) {
      col[3 * i + c] = (float)gw_rng_uniform(g);
    }
  }
  gw_box box = {16, 16, 32, {1, 1, 0}};
  p.view = GW_VIEW_SIDE;
  p.aa = 2;
  p.width = 200;
  p.height = 240;
  check_cull_keeps_pixels(r, &p, &box, n, pos, col);
  gw_rng_free(g);
  free(pos);
  free(col);
  free(rgb);
  gw_frame_free(f);
  gw_renderer_free(r);
}

static void test_slab_and_cut_remove_spheres(void **state)
{
  (void)state;
  gw_renderer *r = open_backend(GW_BACKEND_OSMESA);
  assert_non_null(r);
  float *rgb;
  gw_frame *f = load("../../samples/lammps/fcc-bed.dump", &rgb);
  gw_render_params p;
  plain_params(&p, 100, 100);
  p.slab = 1;
  p.slab_lo = 2;
  p.slab_hi = 4;
  gw_image img;
  assert_int_equal(gw_render_spheres(r, &p, &f->box, f->n, f->pos, rgb, &img), GW_OK);
  size_t in_slab = 0;
  for (size_t i = 0; i < f->n; i++) {
    double y = f->pos[3 * i + 1];
    in_slab += y >= 2 && y <= 4;
  }
  assert_int_equal(gw_renderer_stats(r)->n_kept, in_slab);
  gw_image_free(&img);
  p.slab = 0;
  p.cut = 1;
  p.cut_x = 5;
  p.cut_y = 4;
  p.replicas[0] = 2;
  assert_int_equal(gw_render_spheres(r, &p, &f->box, f->n, f->pos, rgb, &img), GW_OK);
  size_t kept = 0;
  for (size_t i = 0; i < f->n; i++) {
    for (int a = 0; a < 2; a++) {
      double x = f->pos[3 * i] + a * f->box.lx, y = f->pos[3 * i + 1];
      kept += !(x > 5 && y < 4);
    }
  }
  assert_int_equal(gw_renderer_stats(r)->n_kept, kept);
  gw_image_free(&img);
  free(rgb);
  gw_frame_free(f);
  gw_renderer_free(r);
}

/* render tests/data/render/strip.ini on backend b and compare with its golden image */
static void golden_strip(gw_backend b, gw_image *out)
{
  gw_renderer *r = open_backend(b);
  if (!r) {
    fail_msg("no %s context: the golden tests need Mesa (make deps)", gw_backend_name(b));
  }
  gw_scene s;
  assert_int_equal(gw_scene_load(gw_test_data("render/strip.ini"), &s), GW_OK);
  assert_int_equal(gw_scene_read(&s), GW_OK);
  gw_status st = gw_scene_render(r, &s, out);
  if (st != GW_OK) {
    fail_msg("%s: %s", gw_backend_name(b), gw_error_message());
  }
  gw_scene_free(&s);
  gw_renderer_free(r);
  const char *golden = gw_test_data("render/golden_strip.png");
  gw_image ref;
  assert_int_equal(gw_png_read(golden, &ref, 0, NULL, NULL), GW_OK);
  double mad = gw_image_mad(out, &ref);
  print_message("%s: mean absolute difference from golden %.4f (tolerance %.1f)\n",
                gw_backend_name(b), mad, GOLDEN_MAD);
  assert_true(mad >= 0 && mad <= GOLDEN_MAD);
  gw_image_free(&ref);
}

static void test_golden_osmesa(void **state)
{
  (void)state;
  gw_image img;
  golden_strip(GW_BACKEND_OSMESA, &img);
  gw_image_free(&img);
}

static void test_golden_egl(void **state)
{
  (void)state;
  gw_image a, b;
  golden_strip(GW_BACKEND_EGL, &b);
  golden_strip(GW_BACKEND_OSMESA, &a);
  double mad = gw_image_mad(&a, &b);
  print_message("osmesa against egl: %.4f\n", mad);
  assert_true(mad >= 0 && mad <= 0.5); /* the same llvmpipe behind both */
  gw_image_free(&a);
  gw_image_free(&b);
}

/* a strip drawn by two threads (two GL contexts) is the strip one thread draws, to the
 * byte, and so is the one drawn with the automatic choice of threads */
static void test_strip_threads_same_pixels(void **state)
{
  (void)state;
  gw_renderer *r = open_backend(GW_BACKEND_OSMESA);
  if (!r) {
    fail_msg("no osmesa context: the golden tests need Mesa (make deps)");
  }
  gw_image img[3];
  for (int k = 0; k < 3; k++) {
    gw_scene s;
    assert_int_equal(gw_scene_load(gw_test_data("render/strip.ini"), &s), GW_OK);
    assert_int_equal(gw_scene_read(&s), GW_OK);
    assert_true(s.strip.npanel >= 2);
    assert_int_equal(gw_strip_render_threads(r, &s.strip, &img[k],
                                             k == 0   ? 1
                                             : k == 1 ? 2
                                                      : 0),
                     GW_OK);
    gw_scene_free(&s);
  }
  for (int k = 1; k < 3; k++) {
    assert_int_equal(img[k].w, img[0].w);
    assert_int_equal(img[k].h, img[0].h);
    assert_memory_equal(img[k].px, img[0].px, (size_t)img[0].w * img[0].h * 4);
  }
  for (int k = 0; k < 3; k++) {
    gw_image_free(&img[k]);
  }
  gw_renderer_free(r);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_one_sphere_is_a_disc),
      cmocka_unit_test(test_perspective_silhouette),
      cmocka_unit_test(test_intersecting_spheres_exact_depth),
      cmocka_unit_test(test_culling_changes_no_pixel),
      cmocka_unit_test(test_slab_and_cut_remove_spheres),
      cmocka_unit_test(test_golden_osmesa),
      cmocka_unit_test(test_strip_threads_same_pixels),
      cmocka_unit_test(test_golden_egl),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
