/* render/gw_render.h -- granwave renderer: headless GL context, ray-cast sphere
 * impostors, colour maps, text, panels, strips and PNG output.
 *
 * Pipeline of one panel: frame -> gw_field_resolve, gw_field_values (the
 * per-sphere numbers the frame carries) -> gw_cmap_apply (per-sphere RGB) ->
 * gw_render_spheres (culling, ambient occlusion, GL drawing, outlines,
 * antialiasing) -> gw_image.  A strip is a list of frames in memory whose
 * panels are rendered and laid out with labels and a colour bar
 * (gw_strip_render) and written by gw_png_write.  The renderer reads no
 * trajectory or scene file and computes no analysis: the caller does
 * (granwave's cli/scene.h reads scene files and trajectories, and
 * cli/cmd_render.c adds missing order fields with analyze order's code).
 *
 * Everything that can fail returns a gw_status with a message in
 * gw_error_message(); nothing here calls exit().  One renderer owns one GL
 * context; a process may hold several but must use them from one thread, one
 * call at a time (the GL entry points live in one process-wide table).
 */
#ifndef GW_RENDER_H
#define GW_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "gw_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ images */

/* An 8-bit RGBA image, rows top to bottom. */
typedef struct gw_image {
  int w, h;
  uint8_t *px; /* h x w x 4 bytes, RGBA */
} gw_image;

/* Allocate a w x h image filled with rgb (each 0..1). */
gw_status gw_image_alloc(gw_image *img, int w, int h, const float rgb[3]);

/* Free an image's pixels and zero it. */
void gw_image_free(gw_image *img);

/* Copy src into dst with its top-left corner at (x, y), clipped to dst. */
void gw_image_blit(gw_image *dst, const gw_image *src, int x, int y);

/* Fill the rectangle [x, x+w) x [y, y+h) with rgb, clipped to the image. */
void gw_image_fill(gw_image *img, int x, int y, int w, int h, const float rgb[3]);

/* Mean absolute difference per channel (R, G, B), in 0..255 units; -1 if sizes differ. */
double gw_image_mad(const gw_image *a, const gw_image *b);

/* -------------------------------------------------------------- GL context */

typedef enum gw_backend {
  GW_BACKEND_OSMESA = 0, /* Mesa's OSMesa (llvmpipe); gone from Mesa 25.1 on */
  GW_BACKEND_EGL = 1     /* EGL on the surfaceless platform (EGL_MESA_platform_surfaceless) */
} gw_backend;

/* Parse "osmesa" or "egl". */
gw_status gw_backend_parse(const char *name, gw_backend *out);

/* Name of a backend ("osmesa", "egl"). */
const char *gw_backend_name(gw_backend b);

/* ------------------------------------------------------------------- views */

typedef enum gw_view_kind {
  GW_VIEW_SIDE = 0,       /* orthographic, looking along +y: x across, z up (the paper's) */
  GW_VIEW_TOP = 1,        /* orthographic, looking down -z: x across, y up */
  GW_VIEW_PERSPECTIVE = 2 /* perspective camera orbiting the box centre */
} gw_view_kind;

/* Parse "side", "top" or "perspective". */
gw_status gw_view_parse(const char *name, gw_view_kind *out);

/* Name of a view kind. */
const char *gw_view_name(gw_view_kind v);

/* Everything that decides one panel's picture apart from the spheres' colours. */
typedef struct gw_render_params {
  int width, height; /* output pixels, > 0 */
  int aa;            /* antialiasing 1..4: aa^2 samples per pixel (aa 2: 4x MSAA, shaded once) */
  gw_view_kind view;
  double azimuth;   /* perspective: degrees about z, 0 = camera on the -y side */
  double elevation; /* perspective: degrees above the x-y plane */
  double distance;  /* perspective: camera distance from the target; 0 = fit the box */
  double fov;       /* perspective: vertical field of view, degrees */
  double zmax;      /* viewing height (top of the window in side view); 0 = from the spheres */
  int replicas[2];  /* periodic images drawn along x and y (1 = just the box) */
  int slab;         /* keep only spheres with slab_lo <= y <= slab_hi */
  double slab_lo, slab_hi;
  int cut; /* cut-away: drop spheres with x > cut_x and y < cut_y */
  double cut_x, cut_y;
  int ao;              /* ambient occlusion on (see ao.c for the method) */
  double ao_strength;  /* 0..1, how much occlusion darkens */
  double ao_range;     /* neighbours within this centre distance occlude (diameters) */
  int outline;         /* depth-jump outlines on */
  double outline_px;   /* outline width in output pixels */
  double outline_jump; /* smallest depth jump drawn as an edge (diameters) */
  float background[3]; /* 0..1 */
  float light[3];      /* direction towards the light in eye space (x right, y up, z to viewer) */
  double ambient, diffuse, specular, shininess;
  int cull;      /* skip spheres outside the view and hidden ones (opaque ortho views) */
  double radius; /* sphere radius in diameters (0.5) */
} gw_render_params;

