/* tests/test_select.c -- frame selection: parsing ranges and lists, resolving them
 * against an extended XYZ trajectory written into a temporary directory. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L /* mkdtemp */
#endif

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gw_core.h"

/* ------------------------------------------------------------ the trajectory */

/* Frames of traj.xyz: index, shake, A, branch, ramp ("-" = key absent). */
typedef struct tag {
  const char *shake, *a, *branch, *ramp;
} tag;

static const tag FRAMES[] = {
    {"0", "-", "-", "-"},                      /* 0: the start, no amplitude */
    {"100", "0.1", "irreversible", "up"},      /* 1 */
    {"200", "0.2", "irreversible", "up"},      /* 2 */
    {"300", "0.29", "irreversible", "up"},     /* 3 */
    {"400", "0.4", "irreversible", "up"},      /* 4 */
    {"500", "0.29", "irreversible", "down"},   /* 5 */
    {"600", "0.2", "irreversible", "down"},    /* 6 */
    {"700", "0.29", "reversible", "up"},       /* 7 */
    {"800", "0.3", "reversible", "down"},      /* 8 */
    {"800", "0.5", "reversible", "down"},      /* 9: the same shake twice */
    {"-", "-", "-", "-"},                      /* 10: no metadata at all */
    {"1200", "0.2900004", "reversible", "up"}, /* 11: just above frame 7's A */
};
#define NFRAMES ((long)(sizeof FRAMES / sizeof FRAMES[0]))
#define NLONG 100 /* frames of long.xyz: more than the scanner's first allocation */

static char g_dir[4096];
static char g_traj[4200];
static char g_long[4200];

static void write_frame(FILE *fp, long k, const tag *t)
{
  fprintf(fp, "3\nLattice=\"10 0 0 0 8.660254 0 0 0 40\" Properties=species:S:1:pos:R:3:id:I:1 "
              "pbc=\"T T F\"");
  if (t && strcmp(t->shake, "-"))
    fprintf(fp, " shake=%s", t->shake);
  if (t && strcmp(t->a, "-"))
    fprintf(fp, " A=%s", t->a);
  if (t && strcmp(t->branch, "-"))
    fprintf(fp, " branch=%s", t->branch);
  if (t && strcmp(t->ramp, "-"))
    fprintf(fp, " ramp=%s", t->ramp);
  fprintf(fp, " frame=%ld\n", k);
  for (int i = 0; i < 3; i++) {
    fprintf(fp, "X %g %g %g %d\n", 1.0 + i, 2.0 + 0.5 * i, 0.5 + 0.01 * (double)k, i);
  }
}

static int setup(void **state)
{
  (void)state;
  const char *tmp = getenv("TMPDIR");
  snprintf(g_dir, sizeof g_dir, "%s/gw_test_select_XXXXXX", tmp && *tmp ? tmp : "/tmp");
  if (!mkdtemp(g_dir)) {
    return -1;
  }
  snprintf(g_traj, sizeof g_traj, "%s/traj.xyz", g_dir);
  snprintf(g_long, sizeof g_long, "%s/long.xyz", g_dir);
  FILE *fp = fopen(g_traj, "w");
  if (!fp) {
    return -1;
  }
  for (long k = 0; k < NFRAMES; k++) {
    write_frame(fp, k, &FRAMES[k]);
  }
  fclose(fp);
  fp = fopen(g_long, "w");
  if (!fp) {
    return -1;
  }
  for (long k = 0; k < NLONG; k++) {
    char shake[32], a[32];
    snprintf(shake, sizeof shake, "%ld", 10 * k);
    snprintf(a, sizeof a, "%g", 0.01 * (double)k);
    tag t = {shake, a, "irreversible", "up"};
    write_frame(fp, k, &t);
  }
  fclose(fp);
  return 0;
}

static int teardown(void **state)
{
  (void)state;
  remove(g_traj);
  remove(g_long);
  rmdir(g_dir);
  return 0;
}

