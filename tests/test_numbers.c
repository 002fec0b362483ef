/* tests/test_numbers.c -- gw_format_g gives printf's "%.*g" text byte for byte: millions
 * of random doubles (every bit pattern: subnormals, inf, nan), the ranges the CSVs hold,
 * exact decimal rounding ties, powers of ten and the values that round up to the next
 * one; gw_format_double stays the shortest exact text; gw_scan_double gives strtod's
 * value and end.  GW_TEST_FORMAT_N (environment)
 * scales the random counts for a longer run. */
#include <float.h>

#include "gw_test.h"

static uint64_t rng_state = 0x9e3779b97f4a7c15ULL;

/* splitmix64: a fixed sequence, so a failure repeats */
static uint64_t next_u64(void)
{
  uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

static long scale(void)
{
  const char *s = getenv("GW_TEST_FORMAT_N");
  long n = s ? atol(s) : 1;
  return n > 0 ? n : 1;
}

static long checked;

/* gw_format_g against snprintf for one x and digits */
static void check(double x, int digits)
{
  char ref[64], got[GW_FORMAT_G_SIZE];
  int nref = snprintf(ref, sizeof ref, "%.*g", digits, x);
  int ngot = gw_format_g(x, digits, got);
  if (ngot != nref || strcmp(ref, got) != 0) {
    print_error("x = %a, digits %d: printf \"%s\", gw_format_g \"%s\" (%d)\n", x, digits, ref, got,
                ngot);
    fail();
  }
  checked++;
}

static void check_all_digits(double x)
{
  for (int d = 0; d <= 17; d++)
    check(x, d);
}

static double from_bits(uint64_t b)
{
  double x;
  memcpy(&x, &b, sizeof x);
  return x;
}

/* edge cases: zeros, infinities, nans, the extremes, powers of ten and their neighbours */
static void test_format_edges(void **state)
{
  (void)state;
  const double fixed[] = {0.0,  -0.0,    INFINITY,  -INFINITY,        NAN,
                          -NAN, DBL_MIN, DBL_MAX,   -DBL_MAX,         DBL_TRUE_MIN,
                          0.1,  0.29,    1.0 / 3.0, 2.0 / 3.0,        0.5,
                          1.5,  2.5,     9.5,       99999999999999.5, 0.000099999999999999,
                          1e-5, 1e17,    1e16};
  for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
    check_all_digits(fixed[i]);
  for (int j = -30; j <= 30; j++) {
    double p = pow(10.0, j);
    check_all_digits(p);
    check_all_digits(-p);
    check_all_digits(nextafter(p, 0.0));
    check_all_digits(nextafter(p, INFINITY));
  }
  // the values that round up to the next power of ten at p digits: 9.99..95 10^j
  for (int p = 1; p <= 17; p++)
    for (int j = -26; j <= 20; j++) {
      double x = (pow(10.0, p) - 0.5) * pow(10.0, j - p + 1);
      for (int k = -3; k <= 3; k++) {
        double y = x;
        for (int s = 0; s < (k < 0 ? -k : k); s++)
          y = nextafter(y, k < 0 ? 0.0 : INFINITY);
        check(y, p);
        check(-y, p);
      }
    }
  // subnormals: some fixed patterns
  for (uint64_t b = 1; b < (1ULL << 52); b = b * 3 + 1)
    check_all_digits(from_bits(b));
}

/* exact ties: m 2^-t has a decimal expansion ending in 5, so one digits count is a tie
 * for each (rounded half to even by glibc's printf, and here) */
static void test_format_ties(void **state)
{
  (void)state;
  long n = 20000 * scale();
  for (long i = 0; i < n; i++) {
    int bits = 1 + (int)(next_u64() % 53), t = (int)(next_u64() % 72) - 8;
    uint64_t m = next_u64() >> (64 - bits) | 1;
    double x = ldexp((double)m, -t);
    check_all_digits(x);
    check(nextafter(x, 0.0), 1 + (int)(next_u64() % 17));
    check(nextafter(x, INFINITY), 1 + (int)(next_u64() % 17));
  }
}

/* random doubles: every bit pattern, and values of the CSVs' ranges (1e-12 .. 1e8) */
static void test_format_random(void **state)
{
  (void)state;
  long n = 500000 * scale();
  for (long i = 0; i < n; i++) {
    double x = from_bits(next_u64());
    check(x, 14);
    check(x, (int)(next_u64() % 18));
    double y = ldexp(1.0 + (double)(next_u64() >> 11) * 0x1p-53, (int)(next_u64() % 67) - 40);
    y = next_u64() & 1 ? -y : y;
    check(y, 14);
    check(y, 1 + (int)(next_u64() % 17));
  }
  assert_true(checked > 2 * n);
}

/* the shortest exact text, as before: the first of 15, 16, 17 digits that reads back */
static void test_format_double(void **state)
{
  (void)state;
  long n = 200000 * scale();
  for (long i = 0; i < n; i++) {
    double x = i & 1 ? from_bits(next_u64())
                     : ldexp((double)(next_u64() >> 11), (int)(next_u64() % 60) - 60);
    char ref[64], got[64];
    for (int d = 15; d <= 17; d++) {
      snprintf(ref, sizeof ref, "%.*g", d, x);
      if (strtod(ref, NULL) == x)
        break;
    }
    gw_format_double(x, got, sizeof got);
    assert_string_equal(got, ref);
  }
  char small[4];
  gw_format_double(0.125, small, sizeof small); // truncated like snprintf
  assert_string_equal(small, "0.1");
}

/* gw_scan_double against strtod: the same bits and the same end */
static void check_scan(const char *text)
{
  char *e1, *e2;
  double a = strtod(text, &e1), b = gw_scan_double(text, &e2);
  if (memcmp(&a, &b, sizeof a) != 0 || e1 != e2) {
    print_error("\"%s\": strtod %a (end %td), gw_scan_double %a (end %td)\n", text, a, e1 - text, b,
                e2 - text);
    fail();
  }
}

/* decimals as the XYZ files hold them (fixed, %g, %e, shortest, padded), and every form
 * the fast path must hand to strtod */
static void test_scan_double(void **state)
{
  (void)state;
  static const char *const fixed[] = {"0",
                                      "-0",
                                      "+0",
                                      "0.0",
                                      "-0.000",
                                      "1",
                                      "-1",
                                      "1.",
                                      ".5",
                                      "-.5",
                                      ".",
                                      "-",
                                      "+",
                                      "",
                                      "e5",
                                      "1e",
                                      "1e+",
                                      "1e-",
                                      "1e5",
                                      "1E-5",
                                      "1.5e22",
                                      "1.5e23",
                                      "1e-22",
                                      "1e-23",
                                      "0x1p3",
                                      "0X10",
                                      "inf",
                                      "-inf",
                                      "nan",
                                      "infinity",
                                      "1.5abc",
                                      "1.5,2",
                                      "2 3",
                                      "4\t5",
                                      "6\n",
                                      " 7",
                                      "00012.3400",
                                      "9007199254740992",
                                      "9007199254740993",
                                      "123456789012345678901234567890",
                                      "0.000000000000000000000000000001",
                                      "1e99999",
                                      "0e99999",
                                      "-0e-99999",
                                      "1.7976931348623157e308",
                                      "4.9e-324",
                                      "2.2250738585072014e-308"};
  for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
    check_scan(fixed[i]);
  long n = 200000 * scale();
  char buf[80];
  for (long i = 0; i < n; i++) {
    double x = ldexp((double)(next_u64() >> 11), (int)(next_u64() % 90) - 70);
    x = next_u64() & 1 ? -x : x;
    int p = (int)(next_u64() % 21);
    switch (next_u64() % 5) {
      case 0:
        snprintf(buf, sizeof buf, "%.*f", p, x);
        break;
      case 1:
        snprintf(buf, sizeof buf, "%.*g", p, x);
        break;
      case 2:
        snprintf(buf, sizeof buf, "%.*e", p, x);
        break;
      case 3:
        gw_format_double(x, buf, sizeof buf);
        break;
      default:
        snprintf(buf, sizeof buf, "%0*.*f%s", p + 3, p % 12, x, next_u64() & 1 ? " 1" : "x");
    }
    check_scan(buf);
    check(x, 1 + (int)(next_u64() % 17));
  }
  /* 17 to 19 digits (the exact integer path): the simulator's shortest coordinates, their
   * last digit moved by one, and random integers above 2^53 at every exponent it takes
   * and just beyond */
  for (long i = 0; i < n; i++) {
    double x = ldexp((double)(next_u64() >> 11), (int)(next_u64() % 12) - 53);
    gw_format_double(x, buf, sizeof buf);
    check_scan(buf);
    char *last = buf + strlen(buf) - 1;
    if (*last >= '0' && *last <= '8') {
      (*last)++;
      check_scan(buf);
    }
    uint64_t w = (next_u64() >> (next_u64() % 11)) | (1ULL << 53);
    int e = (int)(next_u64() % 46) - 24;
    snprintf(buf, sizeof buf, "%llue%d", (unsigned long long)w, e);
    check_scan(buf);
    int point = (int)(next_u64() % 20);
    snprintf(buf, sizeof buf, "%llu", (unsigned long long)w);
    if (point > 0 && (size_t)point < strlen(buf)) {
      memmove(buf + point + 1, buf + point, strlen(buf + point) + 1);
      buf[point] = '.';
    }
    check_scan(buf);
  }
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_format_edges),  cmocka_unit_test(test_format_ties),
      cmocka_unit_test(test_format_random), cmocka_unit_test(test_format_double),
      cmocka_unit_test(test_scan_double),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
