/* render/dynload.c -- libraries loaded on first use; see dynload.h. */
#include "dynload.h"

#include <dlfcn.h>
#include <pthread.h>
#include <string.h>

gw_status gw_dl_open(const char *soname, void **handle)
{
  /* local: OSMesa's own gl* symbols must not bind anyone else's calls (glapi.h) */
  *handle = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
  if (*handle) {
    return GW_OK;
  }
  const char *why = dlerror();
  size_t n = strlen(soname);
  if (why && !strncmp(why, soname, n) && !strncmp(why + n, ": ", 2)) {
    why += n + 2; /* glibc starts with the name we already give */
  }
  return gw_error(GW_ERR_IO, "cannot load %s: %s", soname, why ? why : "unknown error");
}

gw_status gw_dl_sym(void *handle, const char *soname, const char *name, void **fn)
{
  *fn = dlsym(handle, name);
  return *fn ? GW_OK : gw_error(GW_ERR_IO, "cannot load %s: it has no %s", soname, name);
}

gw_status gw_dl_once(atomic_int *done, gw_status (*fill)(void))
{
  static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
  if (atomic_load(done)) {
    return GW_OK;
  }
  pthread_mutex_lock(&lock);
  gw_status st = atomic_load(done) ? GW_OK : fill();
  if (st == GW_OK) {
    atomic_store(done, 1);
  }
  pthread_mutex_unlock(&lock);
  return st;
}
