/* cli/cmd_render.c -- granwave render frame|strip|movie: headless PNG snapshots and movies.
 *
 * The renderer colours by what a frame carries.  A colour field that a frame lacks but
 * the order analysis computes (q6, class, psi6, ...) is added here first, as a column,
 * with the code and the options of analyze order --xyz-out (order_cli.c), so a bare
 * trajectory renders as the same trajectory would after analyze order.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "order_cli.h"
#include "scene.h"

static const gw_cmd_info frame_cmd = {
    "render frame", "[options] --in FILE -o OUT.png",
    "Draw one frame of a trajectory as a PNG, off screen (OSMesa or EGL, no display).",
    "Spheres are ray-cast impostors with exact depth, Blinn-Phong light, per-sphere ambient\n"
    "occlusion from neighbour form factors and depth-jump outlines.  --color takes x, y, z\n"
    "(height), id or any per-sphere column of the file (q6, class, ...); string columns\n"
    "are coloured with a colour-blind-safe categorical palette.  An order field the file\n"
    "lacks (q<l>, w<l>, q<l>bar, q<l>w, class, solid, bonds, phi, surface, psi6, psi4) is\n"
    "computed first, as analyze order --xyz-out would with the same options and defaults\n"
    "(--neighbors 12nn, --layer-cut 1, ...).  Pick the frame with --frames I, --shake S or\n"
    "--amplitude A (with --branch, --ramp, --tol); the default is frame 0.  The PNG\n"
    "carries tEXt chunks: version, input, frames, field, range."};

static const gw_cmd_info strip_cmd = {
    "render strip", "[options] --scene SCENE.ini -o STRIP.png",
    "Render the panels of an INI scene file side by side, with labels and a colour bar.",
    "See samples/fig5/README.md for the scene keys.  Errors in the scene name its file\n"
    "and line; nothing is written unless the whole strip was drawn.  Order fields a\n"
    "trajectory lacks are computed as in render frame, with the options below.  All\n"
    "panels together may hold at most 2^28 pixels (one 16384 x 16384 panel, or nine of\n"
    "5461 x 5461)."};

/* "A:B" or "A,B" as two numbers; 0 on success */
static int two_numbers(const char *text, double *a, double *b)
{
  char buf[128];
  snprintf(buf, sizeof buf, "%s", text);
  char *sep = strpbrk(buf, ":,");
  if (!sep) {
    return -1;
  }
  *sep = '\0';
  return gw_parse_double(buf, a) == GW_OK && gw_parse_double(sep + 1, b) == GW_OK ? 0 : -1;
}

static int parse_rgb(const char *text, float rgb[3])
{
  unsigned x;
  if (!strcmp(text, "white") || !strcmp(text, "black")) {
    rgb[0] = rgb[1] = rgb[2] = text[0] == 'w' ? 1.0f : 0.0f;
    return 0;
  }
  if (text[0] == '#' && strlen(text) == 7 && sscanf(text + 1, "%6x", &x) == 1) {
    rgb[0] = (float)((x >> 16) & 255) / 255.0f;
    rgb[1] = (float)((x >> 8) & 255) / 255.0f;
    rgb[2] = (float)(x & 255) / 255.0f;
    return 0;
  }
  return -1;
}

/* the options that shape a panel and its order fields, shared by both subcommands' tables */
/* clang-format off */
#define RENDER_QUALITY_OPTS                                                                     \
  {"backend", 0, "NAME", "osmesa", "GL context: osmesa or egl (EGL surfaceless)", NULL},        \
  {"aa", 0, "N", NULL, "antialiasing 1..4: 2 = 4 samples a pixel shaded once, 3-4 = N x N supersampling [frame: 2; strip: from the scene]", NULL}, \
  {"no-ao", 0, NULL, NULL, "turn ambient occlusion off", NULL},                                  \
  {"no-outline", 0, NULL, NULL, "turn depth-jump outlines off", NULL},                           \
  {"no-cull", 0, NULL, NULL, "draw every sphere (for checking culling)", NULL},                  \
  {"stats", 0, NULL, NULL, "print spheres kept, in view, drawn and times per panel", NULL},     \
  {"quiet", 'q', NULL, NULL, "no progress or summary line", NULL},                             \
  GW_CLI_ORDER_FIELD_OPTS
