/* render/strip_internal.h -- what strip.c hands to layout.c. */
#ifndef GW_RENDER_STRIP_INTERNAL_H
#define GW_RENDER_STRIP_INTERNAL_H

#include "gw_render.h"

/* The loaded frames, field values and pictures of a scene's panels. */
typedef struct gw_strip_data {
  gw_frame *frame[GW_SCENE_MAX_PANELS];  /* one per panel */
  double *vals[GW_SCENE_MAX_PANELS];     /* frame[k]->n field values */
  gw_image img[GW_SCENE_MAX_PANELS];     /* rendered panels */
  gw_categories cats;                    /* names of string categories, all panels */
  gw_font *font;
} gw_strip_data;

/* gw_strip_render with the panels drawn on `threads` threads, each with its own GL context
 * (0: two when there are two cores; strip.c); exposed for the tests. */
gw_status gw_strip_render_threads(gw_renderer *r, gw_scene *s, gw_image *out, int threads);

/* Compose panels, labels, title and colour bar into out (layout.c). */
gw_status gw_strip_layout(const gw_scene *s, const gw_strip_data *d, gw_image *out);

#endif /* GW_RENDER_STRIP_INTERNAL_H */
