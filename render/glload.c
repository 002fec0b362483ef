/* render/glload.c -- fill the GL entry-point table from a backend's GetProcAddress. */
#include "glapi.h"

gw_glapi gw_gl;

gw_status gw_gl_load(gw_gl_getproc getproc)
{
  void *p;
  /* storing a data pointer into a function pointer through void **: ISO C leaves the
   * conversion undefined, POSIX (dlsym) defines it, and every GL loader relies on it */
#define GW_GL_LOAD(type, member, sym)                                                              \
  p = getproc(sym);                                                                                \
  if (!p) {                                                                                        \
    return gw_error(GW_ERR_IO, "GL function %s is missing from the context", sym);                 \
  }                                                                                                \
  *(void **)(&gw_gl.member) = p;
  GW_GL_FUNCS(GW_GL_LOAD)
#undef GW_GL_LOAD
  return GW_OK;
}
