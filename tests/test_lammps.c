/* tests/test_lammps.c -- the LAMMPS text dump reader against hand-checked dumps.
 *
 * The dumps live in tests/data/lammps/ (GW_TEST_DATA points at tests/data).  Every
 * expected position is computed here from the numbers written in the file:
 * (x - lo) / d for wrapped and unwrapped coordinates, s * (hi - lo) / d for scaled
 * ones, wrapped into [0, l) along the periodic axes, where d is the sphere diameter.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gw_test.h"

#define TOL 1e-12

static char g_path[4096];

/* path of a dump under tests/data/lammps */
static const char *data_path(const char *name)
{
  const char *dir = getenv("GW_TEST_DATA");
  snprintf(g_path, sizeof g_path, "%s/lammps/%s", dir && *dir ? dir : "data", name);
  return g_path;
}

static gw_reader *open_dump(const char *name, double diameter)
{
  gw_read_opts o = gw_read_opts_default();
  o.diameter = diameter;
  gw_reader *r = NULL;
  gw_status st = gw_reader_open(data_path(name), &o, &r);
  if (st != GW_OK) {
    print_error("open %s: %s\n", g_path, gw_error_message());
  }
  assert_int_equal(st, GW_OK);
  assert_non_null(r);
  assert_int_equal(gw_reader_format(r), GW_FORMAT_LAMMPS);
  return r;
}

/* wrap a length into [0, l) as the box promises */
static double wrap(double x, double l)
{
  double w = x - l * floor(x / l);
  return w >= l ? 0.0 : w;
}

static void check_pos(const gw_frame *f, size_t i, double x, double y, double z)
{
  assert_true(i < f->n);
  const double *p = f->pos + 3 * i;
  if (fabs(p[0] - x) > TOL || fabs(p[1] - y) > TOL || fabs(p[2] - z) > TOL) {
    print_error("sphere %zu: got (%.17g %.17g %.17g), expected (%.17g %.17g %.17g)\n", i, p[0],
                p[1], p[2], x, y, z);
  }
  assert_near(p[0], x, TOL);
  assert_near(p[1], y, TOL);
  assert_near(p[2], z, TOL);
}

static void check_box(const gw_frame *f, double lx, double ly, double lz, int px, int py, int pz)
{
  assert_near(f->box.lx, lx, TOL);
  assert_near(f->box.ly, ly, TOL);
  assert_near(f->box.lz, lz, TOL);
  assert_int_equal(f->box.pbc[0], px);
  assert_int_equal(f->box.pbc[1], py);
  assert_int_equal(f->box.pbc[2], pz);
}

static void check_timestep(const gw_frame *f, const char *ts)
{
  const char *v = gw_meta_get(&f->meta, "timestep");
  assert_non_null(v);
  assert_string_equal(v, ts);
}

static void check_ids(const gw_frame *f, const long long *ids, size_t n)
{
  assert_int_equal(f->n, n);
  for (size_t i = 0; i < n; i++) {
    assert_int_equal(f->id[i], ids[i]);
  }
}

static void expect_end(gw_reader *r, gw_frame *f)
{
  assert_int_equal(gw_reader_next(r, f), GW_END);
}

/* ------------------------------------------------ x y z, shuffled, radius column */

/* wrapped_xyz.dump: ITEM: ATOMS z id x type y radius c_ke[1]; lo = (-2, 1, 0.5),
 * hi = (8, 7, 20.5), boundary pp pp fm, radius 1 so d = 2. */
static const double W_LO[3] = {-2.0, 1.0, 0.5};
static const double W_LEN[3] = {10.0, 6.0, 20.0};

/* raw file values of frame 1 and 2, in the file's column order (z id x type y radius ke) */
static const double W_F1[5][7] = {{1.5, 3, -2.0, 1, 1.0, 1.0, 0.25},
                                  {2.5, 1, 0.5, 2, 2.5, 1.0, 0.5},
                                  {4.0, 7, 7.5, 1, 6.5, 1.0, 1.0},
                                  {0.5, 2, 8.0, 1, 3.0, 1.0, 2.0},
                                  {19.0, 5, 3.25, 2, 6.999, 1.0, 0.0}};