/* ------------------------------------------------------------ helpers */

/* resolve s against path and compare with the expected indices */
static void expect_frames(const gw_select *s, const char *path, const long *want, long nwant)
{
  long *idx = NULL, n = -1;
  gw_status st = gw_select_resolve(s, path, NULL, &idx, &n);
  if (st != GW_OK) {
    print_error("resolve failed: %s\n", gw_error_message());
  }
  assert_int_equal(st, GW_OK);
  if (n != nwant) {
    print_error("got %ld frames:", n);
    for (long k = 0; k < n; k++) {
      print_error(" %ld", idx[k]);
    }
    print_error("\n");
  }
  assert_int_equal(n, nwant);
  for (long k = 0; k < n; k++) {
    assert_int_equal(idx[k], want[k]);
  }
  free(idx);
}

/* resolve must fail with GW_ERR_RANGE; the message contains every non-NULL needle */
static void expect_range_error(const gw_select *s, const char *path, const char *needle,
                               const char *needle2)
{
  long *idx = (long *)(void *)&idx, n = -1;
  gw_error_clear();
  gw_status st = gw_select_resolve(s, path, NULL, &idx, &n);
  const char *msg = gw_error_message();
  if (st != GW_ERR_RANGE || (needle && !strstr(msg, needle)) ||
      (needle2 && !strstr(msg, needle2))) {
    print_error("status %d, message \"%s\"\n", st, msg);
  }
  assert_int_equal(st, GW_ERR_RANGE);
  assert_null(idx);
  assert_int_equal(n, 0);
  assert_non_null(strstr(msg, path)); /* the message names the file */
  if (needle) {
    assert_non_null(strstr(msg, needle));
  }
  if (needle2) {
    assert_non_null(strstr(msg, needle2));
  }
}

/* ------------------------------------------------------------ parsing */

static void range_is(const char *text, long start, long stop, long step)
{
  gw_select s;
  gw_select_init(&s);
  gw_status st = gw_select_parse_range(&s, text);
  if (st != GW_OK) {
    print_error("\"%s\": %s\n", text, gw_error_message());
  }
  assert_int_equal(st, GW_OK);
  assert_int_equal(s.by_index, 1);
  assert_int_equal(s.start, start);
  assert_int_equal(s.stop, stop);
  assert_int_equal(s.step, step);
  assert_false(gw_select_is_all(&s));
  gw_select_free(&s);
}

static void range_bad(const char *text)
{
  gw_select s;
  gw_select_init(&s);
  gw_error_clear();
  gw_status st = gw_select_parse_range(&s, text);
  if (st != GW_ERR_ARG) {
    print_error("\"%s\" was accepted\n", text);
  }
  assert_int_equal(st, GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), text));
  /* a refused range leaves the selection untouched */
  assert_int_equal(s.by_index, 0);
  assert_int_equal(s.start, 0);
  assert_int_equal(s.stop, -1);
  assert_int_equal(s.step, 1);
  assert_true(gw_select_is_all(&s));
  gw_select_free(&s);
}

static void test_parse_range(void **state)
{
  (void)state;
  gw_select s;
  gw_select_init(&s);
  assert_true(gw_select_is_all(&s));
  assert_int_equal(s.stop, -1);
  assert_int_equal(s.step, 1);
  assert_true(s.tol == 1e-6);
  gw_select_free(&s);

  range_is("3", 3, 4, 1);
  range_is("0", 0, 1, 1);
  range_is("2:10", 2, 10, 1);
  range_is("0:10:3", 0, 10, 3);
  range_is("5:", 5, -1, 1);
  range_is(":4", 0, 4, 1);
  range_is("7::2", 7, -1, 2);

  range_bad("a:b");
  range_bad("5:2");
  range_bad("5:5");
  range_bad("0:10:0");
  range_bad("");
  range_bad("-1");
  range_bad("1.5");
  range_bad("3:x");
  range_bad("1:2:3:4");
  range_bad("0:10:");
  range_bad("0:10:-2");
  range_bad("99999999999999999999999");
}

