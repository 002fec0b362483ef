/* tests/test_table.c -- CSV tables written and read back, and PNG figures through PLplot. */
#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gw_analyze.h"
#include "gw_test.h"

/* numbers round-trip exactly, text with commas and quotes survives, NaN is an empty cell */
static void test_csv_round_trip(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200];
  snprintf(path, sizeof path, "%s/t.csv", dir);
  FILE *fp = fopen(path, "w");
  static const char *const head[] = {"x", "label", "y"};
  gw_csv_header(fp, 3, head);
  const double xs[] = {0.1, 1.0 / 3.0, -2.5e-300, 12345678.9};
  for (int i = 0; i < 4; i++) {
    gw_csv_num(fp, xs[i], 1);
    gw_csv_str(fp, i == 1 ? "a,\"b\"" : "plain", 0);
    gw_csv_num(fp, i == 2 ? NAN : (double)i, 0);
    fputc('\n', fp);
  }
  gw_csv_int(fp, 7, 1);
  fputs(",,\n", fp);
  fclose(fp);
  gw_table *t;
  assert_int_equal(gw_table_read(path, &t), GW_OK);
  assert_int_equal(t->ncol, 3);
  assert_int_equal(t->nrow, 5);
  assert_int_equal(gw_table_col(t, "y"), 2);
  assert_int_equal(gw_table_col(t, "nope"), -1);
  for (int i = 0; i < 4; i++)
    assert_true(gw_table_num(t, (size_t)i, 0) == xs[i]);
  assert_string_equal(gw_table_str(t, 1, 1), "a,\"b\"");
  assert_true(isnan(gw_table_num(t, 2, 2)));
  assert_true(isnan(gw_table_num(t, 1, 1)));
  assert_true(gw_table_num(t, 4, 0) == 7.0);
  gw_table_free(t);
  // a short row is a format error naming file and line
  fp = fopen(path, "w");
  fputs("a,b\n1,2\n3\n", fp);
  fclose(fp);
  assert_int_equal(gw_table_read(path, &t), GW_ERR_FORMAT);
  assert_non_null(strstr(gw_error_message(), ":3:"));
  fp = fopen(path, "w");
  fclose(fp);
  assert_int_equal(gw_table_read(path, &t), GW_ERR_FORMAT);
  remove(path);
  assert_int_equal(gw_table_read(path, &t), GW_ERR_IO);
  rmdir(dir);
  free(dir);
}

/* digits-limited cells: one "%.*g" text; GW_CSV_EXACT (or more, or <= 0) is the shortest
 * round-trip text; NaN stays an empty cell */
static void test_csv_digits(void **state)
{
  (void)state;
  char *buf = NULL;
  size_t len = 0;
  FILE *fp = open_memstream(&buf, &len);
  double r = sqrt(2.0) / 2.0;
  gw_csv_num_digits(fp, r, 14, 1);
  gw_csv_num_digits(fp, r, GW_CSV_EXACT, 0);
  gw_csv_num_digits(fp, r, 0, 0);
  gw_csv_num_digits(fp, 0.1, 14, 0);
  gw_csv_num_digits(fp, NAN, 12, 0);
  gw_csv_num_digits(fp, -2.5e-300, 3, 0);
  gw_csv_num_digits(fp, 0.29, 17, 0);
  fclose(fp);
  assert_string_equal(buf,
                      "0.70710678118655,0.7071067811865476,0.7071067811865476,0.1,,-2.5e-300,0.29");
  free(buf);
}

/* a figure is a real PNG; nothing to draw is an error that leaves no file */
static void test_plot_png(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200];
  snprintf(path, sizeof path, "%s/fig.png", dir);
  double x[50], y[50], e[50], y2[50];
  for (int i = 0; i < 50; i++) {
    x[i] = 10.0 * i;
    y[i] = 0.55 + 0.05 * (1.0 - exp(-x[i] / 100.0));
    y2[i] = 0.55 + 0.02 * (1.0 - exp(-x[i] / 30.0));
    e[i] = i % 7 ? 0.002 : NAN;
  }
  y[20] = NAN; // a gap
  gw_plot_series s[2] = {{.label = "A = 0.05", .n = 50, .x = x, .y = y, .yerr = e},
                         {.label = "A = 0.5", .n = 50, .x = x, .y = y2, .symbol_only = 1}};
  gw_plot_params pp = gw_plot_params_default();
  pp.xlabel = "t (shakes)";
  pp.ylabel = "φ";
  pp.title = "test";
  assert_int_equal(gw_plot_png(path, &pp, 2, s), GW_OK);
  size_t len;
  char *png = gw_test_slurp(path, &len);
  assert_true(len > 1000);
  assert_memory_equal(png, "\x89PNG\r\n\x1a\n", 8);
  free(png);
  remove(path);
  // log axis, and a second figure in the same process
  pp.logx = 1;
  assert_int_equal(gw_plot_png(path, &pp, 2, s), GW_OK);
  remove(path);
  double nan[3] = {NAN, NAN, NAN};
  gw_plot_series bad = {.label = "nothing", .n = 3, .x = x, .y = nan};
  assert_int_equal(gw_plot_png(path, &pp, 1, &bad), GW_ERR_ARG);
  struct stat sb;
  assert_int_not_equal(stat(path, &sb), 0);
  rmdir(dir);
  free(dir);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_csv_round_trip),
      cmocka_unit_test(test_csv_digits),
      cmocka_unit_test(test_plot_png),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