/* clang-format on */

/* apply RENDER_QUALITY_OPTS; -1 to go on, else an exit status */
static int quality(const gw_cmd_info *cmd, gw_opt *opts, gw_scene *s)
{
  const char *v = gw_cli_str(opts, "backend");
  if (gw_cli_opt(opts, "backend")->value && gw_backend_parse(v, &s->backend) != GW_OK) {
    return gw_cli_usage_error(cmd, "--backend must be osmesa or egl, got \"%s\"", v);
  }
  gw_render_params *p = &s->strip.params;
  long long aa = p->aa;
  if (gw_cli_long(cmd, opts, "aa", 1, 4, &aa) >= 0) {
    return GW_EXIT_USAGE;
  }
  p->aa = (int)aa;
  p->ao = p->ao && !gw_cli_flag(opts, "no-ao");
  p->outline = p->outline && !gw_cli_flag(opts, "no-outline");
  p->cull = p->cull && !gw_cli_flag(opts, "no-cull");
  return -1;
}

/* order field name of frame f computed with the options of plan opts into a column */
static gw_status add_order_field(const gw_order_plan *opts, const char *name, gw_frame *f)
{
  gw_order_plan plan = *opts;
  gw_status st = gw_order_plan_add(&plan, name);
  if (st != GW_OK) {
    return st;
  }
  gw_order_plan_finish(&plan, 0);
  gw_order_frame o;
  st = gw_order_frame_compute(&plan, f, &o);
  if (st == GW_OK) {
    st = gw_order_frame_columns(&plan, &o, f);
  }
  gw_order_frame_release(&o);
  return st;
}

/* the colour fields the frames lack but the order analysis computes, added as columns;
 * any other missing field is left for the renderer to report */
static gw_status add_order_fields(gw_scene *s, const gw_order_plan *opts)
{
  for (int k = 0; k < s->strip.npanel; k++) {
    gw_frame *f = s->panel[k].frame;
    const char *name = s->strip.panel[k].field;
    gw_order_field fd;
    if (gw_frame_find_column(f, name) >= 0 || !gw_order_field_parse(name, &fd)) {
      continue;
    }
    gw_status st = add_order_field(opts, name, f);
    if (st != GW_OK) { /* bad data for the analysis, not a bad command line */
      char msg[1024];
      snprintf(msg, sizeof msg, "%s", gw_error_message());
      st = gw_error(st == GW_ERR_ARG ? GW_ERR_RANGE : st, "computing colour field \"%s\": %s", name,
                    msg);
      const gw_scene_panel *p = &s->panel[k];
      return gw_scene_at(s, p->field_line ? p->field_line : p->sec_line, st);
    }
  }
  return GW_OK;
}

/* read the scene's frames, add missing order fields, render the scene and write the PNG;
 * the exit status */
static int run(const gw_cmd_info *cmd, gw_opt *opts, gw_scene *s, const char *out)
{
  gw_renderer *r = NULL;
  gw_image img = {0};
  double t0 = gw_clock();
  gw_order_plan plan;
  memset(&plan, 0, sizeof plan);
  int rc = gw_cli_order_opts(cmd, opts, &plan);
  if (rc >= 0) {
    return rc;
  }
  gw_status st = gw_scene_read(s);
  if (st == GW_OK) {
    st = add_order_fields(s, &plan);
  }
  if (st == GW_OK) {
    st = gw_renderer_alloc(s->backend, &r);
  }
  if (st == GW_OK) {
    st = gw_scene_render(r, s, &img);
  }
  if (st == GW_OK) {
    char buf[8192];
    gw_png_text text[8];
    int n = gw_scene_describe(s, text, 8, buf, sizeof buf);
    st = gw_png_write(out, &img, text, n);
  }
  rc = st == GW_OK ? GW_EXIT_OK : gw_cli_fail(cmd, st);
  int npanel = s->strip.npanel;
  if (st == GW_OK && gw_cli_flag(opts, "stats")) {
    gw_cli_say(cmd->name, "%s", gw_renderer_describe(r));
    for (int k = 0; k < npanel; k++) {
      const gw_render_stats *x = &s->strip.panel[k].stats;
      gw_cli_say(cmd->name,
                 "%-20s frame %-5ld N %-8zu kept %-8zu in view %-8zu drawn %-8zu "
                 "cull %.4f s  ao %.4f s  gl %.4f s",
                 s->panel[k].name, s->panel[k].frame_index, x->n_in, x->n_kept, x->n_in_view,
                 x->n_drawn, x->t_cull, x->t_ao, x->t_gl);
    }
  }
  if (st == GW_OK) {
    gw_cli_wrote(cmd, gw_cli_flag(opts, "quiet"), t0, "%s (%d x %d, %d panel%s)", gw_cli_shown(out),
                 img.w, img.h, npanel, npanel == 1 ? "" : "s");
  }
  gw_image_free(&img);
  gw_renderer_free(r);
  return rc;
}