static void test_parse_shakes(void **state)
{
  (void)state;
  gw_select s;
  gw_select_init(&s);
  assert_int_equal(gw_select_parse_shakes(&s, "300"), GW_OK);
  assert_int_equal(s.nshake, 1);
  assert_int_equal(s.shakes[0], 300);
  assert_int_equal(gw_select_parse_shakes(&s, "100,200,1000000000000"), GW_OK);
  assert_int_equal(s.nshake, 3);
  assert_int_equal(s.shakes[0], 100);
  assert_int_equal(s.shakes[1], 200);
  assert_int_equal(s.shakes[2], 1000000000000LL);
  assert_false(gw_select_is_all(&s));

  const char *bad[] = {"", ",", "1,x", "a", "1.5", "100,,b", "1e3"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    gw_error_clear();
    gw_status st = gw_select_parse_shakes(&s, bad[k]);
    if (st != GW_ERR_ARG) {
      print_error("shakes \"%s\" accepted\n", bad[k]);
    }
    assert_int_equal(st, GW_ERR_ARG);
    assert_true(strlen(gw_error_message()) > 0);
    /* regression: a refused list once left nshake counting a freed list */
    if (!(s.nshake == 0 || s.shakes != NULL)) {
      print_error("after a refused \"%s\": nshake = %d, shakes = NULL\n", bad[k], s.nshake);
    }
    assert_true(s.nshake == 0 || s.shakes != NULL);
  }
  gw_select_free(&s);
  assert_null(s.shakes);
  assert_int_equal(s.nshake, 0);
}

static void test_parse_amps(void **state)
{
  (void)state;
  gw_select s;
  gw_select_init(&s);
  assert_int_equal(gw_select_parse_amps(&s, "0.29"), GW_OK);
  assert_int_equal(s.namp, 1);
  assert_true(s.amps[0] == 0.29);
  assert_int_equal(gw_select_parse_amps(&s, "0.1,0.25,1e-3"), GW_OK);
  assert_int_equal(s.namp, 3);
  assert_true(s.amps[0] == 0.1);
  assert_true(s.amps[1] == 0.25);
  assert_true(s.amps[2] == 1e-3);
  assert_false(gw_select_is_all(&s));

  const char *bad[] = {"", ",", "x", "0.1,abc", "nan", "inf", "1e400", "0.2.3"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    gw_status st = gw_select_parse_amps(&s, bad[k]);
    if (st != GW_ERR_ARG) {
      print_error("amplitudes \"%s\" accepted\n", bad[k]);
    }
    assert_int_equal(st, GW_ERR_ARG);
    /* regression: likewise for namp */
    assert_true(s.namp == 0 || s.amps != NULL);
  }
  gw_select_free(&s);
}

/* ------------------------------------------------------------ resolving */

static void test_resolve_all(void **state)
{
  (void)state;
  gw_select s;
  gw_select_init(&s);
  long all[NFRAMES];
  for (long k = 0; k < NFRAMES; k++) {
    all[k] = k;
  }
  expect_frames(&s, g_traj, all, NFRAMES);
  gw_select_free(&s);
}

