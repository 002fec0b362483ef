/* render/layout.c -- a strip's page: panels in a grid, a label under each, an
 * optional title, and a colour bar with ticks (or a legend of categories). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "strip_internal.h"

/* sizes of the page, derived from the font size */
typedef struct page {
  int px;          /* text size */
  int margin, gap; /* outer margin, space between panels */
  int cols, rows;
  int title_h, label_h;
  int bar_w;    /* width of the colour-bar column (0 = none) */
  float ink[3]; /* text colour: black on light backgrounds, white on dark */
} page;

/* true if every panel colours by the same field with the same map and range */
static int one_field(const gw_strip *s)
{
  for (int k = 1; k < s->npanel; k++) {
    const gw_panel *a = &s->panel[0], *b = &s->panel[k];
    if (strcmp(a->field, b->field) || a->cmap != b->cmap || a->used_range[0] != b->used_range[0] ||
        a->used_range[1] != b->used_range[1]) {
      return 0;
    }
  }
  return 1;
}

static const char *bar_title(const gw_strip *s)
{
  if (s->colorbar_title && s->colorbar_title[0]) {
    return s->colorbar_title;
  }
  const char *f = s->panel[0].field;
  return !strcmp(f, "z") || !strcmp(f, "height") ? "height z" : f;
}

static void tick_text(double v, char *buf, size_t len)
{
  snprintf(buf, len, "%.4g", v);
}

/* width of the colour-bar column: bar, ticks, widest tick label or category name */
static gw_status bar_width(const gw_strip *s, const gw_strip_data *d, page *pg)
{
  int w, a, de, widest = 0;
  gw_status st = gw_text_measure(d->font, pg->px, bar_title(s), &w, &a, &de);
  widest = w;
  const gw_panel *p = &s->panel[0];
  if (p->cmap == GW_CMAP_CATEGORICAL) {
    for (int k = 0; st == GW_OK && k < d->cats.n; k++) {
      st = gw_text_measure(d->font, pg->px, d->cats.name[k], &w, &a, &de);
      widest = w + 2 * pg->px > widest ? w + 2 * pg->px : widest;
    }
  } else {
    double ticks[8];
    int nt = gw_nice_ticks(p->used_range[0], p->used_range[1], 6, ticks);
    for (int k = 0; st == GW_OK && k < nt; k++) {
      char buf[32];
      tick_text(ticks[k], buf, sizeof buf);
      st = gw_text_measure(d->font, pg->px, buf, &w, &a, &de);
      widest = w + 2 * pg->px > widest ? w + 2 * pg->px : widest;
    }
  }
  pg->bar_w = widest + pg->gap;
  return st;
}

static gw_status plan(const gw_strip *s, const gw_strip_data *d, page *pg)
{
  memset(pg, 0, sizeof *pg);
  pg->px = s->font_px;
  pg->margin = pg->px;
  pg->gap = pg->px / 2 > 4 ? pg->px / 2 : 4;
  pg->cols = s->columns > 0 && s->columns < s->npanel ? s->columns : s->npanel;
  pg->rows = (s->npanel + pg->cols - 1) / pg->cols;
  pg->title_h = s->title && s->title[0] ? (int)(1.6 * pg->px) : 0;
  int any_label = 0;
  for (int k = 0; k < s->npanel; k++) {
    any_label |= s->panel[k].label && s->panel[k].label[0];
  }
  pg->label_h = any_label ? (int)(1.6 * pg->px) : 0;
  int bar = s->colorbar && one_field(s);
  if (s->npanel == 1 && !pg->title_h && !any_label && !bar) {
    pg->margin = 0; /* a lone panel is exactly the asked size */
  }
  const float *bg = s->params.background;
  float ink = 0.299f * bg[0] + 0.587f * bg[1] + 0.114f * bg[2] > 0.5f ? 0.0f : 1.0f;
  pg->ink[0] = pg->ink[1] = pg->ink[2] = ink;
  return bar ? bar_width(s, d, pg) : GW_OK;
}

/* draw text centred horizontally on cx with its baseline at y */
static gw_status centred(gw_image *img, const gw_strip_data *d, const page *pg, int cx, int y,
                         const char *text)
{
  int w, a, de;
  gw_status st = gw_text_measure(d->font, pg->px, text, &w, &a, &de);
  return st == GW_OK ? gw_text_draw(img, d->font, pg->px, cx - w / 2, y, text, pg->ink) : st;
}

