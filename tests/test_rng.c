/* tests/test_rng.c -- named GSL generators, derived seeds, exact state save and restore. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "gw_core.h"

#define NDRAW 1000

static const char *NAMES[] = {"mt19937", "ranlxd2", "taus2"};
#define NNAMES (sizeof NAMES / sizeof NAMES[0])

static gw_rng *make(const char *name, unsigned long long seed)
{
  gw_rng *r = NULL;
  gw_status st = gw_rng_alloc(name, seed, &r);
  if (st != GW_OK) {
    print_error("gw_rng_alloc(%s): %s\n", name ? name : "NULL", gw_error_message());
  }
  assert_int_equal(st, GW_OK);
  assert_non_null(r);
  return r;
}

/* the generator's raw output, not just doubles: bitwise comparison */
static unsigned long raw(gw_rng *r)
{
  return gsl_rng_get((const gsl_rng *)gw_rng_gsl(r));
}

/* save into a memory buffer (a tmpfile: portable C11) and return the text */
static char *save_text(const gw_rng *r)
{
  FILE *fp = tmpfile();
  assert_non_null(fp);
  assert_int_equal(gw_rng_save(r, fp), GW_OK);
  long n = ftell(fp);
  assert_true(n > 0);
  char *buf = malloc((size_t)n + 1);
  assert_non_null(buf);
  rewind(fp);
  assert_int_equal(fread(buf, 1, (size_t)n, fp), (size_t)n);
  buf[n] = '\0';
  fclose(fp);
  return buf;
}

static gw_status load_text(gw_rng *r, const char *text)
{
  FILE *fp = tmpfile();
  assert_non_null(fp);
  fputs(text, fp);
  rewind(fp);
  gw_status st = gw_rng_load(r, fp);
  fclose(fp);
  return st;
}

static void test_named_generators(void **state)
{
  (void)state;
  for (size_t k = 0; k < NNAMES; k++) {
    gw_rng *r = make(NAMES[k], 12345);
    assert_string_equal(gw_rng_name(r), NAMES[k]);
    const gsl_rng *g = gw_rng_gsl(r);
    assert_string_equal(gsl_rng_name(g), NAMES[k]);
    for (int i = 0; i < NDRAW; i++) {
      double u = gw_rng_uniform(r), v = gw_rng_uniform_pos(r);
      assert_true(u >= 0.0 && u < 1.0);
      assert_true(v > 0.0 && v < 1.0);
    }
    gw_rng_free(r);
  }
  /* NULL is mt19937 */
  gw_rng *d = make(NULL, 1);
  assert_string_equal(gw_rng_name(d), "mt19937");
  gw_rng *m = make("mt19937", 1);
  for (int i = 0; i < NDRAW; i++) {
    assert_int_equal(raw(d), raw(m));
  }
  gw_rng_free(d);
  gw_rng_free(m);
  gw_rng_free(NULL);
}

/* the generators are GSL's: mt19937 seeded with 4357 starts with GSL's reference value */
static void test_matches_gsl(void **state)
{
  (void)state;
  for (size_t k = 0; k < NNAMES; k++) {
    const gsl_rng_type *t = NULL;
    for (const gsl_rng_type **p = gsl_rng_types_setup(); *p; p++) {
      if (!strcmp((*p)->name, NAMES[k])) {
        t = *p;
      }
    }
    assert_non_null(t);
    gsl_rng *ref = gsl_rng_alloc(t);
    assert_non_null(ref);
    gsl_rng_set(ref, 987654321UL);
    gw_rng *r = make(NAMES[k], 987654321ULL);
    for (int i = 0; i < NDRAW; i++) {
      assert_int_equal(raw(r), gsl_rng_get(ref));
    }
    gsl_rng_free(ref);
    gw_rng_free(r);
  }
  gw_rng *mt = make("mt19937", 4357);
  assert_int_equal(raw(mt), 4293858116UL); /* GSL's documented first mt19937 output */
  gw_rng_free(mt);
}

