/* tests/test_render_io.c -- colour maps, labels, PNG metadata and scene files,
 * including bad scenes that must fail with file:line and draw nothing. */
#include <unistd.h>

#include "gw_render.h"
#include "gw_test.h"
#include "internal.h"
#include "scene.h"

static void test_viridis_end_points(void **state)
{
  (void)state;
  float lo[3], hi[3], mid[3];
  gw_cmap_eval(GW_CMAP_VIRIDIS, 0, lo);
  gw_cmap_eval(GW_CMAP_VIRIDIS, 1, hi);
  gw_cmap_eval(GW_CMAP_VIRIDIS, -3, mid); /* clamped */
  /* matplotlib's viridis runs from #440154 to #fde725 */
  assert_near(lo[0] * 255, 0x44, 0.6);
  assert_near(lo[1] * 255, 0x01, 0.6);
  assert_near(lo[2] * 255, 0x54, 0.6);
  assert_near(hi[0] * 255, 0xfd, 0.6);
  assert_near(hi[1] * 255, 0xe7, 0.6);
  assert_near(hi[2] * 255, 0x25, 0.6);
  assert_memory_equal(lo, mid, sizeof lo);
  /* perceptual: luminance rises monotonically from one end to the other */
  double last = -1;
  for (int k = 0; k <= 100; k++) {
    float c[3];
    gw_cmap_eval(GW_CMAP_VIRIDIS, k / 100.0, c);
    double y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    assert_true(y > last);
    last = y;
  }
  /* gw_cmap_apply scales [lo, hi] to the ends */
  double v[2] = {2, 7};
  float rgb[6];
  gw_cmap_apply(GW_CMAP_VIRIDIS, NULL, 2, 7, 2, v, rgb);
  assert_memory_equal(rgb, lo, sizeof lo);
  assert_memory_equal(rgb + 3, hi, sizeof hi);
}

static void test_categories_are_stable_and_distinct(void **state)
{
  (void)state;
  gw_categories a = {0}, b = {0};
  snprintf(a.name[a.n++], GW_STR_MAX, "fcc");
  snprintf(a.name[a.n++], GW_STR_MAX, "hcp");
  snprintf(b.name[b.n++], GW_STR_MAX, "hcp");
  snprintf(b.name[b.n++], GW_STR_MAX, "fcc");
  float fa[3], fb[3], ha[3];
  gw_cmap_category(&a, 0, fa);
  gw_cmap_category(&b, 1, fb);
  gw_cmap_category(&a, 1, ha);
  assert_memory_equal(fa, fb, sizeof fa); /* fcc keeps its colour whatever the order */
  assert_true(fabs(fa[0] - ha[0]) + fabs(fa[1] - ha[1]) + fabs(fa[2] - ha[2]) > 0.5);
  /* the first eight plain categories are all different */
  for (int i = 0; i < 8; i++) {
    for (int j = 0; j < i; j++) {
      float ci[3], cj[3];
      gw_cmap_category(NULL, i, ci);
      gw_cmap_category(NULL, j, cj);
      assert_true(fabs(ci[0] - cj[0]) + fabs(ci[1] - cj[1]) + fabs(ci[2] - cj[2]) > 0.2);
    }
  }
}

/* the analysis writes classes as integers 0..4 (order/gw_order.h); they must get the same
 * names and colours as the string classes */
static void test_integer_classes_are_named(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_frame_resize(f, 4), GW_OK);
  int k = gw_frame_add_column(f, "class", GW_COL_INT, 1);
  assert_true(k >= 0);
  long long cls[4] = {2, 1, 0, 1};
  memcpy(f->col[k].integer, cls, sizeof cls);
  gw_field fd;
  assert_int_equal(gw_field_resolve(f, "class", &fd), GW_OK);
  assert_int_equal(fd.kind, GW_FIELD_COLUMN);
  assert_int_equal(fd.cats, GW_CATS_CLASS);
  gw_categories cats = {0};
  double v[4];
  assert_int_equal(gw_field_values(f, &fd, &cats, v), GW_OK);
  assert_int_equal(cats.n, 5);
  assert_string_equal(cats.name[(int)v[0]], "hcp");
  assert_string_equal(cats.name[(int)v[1]], "fcc");
  assert_string_equal(cats.name[(int)v[2]], "disordered");
  gw_categories named = {0};
  snprintf(named.name[named.n++], GW_STR_MAX, "fcc");
  float a[3], b[3];
  gw_cmap_category(&cats, (int)v[1], a);
  gw_cmap_category(&named, 0, b);
  assert_memory_equal(a, b, sizeof a);
  gw_frame_free(f);
}

