/* render/text.c -- labels with FreeType: DejaVu Sans found at Debian's path or
 * through fontconfig, glyph coverage blended straight into gw_image pixels. */
#include <fontconfig/fontconfig.h>
#include <ft2build.h>
#include FT_FREETYPE_H
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gw_render.h"

struct gw_font {
  FT_Library lib;
  FT_Face face;
  char path[1024];
};

/* fonts-dejavu-core installs it here; fontconfig is the fallback elsewhere */
static const char *const debian_dejavu = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/* ask fontconfig for DejaVu Sans; 0 when it has no such font */
static int fontconfig_dejavu(char *out, size_t len)
{
  if (!FcInit()) {
    return 0;
  }
  FcPattern *pat = FcNameParse((const FcChar8 *)"DejaVu Sans");
  FcResult res;
  FcConfigSubstitute(NULL, pat, FcMatchPattern);
  FcDefaultSubstitute(pat);
  FcPattern *match = FcFontMatch(NULL, pat, &res);
  FcChar8 *file = NULL, *family = NULL;
  int ok = match && FcPatternGetString(match, FC_FILE, 0, &file) == FcResultMatch &&
           FcPatternGetString(match, FC_FAMILY, 0, &family) == FcResultMatch &&
           strstr((const char *)family, "DejaVu") != NULL;
  if (ok) {
    snprintf(out, len, "%s", (const char *)file);
  }
  FcPatternDestroy(pat);
  if (match) {
    FcPatternDestroy(match);
  }
  return ok;
}

gw_status gw_font_open(const char *path, gw_font **out)
{
  gw_font *f = calloc(1, sizeof *f);
  if (!f) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a font");
  }
  if (path) {
    snprintf(f->path, sizeof f->path, "%s", path);
  } else if (access(debian_dejavu, R_OK) == 0) {
    snprintf(f->path, sizeof f->path, "%s", debian_dejavu);
  } else if (!fontconfig_dejavu(f->path, sizeof f->path)) {
    free(f);
    return gw_error(GW_ERR_IO,
                    "DejaVu Sans not found (not at %s, not known to fontconfig); "
                    "install fonts-dejavu-core or give a font file",
                    debian_dejavu);
  }
  if (FT_Init_FreeType(&f->lib)) {
    free(f);
    return gw_error(GW_ERR_IO, "FreeType does not initialise");
  }
  if (FT_New_Face(f->lib, f->path, 0, &f->face)) {
    gw_status st = gw_error(GW_ERR_IO, "%s: not a readable font file", f->path);
    FT_Done_FreeType(f->lib);
    free(f);
    return st;
  }
  *out = f;
  return GW_OK;
}

void gw_font_free(gw_font *f)
{
  if (!f) {
    return;
  }
  FT_Done_Face(f->face);
  FT_Done_FreeType(f->lib);
  free(f);
}

/* next code point of UTF-8 text at *s (invalid bytes read as U+FFFD) */
static unsigned long next_cp(const char **s)
{
  const unsigned char *p = (const unsigned char *)*s;
  unsigned long cp;
  int extra;
  if (p[0] < 0x80) {
    cp = p[0];
    extra = 0;
  } else if ((p[0] & 0xe0) == 0xc0) {
    cp = p[0] & 0x1f;
    extra = 1;
  } else if ((p[0] & 0xf0) == 0xe0) {
    cp = p[0] & 0x0f;
    extra = 2;
  } else if ((p[0] & 0xf8) == 0xf0) {
    cp = p[0] & 0x07;
    extra = 3;
  } else {
    *s += 1;
    return 0xfffd;
  }
  for (int k = 1; k <= extra; k++) {
    if ((p[k] & 0xc0) != 0x80) {
      *s += k;
      return 0xfffd;
    }
    cp = (cp << 6) | (p[k] & 0x3f);
  }
  *s += 1 + extra;
  return cp;
}

static gw_status set_size(gw_font *f, int px)
{
  if (px <= 0 || FT_Set_Pixel_Sizes(f->face, 0, (FT_UInt)px)) {
    return gw_error(GW_ERR_ARG, "%s: cannot use text size %d px", f->path, px);
  }
  return GW_OK;
}

gw_status gw_text_measure(gw_font *f, int px, const char *text, int *w, int *ascent, int *descent)
{
  gw_status st = set_size(f, px);
  if (st != GW_OK) {
    return st;
  }
  long pen = 0;
  for (const char *s = text; *s;) {
    if (!FT_Load_Char(f->face, next_cp(&s), FT_LOAD_DEFAULT)) {
      pen += f->face->glyph->advance.x >> 6;
    }
  }
  *w = (int)pen;
  *ascent = (int)(f->face->size->metrics.ascender >> 6);
  *descent = (int)(-(f->face->size->metrics.descender >> 6));
  return GW_OK;
}

/* blend one glyph's 8-bit coverage bitmap at (x, y) = its top-left corner */
static void blend_glyph(gw_image *img, const FT_Bitmap *bm, int x, int y, const float rgb[3])
{
  for (unsigned j = 0; j < bm->rows; j++) {
    int ty = y + (int)j;
    if (ty < 0 || ty >= img->h) {
      continue;
    }
    for (unsigned i = 0; i < bm->width; i++) {
      int tx = x + (int)i;
      unsigned a = bm->buffer[(size_t)j * (size_t)bm->pitch + i];
      if (tx < 0 || tx >= img->w || a == 0) {
        continue;
      }
      uint8_t *p = img->px + ((size_t)ty * img->w + tx) * 4;
      for (int c = 0; c < 3; c++) {
        double v = rgb[c] * 255.0;
        p[c] = (uint8_t)((p[c] * (255 - a) + v * a) / 255.0 + 0.5);
      }
    }
  }
}

gw_status gw_text_draw(gw_image *img, gw_font *f, int px, int x, int y, const char *text,
                       const float rgb[3])
{
  gw_status st = set_size(f, px);
  if (st != GW_OK) {
    return st;
  }
  long pen = x;
  for (const char *s = text; *s;) {
    if (FT_Load_Char(f->face, next_cp(&s), FT_LOAD_RENDER)) {
      continue; /* a missing glyph leaves a gap rather than failing the figure */
    }
    FT_GlyphSlot g = f->face->glyph;
    blend_glyph(img, &g->bitmap, (int)pen + g->bitmap_left, y - g->bitmap_top, rgb);
    pen += g->advance.x >> 6;
  }
  return GW_OK;
}