static const double W_F2[4][7] = {{2.0, 10, 0.0, 1, 4.0, 1.0, 0.125},
                                  {3.0, 11, -1.0, 2, 5.0, 1.0, -0.5},
                                  {6.5, 12, 1.0, 1, 2.0, 1.0, 3.0},
                                  {10.5, 13, 5.0, 3, 1.5, 1.0, 4.0}};

static void check_wrapped_frame(const gw_frame *f, const double (*raw)[7], size_t n, double d)
{
  assert_int_equal(f->n, n);
  check_box(f, W_LEN[0] / d, W_LEN[1] / d, W_LEN[2] / d, 1, 1, 0);
  int kt = gw_frame_find_column(f, "type");
  int kk = gw_frame_find_column(f, "c_ke_1_");
  assert_true(kt >= 0);
  assert_true(kk >= 0);
  assert_int_equal(f->ncol, 2); /* radius is the size, not a column; id and x y z are not columns */
  assert_int_equal(gw_frame_find_column(f, "radius"), -1);
  assert_int_equal(f->col[kt].type, GW_COL_INT);
  assert_int_equal(f->col[kk].type, GW_COL_REAL);
  for (size_t i = 0; i < n; i++) {
    double x = wrap(raw[i][2] - W_LO[0], W_LEN[0]) / d;
    double y = wrap(raw[i][4] - W_LO[1], W_LEN[1]) / d;
    double z = (raw[i][0] - W_LO[2]) / d;
    check_pos(f, i, x, y, z);
    assert_int_equal(f->id[i], (long long)raw[i][1]);
    assert_int_equal(f->col[kt].integer[i], (long long)raw[i][3]);
    assert_near(f->col[kk].real[i], raw[i][6], 0.0);
  }
}

static void test_wrapped_shuffled_radius(void **state)
{
  (void)state;
  gw_reader *r = open_dump("wrapped_xyz.dump", 0.0);
  gw_frame *f = gw_frame_alloc();
  assert_non_null(f);

  assert_int_equal(gw_reader_index(r), 0);
  assert_int_equal(gw_reader_next(r, f), GW_OK);
  assert_int_equal(gw_reader_index(r), 1);
  check_wrapped_frame(f, W_F1, 5, 2.0);
  check_timestep(f, "0");
  /* by hand, d = 2: sphere 0 at x = lo -> 0; sphere 3 at x = hi wraps to 0 */
  check_pos(f, 0, 0.0, 0.0, 0.5);
  check_pos(f, 1, 1.25, 0.75, 1.0);
  check_pos(f, 2, 4.75, 2.75, 1.75);
  check_pos(f, 3, 0.0, 1.0, 0.0);
  check_pos(f, 4, 2.625, 2.9995, 9.25);
  check_box(f, 5.0, 3.0, 10.0, 1, 1, 0);
  const long long ids1[] = {3, 1, 7, 2, 5};
  check_ids(f, ids1, 5);
  assert_string_equal(gw_meta_get(&f->meta, "lammps_diameter"), "2");

  assert_int_equal(gw_reader_next(r, f), GW_OK);
  check_wrapped_frame(f, W_F2, 4, 2.0);
  check_timestep(f, "100");
  check_pos(f, 0, 1.0, 1.5, 0.75);
  check_pos(f, 1, 0.5, 2.0, 1.25);
  check_pos(f, 2, 1.5, 0.5, 3.0);
  check_pos(f, 3, 3.5, 0.25, 5.0);
  const long long ids2[] = {10, 11, 12, 13};
  check_ids(f, ids2, 4);
  int kt = gw_frame_find_column(f, "type");
  assert_int_equal(f->col[kt].integer[3], 3);

  expect_end(r, f);
  assert_int_equal(gw_reader_index(r), 2);
  gw_frame_free(f);
  gw_reader_close(r);
}

/* the diameter option must agree with the radius column: the same diameter gives the same
 * frame, another one is an error naming both (it would put spheres below the base) */
