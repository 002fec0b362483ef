/* render/context.c -- the off-screen GL context: OSMesa or EGL surfaceless,
 * chosen at run time.
 *
 * Both give a GL 3.3 core (4.5 on llvmpipe) context with no window system and
 * no GPU.  Neither default framebuffer is used: spheres.c draws into its own
 * framebuffer objects, so nothing after this file knows which backend runs.
 * OSMesa still needs a colour buffer to make the context current; a 1x1 one
 * is enough.  EGL binds no surface at all (EGL_KHR_surfaceless_context).
 *
 * Neither library is linked: each is loaded on the first context of its backend
 * (dynload.h), so commands that draw nothing do not map Mesa and LLVM.  Their few entry
 * points go through the tables osm and egl; the headers give only types and constants.
 */
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

/* glcorearb.h (through glapi.h) first: GL/gl.h, which osmesa.h pulls in, would
 * otherwise hide its GL 1.1 typedefs */
#include "glapi.h"
#include "dynload.h"
#include "internal.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

gw_status gw_backend_parse(const char *name, gw_backend *out)
{
  if (!strcmp(name, "osmesa")) {
    *out = GW_BACKEND_OSMESA;
  } else if (!strcmp(name, "egl")) {
    *out = GW_BACKEND_EGL;
  } else {
    return gw_error(GW_ERR_ARG, "unknown backend \"%s\" (valid: osmesa, egl)", name);
  }
  return GW_OK;
}

const char *gw_backend_name(gw_backend b)
{
  return b == GW_BACKEND_EGL ? "egl" : "osmesa";
}

/* X(function) for every OSMesa and EGL entry point used */
#define GW_OSMESA_FUNCS(X)                                                                         \
  X(OSMesaGetProcAddress)                                                                          \
  X(OSMesaCreateContextAttribs)                                                                    \
  X(OSMesaMakeCurrent)                                                                             \
  X(OSMesaDestroyContext)
#define GW_EGL_FUNCS(X)                                                                            \
  X(eglGetProcAddress)                                                                             \
  X(eglInitialize)                                                                                 \
  X(eglGetError)                                                                                   \
  X(eglBindAPI)                                                                                    \
  X(eglCreateContext)                                                                              \
  X(eglMakeCurrent)                                                                                \
  X(eglDestroyContext)                                                                             \
  X(eglReleaseThread)

#define GW_DL_MEMBER(f) __typeof__(f) *f;
static struct {
  GW_OSMESA_FUNCS(GW_DL_MEMBER)
} osm;
static struct {
  GW_EGL_FUNCS(GW_DL_MEMBER)
} egl;
#undef GW_DL_MEMBER

/* Debian's sonames (libosmesa6, libegl1: the glvnd dispatcher) */
#define GW_OSMESA_SONAME "libOSMesa.so.8"
#define GW_EGL_SONAME "libEGL.so.1"