static void test_unknown_name(void **state)
{
  (void)state;
  static int dummy;
  gw_rng *r = (gw_rng *)(void *)&dummy;
  gw_error_clear();
  assert_int_equal(gw_rng_alloc("no-such-generator", 1, &r), GW_ERR_ARG);
  assert_null(r);
  assert_non_null(strstr(gw_error_message(), "no-such-generator"));
  assert_int_equal(gw_rng_alloc("", 1, &r), GW_ERR_ARG);
  assert_int_equal(gw_rng_alloc("MT19937", 1, &r), GW_ERR_ARG); /* names are exact */
}

static void test_same_seed_same_stream(void **state)
{
  (void)state;
  for (size_t k = 0; k < NNAMES; k++) {
    gw_rng *a = make(NAMES[k], 2024), *b = make(NAMES[k], 2024), *c = make(NAMES[k], 2025);
    int differ = 0;
    for (int i = 0; i < NDRAW; i++) {
      unsigned long x = raw(a), y = raw(b), z = raw(c);
      assert_int_equal(x, y);
      differ += x != z;
    }
    assert_true(differ > NDRAW / 2); /* another seed is another stream */
    /* doubles too, bitwise */
    for (int i = 0; i < NDRAW; i++) {
      double u = gw_rng_uniform(a), v = gw_rng_uniform(b);
      assert_memory_equal(&u, &v, sizeof u);
    }
    gw_rng_free(a);
    gw_rng_free(b);
    gw_rng_free(c);
  }
}

static int cmp_ull(const void *a, const void *b)
{
  unsigned long long x = *(const unsigned long long *)a, y = *(const unsigned long long *)b;
  return (x > y) - (x < y);
}

static void test_derive_seed(void **state)
{
  (void)state;
  enum { K = 10000 };
  const unsigned long long masters[] = {0ULL, 1ULL, 42ULL, 20240601ULL, 0xffffffffffffffffULL};
  unsigned long long *s = malloc(K * sizeof *s);
  assert_non_null(s);
  for (size_t m = 0; m < sizeof masters / sizeof masters[0]; m++) {
    for (unsigned long long k = 0; k < K; k++) {
      s[k] = gw_rng_derive_seed(masters[m], k);
      assert_true(s[k] != 0);
      assert_int_equal(s[k], gw_rng_derive_seed(masters[m], k)); /* deterministic */
    }
    qsort(s, K, sizeof *s, cmp_ull);
    for (size_t k = 1; k < K; k++) {
      if (s[k] == s[k - 1]) {
        print_error("master %llu: two realizations share seed %llu\n", masters[m], s[k]);
      }
      assert_true(s[k] != s[k - 1]);
    }
  }
  /* the master matters */
  int same = 0;
  for (unsigned long long k = 0; k < 100; k++) {
    same += gw_rng_derive_seed(1, k) == gw_rng_derive_seed(2, k);
  }
  assert_int_equal(same, 0);
  free(s);
}

static void test_save_load_roundtrip(void **state)
{
  (void)state;
  for (size_t k = 0; k < NNAMES; k++) {
    gw_rng *r = make(NAMES[k], 777);
    for (int i = 0; i < 123; i++) {
      (void)raw(r); /* somewhere in the middle of the stream */
    }
    char *text = save_text(r);
    /* "name hexbytes\n" */
    size_t nl = strlen(NAMES[k]);
    assert_memory_equal(text, NAMES[k], nl);
    assert_int_equal(text[nl], ' ');
    size_t hex = strlen(text) - nl - 2;
    assert_int_equal(text[strlen(text) - 1], '\n');
    assert_int_equal(hex, 2 * gsl_rng_size(gw_rng_gsl(r)));
    assert_int_equal(strspn(text + nl + 1, "0123456789abcdef"), hex);

    unsigned long first[NDRAW];
    double ufirst[NDRAW];
    for (int i = 0; i < NDRAW; i++) {
      first[i] = raw(r);
      ufirst[i] = gw_rng_uniform(r);
    }
    /* load into the same generator and into a fresh one seeded differently */
    gw_rng *fresh = make(NAMES[k], 1);
    assert_int_equal(load_text(r, text), GW_OK);
    assert_int_equal(load_text(fresh, text), GW_OK);
    for (int i = 0; i < NDRAW; i++) {
      assert_int_equal(raw(r), first[i]);
      assert_int_equal(raw(fresh), first[i]);
      double u = gw_rng_uniform(r), v = gw_rng_uniform(fresh);
      assert_memory_equal(&u, &ufirst[i], sizeof u);
      assert_memory_equal(&v, &ufirst[i], sizeof v);
    }
    /* and a state saved after loading is the same text again */
    assert_int_equal(load_text(fresh, text), GW_OK);
    char *again = save_text(fresh);
    assert_string_equal(again, text);
    free(again);
    free(text);
    gw_rng_free(r);
    gw_rng_free(fresh);
  }
}

