/* cli/scene_keys.c -- the keys of a scene file and what each one sets.
 *
 * [scene] holds the settings shared by the strip; [panel] sections (any number,
 * named "panel" or "panel NAME") each pick one frame.  Keys marked "both" may
 * stand in [scene] as a default for every panel and be overridden per panel.
 * Paths are relative to the scene file's folder.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene_internal.h"

enum { IN_SCENE = 1, IN_PANEL = 2, IN_BOTH = 3 };

static const struct {
  const char *name;
  int where;
} keys[] = {{"input", IN_BOTH},         {"color", IN_BOTH},
            {"colormap", IN_BOTH},      {"range", IN_BOTH},
            {"view", IN_BOTH},          {"branch", IN_BOTH},
            {"ramp", IN_BOTH},          {"tol", IN_BOTH},
            {"frame", IN_PANEL},        {"shake", IN_PANEL},
            {"amplitude", IN_PANEL},    {"label", IN_PANEL},
            {"format", IN_SCENE},       {"diameter", IN_SCENE},
            {"width", IN_SCENE},        {"height", IN_SCENE},
            {"aa", IN_SCENE},           {"ao", IN_SCENE},
            {"ao_strength", IN_SCENE},  {"ao_range", IN_SCENE},
            {"outline", IN_SCENE},      {"outline_width", IN_SCENE},
            {"outline_jump", IN_SCENE}, {"azimuth", IN_SCENE},
            {"elevation", IN_SCENE},    {"distance", IN_SCENE},
            {"fov", IN_SCENE},          {"zmax", IN_SCENE},
            {"replicas", IN_SCENE},     {"slab", IN_SCENE},
            {"cut", IN_SCENE},          {"background", IN_SCENE},
            {"light", IN_SCENE},        {"ambient", IN_SCENE},
            {"diffuse", IN_SCENE},      {"specular", IN_SCENE},
            {"shininess", IN_SCENE},    {"cull", IN_SCENE},
            {"colorbar", IN_SCENE},     {"colorbar_title", IN_SCENE},
            {"title", IN_SCENE},        {"columns", IN_SCENE},
            {"font", IN_SCENE},         {"font_size", IN_SCENE},
            {"backend", IN_SCENE}};

static int where_of(const gw_scene_section *s)
{
  return s->kind == 1 || !strncmp(s->name, "panel", 5) ? IN_PANEL : IN_SCENE;
}

int gw_scene_key_known(const gw_scene_section *s, const char *key)
{
  for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
    if (!strcmp(keys[k].name, key) && (keys[k].where & where_of(s))) {
      return 1;
    }
  }
  return 0;
}

void gw_scene_key_list(const gw_scene_section *s, char *buf, size_t len)
{
  size_t at = 0;
  buf[0] = '\0';
  for (size_t k = 0; k < sizeof keys / sizeof keys[0] && at + 24 < len; k++) {
    if (keys[k].where & where_of(s)) {
      at += (size_t)snprintf(buf + at, len - at, "%s%s", at ? ", " : "", keys[k].name);
    }
  }
}

/* ------------------------------------------------------------ values */

/* the value of key in section s (NULL if absent) */
static const gw_scene_kv *find(const gw_scene_section *s, const char *key)
{
  for (int k = 0; s && k < s->n; k++) {
    if (!strcmp(s->kv[k].key, key)) {
      return &s->kv[k];
    }
  }
  return NULL;
}

/* up to n numbers separated by spaces, commas or colons; returns how many */
static int numbers(const char *text, double *out, int n)
{
  char buf[256];
  snprintf(buf, sizeof buf, "%s", text);
  int k = 0;
  char *save = NULL;
  for (char *t = strtok_r(buf, " \t,:", &save); t; t = strtok_r(NULL, " \t,:", &save)) {
    if (k == n || gw_parse_double(t, &out[k]) != GW_OK) {
      return -1;
    }
    k++;
  }
  return k;
}

static gw_status bad(const char *path, const gw_scene_kv *kv, const char *want)
{
  return gw_error_at(GW_ERR_FORMAT, path, kv->line, "%s = \"%s\": expected %s", kv->key, kv->value,
                     want);
}

static gw_status get_numbers(const char *path, const gw_scene_kv *kv, double *out, int n, double lo,
                             double hi, const char *want)
{
  if (!kv) {
    return GW_OK;
  }
  double v[4];
  if (numbers(kv->value, v, n) != n) {
    return bad(path, kv, want);
  }
  for (int k = 0; k < n; k++) {
    if (!(v[k] >= lo && v[k] <= hi)) {
      return bad(path, kv, want);
    }
    out[k] = v[k];
  }
  return GW_OK;
}

