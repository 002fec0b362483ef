/* render/parallel.c -- a minimal parallel for: the CPU passes (culling, ambient
 * occlusion) split their work over the cores while GL is idle.  Each worker gets
 * its index and the count and must touch only its own share of the output. */
#include <pthread.h>
#include <unistd.h>

#include "internal.h"

typedef struct job {
  void (*fn)(void *arg, int t, int nt);
  void *arg;
  int t, nt;
} job;

static void *run(void *p)
{
  job *j = p;
  j->fn(j->arg, j->t, j->nt);
  return NULL;
}

int gw_parallel_threads(size_t work)
{
  if (work < 20000) {
    return 1; /* thread start-up would cost more than the split saves */
  }
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n < 1 ? 1 : n > 8 ? 8 : (int)n;
}

void gw_parallel(int nt, void (*fn)(void *arg, int t, int nt), void *arg)
{
  pthread_t tid[8];
  job jobs[8];
  int started = 0;
  nt = nt < 1 ? 1 : nt > 8 ? 8 : nt;
  for (int t = 1; t < nt; t++) {
    jobs[t] = (job){fn, arg, t, nt};
    if (pthread_create(&tid[t], NULL, run, &jobs[t]) != 0) {
      break; /* no thread: this share runs below, on the calling thread */
    }
    started = t;
  }
  fn(arg, 0, nt);
  for (int t = started + 1; t < nt; t++) {
    fn(arg, t, nt);
  }
  for (int t = 1; t <= started; t++) {
    pthread_join(tid[t], NULL);
  }
}