static void test_diameter_option_against_radius(void **state)
{
  (void)state;
  gw_reader *r = open_dump("wrapped_xyz.dump", 2.0);
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_reader_next(r, f), GW_OK);
  check_wrapped_frame(f, W_F1, 5, 2.0);
  assert_string_equal(gw_meta_get(&f->meta, "lammps_diameter"), "2");
  gw_reader_close(r);

  r = open_dump("wrapped_xyz.dump", 4.0);
  assert_int_equal(gw_reader_next(r, f), GW_ERR_FORMAT);
  assert_non_null(strstr(gw_error_message(), "wrapped_xyz.dump:10: --diameter 4 contradicts the "
                                             "file's radius column (diameter 2)"));
  gw_reader_close(r);

  /* nor does the option hide a polydisperse radius column */
  r = open_dump("bad_polydisperse.dump", 0.5);
  assert_int_equal(gw_reader_next(r, f), GW_ERR_FORMAT);
  assert_non_null(strstr(gw_error_message(), "polydisperse"));
  gw_frame_free(f);
  gw_reader_close(r);
}

/* skipping parses the header (box, timestep) and no atoms */
static void test_skip(void **state)
{
  (void)state;
  gw_reader *r = open_dump("wrapped_xyz.dump", 0.0);
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_reader_skip(r, f), GW_OK);
  assert_int_equal(f->n, 0);
  check_timestep(f, "0");
  assert_int_equal(gw_reader_next(r, f), GW_OK);
  check_wrapped_frame(f, W_F2, 4, 2.0);
  check_timestep(f, "100");
  assert_int_equal(gw_reader_skip(r, f), GW_END);
  gw_frame_free(f);
  gw_reader_close(r);
}

/* ------------------------------------------------------ xs ys zs, diameter column */

static void test_scaled_diameter_column(void **state)
{
  (void)state;
  /* lo = (0, -1, 10), hi = (4, 2, 15), pp pp pp, diameter 0.5 */
  const double len[3] = {4.0, 3.0, 5.0}, d = 0.5;
  const double s1[4][3] = {{0.0, 0.0, 0.0}, {0.5, 0.5, 0.5}, {0.25, 0.75, 0.1}, {1.0, 0.999, 0.9}};
  const double s2[4][3] = {
      {0.125, 0.0, 0.2}, {0.625, 0.5, 0.4}, {0.375, 0.25, 0.6}, {0.875, 0.125, 0.8}};
  gw_reader *r = open_dump("scaled_xs.dump", 0.0);
  gw_frame *f = gw_frame_alloc();
  const long long ids[] = {1, 2, 3, 4};

  assert_int_equal(gw_reader_next(r, f), GW_OK);
  check_ids(f, ids, 4);
  check_box(f, 8.0, 6.0, 10.0, 1, 1, 1);
  check_timestep(f, "0");
  for (size_t i = 0; i < 4; i++) {
    check_pos(f, i, wrap(s1[i][0] * len[0], len[0]) / d, wrap(s1[i][1] * len[1], len[1]) / d,
              wrap(s1[i][2] * len[2], len[2]) / d);
  }
  check_pos(f, 1, 4.0, 3.0, 5.0);
  check_pos(f, 2, 2.0, 4.5, 1.0);
  check_pos(f, 3, 0.0, 5.994, 9.0); /* xs = 1 wraps to 0 */
  assert_int_equal(gw_frame_find_column(f, "diameter"), -1);
  int kt = gw_frame_find_column(f, "type");
  assert_true(kt >= 0);
  assert_int_equal(f->col[kt].integer[2], 2);
  assert_int_equal(f->ncol, 1);

  assert_int_equal(gw_reader_next(r, f), GW_OK);
  check_ids(f, ids, 4);
  check_timestep(f, "50");
  for (size_t i = 0; i < 4; i++) {
    check_pos(f, i, s2[i][0] * len[0] / d, s2[i][1] * len[1] / d, s2[i][2] * len[2] / d);
  }
  check_pos(f, 3, 7.0, 0.75, 8.0);
  expect_end(r, f);
  gw_frame_free(f);
  gw_reader_close(r);
}

/* ---------------------------------------------- xu yu zu, atoms outside the box */

