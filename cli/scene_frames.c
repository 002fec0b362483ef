/* cli/scene_frames.c -- a scene's panels from trajectories to a strip.
 *
 * Only what the scene needs is read: the panels' selections are resolved on
 * frame headers alone, in one pass per input (gw_select_resolve_many skips
 * positions), then every input is
 * streamed once, parsing only the selected frames and skipping the rest.  The
 * renderer then draws the frames in memory; whatever fails, here or there, is
 * reported at the scene file's line of the key behind it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"

gw_status gw_scene_at(const gw_scene *s, long line, gw_status st)
{
  if (!s->path) { /* a scene built from command-line options: nothing to point at */
    return st;
  }
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", gw_error_message());
  return gw_error_at(st == GW_ERR_ARG ? GW_ERR_FORMAT : st, s->path, line, "%s", msg);
}

/* the frame index of every panel reading panel k's input from its selection: one pass
 * over the headers of that input, however many panels read it */
static gw_status resolve_input(gw_scene *s, int k)
{
  const gw_scene_panel *p = &s->panel[k];
  FILE *fp = fopen(p->input, "r");
  if (!fp) {
    return gw_error_at(GW_ERR_IO, s->path, p->input_line, "cannot open trajectory %s", p->input);
  }
  fclose(fp);
  const gw_select *sel[GW_STRIP_MAX_PANELS];
  int who[GW_STRIP_MAX_PANELS], ns = 0, bad;
  for (int j = k; j < s->strip.npanel; j++) {
    if (!strcmp(s->panel[j].input, p->input)) {
      sel[ns] = &s->panel[j].sel;
      who[ns++] = j;
    }
  }
  long *idx[GW_STRIP_MAX_PANELS], n[GW_STRIP_MAX_PANELS];
  gw_status st = gw_select_resolve_many(sel, ns, p->input, &s->read, idx, n, &bad);
  if (st != GW_OK) {
    return gw_scene_at(s, s->panel[who[bad < 0 ? 0 : bad]].sel_line, st);
  }
  for (int m = 0; m < ns; m++) {
    gw_scene_panel *q = &s->panel[who[m]];
    if (st == GW_OK && n[m] != 1) {
      st = gw_error(GW_ERR_RANGE,
                    "%s selects %ld frames in %s, not one (a panel draws one frame; "
                    "`granwave render movie` draws a selection in sequence)",
                    q->name, n[m], q->input);
      st = gw_scene_at(s, q->sel_line, st);
    }
    q->frame_index = n[m] == 1 ? idx[m][0] : -1;
    free(idx[m]);
  }
  return st;
}

/* true if panel k reads the same input as an earlier panel */
static int input_seen(const gw_scene *s, int k)
{
  int seen = 0;
  for (int j = 0; j < k; j++) {
    seen |= !strcmp(s->panel[j].input, s->panel[k].input);
  }
  return seen;
}

/* true if panel k still wants frame at of input */
static int wants(const gw_scene *s, int k, const char *input, long at)
{
  const gw_scene_panel *p = &s->panel[k];
  return !p->frame && !strcmp(p->input, input) && p->frame_index == at;
}

/* stream one input, parsing the frames that panels with this input want */
static gw_status read_input(gw_scene *s, const char *input)
{
  gw_reader *r = NULL;
  gw_status st = gw_reader_open(input, &s->read, &r);
  long last = -1;
  for (int k = 0; k < s->strip.npanel; k++) {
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
    for (int k = 0; k < s->strip.npanel; k++) {
      want |= wants(s, k, input, at);
    }
    st = want ? gw_reader_next(r, f) : gw_reader_skip(r, f);
    for (int k = 0; st == GW_OK && want && k < s->strip.npanel; k++) {
      if (wants(s, k, input, at)) {
        gw_frame *copy = gw_frame_alloc();
        st = copy ? gw_frame_copy(copy, f) : gw_error(GW_ERR_NOMEM, "out of memory");
        s->panel[k].frame = copy;
      }
    }
  }
  gw_frame_free(f);
  gw_reader_close(r);
  return st == GW_END ? gw_error(GW_ERR_FORMAT, "%s ended before frame %ld", input, last) : st;
}

gw_status gw_scene_read(gw_scene *s)
{
  gw_status st = gw_strip_check(&s->strip);
  if (st != GW_OK) {
    return gw_scene_at(s, s->size_line, st);
  }
  for (int k = 0; st == GW_OK && k < s->strip.npanel; k++) {
    st = input_seen(s, k) ? GW_OK : resolve_input(s, k);
  }
  for (int k = 0; st == GW_OK && k < s->strip.npanel; k++) {
    if (!input_seen(s, k) && (st = read_input(s, s->panel[k].input)) != GW_OK) {
      st = gw_scene_at(s, s->panel[k].input_line, st);
    }
  }
  for (int k = 0; st == GW_OK && k < s->strip.npanel; k++) {
    s->strip.panel[k].frame = s->panel[k].frame;
  }
  return st;
}

gw_status gw_scene_render(gw_renderer *r, gw_scene *s, gw_image *out)
{
  gw_status st = gw_strip_render(r, &s->strip, out);
  if (st == GW_OK) {
    return st;
  }
  int k = s->strip.fail_panel;
  const gw_scene_panel *p = k >= 0 ? &s->panel[k] : NULL;
  switch (s->strip.fail_part) {
    case GW_STRIP_SIZE:
      return gw_scene_at(s, s->size_line, st);
    case GW_STRIP_FONT:
      return gw_scene_at(s, s->font_line, st);
    case GW_STRIP_FIELD:
      return p ? gw_scene_at(s, p->field_line ? p->field_line : p->sec_line, st) : st;
    case GW_STRIP_DRAW:
      return p ? gw_scene_at(s, p->sec_line, st) : st;
    case GW_STRIP_NOWHERE:
      break;
  }
  return st;
}
