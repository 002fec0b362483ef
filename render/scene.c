/* render/scene.c -- reading an INI scene file with libinih, keeping the line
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
    if (*p == '[' && t->nsec < GW_SCENE_MAX_PANELS + 1) {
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
      t->st = gw_error_at(GW_ERR_FORMAT, t->path, t->line, "key \"%s\" given twice in [%s] "
                          "(first at line %ld)", name, s->name, s->kv[k].line);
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
                       GW_SCENE_MAX_PANELS);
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