/* Defaults: 400 x 800, aa 2, side view, AO and outlines on, white background. */
void gw_render_params_default(gw_render_params *p);

/* Counts and times of the last gw_render_spheres call. */
typedef struct gw_render_stats {
  size_t n_in;                        /* spheres given */
  size_t n_kept;                      /* after replicas, slab and cut-away */
  size_t n_in_view;                   /* of those, inside the view volume */
  size_t n_drawn;                     /* of those, not hidden behind front layers (sent to GL) */
  double t_cull, t_ao, t_gl, t_total; /* seconds */
  double window[4]; /* orthographic views: eye-space x0, x1, y0, y1 of the picture */
} gw_render_stats;

typedef struct gw_renderer gw_renderer;

/* Create a renderer with its own off-screen GL context on backend b. */
gw_status gw_renderer_alloc(gw_backend b, gw_renderer **out);

/* Free a renderer and its context. NULL is allowed. */
void gw_renderer_free(gw_renderer *r);

/* One line describing the context ("osmesa: 4.5 (Core Profile) Mesa ..., llvmpipe ..."). */
const char *gw_renderer_describe(const gw_renderer *r);

/* Statistics of the last render. */
const gw_render_stats *gw_renderer_stats(const gw_renderer *r);

/* Draw n spheres (pos n x 3 in diameters, rgb n x 3 in 0..1) of box into out (allocated here). */
gw_status gw_render_spheres(gw_renderer *r, const gw_render_params *p, const gw_box *box, size_t n,
                            const double *pos, const float *rgb, gw_image *out);

/* ----------------------------------------------------------- colour fields */

/* Distinct category names met so far, in the order they are numbered. */
typedef struct gw_categories {
  int n;
  char name[16][GW_STR_MAX]; /* at most 16 categories */
} gw_categories;

/* Where a field's values come from. */
typedef enum gw_field_kind {
  GW_FIELD_COORD = 0, /* x, y or z (height), from the positions */
  GW_FIELD_ID = 1,    /* sphere id */
  GW_FIELD_COLUMN = 2 /* a per-sphere column of the frame (q6, class, psi6, ...) */
} gw_field_kind;

/* How a field's values are named when they are categories. */
typedef enum gw_field_cats {
  GW_CATS_NONE = 0,  /* continuous: coloured through a ramp */
  GW_CATS_VALUE = 1, /* strings, bools, integer type/species: named by their value */
  GW_CATS_CLASS = 2, /* integer class/structure 0..4: disordered, fcc, hcp, bcc, ico */
  GW_CATS_YESNO = 3  /* integer solid/surface flags: no, yes */
} gw_field_cats;

/* A colour field resolved against a frame, once. */
typedef struct gw_field {
  gw_field_kind kind;
  int index; /* COORD: the axis 0..2; COLUMN: the column of the frame */
  gw_field_cats cats;
} gw_field;

/* Resolve name ("x", "y", "z" or "height", "id", or a per-sphere column) against f.  The
 * renderer computes nothing: a field the frame lacks is an error naming it, the frame's
 * fields and what adds order fields (granwave analyze order --xyz-out). */
gw_status gw_field_resolve(const gw_frame *f, const char *name, gw_field *out);

/* Values of fd, f->n of them into vals; categories are numbered through cats in order of
 * appearance (structure classes all five, in their order), cats required when fd->cats. */
gw_status gw_field_values(const gw_frame *f, const gw_field *fd, gw_categories *cats, double *vals);

/* ------------------------------------------------------------- colour maps */

typedef enum gw_cmap {
  GW_CMAP_VIRIDIS = 0,    /* perceptually uniform, dark blue -> yellow */
  GW_CMAP_CATEGORICAL = 1 /* Okabe-Ito colour-blind-safe palette, one colour per integer */
} gw_cmap;

/* Parse "viridis" or "categorical". */
gw_status gw_cmap_parse(const char *name, gw_cmap *out);

/* Colour of t in [0, 1] (clamped) on a continuous map. */
void gw_cmap_eval(gw_cmap map, double t, float rgb[3]);

/* Colour of category k (k >= 0; names "fcc", "hcp", ... get fixed colours through cats). */
void gw_cmap_category(const gw_categories *cats, int k, float rgb[3]);

/* Map n values into rgb (n x 3): continuous maps scale [lo, hi] to [0, 1]. */
void gw_cmap_apply(gw_cmap map, const gw_categories *cats, double lo, double hi, size_t n,
                   const double *vals, float *rgb);

/* Up to max "nice" tick values in [lo, hi] into ticks; returns how many. */
int gw_nice_ticks(double lo, double hi, int max, double *ticks);

/* -------------------------------------------------------------------- text */

typedef struct gw_font gw_font;

/* Open a TrueType font: path, or NULL for DejaVu Sans (Debian path, then fontconfig). */
gw_status gw_font_open(const char *path, gw_font **out);

/* Close a font. NULL is allowed. */
void gw_font_free(gw_font *f);