static gw_status get_int(const char *path, const gw_scene_kv *kv, int *out, int lo, int hi,
                         const char *want)
{
  double v = *out;
  gw_status st = get_numbers(path, kv, &v, 1, lo, hi, want);
  if (st == GW_OK && kv && v != floor(v)) {
    return bad(path, kv, want);
  }
  *out = (int)v;
  return st;
}

static gw_status get_bool(const char *path, const gw_scene_kv *kv, int *out)
{
  if (!kv) {
    return GW_OK;
  }
  const char *v = kv->value;
  if (!strcmp(v, "yes") || !strcmp(v, "on") || !strcmp(v, "true") || !strcmp(v, "1")) {
    *out = 1;
  } else if (!strcmp(v, "no") || !strcmp(v, "off") || !strcmp(v, "false") || !strcmp(v, "0")) {
    *out = 0;
  } else {
    return bad(path, kv, "yes or no");
  }
  return GW_OK;
}

/* "#rrggbb", "white", "black" or three numbers in 0..1 */
static gw_status get_rgb(const char *path, const gw_scene_kv *kv, float rgb[3])
{
  if (!kv) {
    return GW_OK;
  }
  const char *v = kv->value;
  unsigned x;
  double d[3];
  if (!strcmp(v, "white") || !strcmp(v, "black")) {
    rgb[0] = rgb[1] = rgb[2] = v[0] == 'w' ? 1.0f : 0.0f;
  } else if (v[0] == '#' && strlen(v) == 7 && sscanf(v + 1, "%6x", &x) == 1) {
    rgb[0] = (float)((x >> 16) & 255) / 255.0f;
    rgb[1] = (float)((x >> 8) & 255) / 255.0f;
    rgb[2] = (float)(x & 255) / 255.0f;
  } else if (get_numbers(path, kv, d, 3, 0, 1, "") == GW_OK) {
    for (int k = 0; k < 3; k++) {
      rgb[k] = (float)d[k];
    }
  } else {
    return bad(path, kv, "#rrggbb, white, black or three numbers in 0..1");
  }
  return GW_OK;
}

static gw_status get_str(const gw_scene_kv *kv, char **out)
{
  if (!kv) {
    return GW_OK;
  }
  char *v = strdup(kv->value);
  if (!v) {
    return gw_error(GW_ERR_NOMEM, "out of memory reading a scene");
  }
  free(*out);
  *out = v;
  return GW_OK;
}

/* path relative to the scene's folder unless absolute */
static gw_status get_path(const char *scene, const gw_scene_kv *kv, char **out)
{
  if (!kv) {
    return GW_OK;
  }
  const char *slash = strrchr(scene, '/');
  size_t dir = kv->value[0] == '/' || !slash ? 0 : (size_t)(slash - scene + 1);
  char *v = malloc(dir + strlen(kv->value) + 1);
  if (!v) {
    return gw_error(GW_ERR_NOMEM, "out of memory reading a scene");
  }
  memcpy(v, scene, dir);
  strcpy(v + dir, kv->value);
  free(*out);
  *out = v;
  return GW_OK;
}

/* ------------------------------------------------------------ [scene] */

static gw_status apply_quality(const char *path, const gw_scene_section *sc, gw_render_params *p)
{
  double d[3];
  gw_status st = get_int(path, find(sc, "aa"), &p->aa, 1, 4, "an integer 1..4");
  if (st == GW_OK)
    st = get_bool(path, find(sc, "ao"), &p->ao);
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "ao_strength"), &p->ao_strength, 1, 0, 1, "a number in 0..1");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "ao_range"), &p->ao_range, 1, 1, 10, "a distance 1..10");
  if (st == GW_OK)
    st = get_bool(path, find(sc, "outline"), &p->outline);
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "outline_width"), &p->outline_px, 1, 0, 20, "pixels 0..20");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "outline_jump"), &p->outline_jump, 1, 0, 100,
                     "a depth jump >= 0");
  if (st == GW_OK)
    st = get_rgb(path, find(sc, "background"), p->background);
  if (st == GW_OK && find(sc, "light")) {
    st = get_numbers(path, find(sc, "light"), d, 3, -1e6, 1e6, "a direction x y z");
    for (int k = 0; k < 3; k++) {
      p->light[k] = (float)d[k];
    }
  }
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "ambient"), &p->ambient, 1, 0, 2, "a number 0..2");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "diffuse"), &p->diffuse, 1, 0, 2, "a number 0..2");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "specular"), &p->specular, 1, 0, 2, "a number 0..2");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "shininess"), &p->shininess, 1, 1, 1000, "a number 1..1000");
  if (st == GW_OK)
    st = get_bool(path, find(sc, "cull"), &p->cull);
  return st;
}

