/* bench/bench_util.h -- the few helpers every benchmark program uses: comma lists from the
 * command line, medians of repeated timings, this process's CPU time. */
#ifndef GW_BENCH_UTIL_H
#define GW_BENCH_UTIL_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Up to max numbers of a comma list into out; returns how many. */
static inline int bench_parse_list(const char *s, double *out, int max)
{
  int n = 0;
  char buf[512];
  snprintf(buf, sizeof buf, "%s", s);
  for (char *save = NULL, *t = strtok_r(buf, ",", &save); t && n < max;
       t = strtok_r(NULL, ",", &save)) {
    out[n++] = atof(t);
  }
  return n;
}

static inline int bench_cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Median of n values (sorts t in place, so t[0] and t[n - 1] are the extremes after). */
static inline double bench_median(double *t, int n)
{
  qsort(t, (size_t)n, sizeof *t, bench_cmp);
  return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

/* CPU seconds of this process: a busy shared machine inflates them less than wall time. */
static inline double bench_cpu_seconds(void)
{
  struct timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#endif
