/* cli/scene.h -- the scenes of granwave render: a strip described by an INI scene file
 * (scene.c reads it, scene_keys.c applies its keys) or built from command-line options,
 * the trajectories its panels read (scene_frames.c), and errors that name the file and
 * the line of the key behind them.  What is drawn is a gw_strip (render/gw_render.h);
 * the scene adds where its frames come from. */
#ifndef GW_CLI_SCENE_H
#define GW_CLI_SCENE_H

#include <stddef.h>

#include "gw_render.h"

/* Where one panel's frame comes from, and the lines of its keys (0: not in a file). */
typedef struct gw_scene_panel {
  char name[GW_KEY_MAX]; /* section name ("panel irr-0.3") */
  long sec_line;         /* line of the section header */
  char *input;           /* trajectory path (resolved against the scene's folder) */
  long input_line;
  gw_select sel;    /* exactly one frame: by index, shake or amplitude */
  long sel_line;    /* line of the key that selects the frame */
  long field_line;  /* line of the color key */
  long frame_index; /* out: the frame the selection resolved to */
  gw_frame *frame;  /* out: that frame, read by gw_scene_read (owned here) */
} gw_scene_panel;

/* A strip and the trajectories behind it. */
typedef struct gw_scene {
  char *path;     /* the scene file (NULL: built from command-line options) */
  gw_strip strip; /* what is drawn; strip.panel[k] draws panel[k]'s frame */
  long size_line; /* line of width/height */
  long font_line;
  gw_read_opts read; /* how to read the trajectories */
  gw_backend backend;
  gw_scene_panel panel[GW_STRIP_MAX_PANELS];
} gw_scene;

/* An empty scene with defaults (gw_strip_init, OSMesa, default reading). */
void gw_scene_init(gw_scene *s);

/* Add a panel named name with the strip's defaults; its index, or -1 when full. */
int gw_scene_add_panel(gw_scene *s, const char *name);

/* Parse an INI scene file; errors name file:line (unknown keys, bad values). */
gw_status gw_scene_load(const char *path, gw_scene *s);

/* Check the strip's size, resolve every panel's selection on frame headers and read just
 * the selected frames, streaming each input once; errors name the key's line. */
gw_status gw_scene_read(gw_scene *s);

/* Render the strip of a read scene into out; errors name the line of the setting behind. */
gw_status gw_scene_render(gw_renderer *r, gw_scene *s, gw_image *out);

/* The current error st again, located at line of the scene file (as it is without a file);
 * a bad value in a scene file is bad input, so GW_ERR_ARG becomes GW_ERR_FORMAT. */
gw_status gw_scene_at(const gw_scene *s, long line, gw_status st);

/* The tEXt chunks describing a rendered scene (into text, using buf of size len). */
int gw_scene_describe(const gw_scene *s, gw_png_text *text, int max, char *buf, size_t len);

/* Free everything a scene owns, its frames too. */
void gw_scene_free(gw_scene *s);

#endif /* GW_CLI_SCENE_H */
