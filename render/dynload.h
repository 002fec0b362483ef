/* render/dynload.h -- libraries loaded on first use (dlopen), so that granwave's other
 * commands neither map nor relocate them.  Internal to render/: context.c (OSMesa, EGL)
 * and movie.c (FFmpeg) fill their tables of entry points through these.
 *
 * Loaded libraries are never closed: Mesa's per-process allocations stay named by their
 * module for the leak checker's suppressions (render/lsan.supp), and loading is paid once.
 */
#ifndef GW_RENDER_DYNLOAD_H
#define GW_RENDER_DYNLOAD_H

#include <stdatomic.h>

#include "gw_core.h"

/* dlopen soname into *handle; the error is one line, "cannot load SONAME: why". */
gw_status gw_dl_open(const char *soname, void **handle);

/* dlsym name from handle into *fn (a function pointer's storage); an error names both. */
gw_status gw_dl_sym(void *handle, const char *soname, const char *name, void **fn);

/* Run fill once per *done for the whole process, under one lock (two render threads may
 * open contexts at once); a failure is retried (and reported again) on the next call. */
gw_status gw_dl_once(atomic_int *done, gw_status (*fill)(void));

#endif /* GW_RENDER_DYNLOAD_H */