static void test_unwrapped_outside_box(void **state)
{
  (void)state;
  /* lo = (1, 2, -1), hi = (11, 7, 9), pp pp fm, no size column: d = 1 */
  const double lo[3] = {1.0, 2.0, -1.0}, len[3] = {10.0, 5.0, 10.0};
  const double u1[5][3] = {
      {4.0, 3.0, 0.0}, {14.5, 3.0, 2.0}, {-1.5, -3.5, -2.0}, {31.25, 22.0, 25.0}, {11.0, 7.0, 9.0}};
  const double u2[5][3] = {
      {-9.0, -8.0, 0.5}, {0.5, 1.5, 1.0}, {21.0, 12.5, 1.5}, {1.0, 2.0, -1.0}, {10.999, 6.5, 3.0}};
  const long long ids[] = {1, 2, 3, 4, 5};
  gw_reader *r = open_dump("unwrapped_xu.dump", 0.0);
  gw_frame *f = gw_frame_alloc();

  assert_int_equal(gw_reader_next(r, f), GW_OK);
  check_ids(f, ids, 5);
  check_box(f, 10.0, 5.0, 10.0, 1, 1, 0);
  check_timestep(f, "1000");
  for (size_t i = 0; i < 5; i++) {
    check_pos(f, i, wrap(u1[i][0] - lo[0], len[0]), wrap(u1[i][1] - lo[1], len[1]),
              u1[i][2] - lo[2]);
  }
  /* by hand: x, y wrap into the box; z (not periodic) is only translated */
  check_pos(f, 0, 3.0, 1.0, 1.0);
  check_pos(f, 1, 3.5, 1.0, 3.0);
  check_pos(f, 2, 7.5, 4.5, -1.0);  /* below the base stays below */
  check_pos(f, 3, 0.25, 0.0, 26.0); /* far above the top stays there */
  check_pos(f, 4, 0.0, 0.0, 10.0);  /* exactly at hi in x and y wraps to 0 */
  assert_string_equal(gw_meta_get(&f->meta, "lammps_diameter"), "1");

  assert_int_equal(gw_reader_next(r, f), GW_OK);
  check_ids(f, ids, 5);
  check_timestep(f, "2000");
  for (size_t i = 0; i < 5; i++) {
    check_pos(f, i, wrap(u2[i][0] - lo[0], len[0]), wrap(u2[i][1] - lo[1], len[1]),
              u2[i][2] - lo[2]);
  }
  check_pos(f, 0, 0.0, 0.0, 1.5);
  check_pos(f, 1, 9.5, 4.5, 2.0);
  check_pos(f, 2, 0.0, 0.5, 2.5);
  check_pos(f, 3, 0.0, 0.0, 0.0);
  check_pos(f, 4, 9.999, 4.5, 4.0);
  for (size_t i = 0; i < f->n; i++) {
    assert_true(f->pos[3 * i] >= 0.0 && f->pos[3 * i] < f->box.lx);
    assert_true(f->pos[3 * i + 1] >= 0.0 && f->pos[3 * i + 1] < f->box.ly);
  }
  expect_end(r, f);
  gw_frame_free(f);
  gw_reader_close(r);
}

/* ------------------------------------------------- xsu ysu zsu, diameter option */

static void test_scaled_unwrapped(void **state)
{
  (void)state;
  /* lo = (-5, 0, 0), hi = (5, 8, 4), pp pp pp; columns xsu ysu zsu id */
  const double len[3] = {10.0, 8.0, 4.0};
  const double s1[4][3] = {{0.25, 0.5, 0.5}, {1.25, -0.5, 1.5}, {-0.75, 2.125, -0.25}, {0, 0, 0}};
  const double s2[4][3] = {
      {0.5, 0.25, 0.25}, {-0.5, 0.75, 0.75}, {2.0, -1.0, 2.0}, {0.125, 0.375, -1.5}};
  const long long ids[] = {1, 2, 3, 4};
  for (int pass = 0; pass < 2; pass++) {
    double d = pass == 0 ? 1.0 : 2.0;
    gw_reader *r = open_dump("scaled_unwrapped_xsu.dump", pass == 0 ? 0.0 : 2.0);
    gw_frame *f = gw_frame_alloc();
    assert_int_equal(gw_reader_next(r, f), GW_OK);
    check_ids(f, ids, 4);
    check_box(f, len[0] / d, len[1] / d, len[2] / d, 1, 1, 1);
    check_timestep(f, "5");
    assert_int_equal(f->ncol, 0);
    for (size_t i = 0; i < 4; i++) {
      check_pos(f, i, wrap(s1[i][0] * len[0], len[0]) / d, wrap(s1[i][1] * len[1], len[1]) / d,
                wrap(s1[i][2] * len[2], len[2]) / d);
    }
    if (pass == 1) {
      check_pos(f, 0, 1.25, 2.0, 1.0);
      check_pos(f, 1, 1.25, 2.0, 1.0);
      check_pos(f, 2, 1.25, 0.5, 1.5);
      check_pos(f, 3, 0.0, 0.0, 0.0);
    }
    assert_int_equal(gw_reader_next(r, f), GW_OK);
    check_timestep(f, "6");
    for (size_t i = 0; i < 4; i++) {
      check_pos(f, i, wrap(s2[i][0] * len[0], len[0]) / d, wrap(s2[i][1] * len[1], len[1]) / d,
                wrap(s2[i][2] * len[2], len[2]) / d);
    }
    if (pass == 0) {
      check_pos(f, 2, 0.0, 0.0, 0.0);
      check_pos(f, 3, 1.25, 3.0, 2.0); /* zsu = -1.5 wraps (z is pp here) */
    }
    expect_end(r, f);
    gw_frame_free(f);
    gw_reader_close(r);
  }
}

