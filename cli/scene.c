/* cli/scene.c -- reading an INI scene file with libinih, keeping the line
 * of every key so later errors (a missing trajectory, no frame near an
 * amplitude, an unknown field) can still name file:line.
 *
 * inih, as Debian builds it, does not pass line numbers to the handler, so we
 * feed it through our own fgets-style reader that counts lines and notices
 * section headers itself; the handler runs while that line is current.  That
 * also lets several sections share the name [panel].  Values are kept as text
 * with their lines and turned into settings afterwards (scene_keys.c), so a
 * [scene] key may come after the panels it applies to.
 */
#include <ctype.h>
#include <ini.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene_internal.h"

/* fgets for inih that counts physical lines and records [section] headers */
static char *reader(char *str, int num, void *stream)
{
  gw_scene_text *t = stream;
  char *got = fgets(str, num, t->fp);
  if (!got) {
    return NULL;
  }
  if (t->at_line_start) {
    t->line++;
    const char *p = got;
    while (isspace((unsigned char)*p)) {
      p++;
    }
    if (*p == '[' && t->nsec < GW_STRIP_MAX_PANELS + 1) {
      gw_scene_section *s = &t->sec[t->nsec++];
      const char *end = strchr(p, ']');
      size_t len = end ? (size_t)(end - p - 1) : strlen(p + 1);
      len = len < GW_KEY_MAX - 1 ? len : GW_KEY_MAX - 1;
      memcpy(s->name, p + 1, len);
      s->name[len] = '\0';
      s->line = t->line;
      t->current = t->nsec - 1;
    } else if (*p == '[') {
      t->overflow_line = t->line;
    }
  }
  size_t len = strlen(got);
  t->at_line_start = len > 0 && got[len - 1] == '\n';
  return got;
}

static gw_status push_kv(gw_scene_section *s, const char *key, const char *value, long line)
{
  if (s->n == s->cap) {
    int cap = s->cap ? 2 * s->cap : 16;
    gw_scene_kv *kv = realloc(s->kv, (size_t)cap * sizeof *kv);
    if (!kv) {
      return gw_error(GW_ERR_NOMEM, "out of memory reading a scene");
    }
    s->kv = kv;
    s->cap = cap;
  }
  gw_scene_kv *kv = &s->kv[s->n];
  snprintf(kv->key, sizeof kv->key, "%s", key);
  kv->value = strdup(value);
  kv->line = line;
  if (!kv->value) {
    return gw_error(GW_ERR_NOMEM, "out of memory reading a scene");
  }
  s->n++;
  return GW_OK;
}

/* a section's kind: 0 scene, 1 panel, -1 unknown */
static int section_kind(const char *name)
{
  if (!strcmp(name, "scene")) {
    return 0;
  }
  return !strncmp(name, "panel", 5) && (name[5] == '\0' || name[5] == ' ') ? 1 : -1;
}

/* inih callback: check the key belongs to its section and keep it */
static int on_key(void *user, const char *section, const char *name, const char *value)
{
  gw_scene_text *t = user;
  (void)section;
  if (t->st != GW_OK) {
    return 0;
  }
  if (t->current < 0) {
    t->st = gw_error_at(GW_ERR_FORMAT, t->path, t->line,
                        "key \"%s\" before any [scene] or [panel] section", name);
    return 0;
  }
  gw_scene_section *s = &t->sec[t->current];
  if (section_kind(s->name) < 0) {
    t->st = gw_error_at(GW_ERR_FORMAT, t->path, s->line,
                        "unknown section [%s] (valid: [scene], [panel] or [panel NAME])", s->name);
    return 0;
  }
  if (!gw_scene_key_known(s, name)) {
    char valid[1024];
    gw_scene_key_list(s, valid, sizeof valid);
    t->st = gw_error_at(GW_ERR_FORMAT, t->path, t->line, "unknown key \"%s\" in [%s] (valid: %s)",
                        name, s->name, valid);
    return 0;
  }
  for (int k = 0; k < s->n; k++) {
    if (!strcmp(s->kv[k].key, name)) {
      t->st = gw_error_at(GW_ERR_FORMAT, t->path, t->line,
                          "key \"%s\" given twice in [%s] "
                          "(first at line %ld)",
                          name, s->name, s->kv[k].line);
      return 0;
    }
  }
  t->st = push_kv(s, name, value, t->line);
  return t->st == GW_OK;
}

static gw_status check_sections(gw_scene_text *t)
{
  int nscene = 0;
  for (int k = 0; k < t->nsec; k++) {
    t->sec[k].kind = section_kind(t->sec[k].name);
    if (t->sec[k].kind < 0) {
      return gw_error_at(GW_ERR_FORMAT, t->path, t->sec[k].line,
                         "unknown section [%s] (valid: [scene], [panel] or [panel NAME])",
                         t->sec[k].name);
    }
    if (t->sec[k].kind == 0 && ++nscene > 1) {
      return gw_error_at(GW_ERR_FORMAT, t->path, t->sec[k].line, "a second [scene] section");
    }
  }
  if (t->overflow_line) {
    return gw_error_at(GW_ERR_FORMAT, t->path, t->overflow_line, "more than %d panels",
                       GW_STRIP_MAX_PANELS);
  }
  return GW_OK;
}