/* a name is resolved once into where its values come from; the renderer computes nothing,
 * so an order field the frame lacks is an error naming it and what adds it */
static void test_fields_resolve_once(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_frame_resize(f, 3), GW_OK);
  for (size_t i = 0; i < 3; i++) {
    f->pos[3 * i + 2] = 1.5 + (double)i;
    f->id[i] = 10 + (long long)i;
  }
  int k = gw_frame_add_column(f, "solid", GW_COL_INT, 1);
  int q = gw_frame_add_column(f, "q6", GW_COL_REAL, 1);
  assert_true(k >= 0 && q >= 0);
  long long flag[3] = {1, 0, 1};
  memcpy(f->col[k].integer, flag, sizeof flag);
  gw_field fd;
  double v[3];
  assert_int_equal(gw_field_resolve(f, "height", &fd), GW_OK);
  assert_int_equal(fd.kind, GW_FIELD_COORD);
  assert_int_equal(fd.index, 2);
  assert_int_equal(gw_field_values(f, &fd, NULL, v), GW_OK);
  assert_true(v[0] == 1.5 && v[2] == 3.5);
  assert_int_equal(gw_field_resolve(f, "id", &fd), GW_OK);
  assert_int_equal(gw_field_values(f, &fd, NULL, v), GW_OK);
  assert_true(fd.kind == GW_FIELD_ID && v[1] == 11);
  assert_int_equal(gw_field_resolve(f, "q6", &fd), GW_OK);
  assert_true(fd.kind == GW_FIELD_COLUMN && fd.index == q && fd.cats == GW_CATS_NONE);
  /* solid flags, as analyze order --xyz-out writes them, are named like categories */
  gw_categories cats = {0};
  assert_int_equal(gw_field_resolve(f, "solid", &fd), GW_OK);
  assert_int_equal(fd.cats, GW_CATS_YESNO);
  assert_int_equal(gw_field_values(f, &fd, &cats, v), GW_OK);
  assert_int_equal(cats.n, 2);
  assert_string_equal(cats.name[(int)v[0]], "yes");
  assert_string_equal(cats.name[(int)v[1]], "no");
  assert_int_equal(gw_field_values(f, &fd, NULL, v), GW_ERR_ARG); /* categories need a table */
  /* a missing field: one line with its name, the frame's fields and what computes it */
  assert_int_equal(gw_field_resolve(f, "q4", &fd), GW_ERR_RANGE);
  const char *msg = gw_error_message();
  assert_non_null(strstr(msg, "\"q4\""));
  assert_non_null(strstr(msg, "solid, q6"));
  assert_non_null(strstr(msg, "analyze order --xyz-out"));
  assert_null(strchr(msg, '\n'));
  gw_frame_free(f);
}

/* a strip drawn from frames in memory, no file behind it; a failure says which panel */
static void test_strip_from_memory(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_frame_resize(f, 2), GW_OK);
  f->box.lx = f->box.ly = 4;
  f->pos[0] = f->pos[1] = 1;
  f->pos[2] = 0.5;
  f->pos[3] = f->pos[4] = 2;
  f->pos[5] = 1.5;
  gw_strip s;
  gw_strip_init(&s);
  s.params.width = 40;
  s.params.height = 60;
  s.colorbar = 0;
  for (int k = 0; k < 2; k++) {
    gw_panel *p = gw_strip_add_panel(&s);
    p->frame = f;
  }
  snprintf(s.panel[1].field, sizeof s.panel[1].field, "x");
  gw_renderer *r;
  assert_int_equal(gw_renderer_alloc(GW_BACKEND_OSMESA, &r), GW_OK);
  gw_image img;
  assert_int_equal(gw_strip_render(r, &s, &img), GW_OK);
  assert_true(img.w > 2 * 40 && img.h >= 60);
  assert_true(s.panel[0].used_range[0] == 0.5 && s.panel[0].used_range[1] == 1.5);
  assert_true(s.panel[1].used_range[0] == 1 && s.panel[1].used_range[1] == 2);
  gw_image_free(&img);
  snprintf(s.panel[1].field, sizeof s.panel[1].field, "q6");
  assert_int_equal(gw_strip_render(r, &s, &img), GW_ERR_RANGE);
  assert_null(img.px);
  assert_int_equal(s.fail_part, GW_STRIP_FIELD);
  assert_int_equal(s.fail_panel, 1);
  s.params.width = 0;
  assert_int_equal(gw_strip_check(&s), GW_ERR_ARG);
  assert_int_equal(s.fail_part, GW_STRIP_SIZE);
  gw_renderer_free(r);
  gw_frame_free(f);
}