/* vertical colour bar from (x, y) of height h with ticks and labels on its right */
static gw_status draw_bar(gw_image *img, const gw_strip *s, const gw_strip_data *d, const page *pg,
                          int x, int y, int h)
{
  const gw_panel *p = &s->panel[0];
  int bw = pg->px;
  gw_status st = gw_text_draw(img, d->font, pg->px, x, y - pg->px / 2, bar_title(s), pg->ink);
  gw_image_fill(img, x - 1, y - 1, bw + 2, h + 2, pg->ink);
  for (int j = 0; j < h; j++) {
    float rgb[3];
    gw_cmap_eval(p->cmap, 1.0 - (j + 0.5) / h, rgb);
    gw_image_fill(img, x, y + j, bw, 1, rgb);
  }
  double ticks[8], lo = p->used_range[0], hi = p->used_range[1];
  int nt = gw_nice_ticks(lo, hi, 6, ticks);
  for (int k = 0; st == GW_OK && k < nt; k++) {
    int ty = hi > lo ? y + (int)lround((hi - ticks[k]) / (hi - lo) * (h - 1)) : y + h / 2;
    char buf[32];
    tick_text(ticks[k], buf, sizeof buf);
    gw_image_fill(img, x + bw, ty, pg->px / 3, 1, pg->ink);
    st =
        gw_text_draw(img, d->font, pg->px, x + bw + pg->px / 2, ty + pg->px * 7 / 20, buf, pg->ink);
  }
  return st;
}

/* one swatch and name per category, from (x, y) down */
static gw_status draw_legend(gw_image *img, const gw_strip *s, const gw_strip_data *d,
                             const page *pg, int x, int y)
{
  gw_status st = gw_text_draw(img, d->font, pg->px, x, y - pg->px / 2, bar_title(s), pg->ink);
  int n = d->cats.n;
  for (int k = 0; st == GW_OK && k < (n ? n : 0); k++) {
    float rgb[3];
    int ty = y + k * (int)(1.5 * pg->px);
    gw_cmap_category(&d->cats, k, rgb);
    gw_image_fill(img, x, ty, pg->px, pg->px, rgb);
    st = gw_text_draw(img, d->font, pg->px, x + pg->px * 3 / 2, ty + pg->px * 17 / 20,
                      d->cats.name[k], pg->ink);
  }
  return st;
}

gw_status gw_strip_layout(const gw_strip *s, const gw_strip_data *d, gw_image *out)
{
  page pg;
  gw_status st = plan(s, d, &pg);
  int pw = s->params.width, ph = s->params.height;
  int cell_h = ph + pg.label_h;
  int W =
      2 * pg.margin + pg.cols * pw + (pg.cols - 1) * pg.gap + (pg.bar_w ? pg.gap + pg.bar_w : 0);
  int H = 2 * pg.margin + pg.title_h + pg.rows * cell_h + (pg.rows - 1) * pg.gap;
  if (st == GW_OK) {
    st = gw_image_alloc(out, W, H, s->params.background);
  }
  int top = pg.margin + pg.title_h;
  if (st == GW_OK && pg.title_h) {
    st = centred(out, d, &pg, W / 2, pg.margin + pg.px, s->title);
  }
  for (int k = 0; st == GW_OK && k < s->npanel; k++) {
    int x = pg.margin + (k % pg.cols) * (pw + pg.gap), y = top + (k / pg.cols) * (cell_h + pg.gap);
    gw_image_blit(out, &d->img[k], x, y);
    const char *label = s->panel[k].label;
    if (label && label[0]) {
      st = centred(out, d, &pg, x + pw / 2, y + ph + pg.px * 5 / 4, label);
    }
  }
  if (st == GW_OK && pg.bar_w) {
    int x = pg.margin + pg.cols * pw + pg.cols * pg.gap, y = top + pg.px * 2;
    st = s->panel[0].cmap == GW_CMAP_CATEGORICAL ? draw_legend(out, s, d, &pg, x, y)
                                                 : draw_bar(out, s, d, &pg, x, y, ph * 3 / 5);
  }
  if (st != GW_OK) {
    gw_image_free(out);
  }
  return st;
}