/* Width, ascent and descent (pixels) of UTF-8 text at size px. */
gw_status gw_text_measure(gw_font *f, int px, const char *text, int *w, int *ascent, int *descent);

/* Draw UTF-8 text with its baseline starting at (x, y), blended in colour rgb. */
gw_status gw_text_draw(gw_image *img, gw_font *f, int px, int x, int y, const char *text,
                       const float rgb[3]);

/* --------------------------------------------------------------------- PNG */

/* One tEXt chunk. */
typedef struct gw_png_text {
  const char *key; /* 1..79 Latin-1 characters */
  const char *value;
} gw_png_text;

/* Write img as an 8-bit RGB PNG with text chunks, atomically (temporary name, then rename). */
gw_status gw_png_write(const char *path, const gw_image *img, const gw_png_text *text, int ntext);

/* Read a PNG into img (RGBA); if keys is non-NULL, copy tEXt value of keys[k] into vals[k]
 * (malloc'd, NULL when absent). */
gw_status gw_png_read(const char *path, gw_image *img, int nkeys, const char *const *keys,
                      char **vals);

/* ------------------------------------------------------------------ strips */

#define GW_STRIP_MAX_PANELS 64

/* One panel: the frame to draw, how to colour it, its label and view.  The strings and the
 * frame belong to the caller. */
typedef struct gw_panel {
  const gw_frame *frame;
  char *label;            /* text under the panel (NULL or "" none) */
  char field[GW_KEY_MAX]; /* colour field (gw_field_resolve) */
  gw_cmap cmap;
  int cmap_set;    /* colormap given; else categorical for category fields */
  double range[2]; /* colour range, used when range_set */
  int range_set;
  gw_view_kind view;
  double used_range[2];  /* out: the colour range drawn */
  gw_render_stats stats; /* out: culling counts and times of this panel */
} gw_panel;

/* What a failed strip failed at, so a caller can point at the setting behind it. */
typedef enum gw_strip_part {
  GW_STRIP_NOWHERE = 0, /* nothing a setting caused (out of memory, text) */
  GW_STRIP_SIZE = 1,    /* the panel size */
  GW_STRIP_FONT = 2,    /* the font */
  GW_STRIP_FIELD = 3,   /* a panel's colour field */
  GW_STRIP_DRAW = 4     /* drawing a panel */
} gw_strip_part;

/* A strip: shared settings and its panels, laid out in order. */
typedef struct gw_strip {
  gw_render_params params; /* panel size, quality, view, lights */
  char *font;              /* font path (NULL = DejaVu Sans) */
  int font_px;             /* label size in pixels */
  char *title;             /* title over the strip (NULL or "" none) */
  int columns;             /* panels per row (0 = all in one row) */
  int colorbar;            /* draw a colour bar (or a category legend) */
  char *colorbar_title;    /* its title (NULL or "" = the field name) */
  int npanel;
  gw_panel panel[GW_STRIP_MAX_PANELS];
  gw_strip_part fail_part; /* out, on failure: what failed */
  int fail_panel;          /* out, on failure: the panel at fault (-1: the strip) */
} gw_strip;

/* Defaults: 300 x 600 panels, labels of 18 pixels, a colour bar, no panels. */
void gw_strip_init(gw_strip *s);

/* Add a panel coloured by height in the strip's view and return it (NULL when full). */
gw_panel *gw_strip_add_panel(gw_strip *s);

/* The most pixels the panels of one strip may hold together: 2^28, one 16384 x 16384 panel
 * (1 GiB as RGBA; every panel is kept until the page is laid out, and the page repeats them). */
#define GW_STRIP_MAX_PIXELS (1LL << 28)

/* Check the panel size and the pixel limit (before any frame is read). */
gw_status gw_strip_check(gw_strip *s);

/* The viewing height all panels share: params.zmax when set, else the top of the highest
 * sphere of any panel's frame. */
double gw_strip_view_height(const gw_strip *s);

/* Render every panel of s with r and lay them out into out (labels, title, colour bar).
 * Panels colouring by the same field share one range, and all share one viewing height. */
gw_status gw_strip_render(gw_renderer *r, gw_strip *s, gw_image *out);

/* ------------------------------------------------------------------ movies */

/* A movie being written (render/movie.c, FFmpeg's libavcodec and libavformat). */
typedef struct gw_movie gw_movie;

/* True if path names a movie format: .mp4 (H.264), .webm (VP9), .mkv (lossless FFV1). */
int gw_movie_format_known(const char *path);

/* Start a movie of w x h RGBA images at fps frames per second, written atomically. */
gw_status gw_movie_open(const char *path, int w, int h, int fps, gw_movie **out);

/* Encode the next image (w x h, as opened). */
gw_status gw_movie_add(gw_movie *m, const gw_image *img);

/* Finish the movie and put it in place when ok, else remove it; frees m (NULL is allowed). */
gw_status gw_movie_close(gw_movie *m, int ok);

#ifdef __cplusplus
}
#endif

#endif /* GW_RENDER_H */
