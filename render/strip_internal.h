/* render/strip_internal.h -- what strip.c hands to layout.c. */
#ifndef GW_RENDER_STRIP_INTERNAL_H
#define GW_RENDER_STRIP_INTERNAL_H

#include "gw_render.h"

/* The field values and pictures of a strip's panels. */
typedef struct gw_strip_data {
  gw_field field[GW_STRIP_MAX_PANELS]; /* each panel's field, resolved once */
  double *vals[GW_STRIP_MAX_PANELS];   /* panel k's frame->n field values */
  gw_image img[GW_STRIP_MAX_PANELS];   /* rendered panels */
  gw_categories cats;                  /* names of categories, all panels */
  gw_font *font;
} gw_strip_data;

/* gw_strip_render with the panels drawn on `threads` threads, each with its own GL context
 * (0: two when there are two cores; strip.c); exposed for the tests. */
gw_status gw_strip_render_threads(gw_renderer *r, gw_strip *s, gw_image *out, int threads);

/* Compose panels, labels, title and colour bar into out (layout.c). */
gw_status gw_strip_layout(const gw_strip *s, const gw_strip_data *d, gw_image *out);

#endif /* GW_RENDER_STRIP_INTERNAL_H */