static gw_status apply_camera(const char *path, const gw_scene_section *sc, gw_render_params *p)
{
  double d[2];
  gw_status st = get_numbers(path, find(sc, "azimuth"), &p->azimuth, 1, -360, 360, "degrees");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "elevation"), &p->elevation, 1, -90, 90, "degrees -90..90");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "distance"), &p->distance, 1, 0, 1e9, "a distance >= 0");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "fov"), &p->fov, 1, 1, 170, "degrees 1..170");
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "zmax"), &p->zmax, 1, 0, 1e9, "a height >= 0");
  if (st == GW_OK && find(sc, "replicas")) {
    st = get_numbers(path, find(sc, "replicas"), d, 2, 1, 16, "two counts 1..16 (x y)");
    if (st == GW_OK && (d[0] != floor(d[0]) || d[1] != floor(d[1]))) {
      st = bad(path, find(sc, "replicas"), "two counts 1..16 (x y)");
    }
    if (st == GW_OK) { /* d is not set on a bad value: found by tests/fuzz/fuzz_scene */
      p->replicas[0] = (int)d[0];
      p->replicas[1] = (int)d[1];
    }
  }
  if (st == GW_OK && find(sc, "slab")) {
    st = get_numbers(path, find(sc, "slab"), d, 2, -1e9, 1e9, "y range LO HI");
    p->slab = 1;
    p->slab_lo = d[0];
    p->slab_hi = d[1];
    if (st == GW_OK && !(d[1] > d[0])) {
      st = bad(path, find(sc, "slab"), "LO < HI");
    }
  }
  if (st == GW_OK && find(sc, "cut")) {
    st = get_numbers(path, find(sc, "cut"), d, 2, -1e9, 1e9, "X Y (drops x > X and y < Y)");
    p->cut = 1;
    p->cut_x = d[0];
    p->cut_y = d[1];
  }
  return st;
}

static gw_status apply_layout(const gw_scene_text *t, const gw_scene_section *sc, gw_scene *s)
{
  const char *path = t->path;
  const gw_scene_kv *kv;
  gw_status st =
      get_int(path, find(sc, "width"), &s->strip.params.width, 1, 16384, "pixels 1..16384");
  if (st == GW_OK)
    st = get_int(path, find(sc, "height"), &s->strip.params.height, 1, 16384, "pixels 1..16384");
  kv = find(sc, "width") ? find(sc, "width") : find(sc, "height");
  s->size_line = kv ? kv->line : 0;
  if (st == GW_OK)
    st = get_bool(path, find(sc, "colorbar"), &s->strip.colorbar);
  if (st == GW_OK)
    st = get_str(find(sc, "colorbar_title"), &s->strip.colorbar_title);
  if (st == GW_OK)
    st = get_str(find(sc, "title"), &s->strip.title);
  if (st == GW_OK)
    st = get_int(path, find(sc, "columns"), &s->strip.columns, 0, GW_STRIP_MAX_PANELS, "a count");
  if (st == GW_OK)
    st = get_path(path, find(sc, "font"), &s->strip.font);
  s->font_line = find(sc, "font") ? find(sc, "font")->line : 0;
  if (st == GW_OK)
    st = get_int(path, find(sc, "font_size"), &s->strip.font_px, 4, 200, "pixels 4..200");
  if (st == GW_OK && (kv = find(sc, "backend")) &&
      gw_backend_parse(kv->value, &s->backend) != GW_OK) {
    st = bad(path, kv, "osmesa or egl");
  }
  if (st == GW_OK && (kv = find(sc, "format"))) {
    if (!strcmp(kv->value, "auto")) {
      s->read.format = GW_FORMAT_AUTO;
    } else if (!strcmp(kv->value, "xyz")) {
      s->read.format = GW_FORMAT_XYZ;
    } else if (!strcmp(kv->value, "lammps")) {
      s->read.format = GW_FORMAT_LAMMPS;
    } else {
      st = bad(path, kv, "auto, xyz or lammps");
    }
  }
  if (st == GW_OK)
    st = get_numbers(path, find(sc, "diameter"), &s->read.diameter, 1, 1e-300, 1e300,
                     "a positive diameter");
  return st;
}

/* ------------------------------------------------------------ [panel] */

/* a panel's value, else the [scene] default */
static const gw_scene_kv *pick(const gw_scene_section *ps, const gw_scene_section *sc,
                               const char *key)
{
  const gw_scene_kv *kv = find(ps, key);
  return kv ? kv : find(sc, key);
}

