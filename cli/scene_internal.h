/* cli/scene_internal.h -- a scene file as text, between reading (scene.c) and applying
 * (scene_keys.c). */
#ifndef GW_CLI_SCENE_INTERNAL_H
#define GW_CLI_SCENE_INTERNAL_H

#include <stdio.h>

#include "scene.h"

/* one key = value with its line */
typedef struct gw_scene_kv {
  char key[GW_KEY_MAX];
  char *value;
  long line;
} gw_scene_kv;

/* one [section] in file order */
typedef struct gw_scene_section {
  char name[GW_KEY_MAX];
  long line; /* line of the header */
  int kind;  /* 0 [scene], 1 [panel ...] */
  int n, cap;
  gw_scene_kv *kv;
} gw_scene_section;

/* the whole file while it is read */
typedef struct gw_scene_text {
  const char *path;
  FILE *fp;
  long line;         /* physical line being parsed */
  int at_line_start; /* the next fgets starts a new physical line */
  int current;       /* section of the line being parsed, -1 before any */
  int nsec;
  gw_scene_section sec[GW_STRIP_MAX_PANELS + 1];
  long overflow_line; /* a section header past the limit */
  gw_status st;       /* first error met by the handler */
} gw_scene_text;

/* True if key may appear in section s. */
int gw_scene_key_known(const gw_scene_section *s, const char *key);

/* The keys valid in section s, comma-separated, into buf. */
void gw_scene_key_list(const gw_scene_section *s, char *buf, size_t len);

/* Turn the text into settings and panels, with file:line on every bad value. */
gw_status gw_scene_apply(const gw_scene_text *t, gw_scene *s);

#endif /* GW_CLI_SCENE_INTERNAL_H */