/* read the file into sections of (key, value, line) */
static gw_status read_text(gw_scene_text *t)
{
  t->fp = fopen(t->path, "r");
  if (!t->fp) {
    return gw_error_at(GW_ERR_IO, t->path, 0, "cannot open the scene file");
  }
  ini_allow_multiline = 0; /* an indented line is an error, not a hidden continuation */
  ini_stop_on_first_error = 1;
  t->at_line_start = 1;
  t->current = -1;
  int rc = ini_parse_stream(reader, t, on_key, t);
  fclose(t->fp);
  t->fp = NULL;
  if (t->st != GW_OK) {
    return t->st;
  }
  if (rc > 0) {
    return gw_error_at(GW_ERR_FORMAT, t->path, rc, "not a \"key = value\" line or [section]");
  }
  if (rc < 0) {
    return gw_error_at(GW_ERR_IO, t->path, 0, "cannot read the scene file");
  }
  return check_sections(t);
}

static void free_text(gw_scene_text *t)
{
  for (int k = 0; k < t->nsec; k++) {
    for (int j = 0; j < t->sec[k].n; j++) {
      free(t->sec[k].kv[j].value);
    }
    free(t->sec[k].kv);
  }
}

gw_status gw_scene_load(const char *path, gw_scene *s)
{
  gw_scene_init(s);
  s->path = strdup(path);
  gw_scene_text *t = calloc(1, sizeof *t);
  if (!s->path || !t) {
    free(t);
    return gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
  }
  t->path = path;
  gw_status st = read_text(t);
  if (st == GW_OK) {
    st = gw_scene_apply(t, s);
  }
  free_text(t);
  free(t);
  if (st != GW_OK) {
    gw_scene_free(s);
  }
  return st;
}

/* ------------------------------------------------------------ life cycle */

void gw_scene_init(gw_scene *s)
{
  memset(s, 0, sizeof *s);
  gw_strip_init(&s->strip);
  s->read = gw_read_opts_default();
  s->backend = GW_BACKEND_OSMESA;
}

int gw_scene_add_panel(gw_scene *s, const char *name)
{
  if (!gw_strip_add_panel(&s->strip)) {
    return -1;
  }
  int k = s->strip.npanel - 1;
  gw_scene_panel *p = &s->panel[k];
  memset(p, 0, sizeof *p);
  snprintf(p->name, sizeof p->name, "%s", name);
  gw_select_init(&p->sel);
  p->frame_index = -1;
  return k;
}

void gw_scene_free(gw_scene *s)
{
  for (int k = 0; k < s->strip.npanel; k++) {
    free(s->panel[k].input);
    gw_select_free(&s->panel[k].sel);
    gw_frame_free(s->panel[k].frame);
    free(s->strip.panel[k].label);
  }
  free(s->path);
  free(s->strip.font);
  free(s->strip.title);
  free(s->strip.colorbar_title);
  memset(s, 0, sizeof *s);
}

/* ------------------------------------------------------------ tEXt */

/* printf at buf + *at, never past len (the text is cut instead) */
static void append(char *buf, size_t len, size_t *at, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void append(char *buf, size_t len, size_t *at, const char *fmt, ...)
{
  if (*at + 1 >= len) {
    return;
  }
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(buf + *at, len - *at, fmt, ap);
  va_end(ap);
  *at = n < 0 ? *at : (*at + (size_t)n < len ? *at + (size_t)n : len - 1);
}

/* the list of panel inputs (k = 2), frames (3) or fields (4), each distinct once */
static void panel_list(const gw_scene *s, int k, char *buf, size_t len, size_t *at)
{
  for (int j = 0; j < s->strip.npanel; j++) {
    const gw_scene_panel *p = &s->panel[j];
    const char *field = s->strip.panel[j].field;
    int dup = 0;
    for (int i = 0; i < j && k != 3; i++) {
      dup |=
          k == 2 ? !strcmp(s->panel[i].input, p->input) : !strcmp(s->strip.panel[i].field, field);
    }
    if (dup) {
      continue;
    }
    if (k == 2) {
      append(buf, len, at, "%s%s", j ? ";" : "", p->input);
    } else if (k == 3) {
      append(buf, len, at, "%s%ld", j ? "," : "", p->frame_index);
    } else {
      append(buf, len, at, "%s%s", j ? "," : "", field);
    }
  }
}

int gw_scene_describe(const gw_scene *s, gw_png_text *text, int max, char *buf, size_t len)
{
  static const char *const keys[] = {"Software", "version", "input", "frames",
                                     "field",    "range",   "view",  "scene"};
  const gw_panel *p0 = &s->strip.panel[0];
  size_t at = 0;
  int n = max < 8 ? max : 8;
  for (int k = 0; k < n; k++) {
    text[k].key = keys[k];
    text[k].value = buf + at;
    if (k == 0) {
      append(buf, len, &at, "granwave %s", gw_version());
    } else if (k == 1) {
      append(buf, len, &at, "%s", gw_version());
    } else if (k == 5) {
      append(buf, len, &at, "%.17g %.17g", p0->used_range[0], p0->used_range[1]);
    } else if (k == 6) {
      append(buf, len, &at, "%s", gw_view_name(p0->view));
    } else if (k == 7) {
      append(buf, len, &at, "%s", s->path ? s->path : "(command line)");
    } else {
      panel_list(s, k, buf, len, &at);
    }
    at = at + 1 < len ? at + 1 : len - 1; /* step past this value's NUL */
  }
  return n;
}