static gw_status apply_select(const char *path, const gw_scene_section *ps,
                              const gw_scene_section *sc, gw_scene_panel *p)
{
  const gw_scene_kv *fr = find(ps, "frame"), *sh = find(ps, "shake"), *am = find(ps, "amplitude");
  const gw_scene_kv *kv = fr ? fr : sh ? sh : am;
  if (!kv || (fr && sh) || (fr && am) || (sh && am)) {
    return gw_error_at(GW_ERR_FORMAT, path, ps->line,
                       "[%s] must pick its frame with exactly one of frame, shake or amplitude",
                       ps->name);
  }
  p->sel_line = kv->line;
  gw_status st = fr   ? gw_select_parse_range(&p->sel, kv->value)
                 : sh ? gw_select_parse_shakes(&p->sel, kv->value)
                      : gw_select_parse_amps(&p->sel, kv->value);
  if (st != GW_OK || (sh && p->sel.nshake != 1) || (am && p->sel.namp != 1) ||
      (fr && p->sel.stop != p->sel.start + 1)) {
    return bad(path, kv, "one frame index, shake or amplitude");
  }
  const gw_scene_kv *b = pick(ps, sc, "branch"), *r = pick(ps, sc, "ramp"),
                    *tol = pick(ps, sc, "tol");
  if (b && strcmp(b->value, "irreversible") && strcmp(b->value, "reversible")) {
    return bad(path, b, "irreversible or reversible");
  }
  if (r && strcmp(r->value, "up") && strcmp(r->value, "down")) {
    return bad(path, r, "up or down");
  }
  snprintf(p->sel.branch, sizeof p->sel.branch, "%s", b ? b->value : "");
  snprintf(p->sel.ramp, sizeof p->sel.ramp, "%s", r ? r->value : "");
  p->sel.tol = 0.01; /* a scene names amplitudes to two decimals */
  return get_numbers(path, tol, &p->sel.tol, 1, 0, 1e9, "a tolerance >= 0");
}

static gw_status apply_panel(const gw_scene_text *t, const gw_scene_section *ps,
                             const gw_scene_section *sc, gw_scene *s)
{
  const char *path = t->path;
  int k = gw_scene_add_panel(s, ps->name);
  if (k < 0) {
    return gw_error_at(GW_ERR_FORMAT, path, ps->line, "more than %d panels", GW_STRIP_MAX_PANELS);
  }
  gw_scene_panel *p = &s->panel[k];
  gw_panel *dp = &s->strip.panel[k]; /* how it is drawn */
  p->sec_line = ps->line;
  const gw_scene_kv *kv = pick(ps, sc, "input");
  if (!kv) {
    return gw_error_at(GW_ERR_FORMAT, path, ps->line,
                       "[%s] has no input (set it here or in [scene])", ps->name);
  }
  p->input_line = kv->line;
  gw_status st = get_path(path, kv, &p->input);
  if (st == GW_OK)
    st = apply_select(path, ps, sc, p);
  if (st == GW_OK)
    st = get_str(find(ps, "label"), &dp->label);
  if (st == GW_OK && (kv = pick(ps, sc, "color"))) {
    snprintf(dp->field, sizeof dp->field, "%s", kv->value);
    p->field_line = kv->line;
  }
  if (st == GW_OK && (kv = pick(ps, sc, "colormap"))) {
    st = gw_cmap_parse(kv->value, &dp->cmap) == GW_OK ? GW_OK
                                                      : bad(path, kv, "viridis or categorical");
    dp->cmap_set = 1;
  }
  if (st == GW_OK && (kv = pick(ps, sc, "range")) && strcmp(kv->value, "auto") != 0) {
    st = get_numbers(path, kv, dp->range, 2, -1e300, 1e300, "LO HI or auto");
    dp->range_set = st == GW_OK && dp->range[1] > dp->range[0];
    if (st == GW_OK && !dp->range_set) {
      st = bad(path, kv, "LO < HI");
    }
  }
  if (st == GW_OK && (kv = pick(ps, sc, "view")) && gw_view_parse(kv->value, &dp->view) != GW_OK) {
    st = bad(path, kv, "side, top or perspective");
  }
  return st;
}

gw_status gw_scene_apply(const gw_scene_text *t, gw_scene *s)
{
  const gw_scene_section *sc = NULL;
  for (int k = 0; k < t->nsec; k++) {
    sc = t->sec[k].kind == 0 ? &t->sec[k] : sc;
  }
  gw_status st = apply_layout(t, sc, s);
  if (st == GW_OK)
    st = apply_quality(t->path, sc, &s->strip.params);
  if (st == GW_OK)
    st = apply_camera(t->path, sc, &s->strip.params);
  for (int k = 0; st == GW_OK && k < t->nsec; k++) {
    if (t->sec[k].kind == 1) {
      st = apply_panel(t, &t->sec[k], sc, s);
    }
  }
  if (st == GW_OK && s->strip.npanel == 0) {
    st = gw_error_at(GW_ERR_FORMAT, t->path, 0, "the scene has no [panel] section");
  }
  return st;
}
