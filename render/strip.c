/* render/strip.c -- a scene's panels from trajectory to pictures.
 *
 * Only what the scene needs is read: each panel's selection is resolved on
 * frame headers alone (gw_select_resolve skips positions), then every input is
 * streamed once, parsing only the selected frames and skipping the rest.  The
 * colour field of a panel is taken from the frame (a coordinate, the id, or a
 * column the file carries); panels colouring by the same field share one
 * range, and all panels share one viewing height, so a strip reads as one
 * figure.  Errors name the scene file and the line of the offending key.
 *
 * Panels are drawn by two threads when there are two cores, each with its own
 * GL context, taking the next undrawn panel in turn: one panel's CPU passes
 * (culling, ambient occlusion: one thread each at this size) then run while
 * the other's GL pass rasterises, instead of leaving a core idle.  The
 * pictures do not depend on which context drew them.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "strip_internal.h"

/* re-issue the current error located at the scene's line */
static gw_status at_line(const gw_scene *s, long line, gw_status st)
{
  if (!s->path) { /* a scene built from command-line options: nothing to point at */
    return st;
  }
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", gw_error_message());
  /* a bad value in a scene file is bad input, not a bad command line */
  return gw_error_at(st == GW_ERR_ARG ? GW_ERR_FORMAT : st, s->path, line, "%s", msg);
}

/* the frame index of every panel from its selection: one pass over the headers of
 * each input, however many panels read it */
static gw_status resolve_panels(gw_scene *s)
{
  for (int k = 0; k < s->npanel; k++) {
    const gw_panel *p = &s->panel[k];
    int seen = 0;
    for (int j = 0; j < k; j++) {
      seen |= !strcmp(s->panel[j].input, p->input);
    }
    if (seen) {
      continue;
    }
    FILE *fp = fopen(p->input, "r");
    if (!fp) {
      return gw_error_at(GW_ERR_IO, s->path, p->input_line, "cannot open trajectory %s", p->input);
    }
    fclose(fp);
    const gw_select *sel[GW_SCENE_MAX_PANELS];
    int who[GW_SCENE_MAX_PANELS], ns = 0, bad;
    for (int j = k; j < s->npanel; j++) {
      if (!strcmp(s->panel[j].input, p->input)) {
        sel[ns] = &s->panel[j].sel;
        who[ns++] = j;
      }
    }
    long *idx[GW_SCENE_MAX_PANELS], n[GW_SCENE_MAX_PANELS];
    gw_status st = gw_select_resolve_many(sel, ns, p->input, &s->read, idx, n, &bad);
    if (st != GW_OK) {
      return at_line(s, s->panel[who[bad < 0 ? 0 : bad]].sel_line, st);
    }
    for (int m = 0; m < ns; m++) {
      gw_panel *q = &s->panel[who[m]];
      if (st == GW_OK && n[m] != 1) {
        st = gw_error(GW_ERR_RANGE, "%s selects %ld frames in %s, not one", q->name, n[m],
                      q->input);
        st = at_line(s, q->sel_line, st);
      }
      q->frame_index = n[m] == 1 ? idx[m][0] : -1;
      free(idx[m]);
    }
    if (st != GW_OK) {
      return st;
    }
  }
  return GW_OK;
}

/* stream one input, parsing the frames that panels with this input want */
static gw_status read_input(const gw_scene *s, const char *input, gw_strip_data *d)
{
  gw_reader *r = NULL;
  gw_status st = gw_reader_open(input, &s->read, &r);
  long last = -1;
  for (int k = 0; k < s->npanel; k++) {
    if (!strcmp(s->panel[k].input, input)) {
      last = s->panel[k].frame_index > last ? s->panel[k].frame_index : last;
    }
  }
  gw_frame *f = gw_frame_alloc();
  if (!f && st == GW_OK) {
    st = gw_error(GW_ERR_NOMEM, "out of memory reading %s", input);
  }
  while (st == GW_OK && gw_reader_index(r) <= last) {
    long at = gw_reader_index(r);
    int want = 0;
    for (int k = 0; k < s->npanel; k++) {
      want |= !d->frame[k] && !strcmp(s->panel[k].input, input) && s->panel[k].frame_index == at;
    }
    st = want ? gw_reader_next(r, f) : gw_reader_skip(r, f);
    for (int k = 0; st == GW_OK && want && k < s->npanel; k++) {
      if (!d->frame[k] && !strcmp(s->panel[k].input, input) && s->panel[k].frame_index == at) {
        d->frame[k] = gw_frame_alloc();
        st = d->frame[k] ? gw_frame_copy(d->frame[k], f) : gw_error(GW_ERR_NOMEM, "out of memory");
      }
    }
  }
  gw_frame_free(f);
  gw_reader_close(r);
  return st == GW_END ? gw_error(GW_ERR_FORMAT, "%s ended before frame %ld", input, last) : st;
}

