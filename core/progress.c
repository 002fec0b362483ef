/* core/progress.c -- a progress line on stderr when a person is watching. */
#include <stdio.h>
#include <time.h>
#include <unistd.h>

#include "gw_core.h"

double gw_clock(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void gw_progress_begin(gw_progress *p, const char *label, double total, int quiet)
{
  p->label = label;
  p->total = total;
  p->enabled = !quiet && isatty(fileno(stderr));
  p->t0 = gw_clock();
  p->last = 0.0;
}

void gw_progress_update(gw_progress *p, double done)
{
  if (!p->enabled) {
    return;
  }
  double now = gw_clock();
  if (now - p->last < 0.1) {
    return;
  }
  p->last = now;
  double el = now - p->t0;
  if (p->total > 0) {
    double frac = done / p->total;
    double eta = frac > 0 ? el * (1 - frac) / frac : 0;
    fprintf(stderr, "\r%s: %.0f/%.0f (%3.0f%%) %.0fs elapsed, ~%.0fs left   ", p->label, done,
            p->total, 100 * frac, el, eta);
  } else {
    fprintf(stderr, "\r%s: %.0f, %.0fs elapsed   ", p->label, done, el);
  }
  fflush(stderr);
}

void gw_progress_end(gw_progress *p)
{
  if (p->enabled) {
    fprintf(stderr, "\r%s: done in %.1fs%*s\n", p->label, gw_clock() - p->t0, 30, "");
  }
  p->enabled = 0;
}
