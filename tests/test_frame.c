/* tests/test_frame.c -- frames, columns, metadata and box geometry. */
#include <math.h>

#include "gw_test.h"

static void test_resize_sets_default_ids(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  assert_non_null(f);
  assert_int_equal(gw_frame_resize(f, 5), GW_OK);
  assert_int_equal(f->n, 5);
  for (size_t i = 0; i < 5; i++) {
    assert_int_equal(f->id[i], (long long)i);
    assert_true(f->pos[3 * i] == 0.0);
  }
  assert_int_equal(gw_frame_resize(f, 100000), GW_OK);
  assert_true(f->cap >= 100000);
  assert_int_equal(f->id[99999], 99999);
  gw_frame_free(f);
  gw_frame_free(NULL);
}

static void test_columns(void **state)
{
  (void)state;
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, 3);
  int q = gw_frame_add_column(f, "q6", GW_COL_REAL, 1);
  int c = gw_frame_add_column(f, "class", GW_COL_STR, 1);
  int v = gw_frame_add_column(f, "vel", GW_COL_REAL, 3);
  assert_true(q == 0 && c == 1 && v == 2);
  assert_true(gw_frame_add_column(f, "q6", GW_COL_INT, 1) < 0);
  f->col[q].real[2] = 0.57452;
  strcpy(gw_column_str(&f->col[c], 1, 0), "fcc");
  f->col[v].real[3 * 2 + 1] = -1.25;
  /* growing keeps the data of every column */
  assert_int_equal(gw_frame_resize(f, 5000), GW_OK);
  assert_true(f->col[q].real[2] == 0.57452);
  assert_string_equal(gw_column_str(&f->col[c], 1, 0), "fcc");
  assert_true(f->col[v].real[7] == -1.25);
  assert_true(f->col[q].real[4999] == 0.0);
  assert_int_equal(gw_frame_find_column(f, "vel"), 2);
  gw_frame_remove_column(f, c);
  assert_int_equal(gw_frame_find_column(f, "class"), -1);
  assert_int_equal(gw_frame_find_column(f, "vel"), 1);
  assert_true(f->col[1].real[7] == -1.25);
  gw_frame_free(f);
}

static void test_copy_is_deep(void **state)
{
  (void)state;
  gw_frame *a = gw_frame_alloc(), *b = gw_frame_alloc();
  gw_frame_resize(a, 4);
  a->pos[5] = 3.5;
  a->box.lx = 10;
  a->meta.set = GW_META_SHAKE | GW_META_A;
  a->meta.shake = 120;
  a->meta.amplitude = 0.29;
  gw_meta_set(&a->meta, "note", "hello world");
  int k = gw_frame_add_column(a, "q6", GW_COL_REAL, 1);
  a->col[k].real[3] = 0.5;
  assert_int_equal(gw_frame_copy(b, a), GW_OK);
  a->pos[5] = -1;
  a->col[k].real[3] = -1;
  gw_meta_set(&a->meta, "note", "changed");
  assert_true(b->pos[5] == 3.5);
  assert_true(b->col[0].real[3] == 0.5);
  assert_string_equal(gw_meta_get(&b->meta, "note"), "hello world");
  assert_int_equal(b->meta.shake, 120);
  assert_true(b->box.lx == 10);
  /* copying again into a used frame reuses it cleanly */
  assert_int_equal(gw_frame_copy(b, a), GW_OK);
  assert_string_equal(gw_meta_get(&b->meta, "note"), "changed");
  assert_int_equal(b->meta.nextra, 1);
  gw_frame_free(a);
  gw_frame_free(b);
}

static void test_meta_pairs(void **state)
{
  (void)state;
  gw_meta m;
  memset(&m, 0, sizeof m);
  assert_null(gw_meta_get(&m, "x"));
  for (int i = 0; i < 40; i++) {
    char key[16], val[16];
    snprintf(key, sizeof key, "k%d", i);
    snprintf(val, sizeof val, "v%d", i);
    assert_int_equal(gw_meta_set(&m, key, val), GW_OK);
  }
  assert_int_equal(m.nextra, 40);
  assert_string_equal(gw_meta_get(&m, "k17"), "v17");
  gw_meta_set(&m, "k17", "again");
  assert_int_equal(m.nextra, 40);
  assert_string_equal(gw_meta_get(&m, "k17"), "again");
  char longkey[100];
  memset(longkey, 'a', 99);
  longkey[99] = '\0';
  assert_int_equal(gw_meta_set(&m, longkey, "v"), GW_ERR_ARG);
  gw_meta_clear(&m);
  assert_int_equal(m.nextra, 0);
  free(m.extra);
}

static void test_wrap_and_minimum_image(void **state)
{
  (void)state;
  gw_box box = {10.0, 8.660254, 40.0, {1, 1, 0}};
  double p[3] = {-0.5, 8.660254 + 1.0, 3.0};
  gw_box_wrap(&box, p);
  assert_true(fabs(p[0] - 9.5) < 1e-15);
  assert_true(fabs(p[1] - 1.0) < 1e-14);
  assert_true(p[2] == 3.0);
  double q[3] = {-1e-300, 10.0, 0};
  gw_box_wrap(&box, q);
  assert_true(q[0] >= 0 && q[0] < 10.0);
  assert_true(q[1] >= 0 && q[1] < box.ly);
  double a[3] = {0.2, 0.1, 1.0}, b[3] = {9.9, 8.5, 2.0}, d[3];
  double r2 = gw_box_delta(&box, a, b, d);
  assert_true(fabs(d[0] - (-0.3)) < 1e-12);
  assert_true(fabs(d[1] - (8.5 - 8.660254 - 0.1)) < 1e-12);
  assert_true(d[2] == 1.0);
  assert_true(fabs(r2 - (d[0] * d[0] + d[1] * d[1] + 1.0)) < 1e-15);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_resize_sets_default_ids),
      cmocka_unit_test(test_columns),
      cmocka_unit_test(test_copy_is_deep),
      cmocka_unit_test(test_meta_pairs),
      cmocka_unit_test(test_wrap_and_minimum_image),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