static void test_nice_ticks(void **state)
{
  (void)state;
  double t[8];
  int n = gw_nice_ticks(0.5, 12.3, 6, t);
  assert_true(n >= 3 && n <= 6);
  assert_near(t[0], 2.5, 1e-12);
  assert_near(t[1] - t[0], 2.5, 1e-12);
  assert_true(t[n - 1] <= 12.3);
  n = gw_nice_ticks(0.48, 0.575, 6, t);
  assert_true(n >= 3 && t[0] >= 0.48 && t[n - 1] <= 0.575);
}

static void test_label_box_is_not_blank(void **state)
{
  (void)state;
  gw_font *f;
  assert_int_equal(gw_font_open(NULL, &f), GW_OK);
  const float white[3] = {1, 1, 1}, black[3] = {0, 0, 0};
  gw_image img;
  assert_int_equal(gw_image_alloc(&img, 200, 60, white), GW_OK);
  int w, a, d;
  const char *text = "A = 0.3, \xcf\x86"; /* with a phi: UTF-8 goes through */
  assert_int_equal(gw_text_measure(f, 24, text, &w, &a, &d), GW_OK);
  assert_true(w > 60 && w < 200 && a > 15 && a < 30);
  assert_int_equal(gw_text_draw(&img, f, 24, 10, 40, text, black), GW_OK);
  int x0 = 1000, x1 = -1, y0 = 1000, y1 = -1, dark = 0;
  for (int y = 0; y < img.h; y++) {
    for (int x = 0; x < img.w; x++) {
      if (img.px[(y * img.w + x) * 4] < 128) {
        dark++;
        x0 = x < x0 ? x : x0;
        x1 = x > x1 ? x : x1;
        y0 = y < y0 ? y : y0;
        y1 = y > y1 ? y : y1;
      }
    }
  }
  /* ink inside the measured box, covering a real share of it */
  assert_true(dark > 100);
  assert_true(x0 >= 10 && x1 <= 10 + w && y0 >= 40 - a && y1 <= 40 + d);
  assert_true(x1 - x0 > w * 3 / 4);
  gw_image_free(&img);
  gw_font_free(f);
  assert_int_not_equal(gw_font_open("/nonexistent/font.ttf", &f), GW_OK);
}

static void test_png_round_trip(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200];
  snprintf(path, sizeof path, "%s/a.png", dir);
  gw_image img;
  const float grey[3] = {0.5f, 0.25f, 1.0f};
  assert_int_equal(gw_image_alloc(&img, 7, 5, grey), GW_OK);
  img.px[0] = 1;
  img.px[4 * 34 + 2] = 200;
  gw_png_text t[3] = {{"Software", "granwave test"}, {"frames", "3,5,8"}, {"range", "0.5 12.25"}};
  assert_int_equal(gw_png_write(path, &img, t, 3), GW_OK);
  const char *keys[4] = {"Software", "frames", "range", "absent"};
  char *vals[4];
  gw_image back;
  assert_int_equal(gw_png_read(path, &back, 4, keys, vals), GW_OK);
  assert_int_equal(back.w, 7);
  assert_int_equal(back.h, 5);
  assert_memory_equal(back.px, img.px, 7 * 5 * 4);
  for (int k = 0; k < 3; k++) {
    assert_string_equal(vals[k], t[k].value);
    free(vals[k]);
  }
  assert_null(vals[3]);
  gw_image_free(&back);
  gw_image_free(&img);
  remove(path);
  rmdir(dir);
  free(dir);
}