static int strip_main(int argc, char **argv)
{
  gw_opt opts[] = {{"scene", 's', "FILE", NULL, "INI scene file", NULL},
                   {"out", 'o', "FILE", NULL, "output PNG", NULL},
                   RENDER_QUALITY_OPTS,
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&strip_cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0) {
    return rc;
  }
  const char *scene = gw_cli_str(opts, "scene"), *out = gw_cli_str(opts, "out");
  if (!scene && npos == 1) {
    scene = pos[0];
  } else if (npos > 0) {
    return gw_cli_usage_error(&strip_cmd, "unexpected argument \"%s\"", pos[0]);
  }
  if (!scene || !out) {
    return gw_cli_usage_error(&strip_cmd, "need --scene FILE and -o OUT.png");
  }
  if ((rc = gw_cli_binary_output(&strip_cmd, out)) >= 0) {
    return rc;
  }
  if (!strcmp(scene, "-")) { /* its paths are relative to its folder: it must be a file */
    return gw_cli_usage_error(&strip_cmd, "a scene is read from a file, not standard input "
                                          "(its input paths are relative to the scene's folder)");
  }
  gw_scene s;
  gw_status st = gw_scene_load(scene, &s);
  if (st != GW_OK) {
    return gw_cli_fail(&strip_cmd, st == GW_ERR_ARG ? GW_ERR_FORMAT : st);
  }
  if ((rc = quality(&strip_cmd, opts, &s)) < 0) {
    rc = run(&strip_cmd, opts, &s, out);
  }
  gw_scene_free(&s);
  return rc;
}

/* the view options of render frame; -1 to go on, else an exit status */
static int view_opts(const gw_cmd_info *c, gw_opt *opts, gw_render_params *p)
{
  const char *v;
  double a, b;
  if ((v = gw_cli_str(opts, "view")) && gw_view_parse(v, &p->view) != GW_OK) {
    return gw_cli_usage_error(c, "--view must be side, top or perspective, got \"%s\"", v);
  }
  if (gw_cli_double(c, opts, "azimuth", &p->azimuth) >= 0 ||
      gw_cli_double(c, opts, "elevation", &p->elevation) >= 0 ||
      gw_cli_double(c, opts, "distance", &p->distance) >= 0 ||
      gw_cli_double(c, opts, "fov", &p->fov) >= 0 ||
      gw_cli_double(c, opts, "zmax", &p->zmax) >= 0) {
    return GW_EXIT_USAGE;
  }
  if ((v = gw_cli_str(opts, "slab"))) {
    if (two_numbers(v, &a, &b) || !(b > a)) {
      return gw_cli_usage_error(c, "--slab needs LO:HI with LO < HI, got \"%s\"", v);
    }
    p->slab = 1;
    p->slab_lo = a;
    p->slab_hi = b;
  }
  if ((v = gw_cli_str(opts, "cut"))) {
    if (two_numbers(v, &a, &b)) {
      return gw_cli_usage_error(c, "--cut needs X:Y, got \"%s\"", v);
    }
    p->cut = 1;
    p->cut_x = a;
    p->cut_y = b;
  }
  if ((v = gw_cli_str(opts, "replicas"))) {
    if (two_numbers(v, &a, &b) || a < 1 || b < 1 || a > 16 || b > 16 || a != (int)a ||
        b != (int)b) {
      return gw_cli_usage_error(c, "--replicas needs NX:NY, each 1..16, got \"%s\"", v);
    }
    p->replicas[0] = (int)a;
    p->replicas[1] = (int)b;
  }
  if ((v = gw_cli_str(opts, "background")) && parse_rgb(v, p->background)) {
    return gw_cli_usage_error(c, "--background needs #rrggbb, white or black, got \"%s\"", v);
  }
  return -1;
}

