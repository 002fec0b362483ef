/* tests/test_dynload.c -- libraries loaded on first use (render/dynload.h): one error line
 * naming the library, a missing symbol named, and a table filled once. */
#include "dynload.h"
#include "gw_test.h"

static void test_missing_library_named_once(void **state)
{
  (void)state;
  void *h = (void *)1;
  assert_int_equal(gw_dl_open("libgw-no-such-library.so.0", &h), GW_ERR_IO);
  assert_null(h);
  const char *msg = gw_error_message();
  const char *lead = "cannot load libgw-no-such-library.so.0: ";
  assert_int_equal(strncmp(msg, lead, strlen(lead)), 0);
  /* glibc's own text repeats the name: given once */
  assert_null(strstr(msg + strlen(lead), "libgw-no-such-library"));
  assert_non_null(strstr(msg, "No such file"));
  assert_null(strchr(msg, '\n'));
}

static void test_missing_symbol_named(void **state)
{
  (void)state;
  void *h, *fn;
  assert_int_equal(gw_dl_open("libc.so.6", &h), GW_OK);
  assert_int_equal(gw_dl_sym(h, "libc.so.6", "strlen", &fn), GW_OK);
  assert_non_null(fn);
  assert_int_equal(gw_dl_sym(h, "libc.so.6", "gw_no_such_function", &fn), GW_ERR_IO);
  assert_string_equal(gw_error_message(), "cannot load libc.so.6: it has no gw_no_such_function");
}

static int fills, fail_first;

static gw_status fill(void)
{
  fills++;
  if (fail_first) {
    fail_first = 0;
    return gw_error(GW_ERR_IO, "cannot load libx.so.1: test");
  }
  return GW_OK;
}

static void test_once_retries_a_failure_only(void **state)
{
  (void)state;
  static atomic_int done;
  fills = 0;
  fail_first = 1;
  assert_int_equal(gw_dl_once(&done, fill), GW_ERR_IO);
  assert_int_equal(gw_dl_once(&done, fill), GW_OK);
  assert_int_equal(gw_dl_once(&done, fill), GW_OK);
  assert_int_equal(fills, 2);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_missing_library_named_once),
      cmocka_unit_test(test_missing_symbol_named),
      cmocka_unit_test(test_once_retries_a_failure_only),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