static void test_resolve_index(void **state)
{
  (void)state;
  const struct {
    const char *range;
    long n;
    long want[12];
  } cases[] = {
      {"3", 1, {3}},
      {"2:10", 8, {2, 3, 4, 5, 6, 7, 8, 9}},
      {"0:10:3", 4, {0, 3, 6, 9}},
      {"5:", 7, {5, 6, 7, 8, 9, 10, 11}},
      {":3", 3, {0, 1, 2}},
      {"10:100", 2, {10, 11}}, /* stop past the end is clipped */
      {"11", 1, {11}},
      {"1::5", 3, {1, 6, 11}},
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    gw_select s;
    gw_select_init(&s);
    assert_int_equal(gw_select_parse_range(&s, cases[c].range), GW_OK);
    expect_frames(&s, g_traj, cases[c].want, cases[c].n);
    gw_select_free(&s);
  }
  gw_select s;
  gw_select_init(&s);
  assert_int_equal(gw_select_parse_range(&s, "12"), GW_OK); /* the file has 0..11 */
  expect_range_error(&s, g_traj, "12", NULL);
  assert_int_equal(gw_select_parse_range(&s, "40:50"), GW_OK);
  expect_range_error(&s, g_traj, NULL, NULL);
  gw_select_free(&s);

  /* a long file: more frames than the scanner's first allocation */
  gw_select_init(&s);
  assert_int_equal(gw_select_parse_range(&s, "60::13"), GW_OK);
  const long want[] = {60, 73, 86, 99};
  expect_frames(&s, g_long, want, 4);
  assert_int_equal(gw_select_parse_range(&s, "99"), GW_OK);
  const long last[] = {99};
  expect_frames(&s, g_long, last, 1);
  gw_select_free(&s);
}

static void test_resolve_shakes(void **state)
{
  (void)state;
  gw_select s;
  gw_select_init(&s);
  assert_int_equal(gw_select_parse_shakes(&s, "300"), GW_OK);
  const long w1[] = {3};
  expect_frames(&s, g_traj, w1, 1);
  assert_int_equal(gw_select_parse_shakes(&s, "800"), GW_OK);
  const long w2[] = {8, 9}; /* every frame with that shake */
  expect_frames(&s, g_traj, w2, 2);
  assert_int_equal(gw_select_parse_shakes(&s, "1200,0,500,0"), GW_OK);
  const long w3[] = {0, 5, 11};
  expect_frames(&s, g_traj, w3, 3);
  assert_int_equal(gw_select_parse_shakes(&s, "999"), GW_OK);
  expect_range_error(&s, g_traj, "shake=999", NULL);
  assert_int_equal(gw_select_parse_shakes(&s, "100,150"), GW_OK);
  expect_range_error(&s, g_traj, "shake=150", NULL);
  gw_select_free(&s);

  gw_select_init(&s);
  assert_int_equal(gw_select_parse_shakes(&s, "0,990,500"), GW_OK);
  const long w4[] = {0, 50, 99};
  expect_frames(&s, g_long, w4, 3);
  gw_select_free(&s);
}

static void amp_case(const char *amps, const char *branch, const char *ramp, double tol,
                     const long *want, long n)
{
  gw_select s;
  gw_select_init(&s);
  assert_int_equal(gw_select_parse_amps(&s, amps), GW_OK);
  snprintf(s.branch, sizeof s.branch, "%s", branch);
  snprintf(s.ramp, sizeof s.ramp, "%s", ramp);
  if (tol > 0) {
    s.tol = tol;
  }
  expect_frames(&s, g_traj, want, n);
  gw_select_free(&s);
}

static void test_resolve_amplitude(void **state)
{
  (void)state;
  const long f3[] = {3}, f5[] = {5}, f7[] = {7}, f4[] = {4}, f6[] = {6}, f11[] = {11}, f8[] = {8},
             f9[] = {9}, f134[] = {1, 3, 4};
  amp_case("0.29", "irreversible", "up", 0, f3, 1);
  amp_case("0.29", "irreversible", "down", 0, f5, 1);
  amp_case("0.29", "reversible", "up", 0, f7, 1);
  amp_case("0.4", "", "", 0, f4, 1); /* any branch, any ramp */
  amp_case("0.2", "irreversible", "down", 0, f6, 1);
  amp_case("0.2900003", "reversible", "up", 0, f11, 1); /* 1e-7 from 11, 3e-7 from 7 */
  amp_case("0.2900001", "reversible", "up", 0, f7, 1);  /* 1e-7 from 7, 3e-7 from 11 */
  amp_case("0.3", "reversible", "", 0, f8, 1);
  amp_case("0.5", "", "down", 0, f9, 1);
  amp_case("0.2905", "irreversible", "up", 1e-3, f3, 1); /* within a wider tolerance */
  amp_case("0.33", "irreversible", "up", 0.05, f3, 1);   /* 0.29 is nearer than 0.4 */
  amp_case("0.29,0.29", "irreversible", "up", 0, f3, 1); /* asked twice, listed once */
  /* two amplitudes on two ramps need two selections; one list on one ramp: */
  amp_case("0.1,0.4,0.29", "irreversible", "up", 0, f134, 3);
}

