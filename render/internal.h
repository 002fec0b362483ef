/* render/internal.h -- pieces shared by the render/ files; not installed. */
#ifndef GW_RENDER_INTERNAL_H
#define GW_RENDER_INTERNAL_H

#include "gw_render.h"

/* The GL objects of a renderer (ids are GLuint; kept as unsigned so this header needs no GL). */
typedef struct gw_gl_objects {
  unsigned sphere_prog[8];          /* impostor pass per (msaa, ortho, ao), lazily */
  unsigned post_prog[8];            /* outline + downsample pass per (aa - 1, outline), lazily */
  unsigned vao, quad_vbo, inst_vbo; /* quad corners; per-sphere instance data */
  unsigned post_vao;
  unsigned fbo, color_tex, depth_tex; /* supersampled target */
  unsigned out_fbo, out_tex;          /* final-size target */
  int fbo_w, fbo_h, out_w, out_h;     /* allocated sizes (0 = none) */
  int msaa;                           /* 1: the target is 4x multisampled at the output size */
  size_t inst_cap;                    /* bytes allocated in inst_vbo */
} gw_gl_objects;

struct gw_renderer {
  gw_backend backend;
  void *osmesa;           /* OSMesaContext */
  unsigned char dummy[4]; /* OSMesa's own 1x1 colour buffer; we draw into FBOs */
  void *egl_display, *egl_context;
  char describe[256];
  gw_gl_objects gl;
  gw_render_stats stats;
};

/* Create the context of backend b in r and load GL entry points (context.c). */
gw_status gw_context_open(gw_renderer *r, gw_backend b);

/* Make r's context current again (context.c). */
gw_status gw_context_current(gw_renderer *r);

/* Destroy r's context (context.c). */
void gw_context_close(gw_renderer *r);

/* Build shaders and buffers (spheres.c). */
gw_status gw_spheres_init(gw_renderer *r);

/* Release shaders and buffers (spheres.c). */
void gw_spheres_free(gw_renderer *r);

/* One sphere as the GPU sees it: centre and radius, colour, visibility (ambient occlusion). */
typedef struct gw_instance {
  float c[3], r; /* centre (world, diameters), radius */
  float rgb[4];  /* colour (alpha unused) */
  float vis[4];  /* visibility v(n) = vis[0] + vis[1..3] . n, n the world normal */
} gw_instance;

/* Camera of one panel: world -> eye (x right, y up, looking down -z), projection. */
typedef struct gw_camera {
  double view[16]; /* column-major 4x4 */
  double proj[16]; /* column-major 4x4 */
  int ortho;
  double x0, x1, y0, y1; /* ortho: eye-space window; perspective: unused */
  double znear, zfar;    /* positive distances in front of the eye */
  double eye[3];         /* perspective: camera position (world) */
  double px_per_unit;    /* ortho: output pixels per diameter */
} gw_camera;

/* Set up the camera for params p around spheres of extent lo..hi (camera.c). */
void gw_camera_setup(gw_camera *cam, const gw_render_params *p, const double lo[3],
                     const double hi[3]);

/* World point to eye space (camera.c). */
void gw_camera_eye(const gw_camera *cam, const double w[3], double e[3]);

/* Build the instances of n spheres: wrap, replicas, slab and cut-away (cull.c).
 * src[k] is the input sphere of instance k. */
gw_status gw_instances_build(const gw_render_params *p, const gw_box *box, size_t n,
                             const double *pos, const float *rgb, gw_instance **inst, size_t **src,
                             size_t *ninst);

/* Keep the instances inside the view and not hidden (cull.c); writes kept indices into keep. */
size_t gw_cull_view(const gw_camera *cam, const gw_render_params *p, const gw_instance *inst,
                    size_t n, size_t *keep);

/* Drop instances hidden behind nearer ones in an orthographic view (cull.c). */
size_t gw_cull_hidden(const gw_camera *cam, const gw_render_params *p, const gw_instance *inst,
                      size_t *keep, size_t nkeep);

/* Per-instance visibility for ambient occlusion of the kept instances (ao.c). */
gw_status gw_ao_compute(const gw_render_params *p, const gw_box *box, gw_instance *inst, size_t n,
                        const size_t *keep, size_t nkeep);

/* Draw instances keep[0..nkeep) with camera cam into out (spheres.c). */
gw_status gw_spheres_draw(gw_renderer *r, const gw_render_params *p, const gw_camera *cam,
                          const gw_instance *inst, const size_t *keep, size_t nkeep, gw_image *out);

/* Threads worth using for work items of a CPU pass (1 when small) (parallel.c). */
int gw_parallel_threads(size_t work);

/* Run fn(arg, t, nt) for t = 0..nt-1 on nt threads, the caller taking t = 0 (parallel.c). */
void gw_parallel(int nt, void (*fn)(void *arg, int t, int nt), void *arg);

/* gw_png_write with the rows deflated in `bands` bands, one a thread (0: by size and
 * cores); exposed so the tests can join bands on any machine (png.c). */
gw_status gw_png_write_bands(const char *path, const gw_image *img, const gw_png_text *text,
                             int ntext, int bands);

#endif /* GW_RENDER_INTERNAL_H */