/* ------------------------------------------------------------------ triclinic */

static void test_triclinic_zero_tilt(void **state)
{
  (void)state;
  gw_reader *r = open_dump("triclinic_zero.dump", 0.0);
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_reader_next(r, f), GW_OK);
  const long long ids[] = {1, 2};
  check_ids(f, ids, 2);
  check_box(f, 10.0, 10.0, 10.0, 1, 1, 0);
  check_timestep(f, "7");
  check_pos(f, 0, 1.0, 2.0, 3.0);
  check_pos(f, 1, 4.0, 5.0, 6.0);
  expect_end(r, f);
  gw_frame_free(f);
  gw_reader_close(r);
}

/* ----------------------------------------------------------------- bad input */

/* skipping the frames read to the failure at message msg fails the same way, unless what
 * failed was an atom value, which a skipped frame does not read */
static void expect_skip_agrees(const char *name, int good_frames, const char *msg)
{
  char want[4400];
  snprintf(want, sizeof want, "%s", msg);
  gw_reader *r = open_dump(name, 0.0);
  gw_frame *f = gw_frame_alloc();
  gw_status st = GW_OK;
  for (int k = 0; k <= good_frames && st == GW_OK; k++) {
    st = gw_reader_skip(r, f);
  }
  /* the messages of atom values, and of a diameter taken from a size column */
  const char *values[] = {
      "polydisperse",     "needs an integer",
      "integer in range", "non-finite value in atom",
      "more values than", "bad or missing value in atom",
      "sphere diameters",
  };
  int in_values = 0;
  for (size_t k = 0; k < sizeof values / sizeof values[0]; k++) {
    in_values |= strstr(want, values[k]) != NULL;
  }
  if (st != GW_OK || !in_values) {
    if (st != GW_ERR_FORMAT || strcmp(gw_error_message(), want) != 0) {
      print_error("%s: skipping says %d \"%s\", reading \"%s\"\n", name, st, gw_error_message(),
                  want);
    }
    assert_int_equal(st, GW_ERR_FORMAT);
    assert_string_equal(gw_error_message(), want);
  }
  gw_frame_free(f);
  gw_reader_close(r);
}

/* open name, read frames until an error; it must be GW_ERR_FORMAT at file:line */
static void expect_format_error(const char *name, int good_frames, long line, const char *what)
{
  gw_reader *r = open_dump(name, 0.0);
  gw_frame *f = gw_frame_alloc();
  for (int k = 0; k < good_frames; k++) {
    assert_int_equal(gw_reader_next(r, f), GW_OK);
  }
  gw_error_clear();
  gw_status st = gw_reader_next(r, f);
  const char *msg = gw_error_message();
  char prefix[4200];
  snprintf(prefix, sizeof prefix, "%s:%ld: ", g_path, line);
  if (st != GW_ERR_FORMAT || strncmp(msg, prefix, strlen(prefix)) != 0 ||
      (what && !strstr(msg, what))) {
    print_error("%s: status %d, message \"%s\", expected prefix \"%s\" and \"%s\"\n", name, st, msg,
                prefix, what ? what : "");
  }
  assert_int_equal(st, GW_ERR_FORMAT);
  assert_true(strncmp(msg, prefix, strlen(prefix)) == 0);
  if (what) {
    assert_non_null(strstr(msg, what));
  }
  gw_frame_free(f);
  gw_reader_close(r);
  expect_skip_agrees(name, good_frames, msg);
}