static gw_status read_frames(const gw_scene *s, gw_strip_data *d)
{
  gw_status st = GW_OK;
  for (int k = 0; st == GW_OK && k < s->npanel; k++) {
    int seen = 0;
    for (int j = 0; j < k; j++) {
      seen |= !strcmp(s->panel[j].input, s->panel[k].input);
    }
    if (!seen) {
      st = read_input(s, s->panel[k].input, d);
      if (st != GW_OK) {
        st = at_line(s, s->panel[k].input_line, st);
      }
    }
  }
  return st;
}

/* field values of every panel; categorical panels share one category table */
static gw_status field_values(gw_scene *s, gw_strip_data *d)
{
  for (int k = 0; k < s->npanel; k++) {
    gw_panel *p = &s->panel[k];
    const gw_frame *f = d->frame[k];
    gw_status st = gw_field_check(f, p->field);
    if (st != GW_OK) {
      return at_line(s, p->field_line ? p->field_line : p->sec_line, st);
    }
    if (!p->cmap_set) {
      p->cmap = gw_field_is_categorical(f, p->field) ? GW_CMAP_CATEGORICAL : GW_CMAP_VIRIDIS;
    }
    d->vals[k] = malloc((f->n ? f->n : 1) * sizeof *d->vals[k]);
    if (!d->vals[k]) {
      return gw_error(GW_ERR_NOMEM, "out of memory for %zu values", f->n);
    }
    st = gw_field_values(f, p->field, &d->cats, d->vals[k]);
    if (st != GW_OK) {
      return at_line(s, p->field_line ? p->field_line : p->sec_line, st);
    }
    p->shake = f->meta.set & GW_META_SHAKE ? f->meta.shake : -1;
    p->amplitude = f->meta.set & GW_META_A ? f->meta.amplitude : NAN;
  }
  return GW_OK;
}