/* fill the one panel of render frame; -1 to go on, else an exit status */
static int panel_opts(const gw_cmd_info *c, gw_opt *opts, gw_scene *s, const char *in, int all)
{
  int k = gw_scene_add_panel(s, "frame");
  gw_scene_panel *sp = &s->panel[k];
  gw_panel *p = &s->strip.panel[k];
  gw_select_free(&sp->sel);
  int rc = gw_cli_select(c, opts, &sp->sel);
  if (rc >= 0) {
    gw_select_init(&sp->sel);
    return rc;
  }
  if (!all && gw_select_is_all(&sp->sel)) { /* one frame: the first */
    gw_select_parse_range(&sp->sel, "0");
  }
  sp->input = strdup(in);
  const char *v = gw_cli_str(opts, "label");
  p->label = v ? strdup(v) : NULL;
  snprintf(p->field, sizeof p->field, "%s", gw_cli_str(opts, "color"));
  p->view = s->strip.params.view;
  if ((v = gw_cli_str(opts, "colormap"))) {
    if (gw_cmap_parse(v, &p->cmap) != GW_OK) {
      return gw_cli_usage_error(c, "--colormap must be viridis or categorical, got \"%s\"", v);
    }
    p->cmap_set = 1;
  }
  if ((v = gw_cli_str(opts, "range"))) {
    if (two_numbers(v, &p->range[0], &p->range[1]) || !(p->range[1] > p->range[0])) {
      return gw_cli_usage_error(c, "--range needs LO:HI with LO < HI, got \"%s\"", v);
    }
    p->range_set = 1;
  }
  return sp->input ? -1 : gw_cli_fail(c, gw_error(GW_ERR_NOMEM, "out of memory"));
}

/* the options of render frame, which render movie shares */
/* clang-format off */
#define FRAME_OPTS                                                                                \
  {"in", 'i', "FILE", NULL, "input trajectory, '-' for stdin (or give it as an argument)", NULL},               \
  GW_CLI_READ_OPTS,                                                                              \
  GW_CLI_SELECT_OPTS,                                                                            \
  {"color", 'c', "FIELD", "z", "colour by x, y, z, id or a per-sphere column", NULL},            \
  {"range", 0, "LO:HI", NULL, "colour range (default: the frame's min:max)", NULL},              \
  {"colormap", 0, "NAME", NULL, "viridis or categorical (default from the field)", NULL},       \
  {"view", 0, "NAME", "side", "side (along y), top (down z) or perspective", NULL},             \
  {"azimuth", 0, "DEG", "30", "perspective: camera angle about z (0 = from -y)", NULL},         \
  {"elevation", 0, "DEG", "20", "perspective: camera angle above the x-y plane", NULL},         \
  {"distance", 0, "D", NULL, "perspective: camera distance (default: fit)", NULL},              \
  {"fov", 0, "DEG", "30", "perspective: vertical field of view", NULL},                         \
  {"zmax", 0, "Z", NULL, "viewing height (default: top of the spheres)", NULL},                 \
  {"slab", 0, "LO:HI", NULL, "only spheres with LO <= y <= HI", NULL},                          \
  {"cut", 0, "X:Y", NULL, "cut-away: drop spheres with x > X and y < Y", NULL},                 \
  {"replicas", 0, "NX:NY", NULL, "periodic images along x and y", NULL},                        \
  {"width", 'W', "PX", "400", "image width", NULL},                                              \
  {"height", 'H', "PX", "800", "image height", NULL},                                            \
  {"background", 0, "COLOR", "white", "#rrggbb, white or black", NULL},                         \
  {"colorbar", 0, NULL, NULL, "add a colour bar (or category legend)", NULL},                   \
  {"font", 0, "FILE", NULL, "TrueType font (default: DejaVu Sans)", NULL},                      \
  RENDER_QUALITY_OPTS
/* clang-format on */

/* a one-panel scene from the options of render frame (all: every frame selected by
 * default, for a movie); -1 to go on, else an exit status */