static void test_bad_triclinic_tilt(void **state)
{
  (void)state;
  expect_format_error("triclinic_tilt.dump", 0, 7, "triclinic");
}

static void test_bad_truncated(void **state)
{
  (void)state;
  /* frame 2 says 3 atoms; the file ends after line 23 with 2 of them */
  expect_format_error("bad_truncated.dump", 1, 23, "truncated");
}

static void test_bad_polydisperse(void **state)
{
  (void)state;
  expect_format_error("bad_polydisperse.dump", 0, 12, "polydisperse");
}

static void test_bad_missing_coordinates(void **state)
{
  (void)state;
  expect_format_error("bad_missing_coords.dump", 0, 9, "coordinates");
}

static void test_bad_non_numeric(void **state)
{
  (void)state;
  expect_format_error("bad_nonnumeric.dump", 0, 11, "column 3");
}

static void test_bad_nan(void **state)
{
  (void)state;
  expect_format_error("bad_nan.dump", 1, 22, "non-finite");
}

static void test_bad_inf(void **state)
{
  (void)state;
  expect_format_error("bad_inf.dump", 0, 10, "non-finite");
}

static void test_bad_atoms_before_count(void **state)
{
  (void)state;
  expect_format_error("bad_atoms_before_count.dump", 0, 7, "NUMBER OF ATOMS");
}

static void test_bad_type_overflow(void **state)
{
  (void)state;
  /* was undefined behaviour: 1e30 converted to a long long */
  expect_format_error("bad_type_huge.dump", 0, 11, "integer in range, got \"1e30\"");
}

static void test_bad_type_fraction(void **state)
{
  (void)state;
  /* was read as type 1 */
  expect_format_error("bad_type_fraction.dump", 0, 10, "column 2 (type) needs an integer");
}

static void test_bad_id_overflow(void **state)
{
  (void)state;
  /* was clamped to 2^63 - 1 */
  expect_format_error("bad_id_overflow.dump", 0, 10, "column 1 (id) needs an integer");
}

static void test_bad_duplicate_columns(void **state)
{
  (void)state;
  /* "q q" gave the message "file:9: file:9: " and nothing else; "x ... x" was accepted */
  expect_format_error("bad_duplicate_column.dump", 0, 9, "names column q twice (columns 5 and 6)");
  expect_format_error("bad_duplicate_coord.dump", 0, 9, "names column x twice");
}

static void test_bad_long_column_names(void **state)
{
  (void)state;
  /* names cut to 63 characters that then collide: gw_frame_add_column's message, located once */
  char text[512], name[80];
  memset(name, 'c', 70);
  name[70] = '\0';
  int len = snprintf(text, sizeof text,
                     "ITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp fm\n0 4\n0 4\n0 9\n"
                     "ITEM: ATOMS x y z %s1 %s2\n1 1 1 1 1\n",
                     name, name);
  const char *dir = getenv("TMPDIR");
  char path[4200];
  snprintf(path, sizeof path, "%s/gw_test_longname.dump", dir && *dir ? dir : "/tmp");
  gw_test_write(path, text, (size_t)len);
  gw_reader *r = NULL;
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_reader_open(path, NULL, &r), GW_OK);
  assert_int_equal(gw_reader_next(r, f), GW_ERR_FORMAT);
  char want[4300];
  snprintf(want, sizeof want, "%s:7: column '%.63s' appears twice", path, name);
  assert_string_equal(gw_error_message(), want);
  gw_reader_close(r);
  /* a skipped frame allocates no columns, and still finds the collision */
  assert_int_equal(gw_reader_open(path, NULL, &r), GW_OK);
  assert_int_equal(gw_reader_skip(r, f), GW_ERR_FORMAT);
  assert_string_equal(gw_error_message(), want);
  gw_reader_close(r);
  gw_frame_free(f);
  remove(path);
}

