/* render/png.c -- PNG files.  Writing is done here, chunk by chunk, with zlib;
 * reading goes through libpng's classic API.  Files are written via gw_afile so
 * a failed or interrupted write never leaves a half image under the final name.
 *
 * Why not libpng for writing: a rendered frame is most of a whole process's
 * work when libpng encodes it (issue 15: 35 % of a plain 800 x 1600 frame's
 * instructions at zlib level 3), and libpng compresses on one thread.  Here
 * the rows are cut into one band per core; each band is filtered (SUB) and
 * deflated on its own thread as a raw deflate stream ending on a byte boundary
 * (Z_SYNC_FLUSH), and the bands are joined into the one zlib stream of the IDAT
 * chunk, their Adler-32 sums combined -- as pigz does.  A band boundary only
 * costs the matches that would reach back across it.
 */
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "internal.h"

/* zlib level 1: on rendered frames (flat shading, white background) it takes half of
 * level 3's time for a file 15-20 % larger; Z_RLE and Z_HUFFMAN_ONLY are both slower and
 * larger here (bench/RESULTS.md, issue 15). */
enum { PNG_LEVEL = 1, PNG_MAX_BANDS = 8, PNG_BAND_ROWS = 16 };

/* one band of rows, filtered and deflated by one thread */
typedef struct png_band {
  int y0, y1, last;
  unsigned char *out; /* raw deflate data */
  size_t len;
  uLong adler; /* of the filtered bytes of this band */
  size_t raw;  /* filtered bytes of this band */
  int ok;
} png_band;

typedef struct png_job {
  const gw_image *img;
  png_band band[PNG_MAX_BANDS];
} png_job;

/* filter type SUB: each byte minus the byte one pixel (3 bytes) to the left */
static void sub_row(const uint8_t *px, int w, unsigned char *row)
{
  row[0] = 1;
  unsigned char *o = row + 1;
  o[0] = px[0];
  o[1] = px[1];
  o[2] = px[2];
  for (int x = 1; x < w; x++) {
    const uint8_t *p = px + 4 * x;
    o[3 * x] = (unsigned char)(p[0] - p[-4]);
    o[3 * x + 1] = (unsigned char)(p[1] - p[-3]);
    o[3 * x + 2] = (unsigned char)(p[2] - p[-2]);
  }
}