/* each symbol of the table into its member, stopping at the first missing one */
#define GW_DL_FILL(tbl, f)                                                                         \
  if (st == GW_OK) {                                                                               \
    st = gw_dl_sym(h, soname, #f, (void **)&tbl.f);                                                \
  }
#define GW_DL_FILL_OSM(f) GW_DL_FILL(osm, f)
#define GW_DL_FILL_EGL(f) GW_DL_FILL(egl, f)

static gw_status fill_osmesa(void)
{
  const char *soname = GW_OSMESA_SONAME;
  void *h;
  gw_status st = gw_dl_open(soname, &h);
  GW_OSMESA_FUNCS(GW_DL_FILL_OSM)
  return st;
}

static gw_status fill_egl(void)
{
  const char *soname = GW_EGL_SONAME;
  void *h;
  gw_status st = gw_dl_open(soname, &h);
  GW_EGL_FUNCS(GW_DL_FILL_EGL)
  return st;
}

/* the backend's library, loaded on its first context */
static gw_status load_backend(gw_backend b)
{
  static atomic_int osmesa_done, egl_done;
  return b == GW_BACKEND_EGL ? gw_dl_once(&egl_done, fill_egl)
                             : gw_dl_once(&osmesa_done, fill_osmesa);
}

static void *osmesa_getproc(const char *name)
{
  OSMESAproc p = osm.OSMesaGetProcAddress(name);
  void *v;
  memcpy(&v, &p, sizeof v); /* function to data pointer, as POSIX allows */
  return v;
}

static void *egl_getproc(const char *name)
{
  __eglMustCastToProperFunctionPointerType p = egl.eglGetProcAddress(name);
  void *v;
  memcpy(&v, &p, sizeof v);
  return v;
}

/* the backend whose entry points gw_gl holds (-1: none).  Renderers of one backend share
 * them (both backends hand out context-independent dispatch stubs), so the table is
 * written once per backend switch, never while another thread's renderer calls through
 * it (render strip draws on two threads, one context each). */
static atomic_int gl_loaded = -1;

static gw_status load_for(gw_backend b)
{
  if (atomic_load(&gl_loaded) == (int)b) {
    return GW_OK;
  }
  gw_status st = gw_gl_load(b == GW_BACKEND_EGL ? egl_getproc : osmesa_getproc);
  atomic_store(&gl_loaded, st == GW_OK ? (int)b : -1);
  return st;
}

static gw_status open_osmesa(gw_renderer *r)
{
  /* no forward-compatible flag: OSMesa has none (docs/RENDERING.md, 'The GL context') */
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  OSMesaContext ctx = osm.OSMesaCreateContextAttribs(attribs, NULL);
  if (!ctx) {
    return gw_error(GW_ERR_IO, "OSMesa: cannot create a GL 3.3 core context");
  }
  r->osmesa = ctx;
  if (!osm.OSMesaMakeCurrent(ctx, r->dummy, GL_UNSIGNED_BYTE, 1, 1)) {
    return gw_error(GW_ERR_IO, "OSMesa: cannot make the context current");
  }
  return load_for(GW_BACKEND_OSMESA);
}

static gw_status open_egl(gw_renderer *r)
{
  PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
      (PFNEGLGETPLATFORMDISPLAYEXTPROC)egl.eglGetProcAddress("eglGetPlatformDisplayEXT");
  if (!get_display) {
    return gw_error(GW_ERR_IO, "EGL: eglGetPlatformDisplayEXT is not available");
  }
  EGLDisplay dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
  EGLint major, minor;
  if (dpy == EGL_NO_DISPLAY || !egl.eglInitialize(dpy, &major, &minor)) {
    return gw_error(GW_ERR_IO,
                    "EGL: no surfaceless display (EGL_MESA_platform_surfaceless; "
                    "error 0x%x)",
                    (unsigned)egl.eglGetError());
  }
  r->egl_display = dpy;
  if (!egl.eglBindAPI(EGL_OPENGL_API)) {
    return gw_error(GW_ERR_IO, "EGL: the display has no desktop OpenGL");
  }
  const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                            3,
                            EGL_CONTEXT_MINOR_VERSION,
                            3,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                            EGL_NONE};
  EGLContext ctx = egl.eglCreateContext(dpy, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
  if (ctx == EGL_NO_CONTEXT) {
    return gw_error(GW_ERR_IO, "EGL: cannot create a GL 3.3 core context (error 0x%x)",
                    (unsigned)egl.eglGetError());
  }
  r->egl_context = ctx;
  if (!egl.eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    return gw_error(GW_ERR_IO, "EGL: cannot make the context current without a surface");
  }
  return load_for(GW_BACKEND_EGL);
}

gw_status gw_context_open(gw_renderer *r, gw_backend b)
{
  r->backend = b;
  gw_status st = load_backend(b);
  st = st != GW_OK ? st : b == GW_BACKEND_EGL ? open_egl(r) : open_osmesa(r);
  if (st != GW_OK) {
    return st;
  }
  const char *ver = (const char *)gw_gl.GetString(GL_VERSION);
  const char *ren = (const char *)gw_gl.GetString(GL_RENDERER);
  if (!ver) {
    return gw_error(GW_ERR_IO, "%s: the context answers no GL_VERSION", gw_backend_name(b));
  }
  snprintf(r->describe, sizeof r->describe, "%s: %s, %s", gw_backend_name(b), ver, ren ? ren : "?");
  return GW_OK;
}

gw_status gw_context_current(gw_renderer *r)
{
  int ok;
  if (r->backend == GW_BACKEND_EGL) {
    ok = egl.eglMakeCurrent(r->egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, r->egl_context);
  } else {
    ok = osm.OSMesaMakeCurrent(r->osmesa, r->dummy, GL_UNSIGNED_BYTE, 1, 1);
  }
  if (!ok) {
    return gw_error(GW_ERR_IO, "%s: cannot make the context current", gw_backend_name(r->backend));
  }
  /* the table may hold the other backend's pointers */
  return load_for(r->backend);
}

void gw_context_close(gw_renderer *r)
{
  if (r->osmesa) {
    osm.OSMesaDestroyContext(r->osmesa);
    r->osmesa = NULL;
  }
  if (r->egl_display) {
    egl.eglMakeCurrent(r->egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (r->egl_context) {
      egl.eglDestroyContext(r->egl_display, r->egl_context);
    }
    /* no eglTerminate: it unloads the Mesa driver, whose process-lifetime allocations then
     * have no module to be named by (and suppressed in) leak checkers; the display is
     * shared by every renderer of the process and initialising it again is free */
    egl.eglReleaseThread();
    r->egl_display = r->egl_context = NULL;
  }
}
