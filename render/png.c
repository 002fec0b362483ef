/* render/png.c -- PNG files through libpng's classic API (the simplified API
 * cannot write tEXt chunks), written via gw_afile so a failed or interrupted
 * write never leaves a half image under the final name. */
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

#include "gw_render.h"

/* libpng reports through longjmp; keep its message for gw_error */
static void on_png_error(png_structp png, png_const_charp msg)
{
  char *buf = png_get_error_ptr(png);
  snprintf(buf, 256, "%s", msg);
  png_longjmp(png, 1);
}

static void on_png_warning(png_structp png, png_const_charp msg)
{
  (void)png;
  (void)msg;
}

/* rows of RGB from the RGBA image, written one at a time */
static void write_rows(png_structp png, const gw_image *img, png_bytep row)
{
  for (int y = 0; y < img->h; y++) {
    const uint8_t *p = img->px + (size_t)y * img->w * 4;
    for (int x = 0; x < img->w; x++) {
      memcpy(row + 3 * x, p + 4 * x, 3);
    }
    png_write_row(png, row);
  }
}

static gw_status write_png(FILE *fp, const char *path, const gw_image *img,
                           const gw_png_text *text, int ntext)
{
  char msg[256] = "";
  png_bytep row = malloc((size_t)img->w * 3);
  png_textp t = calloc((size_t)(ntext > 0 ? ntext : 1), sizeof *t);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, msg, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  if (!row || !t || !info) {
    png_destroy_write_struct(&png, &info);
    free(row);
    free(t);
    return gw_error(GW_ERR_NOMEM, "out of memory writing %s", path);
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    free(row);
    free(t);
    return gw_error(GW_ERR_IO, "%s: PNG write failed: %s", path, msg);
  }
  png_init_io(png, fp);
  /* level 3: within 10% of the smallest file for a fraction of level 9's time.  One filter,
   * SUB, instead of libpng's per-row trial of all five: on a rendered 800 x 1600 frame it
   * halves the instructions of the whole process and the file is 9 % smaller. */
  png_set_compression_level(png, 3);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_set_IHDR(png, info, (png_uint_32)img->w, (png_uint_32)img->h, 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  for (int k = 0; k < ntext; k++) {
    t[k].compression = PNG_TEXT_COMPRESSION_NONE; /* tEXt */
    t[k].key = (png_charp)text[k].key;
    t[k].text = (png_charp)text[k].value;
  }
  if (ntext > 0) {
    png_set_text(png, info, t, ntext);
  }
  png_write_info(png, info);
  write_rows(png, img, row);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  free(row);
  free(t);
  return GW_OK;
}

gw_status gw_png_write(const char *path, const gw_image *img, const gw_png_text *text, int ntext)
{
  if (!img->px || img->w <= 0 || img->h <= 0) {
    return gw_error(GW_ERR_ARG, "%s: refusing to write an empty image", path);
  }
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st != GW_OK) {
    return st;
  }
  st = write_png(af.fp, path, img, text, ntext);
  if (st != GW_OK) {
    gw_afile_abort(&af);
    return st;
  }
  return gw_afile_commit(&af);
}

/* copy the tEXt values of the asked keys */
static gw_status copy_text(png_structp png, png_infop info, int nkeys, const char *const *keys,
                           char **vals)
{
  png_textp t = NULL;
  int n = 0;
  png_get_text(png, info, &t, &n);
  for (int k = 0; k < nkeys; k++) {
    vals[k] = NULL;
    for (int i = 0; i < n; i++) {
      if (!strcmp(t[i].key, keys[k])) {
        vals[k] = strdup(t[i].text ? t[i].text : "");
        if (!vals[k]) {
          return gw_error(GW_ERR_NOMEM, "out of memory reading PNG text");
        }
      }
    }
  }
  return GW_OK;
}

static gw_status read_png(FILE *fp, const char *path, gw_image *img, int nkeys,
                          const char *const *keys, char **vals)
{
  char msg[256] = "";
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, msg, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  png_bytep *volatile rows = NULL;
  if (!info) {
    png_destroy_read_struct(&png, &info, NULL);
    return gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, NULL);
    free(rows);
    gw_image_free(img);
    return gw_error(GW_ERR_FORMAT, "%s: not a readable PNG: %s", path, msg);
  }
  png_init_io(png, fp);
  png_read_info(png, info);
  /* normalise every PNG flavour to 8-bit RGBA */
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  int w = (int)png_get_image_width(png, info), h = (int)png_get_image_height(png, info);
  gw_status st = gw_image_alloc(img, w, h, NULL);
  rows = st == GW_OK ? malloc((size_t)h * sizeof *rows) : NULL;
  if (!rows) {
    png_destroy_read_struct(&png, &info, NULL);
    gw_image_free(img);
    return st == GW_OK ? gw_error(GW_ERR_NOMEM, "out of memory reading %s", path) : st;
  }
  for (int y = 0; y < h; y++) {
    rows[y] = img->px + (size_t)y * w * 4;
  }
  png_read_image(png, rows);
  png_read_end(png, info);
  st = keys ? copy_text(png, info, nkeys, keys, vals) : GW_OK;
  png_destroy_read_struct(&png, &info, NULL);
  free(rows);
  return st;
}

gw_status gw_png_read(const char *path, gw_image *img, int nkeys, const char *const *keys,
                      char **vals)
{
  memset(img, 0, sizeof *img);
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    return gw_error_at(GW_ERR_IO, path, 0, "cannot open for reading");
  }
  gw_status st = read_png(fp, path, img, nkeys, keys, vals);
  fclose(fp);
  return st;
}