/* the writer's bands joined into one zlib stream decode (libpng) to the same pixels, for
 * 1 to 8 bands and band edges anywhere; a text key PNG cannot hold is refused */
static void test_png_bands_decode(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200];
  snprintf(path, sizeof path, "%s/b.png", dir);
  gw_image img;
  const float white[3] = {1, 1, 1};
  assert_int_equal(gw_image_alloc(&img, 301, 203, white), GW_OK);
  uint32_t h = 12345;
  for (int y = 0; y < img.h; y++) {
    for (int x = 0; x < img.w; x++) {
      uint8_t *p = img.px + 4 * ((size_t)y * img.w + x);
      h = h * 1103515245u + 12345u;
      if ((x / 37 + y / 23) % 3 == 0) { /* noise between flat areas, as in a render */
        p[0] = (uint8_t)(h >> 24);
        p[1] = (uint8_t)(h >> 16);
        p[2] = (uint8_t)(x + y);
      } else if ((x / 37 + y / 23) % 3 == 1) {
        p[0] = (uint8_t)(x * 3);
        p[1] = 40;
        p[2] = (uint8_t)y;
      }
    }
  }
  gw_png_text t[1] = {{"Software", "granwave test"}};
  for (int bands = 1; bands <= 9; bands += 2) {
    assert_int_equal(gw_png_write_bands(path, &img, t, 1, bands), GW_OK);
    gw_image back;
    const char *keys[1] = {"Software"};
    char *vals[1];
    assert_int_equal(gw_png_read(path, &back, 1, keys, vals), GW_OK);
    assert_int_equal(back.w, img.w);
    assert_int_equal(back.h, img.h);
    assert_memory_equal(back.px, img.px, (size_t)img.w * img.h * 4);
    assert_string_equal(vals[0], "granwave test");
    free(vals[0]);
    gw_image_free(&back);
  }
  gw_png_text bad[1] = {{"", "no key"}};
  assert_int_equal(gw_png_write(path, &img, bad, 1), GW_ERR_ARG);
  gw_image_free(&img);
  remove(path);
  rmdir(dir);
  free(dir);
}

static void test_scene_values(void **state)
{
  (void)state;
  gw_scene s;
  assert_int_equal(gw_scene_load(gw_test_data("render/strip.ini"), &s), GW_OK);
  assert_int_equal(s.strip.npanel, 3);
  assert_int_equal(s.strip.params.width, 120);
  assert_int_equal(s.strip.params.aa, 2);
  assert_string_equal(s.strip.panel[0].field, "class"); /* [scene] default reaches the panels */
  assert_int_equal(s.panel[0].sel.namp, 1);
  assert_near(s.panel[0].sel.amps[0], 0.3, 0);
  assert_string_equal(s.panel[0].sel.branch, "irreversible");
  assert_int_equal(s.panel[1].sel.shakes[0], 10);
  assert_int_equal(s.panel[2].sel.start, 2);
  assert_string_equal(s.panel[2].name, "panel last");
  assert_string_equal(s.strip.panel[2].label, "frame 2");
  assert_non_null(strstr(s.panel[0].input, "tests/data/render/classes.xyz")); /* beside the scene */
  gw_scene_free(&s);
}

/* write a scene into dir and check it fails at line with a message containing what;
 * load_fails says whether loading (rather than rendering) is where it fails */
static void bad_scene(gw_renderer *r, const char *dir, const char *text, long line,
                      const char *what)
{
  char path[4200], want[4300];
  snprintf(path, sizeof path, "%s/bad.ini", dir);
  gw_test_write(path, text, strlen(text));
  gw_scene s;
  gw_image img = {0};
  gw_status st = gw_scene_load(path, &s);
  if (st == GW_OK && (st = gw_scene_read(&s)) == GW_OK) {
    st = gw_scene_render(r, &s, &img);
  }
  gw_scene_free(&s); /* also after a failed load, which leaves it empty */
  assert_int_not_equal(st, GW_OK);
  assert_null(img.px); /* nothing drawn, so nothing to write */
  snprintf(want, sizeof want, "%s:%ld: ", path, line);
  const char *msg = gw_error_message();
  if (strncmp(msg, want, strlen(want)) || !strstr(msg, what)) {
    fail_msg("got \"%s\", wanted \"%s...%s...\"", msg, want, what);
  }
  remove(path);
}