/* the A named after "nearest: A=" in the last error message */
static double nearest_a(void)
{
  const char *m = strstr(gw_error_message(), "nearest: A=");
  assert_non_null(m);
  char *end;
  double a = strtod(m + strlen("nearest: A="), &end);
  assert_true(end != m + strlen("nearest: A="));
  return a;
}

static void test_resolve_amplitude_errors(void **state)
{
  (void)state;
  gw_select s;
  gw_select_init(&s);
  /* default tolerance 1e-6: 0.2905 is 5e-4 from the nearest, A=0.29 (frame 3) */
  assert_int_equal(gw_select_parse_amps(&s, "0.2905"), GW_OK);
  strcpy(s.branch, "irreversible");
  strcpy(s.ramp, "up");
  expect_range_error(&s, g_traj, "nearest", "irreversible");
  /* the message names the nearest A as a number that reads back as 0.29 */
  assert_true(nearest_a() == 0.29);
  /* far from everything on reversible/down: the nearest there is 0.5 */
  assert_int_equal(gw_select_parse_amps(&s, "0.9"), GW_OK);
  strcpy(s.branch, "reversible");
  strcpy(s.ramp, "down");
  expect_range_error(&s, g_traj, "nearest: A=", "reversible");
  assert_true(nearest_a() == 0.5);
  /* one good and one bad amplitude: the whole selection fails */
  assert_int_equal(gw_select_parse_amps(&s, "0.3,0.31"), GW_OK);
  expect_range_error(&s, g_traj, "A=0.31", NULL);
  assert_true(nearest_a() == 0.3);
  /* a branch that no frame has */
  assert_int_equal(gw_select_parse_amps(&s, "0.29"), GW_OK);
  strcpy(s.branch, "sideways");
  s.ramp[0] = '\0';
  expect_range_error(&s, g_traj, "sideways", NULL);
  gw_select_free(&s);
}

static void test_resolve_union(void **state)
{
  (void)state;
  gw_select s;
  gw_select_init(&s);
  /* index 0:2 -> {0, 1}; shakes 800, 300 -> {8, 9, 3}; A = 0.29 down -> {5} */
  assert_int_equal(gw_select_parse_range(&s, "0:2"), GW_OK);
  assert_int_equal(gw_select_parse_shakes(&s, "800,300"), GW_OK);
  assert_int_equal(gw_select_parse_amps(&s, "0.29"), GW_OK);
  strcpy(s.branch, "irreversible");
  strcpy(s.ramp, "down");
  const long w1[] = {0, 1, 3, 5, 8, 9};
  expect_frames(&s, g_traj, w1, 6);
  gw_select_free(&s);

  /* overlapping criteria: every frame once, in order */
  gw_select_init(&s);
  assert_int_equal(gw_select_parse_range(&s, "2:6"), GW_OK);
  assert_int_equal(gw_select_parse_shakes(&s, "1200,300,400"), GW_OK);
  assert_int_equal(gw_select_parse_amps(&s, "0.4,0.29,0.2"), GW_OK);
  strcpy(s.branch, "irreversible");
  strcpy(s.ramp, "up");
  const long w2[] = {2, 3, 4, 5, 11};
  expect_frames(&s, g_traj, w2, 5);
  gw_select_free(&s);

  /* on the long file: a stepped range, shakes and amplitudes interleaved */
  gw_select_init(&s);
  assert_int_equal(gw_select_parse_range(&s, "90::4"), GW_OK);
  assert_int_equal(gw_select_parse_shakes(&s, "920,10"), GW_OK);
  assert_int_equal(gw_select_parse_amps(&s, "0.95,0.5"), GW_OK);
  const long w3[] = {1, 50, 90, 92, 94, 95, 98};
  expect_frames(&s, g_long, w3, 7);
  gw_select_free(&s);
}