static void test_bad_control_bytes_escaped(void **state)
{
  (void)state;
  /* an ESC, BEL, CR or form feed of the file reaches the terminal only escaped */
  expect_format_error("bad_control_bytes.dump", 0, 9,
                      "unknown dump section \"ITEM: \\x1b[2J\\x1b]0;pwned\\a\\r\\fx\"");
  const char *msg = gw_error_message();
  for (const char *p = msg; *p; p++) {
    assert_true((unsigned char)*p >= 0x20 && *p != 0x7f);
  }
}

static void test_bad_box_in_diameters(void **state)
{
  (void)state;
  /* were read as a box of inf diameters with NaN positions */
  expect_format_error("bad_box_overflow.dump", 0, 10, "not a finite number of sphere diameters");
  expect_format_error("bad_tiny_diameter.dump", 0, 10, "not a finite number of sphere diameters");
}

static void test_missing_file(void **state)
{
  (void)state;
  static int dummy;
  gw_reader *r = (gw_reader *)(void *)&dummy; /* must be reset to NULL */
  gw_status st = gw_reader_open(data_path("no_such_file.dump"), NULL, &r);
  assert_int_equal(st, GW_ERR_IO);
  assert_null(r);
  assert_non_null(strstr(gw_error_message(), "no_such_file.dump"));
}

/* ------------------------------------------------------ the [0, lx) promise */

/* x = 6.999999999999999 (the double just below hi = 7) divided by d = 2.5 rounds to
 * exactly 7 / 2.5 = lx: the wrapped position must still be < lx (gw_core.h: x in [0, lx)). */
static void test_wrap_edge_after_scaling(void **state)
{
  (void)state;
  gw_reader *r = open_dump("edge_wrap.dump", 2.5);
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_reader_next(r, f), GW_OK);
  assert_int_equal(f->n, 2);
  assert_near(f->box.lx, 2.8, TOL);
  assert_near(f->box.ly, 2.8, TOL);
  /* the position is the image of x = 7 - 1e-15, i.e. the sphere sits on the periodic edge */
  double dx = fmin(fabs(f->pos[0] - 0.0), fabs(f->pos[0] - f->box.lx));
  assert_near(dx, 0.0, TOL);
  /* regression: wrapping before dividing by d let x / d round up onto lx */
  if (!(f->pos[0] >= 0.0 && f->pos[0] < f->box.lx) ||
      !(f->pos[4] >= 0.0 && f->pos[4] < f->box.ly)) {
    print_error("pos x = %.17g, lx = %.17g; pos y = %.17g, ly = %.17g\n", f->pos[0], f->box.lx,
                f->pos[4], f->box.ly);
  }
  assert_true(f->pos[0] >= 0.0 && f->pos[0] < f->box.lx);
  assert_true(f->pos[4] >= 0.0 && f->pos[4] < f->box.ly);
  gw_frame_free(f);
  gw_reader_close(r);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_wrapped_shuffled_radius),
      cmocka_unit_test(test_diameter_option_against_radius),
      cmocka_unit_test(test_skip),
      cmocka_unit_test(test_scaled_diameter_column),
      cmocka_unit_test(test_unwrapped_outside_box),
      cmocka_unit_test(test_scaled_unwrapped),
      cmocka_unit_test(test_triclinic_zero_tilt),
      cmocka_unit_test(test_bad_triclinic_tilt),
      cmocka_unit_test(test_bad_truncated),
      cmocka_unit_test(test_bad_polydisperse),
      cmocka_unit_test(test_bad_missing_coordinates),
      cmocka_unit_test(test_bad_non_numeric),
      cmocka_unit_test(test_bad_nan),
      cmocka_unit_test(test_bad_inf),
      cmocka_unit_test(test_bad_atoms_before_count),
      cmocka_unit_test(test_bad_type_overflow),
      cmocka_unit_test(test_bad_type_fraction),
      cmocka_unit_test(test_bad_id_overflow),
      cmocka_unit_test(test_bad_duplicate_columns),
      cmocka_unit_test(test_bad_long_column_names),
      cmocka_unit_test(test_bad_control_bytes_escaped),
      cmocka_unit_test(test_bad_box_in_diameters),
      cmocka_unit_test(test_missing_file),
      cmocka_unit_test(test_wrap_edge_after_scaling),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