static void test_bad_scenes(void **state)
{
  (void)state;
  gw_renderer *r;
  assert_int_equal(gw_renderer_alloc(GW_BACKEND_OSMESA, &r), GW_OK);
  char *dir = gw_test_tmpdir(), text[16384], xyz[4096], junk[4200];
  snprintf(xyz, sizeof xyz, "%s", gw_test_data("render/classes.xyz"));
  snprintf(junk, sizeof junk, "%s/junk.ttf", dir);
  gw_test_write(junk, "not a font\n", 11);
  const char *panel = "[panel]\nframe = 0\n";
  snprintf(text, sizeof text, "[scene]\ninput = %s\ncolour_map = viridis\n%s", xyz, panel);
  bad_scene(r, dir, text, 3, "unknown key \"colour_map\"");
  snprintf(text, sizeof text, "[scene]\ninput = /nonexistent/run.xyz\n%s", panel);
  bad_scene(r, dir, text, 2, "cannot open trajectory");
  snprintf(text, sizeof text,
           "[scene]\ninput = %s\n[panel]\nbranch = reversible\namplitude = 0.95\n", xyz);
  bad_scene(r, dir, text, 5, "no frame within 0.01 of A=0.95");
  snprintf(text, sizeof text, "[scene]\ninput = %s\ncolor = q_eight\n%s", xyz, panel);
  bad_scene(r, dir, text, 3, "unknown colour field \"q_eight\"");
  snprintf(text, sizeof text, "[scene]\ninput = %s\nfont = %s\n%s", xyz, junk, panel);
  bad_scene(r, dir, text, 3, "not a readable font");
  snprintf(text, sizeof text, "[scene]\ninput = %s\nwidth = 0\n%s", xyz, panel);
  bad_scene(r, dir, text, 3, "width = \"0\"");
  snprintf(text, sizeof text, "[scene]\ninput = %s\n\n[panel]\nframe = 0\nthis is not a key\n",
           xyz);
  bad_scene(r, dir, text, 6, "not a \"key = value\" line");
  snprintf(text, sizeof text, "[scene]\ninput = %s\n[panel]\nlabel = no frame\n", xyz);
  bad_scene(r, dir, text, 3, "exactly one of frame, shake or amplitude");
  snprintf(text, sizeof text, "[scene]\ninput = %s\naa = 9\n%s", xyz, panel);
  bad_scene(r, dir, text, 3, "aa = \"9\"");
  snprintf(text, sizeof text, "[scene]\ninput = %s\nreplicas = x\n%s", xyz, panel);
  bad_scene(r, dir, text, 3, "replicas = \"x\": expected two counts");
  snprintf(text, sizeof text, "[scene]\ninput = %s\nreplicas = 1.5 2\n%s", xyz, panel);
  bad_scene(r, dir, text, 3, "replicas = \"1.5 2\": expected two counts");
  snprintf(text, sizeof text, "[scene]\ninput = %s\n[view]\nside = 1\n%s", xyz, panel);
  bad_scene(r, dir, text, 3, "unknown section [view]");
  remove(junk);
  rmdir(dir);
  free(dir);
  gw_renderer_free(r);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_viridis_end_points),
      cmocka_unit_test(test_categories_are_stable_and_distinct),
      cmocka_unit_test(test_integer_classes_are_named),
      cmocka_unit_test(test_fields_resolve_once),
      cmocka_unit_test(test_strip_from_memory),
      cmocka_unit_test(test_nice_ticks),
      cmocka_unit_test(test_label_box_is_not_blank),
      cmocka_unit_test(test_png_round_trip),
      cmocka_unit_test(test_png_bands_decode),
      cmocka_unit_test(test_scene_values),
      cmocka_unit_test(test_bad_scenes),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