static int frame_setup(const gw_cmd_info *cmd, gw_opt *opts, int npos, char **pos, gw_scene *s,
                       int all, const char **inp)
{
  const char *out = gw_cli_str(opts, "out");
  s->strip.params.width = 400;
  s->strip.params.height = 800;
  s->strip.colorbar = gw_cli_flag(opts, "colorbar");
  int rc = gw_cli_read_opts(cmd, opts, &s->read);
  const char *in = NULL;
  if (rc < 0) {
    rc = gw_cli_input(cmd, opts, npos, pos, &in);
  }
  if (rc < 0 && !strcmp(in, "-") && gw_cli_spool_stdin(&in) != GW_OK) {
    rc = gw_cli_runtime_fail(cmd);
  }
  if (rc < 0 && !out) {
    rc = gw_cli_usage_error(cmd, "missing -o %s", all ? "OUT.mp4" : "OUT.png");
  }
  if (rc < 0) {
    rc = gw_cli_binary_output(cmd, out);
  }
  long long w = 400, h = 800;
  if (rc < 0 && (gw_cli_long(cmd, opts, "width", 1, 16384, &w) >= 0 ||
                 gw_cli_long(cmd, opts, "height", 1, 16384, &h) >= 0)) {
    rc = GW_EXIT_USAGE;
  }
  s->strip.params.width = (int)w;
  s->strip.params.height = (int)h;
  const char *font = gw_cli_str(opts, "font");
  s->strip.font = font ? strdup(font) : NULL;
  rc = rc < 0 ? view_opts(cmd, opts, &s->strip.params) : rc;
  rc = rc < 0 ? quality(cmd, opts, s) : rc;
  rc = rc < 0 ? panel_opts(cmd, opts, s, in, all) : rc;
  *inp = in;
  return rc;
}

