/* core/pool.c -- the one thread launcher: workers take items from a shared counter, so
 * each item runs exactly once whatever the timing, and the caller is a worker too (a
 * machine that refuses threads still gets all the work done). */
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

#include "gw_core.h"

typedef struct pool {
  gw_pool_fn fn;
  void *ctx;
  size_t nitems;
  size_t next; /* next item to take, under lock */
  pthread_mutex_t lock;
} pool;

typedef struct worker_arg {
  pool *p;
  int w;
} worker_arg;

int gw_core_count(void)
{
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? (n > 1 << 20 ? 1 << 20 : (int)n) : 1;
}

/* take items until none is left */
static void drain(pool *p, int w)
{
  for (;;) {
    pthread_mutex_lock(&p->lock);
    size_t k = p->next < p->nitems ? p->next++ : p->nitems;
    pthread_mutex_unlock(&p->lock);
    if (k >= p->nitems)
      return;
    p->fn(p->ctx, k, w);
  }
}

static void *worker(void *arg)
{
  worker_arg *a = arg;
  drain(a->p, a->w);
  return NULL;
}

void gw_pool_run(int nthreads, size_t nitems, gw_pool_fn fn, void *ctx)
{
  if (nthreads < 1)
    nthreads = 1;
  if ((size_t)nthreads > nitems)
    nthreads = nitems ? (int)nitems : 1;
  if (nthreads == 1) { /* no threads, no lock */
    for (size_t k = 0; k < nitems; k++)
      fn(ctx, k, 0);
    return;
  }
  pool p = {fn, ctx, nitems, 0, PTHREAD_MUTEX_INITIALIZER};
  pthread_t *tid = malloc((size_t)nthreads * sizeof *tid);
  worker_arg *args = malloc((size_t)nthreads * sizeof *args);
  int started = 0;
  for (int t = 1; tid && args && t < nthreads; t++) {
    args[started] = (worker_arg){&p, t};
    if (pthread_create(&tid[started], NULL, worker, &args[started]) != 0)
      break; /* fewer threads: the others take their items */
    started++;
  }
  drain(&p, 0);
  for (int t = 0; t < started; t++)
    pthread_join(tid[t], NULL);
  free(tid);
  free(args);
  pthread_mutex_destroy(&p.lock);
}