static void test_load_wrong_type(void **state)
{
  (void)state;
  gw_rng *mt = make("mt19937", 5), *tau = make("taus2", 5);
  char *text = save_text(mt);
  char *before = save_text(tau);
  gw_error_clear();
  assert_int_equal(load_text(tau, text), GW_ERR_FORMAT);
  assert_non_null(strstr(gw_error_message(), "mt19937"));
  /* a failed load leaves the generator as it was */
  char *after = save_text(tau);
  assert_string_equal(after, before);
  free(after);
  free(before);
  free(text);
  gw_rng_free(mt);
  gw_rng_free(tau);
}

static void test_load_corrupted(void **state)
{
  (void)state;
  gw_rng *r = make("ranlxd2", 99);
  char *good = save_text(r);
  char *before = strdup(good);
  size_t len = strlen(good), start = strlen("ranlxd2 ");
  char *bad = malloc(len + 16);
  assert_non_null(bad);

  /* a non-hex digit in the middle */
  strcpy(bad, good);
  bad[start + 10] = 'g';
  assert_int_equal(load_text(r, bad), GW_ERR_FORMAT);
  /* short data */
  strcpy(bad, good);
  bad[len - 5] = '\n';
  bad[len - 4] = '\0';
  assert_int_equal(load_text(r, bad), GW_ERR_FORMAT);
  /* trailing data */
  strcpy(bad, good);
  strcpy(bad + len - 1, "00\n");
  assert_int_equal(load_text(r, bad), GW_ERR_FORMAT);
  /* no name, empty text, a name with no data */
  assert_int_equal(load_text(r, ""), GW_ERR_FORMAT);
  assert_int_equal(load_text(r, "ranlxd2"), GW_ERR_FORMAT);
  assert_int_equal(load_text(r, "ranlxd2 \n"), GW_ERR_FORMAT);
  /* a space inside the hex */
  strcpy(bad, good);
  bad[start + 4] = ' ';
  assert_int_equal(load_text(r, bad), GW_ERR_FORMAT);

  /* none of the failures touched the state */
  char *after = save_text(r);
  assert_string_equal(after, before);
  /* and the good text still loads */
  assert_int_equal(load_text(r, good), GW_OK);
  free(after);
  free(bad);
  free(before);
  free(good);
  gw_rng_free(r);
}

static void test_save_reproducible(void **state)
{
  (void)state;
  for (size_t k = 0; k < NNAMES; k++) {
    gw_rng *a = make(NAMES[k], 31337), *b = make(NAMES[k], 31337);
    char *ta = save_text(a), *tb = save_text(b);
    assert_string_equal(ta, tb);
    for (int i = 0; i < 500; i++) {
      (void)raw(a);
      (void)raw(b);
    }
    char *ua = save_text(a), *ub = save_text(b);
    assert_string_equal(ua, ub);
    assert_true(strcmp(ta, ua) != 0); /* the state moved */
    gw_rng *c = make(NAMES[k], 31338);
    char *tc = save_text(c);
    assert_true(strcmp(ta, tc) != 0);
    free(ta);
    free(tb);
    free(ua);
    free(ub);
    free(tc);
    gw_rng_free(a);
    gw_rng_free(b);
    gw_rng_free(c);
  }
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_named_generators),  cmocka_unit_test(test_matches_gsl),
      cmocka_unit_test(test_unknown_name),      cmocka_unit_test(test_same_seed_same_stream),
      cmocka_unit_test(test_derive_seed),       cmocka_unit_test(test_save_load_roundtrip),
      cmocka_unit_test(test_load_wrong_type),   cmocka_unit_test(test_load_corrupted),
      cmocka_unit_test(test_save_reproducible),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
