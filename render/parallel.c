/* render/parallel.c -- the CPU passes (culling, ambient occlusion) split their work into
 * shares over core's thread pool while GL is idle.  Each share gets its index and the
 * count and must touch only its own part of the output. */
#include "internal.h"

typedef struct shares {
  void (*fn)(void *arg, int t, int nt);
  void *arg;
  int nt;
} shares;

int gw_parallel_threads(size_t work)
{
  if (work < 20000) {
    return 1; /* thread start-up would cost more than the split saves */
  }
  int n = gw_core_count();
  return n > 8 ? 8 : n;
}

static void share(void *ctx, size_t item, int worker)
{
  (void)worker;
  const shares *s = ctx;
  s->fn(s->arg, (int)item, s->nt);
}

void gw_parallel(int nt, void (*fn)(void *arg, int t, int nt), void *arg)
{
  shares s = {fn, arg, nt < 1 ? 1 : nt > 8 ? 8 : nt};
  gw_pool_run(s.nt, (size_t)s.nt, share, &s);
}