static int frame_main(int argc, char **argv)
{
  gw_opt opts[] = {FRAME_OPTS,
                   {"out", 'o', "FILE", NULL, "output PNG", NULL},
                   {"label", 0, "TEXT", NULL, "label under the picture", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&frame_cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0) {
    return rc;
  }
  const char *in = NULL;
  gw_scene s;
  gw_scene_init(&s);
  rc = frame_setup(&frame_cmd, opts, npos, pos, &s, 0, &in);
  if (rc < 0) {
    rc = run(&frame_cmd, opts, &s, gw_cli_str(opts, "out"));
  }
  gw_scene_free(&s);
  return rc;
}

/* ------------------------------------------------------------------ movies */

static const gw_cmd_info movie_cmd = {
    "render movie", "[options] --in FILE [selection] -o RUN.mp4",
    "Render the selected frames of a trajectory in sequence into a movie or a PNG series.",
    "The frames are drawn as render frame draws one (every option of render frame applies),\n"
    "with a label per frame from --label's template: {shake}, {A}, {branch}, {ramp},\n"
    "{frame} (the index in the file) and {n} (the movie's frame number).  The colour range\n"
    "and the viewing height are the first frame's unless --range and --zmax fix them, so\n"
    "colours mean the same all through.  OUT.mp4 is H.264, OUT.webm VP9, OUT.mkv lossless\n"
    "FFV1 (the rendered pixels exactly); a name with a printf number (frames/f%05d.png)\n"
    "writes one PNG per frame.  Every frame is selected by default."};

typedef struct movie_ctx {
  gw_opt *opts;
  gw_scene *s;
  gw_order_plan plan; /* the order options, for fields a frame lacks */
  gw_renderer *r;
  gw_movie *movie; /* NULL for a PNG series */
  const char *out;
  const char *label; /* the label template */
  int fps;
  gw_frame *copy; /* the frame being drawn, with any order fields added */
  long long n;    /* frames written */
} movie_ctx;

/* the label of frame f from template t ({shake}, {A}, {branch}, {ramp}, {frame}, {n}) */
static void movie_label(const char *t, const gw_frame *f, long index, long long n, char *buf,
                        size_t size)
{
  size_t k = 0;
  while (*t && k + 1 < size) {
    char val[96] = "";
    const char *close = *t == '{' ? strchr(t, '}') : NULL;
    size_t len = close ? (size_t)(close - t - 1) : 0;
    const gw_meta *m = &f->meta;
#define KEY(name) (len == strlen(name) && !strncmp(t + 1, name, len))
    if (close && KEY("shake")) {
      snprintf(val, sizeof val, "%lld", gw_cli_frame_time(f, index));
    } else if (close && KEY("A")) {
      snprintf(val, sizeof val, m->set & GW_META_A ? "%.4g" : "", m->amplitude);
    } else if (close && KEY("branch")) {
      snprintf(val, sizeof val, "%s", m->set & GW_META_BRANCH ? m->branch : "");
    } else if (close && KEY("ramp")) {
      snprintf(val, sizeof val, "%s", m->set & GW_META_RAMP ? m->ramp : "");
    } else if (close && KEY("frame")) {
      snprintf(val, sizeof val, "%ld", index);
    } else if (close && KEY("n")) {
      snprintf(val, sizeof val, "%lld", n);
    } else {
      buf[k++] = *t++;
      continue;
    }
#undef KEY
    k += (size_t)snprintf(buf + k, size - k, "%s", val);
    k = k < size ? k : size - 1;
    t = close + 1;
  }
  while (k > 0 && buf[k - 1] == ' ') { /* an empty last field leaves no padding */
    k--;
  }
  buf[k] = '\0';
}

/* file n of a PNG series named like frames/f%05d.png (checked by movie_target) */
static void series_path(const char *pattern, long long n, char *buf, size_t size)
{
  const char *pc = strchr(pattern, '%');
  char *end;
  int width = (int)strtol(pc + 1, &end, 10); /* the digits after %, with a leading 0 */
  snprintf(buf, size, "%.*s%0*lld%s", (int)(pc - pattern), pattern, width, n, end + 1);
}

/* one frame of the movie: order fields, label, render, encode (or write its PNG) */
static gw_status movie_frame(const gw_frame *f, long index, void *arg)
{
  movie_ctx *c = arg;
  gw_scene *s = c->s;
  gw_panel *p = &s->strip.panel[0];
  gw_status st = gw_frame_copy(c->copy, f);
  gw_order_field fd;
  if (st == GW_OK && gw_frame_find_column(c->copy, p->field) < 0 &&
      gw_order_field_parse(p->field, &fd)) {
    st = add_order_field(&c->plan, p->field, c->copy);
  }
  char label[256];
  movie_label(c->label, f, index, c->n, label, sizeof label);
  free(p->label);
  p->label = label[0] ? strdup(label) : NULL;
  p->frame = c->copy;
  if (c->n == 0) { /* the first frame's viewing height, and below its range, for all */
    s->strip.params.zmax = gw_strip_view_height(&s->strip);
  }
  gw_image img = {0};
  st = st == GW_OK ? gw_strip_render(c->r, &s->strip, &img) : st;
  if (st == GW_OK && c->n == 0 && !p->range_set) {
    p->range[0] = p->used_range[0];
    p->range[1] = p->used_range[1];
    p->range_set = p->range[1] > p->range[0];
  }
  if (st == GW_OK && gw_movie_format_known(c->out) && !c->movie) {
    st = gw_movie_open(c->out, img.w, img.h, c->fps, &c->movie);
  }
  if (st == GW_OK && c->movie) {
    st = gw_movie_add(c->movie, &img);
  } else if (st == GW_OK) {
    char path[4096];
    series_path(c->out, c->n, path, sizeof path);
    st = gw_png_write(path, &img, NULL, 0);
  }
  gw_image_free(&img);
  c->n += st == GW_OK;
  return st;
}

/* a movie file by its name, or a PNG series by a printf number in it; 0 when valid */
static int movie_target(const char *out)
{
  if (gw_movie_format_known(out)) {
    return 0;
  }
  const char *pc = strchr(out, '%');
  if (!pc || strchr(pc + 1, '%')) {
    return -1;
  }
  size_t k = 1;
  k += pc[k] == '0';
  while (pc[k] >= '0' && pc[k] <= '9') {
    k++;
  }
  return pc[k] == 'd' && (!strcmp(out + strlen(out) - 4, ".png")) ? 0 : -1;
}

static int movie_run(movie_ctx *c, const char *in)
{
  gw_scene *s = c->s;
  gw_scene_panel *sp = &s->panel[0];
  gw_cli_source src = {.in = in, .ro = s->read, .quiet = gw_cli_flag(c->opts, "quiet")};
  gw_status st = gw_select_is_all(&sp->sel)
                     ? GW_OK
                     : gw_select_resolve(&sp->sel, in, &s->read, &src.idx, &src.nidx);
  c->copy = gw_frame_alloc();
  if (st == GW_OK && !c->copy) {
    st = gw_error(GW_ERR_NOMEM, "out of memory");
  }
  st = st == GW_OK ? gw_renderer_alloc(s->backend, &c->r) : st;
  long nframes = 0;
  double t0 = gw_clock();
  st = st == GW_OK ? gw_cli_stream(&src, "granwave render movie", movie_frame, c, &nframes) : st;
  gw_status sc = gw_movie_close(c->movie, st == GW_OK);
  st = st != GW_OK ? st : sc;
  s->strip.panel[0].frame = NULL;
  gw_frame_free(c->copy);
  gw_renderer_free(c->r);
  free(src.idx);
  if (st != GW_OK) {
    return gw_cli_fail(&movie_cmd, st);
  }
  gw_cli_wrote(&movie_cmd, src.quiet, t0, "%s (%lld frame%s)", c->out, c->n, c->n == 1 ? "" : "s");
  return GW_EXIT_OK;
}

static int movie_main(int argc, char **argv)
{
  gw_opt opts[] = {FRAME_OPTS,
                   {"out", 'o', "FILE", NULL, "RUN.mp4, RUN.webm, RUN.mkv or DIR/f%05d.png", NULL},
                   {"label", 0, "TEXT", "shake {shake}   A = {A}   {branch}",
                    "label template under each frame ('' none)", NULL},
                   {"fps", 0, "N", "10", "frames per second", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&movie_cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0) {
    return rc;
  }
  const char *out = gw_cli_str(opts, "out");
  if (out && movie_target(out) != 0) {
    return gw_cli_usage_error(&movie_cmd,
                              "-o needs a name ending .mp4, .webm or .mkv, or a PNG "
                              "series like frames/f%%05d.png, got \"%s\"",
                              out);
  }
  long long fps = 10;
  if (gw_cli_long(&movie_cmd, opts, "fps", 1, 240, &fps) >= 0) {
    return GW_EXIT_USAGE;
  }
  movie_ctx c = {.opts = opts, .out = out, .label = gw_cli_str(opts, "label"), .fps = (int)fps};
  gw_scene s;
  gw_scene_init(&s);
  c.s = &s;
  const char *in = NULL;
  rc = frame_setup(&movie_cmd, opts, npos, pos, &s, 1, &in);
  if (rc < 0) {
    rc = gw_cli_order_opts(&movie_cmd, opts, &c.plan);
  }
  if (rc < 0) {
    rc = movie_run(&c, in);
  }
  gw_scene_free(&s);
  return rc;
}

static void render_usage(FILE *fp)
{
  fprintf(fp,
          "usage: granwave render frame|strip|movie [options]\n\n"
          "Draw spheres headless (OSMesa or EGL surfaceless) into PNG files.\n\n"
          "subcommands:\n"
          "  frame      one frame of a trajectory, from options alone\n"
          "  strip      the panels of an INI scene file, laid out with labels and a colour bar\n"
          "  movie      the selected frames in sequence: MP4, WebM, lossless MKV or PNG series\n\n"
          "Run 'granwave render SUBCOMMAND --help' for its options.\n"
          "Exit status: 0 success, 1 runtime error, 2 usage error.\n");
}

int gw_cmd_render_main(int argc, char **argv)
{
  if (argc < 2) {
    gw_cli_say("render", "missing subcommand (valid: frame, strip, movie); see 'granwave render "
                         "--help'");
    return GW_EXIT_USAGE;
  }
  const char *sub = argv[1];
  if (!strcmp(sub, "-h") || !strcmp(sub, "--help") || !strcmp(sub, "help")) {
    render_usage(stdout);
    return GW_EXIT_OK;
  }
  if (!strcmp(sub, "frame")) {
    return frame_main(argc - 1, argv + 1);
  }
  if (!strcmp(sub, "strip")) {
    return strip_main(argc - 1, argv + 1);
  }
  if (!strcmp(sub, "movie")) {
    return movie_main(argc - 1, argv + 1);
  }
  gw_cli_say("render",
             "unknown subcommand '%s' (valid: frame, strip, movie); see 'granwave "
             "render --help'",
             sub);
  return GW_EXIT_USAGE;
}
