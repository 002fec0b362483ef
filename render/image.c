/* render/image.c -- RGBA images: allocation, blits, fills and comparison. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gw_render.h"

static uint8_t to_byte(float v)
{
  return (uint8_t)(v <= 0 ? 0 : v >= 1 ? 255 : (int)(v * 255 + 0.5f));
}

gw_status gw_image_alloc(gw_image *img, int w, int h, const float rgb[3])
{
  memset(img, 0, sizeof *img);
  if (w <= 0 || h <= 0) {
    return gw_error(GW_ERR_ARG, "image size %d x %d is not positive", w, h);
  }
  img->px = malloc((size_t)w * h * 4);
  if (!img->px) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a %d x %d image", w, h);
  }
  img->w = w;
  img->h = h;
  static const float black[3] = {0, 0, 0};
  gw_image_fill(img, 0, 0, w, h, rgb ? rgb : black);
  return GW_OK;
}

void gw_image_free(gw_image *img)
{
  free(img->px);
  memset(img, 0, sizeof *img);
}

void gw_image_fill(gw_image *img, int x, int y, int w, int h, const float rgb[3])
{
  uint8_t c[4] = {to_byte(rgb[0]), to_byte(rgb[1]), to_byte(rgb[2]), 255};
  int x0 = x < 0 ? 0 : x, y0 = y < 0 ? 0 : y;
  int x1 = x + w > img->w ? img->w : x + w, y1 = y + h > img->h ? img->h : y + h;
  for (int j = y0; j < y1; j++) {
    uint8_t *p = img->px + ((size_t)j * img->w + x0) * 4;
    for (int i = x0; i < x1; i++, p += 4) {
      memcpy(p, c, 4);
    }
  }
}

void gw_image_blit(gw_image *dst, const gw_image *src, int x, int y)
{
  for (int j = 0; j < src->h; j++) {
    int ty = y + j;
    if (ty < 0 || ty >= dst->h) {
      continue;
    }
    int i0 = x < 0 ? -x : 0, i1 = x + src->w > dst->w ? dst->w - x : src->w;
    if (i1 > i0) {
      memcpy(dst->px + ((size_t)ty * dst->w + x + i0) * 4, src->px + ((size_t)j * src->w + i0) * 4,
             (size_t)(i1 - i0) * 4);
    }
  }
}

double gw_image_mad(const gw_image *a, const gw_image *b)
{
  if (a->w != b->w || a->h != b->h) {
    return -1;
  }
  double sum = 0;
  size_t n = (size_t)a->w * a->h;
  for (size_t k = 0; k < n; k++) {
    for (int c = 0; c < 3; c++) {
      sum += abs((int)a->px[4 * k + c] - (int)b->px[4 * k + c]);
    }
  }
  return sum / (3.0 * (double)n);
}