static void test_resolve_lammps_and_missing(void **state)
{
  (void)state;
  gw_select s;
  gw_select_init(&s);
  char path[4200];
  const char *dir = getenv("GW_TEST_DATA");
  snprintf(path, sizeof path, "%s/lammps/wrapped_xyz.dump", dir && *dir ? dir : "data");
  assert_int_equal(gw_select_parse_range(&s, "1:"), GW_OK);
  const long w[] = {1};
  expect_frames(&s, path, w, 1);
  /* LAMMPS frames carry no shake: asking for one is a range error */
  assert_int_equal(gw_select_parse_shakes(&s, "100"), GW_OK);
  expect_range_error(&s, path, "shake=100", NULL);
  gw_select_free(&s);

  gw_select_init(&s);
  char missing[4300];
  snprintf(missing, sizeof missing, "%s/no_such.xyz", g_dir);
  long *idx = NULL, n = 0;
  assert_int_equal(gw_select_resolve(&s, missing, NULL, &idx, &n), GW_ERR_IO);
  assert_null(idx);
  assert_non_null(strstr(gw_error_message(), "no_such.xyz"));
  gw_select_free(&s);
}

/* several selections resolved in one pass give what each gives alone; a failing one is
 * named by its position and leaves no list allocated */
static void test_resolve_many(void **state)
{
  (void)state;
  gw_select a, b, c;
  gw_select_init(&a);
  gw_select_init(&b);
  gw_select_init(&c);
  assert_int_equal(gw_select_parse_range(&a, "1:4"), GW_OK);
  assert_int_equal(gw_select_parse_shakes(&b, "20,50"), GW_OK);
  assert_int_equal(gw_select_parse_amps(&c, "0.03"), GW_OK);
  const gw_select *sel[3] = {&a, &b, &c};
  long *idx[3], n[3];
  int bad = 7;
  assert_int_equal(gw_select_resolve_many(sel, 3, g_long, NULL, idx, n, &bad), GW_OK);
  assert_int_equal(bad, -1);
  for (int k = 0; k < 3; k++) {
    long *one = NULL, m = -1;
    assert_int_equal(gw_select_resolve(sel[k], g_long, NULL, &one, &m), GW_OK);
    assert_int_equal(n[k], m);
    assert_true(m > 0);
    assert_memory_equal(idx[k], one, (size_t)m * sizeof *one);
    free(one);
    free(idx[k]);
  }
  assert_int_equal(n[0], 3);
  assert_int_equal(n[1], 2);
  gw_select far;
  gw_select_init(&far);
  assert_int_equal(gw_select_parse_amps(&far, "7"), GW_OK); /* no frame within tol */
  const gw_select *sel2[2] = {&a, &far};
  assert_int_equal(gw_select_resolve_many(sel2, 2, g_long, NULL, idx, n, &bad), GW_ERR_RANGE);
  assert_int_equal(bad, 1);
  assert_null(idx[0]);
  assert_null(idx[1]);
  gw_select_free(&a);
  gw_select_free(&b);
  gw_select_free(&c);
  gw_select_free(&far);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_parse_range),       cmocka_unit_test(test_parse_shakes),
      cmocka_unit_test(test_parse_amps),        cmocka_unit_test(test_resolve_all),
      cmocka_unit_test(test_resolve_index),     cmocka_unit_test(test_resolve_shakes),
      cmocka_unit_test(test_resolve_amplitude), cmocka_unit_test(test_resolve_amplitude_errors),
      cmocka_unit_test(test_resolve_union),     cmocka_unit_test(test_resolve_lammps_and_missing),
      cmocka_unit_test(test_resolve_many),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