static int deflate_band(const gw_image *img, png_band *b)
{
  size_t stride = (size_t)img->w * 3 + 1, rows = (size_t)(b->y1 - b->y0);
  z_stream z;
  memset(&z, 0, sizeof z);
  if (deflateInit2(&z, PNG_LEVEL, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return 0;
  }
  size_t cap = deflateBound(&z, (uLong)(stride * rows)) + 64; /* + the sync flush's marker */
  unsigned char *buf = malloc(stride * PNG_BAND_ROWS);
  b->out = malloc(cap);
  b->adler = adler32(0, NULL, 0);
  int ok = buf && b->out;
  z.next_out = b->out;
  z.avail_out = (uInt)cap;
  for (int y = b->y0; ok && y < b->y1; y += PNG_BAND_ROWS) {
    int n = b->y1 - y < PNG_BAND_ROWS ? b->y1 - y : PNG_BAND_ROWS;
    for (int k = 0; k < n; k++) {
      sub_row(img->px + (size_t)(y + k) * img->w * 4, img->w, buf + k * stride);
    }
    b->adler = adler32(b->adler, buf, (uInt)(n * stride));
    z.next_in = buf;
    z.avail_in = (uInt)(n * stride);
    int flush = y + n < b->y1 ? Z_NO_FLUSH : b->last ? Z_FINISH : Z_SYNC_FLUSH;
    int rc = deflate(&z, flush);
    ok = z.avail_in == 0 && (flush == Z_FINISH ? rc == Z_STREAM_END : rc == Z_OK);
  }
  b->len = cap - z.avail_out;
  b->raw = stride * rows;
  deflateEnd(&z);
  free(buf);
  return ok;
}

static void band_share(void *arg, int t, int nt)
{
  png_job *j = arg;
  (void)nt;
  j->band[t].ok = deflate_band(j->img, &j->band[t]);
}

static void put32(unsigned char *p, uint32_t v)
{
  p[0] = (unsigned char)(v >> 24);
  p[1] = (unsigned char)(v >> 16);
  p[2] = (unsigned char)(v >> 8);
  p[3] = (unsigned char)v;
}

/* one chunk whose data is the concatenation of parts (NULL-terminated) */
static int put_chunk(FILE *fp, const char *type, const unsigned char *const *part,
                     const size_t *len)
{
  size_t total = 0;
  for (int k = 0; part[k]; k++) {
    total += len[k];
  }
  unsigned char h[8];
  put32(h, (uint32_t)total);
  memcpy(h + 4, type, 4);
  uLong crc = crc32(0, h + 4, 4);
  int ok = fwrite(h, 1, 8, fp) == 8;
  for (int k = 0; ok && part[k]; k++) {
    crc = crc32(crc, part[k], (uInt)len[k]);
    ok = len[k] == 0 || fwrite(part[k], 1, len[k], fp) == len[k];
  }
  put32(h, (uint32_t)crc);
  return ok && fwrite(h, 1, 4, fp) == 4;
}

static int put_simple(FILE *fp, const char *type, const unsigned char *data, size_t len)
{
  const unsigned char *part[2] = {data ? data : (const unsigned char *)"", NULL};
  return put_chunk(fp, type, part, &len);
}

static int put_header(FILE *fp, const gw_image *img, const gw_png_text *text, int ntext)
{
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  unsigned char ihdr[13];
  put32(ihdr, (uint32_t)img->w);
  put32(ihdr + 4, (uint32_t)img->h);
  ihdr[8] = 8;                        /* bits per sample */
  ihdr[9] = 2;                        /* RGB */
  ihdr[10] = ihdr[11] = ihdr[12] = 0; /* deflate, adaptive filtering, no interlace */
  int ok = fwrite(sig, 1, 8, fp) == 8 && put_simple(fp, "IHDR", ihdr, sizeof ihdr);
  for (int k = 0; ok && k < ntext; k++) {
    size_t nk = strlen(text[k].key), nv = strlen(text[k].value);
    const unsigned char *part[4] = {(const unsigned char *)text[k].key, (const unsigned char *)"",
                                    (const unsigned char *)text[k].value, NULL};
    size_t len[3] = {nk, 1, nv}; /* keyword, NUL separator, text */
    ok = put_chunk(fp, "tEXt", part, len);
  }
  return ok;
}

/* the IDAT chunk: zlib header, the bands' deflate data, the combined Adler-32 */
static int put_data(FILE *fp, const png_job *j, int nb)
{
  static const unsigned char zhead[2] = {0x78, 0x01}; /* deflate, 32 K window, fastest */
  const unsigned char *part[PNG_MAX_BANDS + 3];
  size_t len[PNG_MAX_BANDS + 2];
  unsigned char tail[4];
  uLong adler = j->band[0].adler;
  for (int k = 1; k < nb; k++) {
    adler = adler32_combine(adler, j->band[k].adler, (z_off_t)j->band[k].raw);
  }
  put32(tail, (uint32_t)adler);
  part[0] = zhead;
  len[0] = 2;
  for (int k = 0; k < nb; k++) {
    part[k + 1] = j->band[k].out;
    len[k + 1] = j->band[k].len;
  }
  part[nb + 1] = tail;
  len[nb + 1] = 4;
  part[nb + 2] = NULL;
  return put_chunk(fp, "IDAT", part, len);
}

static gw_status write_png(FILE *fp, const char *path, const gw_image *img, const gw_png_text *text,
                           int ntext, int bands)
{
  for (int k = 0; k < ntext; k++) {
    size_t nk = strlen(text[k].key);
    if (nk < 1 || nk > 79) {
      return gw_error(GW_ERR_ARG, "%s: PNG text key \"%s\" is not 1 to 79 characters", path,
                      text[k].key);
    }
  }
  int nb = bands > PNG_MAX_BANDS ? PNG_MAX_BANDS : bands;
  if (nb < 1) { /* bands of 160 K pixels and 64 rows at least: a thread costs more below */
    nb = gw_parallel_threads((size_t)img->w * img->h / 8);
    nb = nb > PNG_MAX_BANDS ? PNG_MAX_BANDS : nb;
    while (nb > 1 && img->h / nb < 64) {
      nb--;
    }
  }
  nb = nb > img->h ? img->h : nb;
  png_job j = {.img = img};
  for (int k = 0; k < nb; k++) {
    j.band[k] = (png_band){.y0 = img->h * k / nb, .y1 = img->h * (k + 1) / nb, .last = k == nb - 1};
  }
  gw_parallel(nb, band_share, &j);
  int ok = 1;
  for (int k = 0; k < nb; k++) {
    ok = ok && j.band[k].ok;
  }
  gw_status st =
      ok ? GW_OK : gw_error(GW_ERR_NOMEM, "%s: out of memory compressing the image", path);
  if (st == GW_OK && !(put_header(fp, img, text, ntext) && put_data(fp, &j, nb) &&
                       put_simple(fp, "IEND", NULL, 0))) {
    st = gw_error(GW_ERR_IO, "%s: cannot write the PNG", path);
  }
  for (int k = 0; k < nb; k++) {
    free(j.band[k].out);
  }
  return st;
}

gw_status gw_png_write_bands(const char *path, const gw_image *img, const gw_png_text *text,
                             int ntext, int bands)
{
  if (!img->px || img->w <= 0 || img->h <= 0) {
    return gw_error(GW_ERR_ARG, "%s: refusing to write an empty image", path);
  }
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st != GW_OK) {
    return st;
  }
  st = write_png(af.fp, path, img, text, ntext, bands);
  if (st != GW_OK) {
    gw_afile_abort(&af);
    return st;
  }
  return gw_afile_commit(&af);
}

gw_status gw_png_write(const char *path, const gw_image *img, const gw_png_text *text, int ntext)
{
  return gw_png_write_bands(path, img, text, ntext, 0);
}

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
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, msg, on_png_error, on_png_warning);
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
