/* tests/test_errors.c -- error messages, the handler, and strict number parsing. */
#include <math.h>
#include <pthread.h>

#include "gw_test.h"

static int calls;
static gw_status seen_status;
static char seen_msg[256];

static void recording_handler(gw_status status, const char *msg, void *user)
{
  calls += *(int *)user;
  seen_status = status;
  snprintf(seen_msg, sizeof seen_msg, "%s", msg);
}

static void test_message_names_file_and_line(void **state)
{
  (void)state;
  assert_int_equal(gw_error_at(GW_ERR_FORMAT, "bed.xyz", 12, "bad %s", "count"), GW_ERR_FORMAT);
  assert_string_equal(gw_error_message(), "bed.xyz:12: bad count");
  gw_error_at(GW_ERR_IO, "bed.xyz", 0, "cannot open");
  assert_string_equal(gw_error_message(), "bed.xyz: cannot open");
  gw_error(GW_ERR_ARG, "plain %d", 7);
  assert_string_equal(gw_error_message(), "plain 7");
  gw_error_clear();
  assert_string_equal(gw_error_message(), "");
}

static void test_handler_is_replaceable(void **state)
{
  (void)state;
  int one = 1;
  calls = 0;
  gw_error_set_handler(recording_handler, &one);
  gw_error_at(GW_ERR_RANGE, "f", 3, "x");
  assert_int_equal(calls, 1);
  assert_int_equal(seen_status, GW_ERR_RANGE);
  assert_string_equal(seen_msg, "f:3: x");
  gw_error_set_handler(NULL, NULL);
  gw_error(GW_ERR_IO, "y");
  assert_int_equal(calls, 1);
}

static void *other_thread(void *arg)
{
  (void)arg;
  gw_error(GW_ERR_IO, "from the other thread");
  return NULL;
}

static void test_messages_are_per_thread(void **state)
{
  (void)state;
  gw_error(GW_ERR_ARG, "main thread");
  pthread_t t;
  assert_int_equal(pthread_create(&t, NULL, other_thread, NULL), 0);
  pthread_join(t, NULL);
  assert_string_equal(gw_error_message(), "main thread");
}

static void test_reissued_message_is_kept(void **state)
{
  (void)state;
  /* a message re-issued with a location: the buffer read is the one written */
  gw_error(GW_ERR_ARG, "column 'q' appears twice");
  gw_error_at(GW_ERR_FORMAT, "d.dump", 2, "%s", gw_error_message());
  assert_string_equal(gw_error_message(), "d.dump:2: column 'q' appears twice");
  gw_error(GW_ERR_ARG, "inner %d", 1);
  assert_int_equal(gw_error_prefix(GW_ERR_FORMAT, "f.xyz", 0), GW_ERR_FORMAT);
  assert_string_equal(gw_error_message(), "f.xyz: inner 1");
  gw_error(GW_ERR_ARG, "%s and %s", gw_error_message(), gw_error_message());
  assert_string_equal(gw_error_message(), "f.xyz: inner 1 and f.xyz: inner 1");
}

static void test_control_bytes_are_escaped(void **state)
{
  (void)state;
  gw_error_at(GW_ERR_FORMAT, "f", 3, "got \"%s\"", "a\x1b[2Jb\rc\fd\te\x7f\x01");
  assert_string_equal(gw_error_message(), "f:3: got \"a\\x1b[2Jb\\rc\\fd\\te\\x7f\\x01\"");
  /* UTF-8 text stays; C1 controls (U+009B is CSI), stray and overlong bytes do not */
  gw_error(GW_ERR_FORMAT, "%s", "caf\xc3\xa9 \xe2\x86\x92 \xc2\x9b \xff \xc0\xaf \xe2\x86");
  assert_string_equal(gw_error_message(),
                      "caf\xc3\xa9 \xe2\x86\x92 \\xc2\\x9b \\xff \\xc0\\xaf \\xe2\\x86");
  /* a long message is cut between escapes, never inside one */
  char big[2000], out[16];
  memset(big, '\x1b', sizeof big - 1);
  big[sizeof big - 1] = '\0';
  gw_error(GW_ERR_FORMAT, "%s", big);
  assert_int_equal(strlen(gw_error_message()) % 4, 0);
  assert_int_equal(gw_error_escape(out, sizeof out, "\x1b\x1b\x1b\x1b"), 12);
  assert_string_equal(out, "\\x1b\\x1b\\x1b");
}

static void test_status_names(void **state)
{
  (void)state;
  assert_string_equal(gw_status_name(GW_OK), "ok");
  assert_string_equal(gw_status_name(GW_ERR_FORMAT), "format error");
  assert_string_equal(gw_status_name((gw_status)99), "unknown status");
}

static void test_parse_double_is_strict(void **state)
{
  (void)state;
  double x = 0;
  assert_int_equal(gw_parse_double("2.385", &x), GW_OK);
  assert_true(x == 2.385);
  assert_int_equal(gw_parse_double("-1e-300", &x), GW_OK);
  const char *bad[] = {"", "1.5x", "nan", "NaN", "inf", "-inf", "1e999", "0.3 ", "abc"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    assert_int_equal(gw_parse_double(bad[k], &x), GW_ERR_FORMAT);
  }
  long long k = 0;
  assert_int_equal(gw_parse_ll("-42", &k), GW_OK);
  assert_int_equal(k, -42);
  assert_int_equal(gw_parse_ll("99999999999999999999", &k), GW_ERR_FORMAT);
  assert_int_equal(gw_parse_ll("4.0", &k), GW_ERR_FORMAT);
}

static void test_format_double_is_shortest_and_exact(void **state)
{
  (void)state;
  char buf[32];
  assert_string_equal(gw_format_double(0.29, buf, sizeof buf), "0.29");
  assert_string_equal(gw_format_double(0.1 + 0.2, buf, sizeof buf), "0.30000000000000004");
  assert_string_equal(gw_format_double(8.660254, buf, sizeof buf), "8.660254");
  unsigned long long s = 88172645463325252ULL;
  for (int i = 0; i < 100000; i++) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    double x;
    memcpy(&x, &s, sizeof x);
    if (!isfinite(x)) {
      continue;
    }
    gw_format_double(x, buf, sizeof buf);
    double y = strtod(buf, NULL);
    assert_memory_equal(&x, &y, sizeof x);
  }
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_message_names_file_and_line),
      cmocka_unit_test(test_handler_is_replaceable),
      cmocka_unit_test(test_messages_are_per_thread),
      cmocka_unit_test(test_reissued_message_is_kept),
      cmocka_unit_test(test_control_bytes_are_escaped),
      cmocka_unit_test(test_status_names),
      cmocka_unit_test(test_parse_double_is_strict),
      cmocka_unit_test(test_format_double_is_shortest_and_exact),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
