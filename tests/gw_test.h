/* tests/gw_test.h -- small helpers shared by the cmocka test programs. */
#ifndef GW_TEST_H
#define GW_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <math.h>

#include "gw_core.h"

/* cmocka 1.1 compares floats only: a double comparison that reports both values. */
#define assert_near(a, b, tol)                                                                     \
  do {                                                                                             \
    double a_ = (a), b_ = (b);                                                                     \
    if (!(fabs(a_ - b_) <= (tol))) {                                                               \
      print_error("%s = %.17g, expected %.17g (tol %g)\n", #a, a_, b_, (double)(tol));             \
      fail();                                                                                      \
    }                                                                                              \
  } while (0)

/* Path of a file under tests/data (GW_TEST_DATA, set by ctest). */
static inline const char *gw_test_data(const char *rel)
{
  static char buf[4096];
  const char *root = getenv("GW_TEST_DATA");
  snprintf(buf, sizeof buf, "%s/%s", root ? root : "data", rel);
  return buf;
}

/* A fresh temporary directory (under TMPDIR or /tmp); the caller frees the name. */
static inline char *gw_test_tmpdir(void)
{
  const char *t = getenv("TMPDIR");
  char *d = malloc(4096);
  snprintf(d, 4096, "%s/gwtest.XXXXXX", t && *t ? t : "/tmp");
  if (!mkdtemp(d)) {
    fail_msg("mkdtemp failed");
  }
  return d;
}

/* Write text to path. */
static inline void gw_test_write(const char *path, const char *text, size_t len)
{
  FILE *fp = fopen(path, "wb");
  assert_non_null(fp);
  assert_int_equal(fwrite(text, 1, len, fp), len);
  fclose(fp);
}

/* Read a whole file; *len gets its size. */
static inline char *gw_test_slurp(const char *path, size_t *len)
{
  FILE *fp = fopen(path, "rb");
  assert_non_null(fp);
  fseek(fp, 0, SEEK_END);
  long n = ftell(fp);
  fseek(fp, 0, SEEK_SET);
  char *b = malloc((size_t)n + 1);
  assert_int_equal(fread(b, 1, (size_t)n, fp), (size_t)n);
  b[n] = '\0';
  fclose(fp);
  *len = (size_t)n;
  return b;
}

#endif