/* ranges: given, or the min..max over all panels colouring by the same field */
static void ranges(gw_scene *s, gw_strip_data *d)
{
  for (int k = 0; k < s->npanel; k++) {
    gw_panel *p = &s->panel[k];
    if (p->range_set) {
      memcpy(p->used_range, p->range, sizeof p->range);
      continue;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (int j = 0; j < s->npanel; j++) {
      if (!strcmp(s->panel[j].field, p->field)) {
        for (size_t i = 0; i < d->frame[j]->n; i++) {
          lo = fmin(lo, d->vals[j][i]);
          hi = fmax(hi, d->vals[j][i]);
        }
      }
    }
    p->used_range[0] = isfinite(lo) ? lo : 0;
    p->used_range[1] = isfinite(hi) ? hi : 1;
  }
}

/* one viewing height for every panel, unless the scene sets zmax */
static double common_zmax(const gw_scene *s, const gw_strip_data *d)
{
  if (s->params.zmax > 0) {
    return s->params.zmax;
  }
  double top = 0;
  for (int k = 0; k < s->npanel; k++) {
    for (size_t i = 0; i < d->frame[k]->n; i++) {
      top = fmax(top, d->frame[k]->pos[3 * i + 2] + s->params.radius);
    }
  }
  return top > 0 ? top : 1;
}

static gw_status render_panel(gw_renderer *r, gw_scene *s, gw_strip_data *d, int k,
                              const gw_render_params *base)
{
  gw_panel *p = &s->panel[k];
  const gw_frame *f = d->frame[k];
  gw_render_params prm = *base;
  prm.view = p->view;
  float *rgb = malloc((f->n ? f->n : 1) * 3 * sizeof *rgb);
  if (!rgb) {
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu colours", f->n);
  }
  gw_cmap_apply(p->cmap, &d->cats, p->used_range[0], p->used_range[1], f->n, d->vals[k], rgb);
  gw_status st = gw_render_spheres(r, &prm, &f->box, f->n, f->pos, rgb, &d->img[k]);
  free(rgb);
  p->stats = *gw_renderer_stats(r);
  return st == GW_OK ? GW_OK : at_line(s, p->sec_line, st);
}

/* the panel loop shared by the drawing threads */
typedef struct panel_job {
  gw_renderer *r;         /* the caller's renderer, for thread 0 */
  gw_scene *s;
  gw_strip_data *d;
  const gw_render_params *base;
  atomic_int next;        /* next panel to draw */
  gw_status st[GW_SCENE_MAX_PANELS];
  char msg[GW_SCENE_MAX_PANELS][1024]; /* errors are per thread: kept per panel */
} panel_job;

static void draw_share(void *arg, int t, int nt)
{
  panel_job *j = arg;
  (void)nt;
  gw_renderer *own = NULL, *r = j->r;
  if (t > 0 && gw_renderer_alloc(j->r->backend, &own) != GW_OK) {
    return; /* no second context: the other thread draws every panel */
  }
  r = t > 0 ? own : r;
  for (int k; (k = atomic_fetch_add(&j->next, 1)) < j->s->npanel;) {
    j->st[k] = render_panel(r, j->s, j->d, k, j->base);
    if (j->st[k] != GW_OK) {
      snprintf(j->msg[k], sizeof j->msg[k], "%s", gw_error_message());
      atomic_store(&j->next, j->s->npanel); /* stop both threads */
    }
  }
  gw_renderer_free(own);
}

/* draw every panel on `threads` threads (0: two when there are two cores and panels) */
static gw_status draw_panels(gw_renderer *r, gw_scene *s, gw_strip_data *d,
                             const gw_render_params *base, int threads)
{
  panel_job *j = calloc(1, sizeof *j);
  if (!j) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a strip");
  }
  j->r = r;
  j->s = s;
  j->d = d;
  j->base = base;
  atomic_init(&j->next, 0);
  for (int k = 0; k < s->npanel; k++) {
    j->st[k] = GW_OK;
  }
  /* gw_parallel_threads of a large job: the cores, capped at 8 */
  int nt = threads > 0 ? threads : gw_parallel_threads(1 << 20) > 1 && s->npanel > 1 ? 2 : 1;
  gw_parallel(nt > 2 ? 2 : nt, draw_share, j);
  gw_status st = GW_OK;
  for (int k = 0; k < s->npanel && st == GW_OK; k++) {
    if (j->st[k] != GW_OK) { /* the first failing panel, as one thread would report it */
      st = gw_error(j->st[k], "%s", j->msg[k]);
    }
  }
  free(j);
  return st;
}

static void free_data(gw_strip_data *d, int n)
{
  for (int k = 0; k < n; k++) {
    gw_frame_free(d->frame[k]);
    free(d->vals[k]);
    gw_image_free(&d->img[k]);
  }
  gw_font_free(d->font);
  free(d);
}

gw_status gw_strip_render(gw_renderer *r, gw_scene *s, gw_image *out)
{
  return gw_strip_render_threads(r, s, out, 0);
}

gw_status gw_strip_render_threads(gw_renderer *r, gw_scene *s, gw_image *out, int threads)
{
  memset(out, 0, sizeof *out);
  if (s->params.width <= 0 || s->params.height <= 0) {
    gw_status st = gw_error(GW_ERR_ARG, "panel size %d x %d is empty", s->params.width,
                            s->params.height);
    return at_line(s, s->size_line, st);
  }
  long long px = (long long)s->npanel * s->params.width * s->params.height;
  if (px > GW_STRIP_MAX_PIXELS) {
    gw_status st = gw_error(GW_ERR_ARG, "%d panels of %d x %d pixels make %.0f M pixels, more "
                            "than a strip's limit of %lld M (one 16384 x 16384 panel)",
                            s->npanel, s->params.width, s->params.height, (double)px / 1048576.0,
                            GW_STRIP_MAX_PIXELS >> 20);
    return at_line(s, s->size_line, st);
  }
  gw_strip_data *d = calloc(1, sizeof *d);
  if (!d) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a strip");
  }
  gw_status st = gw_font_open(s->font, &d->font);
  if (st != GW_OK) {
    st = at_line(s, s->font_line, st);
  }
  if (st == GW_OK) {
    st = resolve_panels(s);
  }
  if (st == GW_OK) {
    st = read_frames(s, d);
  }
  if (st == GW_OK) {
    st = field_values(s, d);
  }
  if (st == GW_OK) {
    ranges(s, d);
    gw_render_params base = s->params;
    base.zmax = common_zmax(s, d);
    st = draw_panels(r, s, d, &base, threads);
  }
  if (st == GW_OK) {
    st = gw_strip_layout(s, d, out);
  }
  free_data(d, s->npanel);
  return st;
}
