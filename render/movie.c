/* render/movie.c -- a sequence of images as a movie through FFmpeg's libraries: H.264 in
 * MP4, VP9 in WebM, or lossless FFV1 in Matroska, chosen by the file name.
 *
 * The file is written through core's atomic output (a temporary beside the target, renamed
 * when the movie is complete), so the muxer writes through a small AVIO context over that
 * FILE; MP4 seeks back to fill in sizes at the end, which a regular file allows.  Images
 * arrive as RGBA; libswscale converts them to the codec's pixel format (a plain reordering
 * for FFV1, so a Matroska movie holds the rendered pixels exactly).  Odd sizes are padded
 * by one row or column with the edge pixels, since 4:2:0 chroma needs even ones. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>

#include "dynload.h"
#include "gw_render.h"

/* FFmpeg is loaded on the first movie (dynload.h), not linked: only `render movie` needs it.
 * X(library, function) for every entry point used, called through ff. */
#define GW_AV_FUNCS(X)                                                                             \
  X(AVUTIL, av_strerror)                                                                           \
  X(AVUTIL, av_opt_set)                                                                            \
  X(AVUTIL, av_log_set_level)                                                                      \
  X(AVUTIL, av_malloc)                                                                             \
  X(AVUTIL, av_free)                                                                               \
  X(AVUTIL, av_freep)                                                                              \
  X(AVUTIL, av_frame_alloc)                                                                        \
  X(AVUTIL, av_frame_free)                                                                         \
  X(AVUTIL, av_frame_get_buffer)                                                                   \
  X(AVUTIL, av_frame_make_writable)                                                                \
  X(AVCODEC, avcodec_find_encoder_by_name)                                                         \
  X(AVCODEC, avcodec_alloc_context3)                                                               \
  X(AVCODEC, avcodec_open2)                                                                        \
  X(AVCODEC, avcodec_parameters_from_context)                                                      \
  X(AVCODEC, avcodec_send_frame)                                                                   \
  X(AVCODEC, avcodec_receive_packet)                                                               \
  X(AVCODEC, avcodec_free_context)                                                                 \
  X(AVCODEC, av_packet_alloc)                                                                      \
  X(AVCODEC, av_packet_free)                                                                       \
  X(AVCODEC, av_packet_rescale_ts)                                                                 \
  X(AVFORMAT, avformat_alloc_output_context2)                                                      \
  X(AVFORMAT, avformat_new_stream)                                                                 \
  X(AVFORMAT, avformat_write_header)                                                               \
  X(AVFORMAT, avformat_free_context)                                                               \
  X(AVFORMAT, av_interleaved_write_frame)                                                          \
  X(AVFORMAT, av_write_trailer)                                                                    \
  X(AVFORMAT, avio_alloc_context)                                                                  \
  X(AVFORMAT, avio_flush)                                                                          \
  X(AVFORMAT, avio_context_free)                                                                   \
  X(SWSCALE, sws_getContext)                                                                       \
  X(SWSCALE, sws_scale)                                                                            \
  X(SWSCALE, sws_freeContext)

enum { AVUTIL, AVCODEC, AVFORMAT, SWSCALE, NLIBS }; /* in load order: each on the ones before */

/* the sonames of the headers built against, so a mismatched FFmpeg is not loaded */
static const char *const sonames[NLIBS] = {
    "libavutil.so." AV_STRINGIFY(LIBAVUTIL_VERSION_MAJOR),
    "libavcodec.so." AV_STRINGIFY(LIBAVCODEC_VERSION_MAJOR),
    "libavformat.so." AV_STRINGIFY(LIBAVFORMAT_VERSION_MAJOR),
    "libswscale.so." AV_STRINGIFY(LIBSWSCALE_VERSION_MAJOR),
};

#define GW_AV_MEMBER(lib, f) __typeof__(f) *f;
static struct {
  GW_AV_FUNCS(GW_AV_MEMBER)
} ff;
#undef GW_AV_MEMBER

static gw_status fill_ffmpeg(void)
{
  void *lib[NLIBS];
  gw_status st = GW_OK;
  for (int k = 0; k < NLIBS && st == GW_OK; k++) {
    st = gw_dl_open(sonames[k], &lib[k]);
  }
#define GW_AV_FILL(L, f)                                                                           \
  if (st == GW_OK) {                                                                               \
    st = gw_dl_sym(lib[L], sonames[L], #f, (void **)&ff.f);                                        \
  }
  GW_AV_FUNCS(GW_AV_FILL)
#undef GW_AV_FILL
  return st;
}

struct gw_movie {
  gw_afile af;
  AVFormatContext *oc;
  AVCodecContext *cc;
  AVStream *st;
  AVFrame *frame;
  AVPacket *pkt;
  struct SwsContext *sws;
  uint8_t *pad; /* w x h RGBA, the image padded to the codec's even size */
  int w, h;     /* image size the caller gives */
  long long n;  /* frames written */
};

/* What a file name asks for. */
typedef struct movie_kind {
  const char *ext, *codec;
  enum AVPixelFormat pix;
} movie_kind;

static const movie_kind kinds[] = {
    {".mp4", "libx264", AV_PIX_FMT_YUV420P},
    {".webm", "libvpx-vp9", AV_PIX_FMT_YUV420P},
    {".mkv", "ffv1", AV_PIX_FMT_BGR0},
};

static const movie_kind *kind_of(const char *path)
{
  size_t n = strlen(path);
  for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
    size_t e = strlen(kinds[k].ext);
    if (n > e && !strcmp(path + n - e, kinds[k].ext)) {
      return &kinds[k];
    }
  }
  return NULL;
}

int gw_movie_format_known(const char *path)
{
  return kind_of(path) != NULL;
}

static gw_status av_fail(const char *path, const char *what, int err)
{
  char buf[AV_ERROR_MAX_STRING_SIZE] = "";
  ff.av_strerror(err, buf, sizeof buf);
  return gw_error_at(GW_ERR_IO, path, 0, "%s: %s", what, buf);
}

static int write_cb(void *opaque, uint8_t *buf, int size)
{
  return fwrite(buf, 1, (size_t)size, opaque) == (size_t)size ? size : AVERROR(EIO);
}

static int64_t seek_cb(void *opaque, int64_t offset, int whence)
{
  FILE *fp = opaque;
  if (whence == AVSEEK_SIZE) {
    return -1; /* unknown: the muxers do without */
  }
  if (fseeko(fp, (off_t)offset, whence & ~AVSEEK_FORCE) != 0) {
    return AVERROR(errno);
  }
  return ftello(fp);
}

/* the encoder: a quality that keeps thin sphere outlines, and settings that need no tuning */
static gw_status open_codec(gw_movie *m, const movie_kind *k, const char *path, int fps)
{
  const AVCodec *codec = ff.avcodec_find_encoder_by_name(k->codec);
  if (!codec) {
    return gw_error_at(GW_ERR_IO, path, 0, "this FFmpeg has no %s encoder", k->codec);
  }
  m->cc = ff.avcodec_alloc_context3(codec);
  if (!m->cc) {
    return gw_error(GW_ERR_NOMEM, "out of memory opening %s", path);
  }
  AVCodecContext *cc = m->cc;
  cc->width = m->w + (m->w & 1);
  cc->height = m->h + (m->h & 1);
  cc->pix_fmt = k->pix;
  cc->time_base = (AVRational){1, fps};
  cc->framerate = (AVRational){fps, 1};
  cc->gop_size = 2 * fps;
  if (!strcmp(k->codec, "libx264")) {
    ff.av_opt_set(cc->priv_data, "crf", "18", 0);
    ff.av_opt_set(cc->priv_data, "preset", "medium", 0);
  } else if (!strcmp(k->codec, "libvpx-vp9")) {
    cc->bit_rate = 0;
    ff.av_opt_set(cc->priv_data, "crf", "30", 0);
    ff.av_opt_set(cc->priv_data, "deadline", "good", 0);
    ff.av_opt_set(cc->priv_data, "cpu-used", "4", 0);
  }
  if (m->oc->oformat->flags & AVFMT_GLOBALHEADER) {
    cc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  }
  int err = ff.avcodec_open2(cc, codec, NULL);
  if (err < 0) {
    return av_fail(path, "cannot open the encoder", err);
  }
  m->st = ff.avformat_new_stream(m->oc, NULL);
  if (!m->st || (err = ff.avcodec_parameters_from_context(m->st->codecpar, cc)) < 0) {
    return m->st ? av_fail(path, "encoder parameters", err)
                 : gw_error(GW_ERR_NOMEM, "out of memory opening %s", path);
  }
  m->st->time_base = cc->time_base;
  return GW_OK;
}

/* the frame the encoder takes, the converter into it, and the padded source image */
static gw_status open_frames(gw_movie *m, const char *path)
{
  AVCodecContext *cc = m->cc;
  m->frame = ff.av_frame_alloc();
  m->pkt = ff.av_packet_alloc();
  m->pad = malloc((size_t)cc->width * (size_t)cc->height * 4);
  if (!m->frame || !m->pkt || !m->pad) {
    return gw_error(GW_ERR_NOMEM, "out of memory opening %s", path);
  }
  m->frame->format = cc->pix_fmt;
  m->frame->width = cc->width;
  m->frame->height = cc->height;
  int err = ff.av_frame_get_buffer(m->frame, 0);
  if (err < 0) {
    return av_fail(path, "frame buffer", err);
  }
  m->sws =
      ff.sws_getContext(cc->width, cc->height, AV_PIX_FMT_RGBA, cc->width, cc->height, cc->pix_fmt,
                        SWS_POINT | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, NULL, NULL, NULL);
  return m->sws ? GW_OK : gw_error_at(GW_ERR_IO, path, 0, "no pixel format conversion");
}

/* the muxer, writing through the atomic output's FILE */
static gw_status open_muxer(gw_movie *m, const char *path)
{
  int err = ff.avformat_alloc_output_context2(&m->oc, NULL, NULL, path);
  if (err < 0 || !m->oc) {
    return av_fail(path, "no container for this name", err);
  }
  gw_status st = gw_afile_open(path, &m->af);
  if (st != GW_OK) {
    return st;
  }
  enum { BUF = 1 << 16 };
  uint8_t *buf = ff.av_malloc(BUF);
  m->oc->pb = buf ? ff.avio_alloc_context(buf, BUF, 1, m->af.fp, NULL, write_cb, seek_cb) : NULL;
  if (!m->oc->pb) {
    ff.av_free(buf);
    return gw_error(GW_ERR_NOMEM, "out of memory opening %s", path);
  }
  return GW_OK;
}

gw_status gw_movie_open(const char *path, int w, int h, int fps, gw_movie **out)
{
  *out = NULL;
  const movie_kind *k = kind_of(path);
  if (!k) {
    return gw_error(GW_ERR_ARG, "%s: a movie is .mp4 (H.264), .webm (VP9) or .mkv (FFV1)", path);
  }
  if (w < 1 || h < 1 || fps < 1) {
    return gw_error(GW_ERR_ARG, "%s: movie size %d x %d at %d fps", path, w, h, fps);
  }
  static atomic_int loaded;
  gw_status st = gw_dl_once(&loaded, fill_ffmpeg);
  if (st != GW_OK) {
    return st;
  }
  ff.av_log_set_level(AV_LOG_ERROR); /* the encoders' statistics are not ours to print */
  gw_movie *m = calloc(1, sizeof *m);
  if (!m) {
    return gw_error(GW_ERR_NOMEM, "out of memory opening %s", path);
  }
  m->w = w;
  m->h = h;
  st = open_muxer(m, path);
  st = st == GW_OK ? open_codec(m, k, path, fps) : st;
  st = st == GW_OK ? open_frames(m, path) : st;
  int err = st == GW_OK ? ff.avformat_write_header(m->oc, NULL) : 0;
  if (err < 0) {
    st = av_fail(path, "cannot start the movie", err);
  }
  if (st != GW_OK) {
    gw_movie_close(m, 0);
    return st;
  }
  *out = m;
  return GW_OK;
}

/* every packet the encoder has ready, into the file */
static gw_status drain(gw_movie *m)
{
  int err;
  while ((err = ff.avcodec_receive_packet(m->cc, m->pkt)) == 0) {
    m->pkt->duration = 1; /* one frame: without it MP4's edit list cuts the last one off */
    ff.av_packet_rescale_ts(m->pkt, m->cc->time_base, m->st->time_base);
    m->pkt->stream_index = m->st->index;
    err = ff.av_interleaved_write_frame(m->oc, m->pkt);
    if (err < 0) {
      return av_fail(m->af.path ? m->af.path : "movie", "cannot write", err);
    }
  }
  return err == AVERROR(EAGAIN) || err == AVERROR_EOF
             ? GW_OK
             : av_fail(m->af.path ? m->af.path : "movie", "cannot encode", err);
}

/* copy img into the even-sized buffer, repeating the last column and row */
static void pad_image(gw_movie *m, const gw_image *img)
{
  int W = m->cc->width, H = m->cc->height;
  for (int y = 0; y < H; y++) {
    const uint8_t *src = img->px + (size_t)(y < img->h ? y : img->h - 1) * (size_t)img->w * 4;
    uint8_t *dst = m->pad + (size_t)y * (size_t)W * 4;
    memcpy(dst, src, (size_t)img->w * 4);
    if (W > img->w) {
      memcpy(dst + (size_t)img->w * 4, src + (size_t)(img->w - 1) * 4, 4);
    }
  }
}

gw_status gw_movie_add(gw_movie *m, const gw_image *img)
{
  if (img->w != m->w || img->h != m->h) {
    return gw_error(GW_ERR_ARG, "movie frame %lld is %d x %d, the movie %d x %d", m->n, img->w,
                    img->h, m->w, m->h);
  }
  int err = ff.av_frame_make_writable(m->frame);
  if (err < 0) {
    return av_fail("movie", "frame buffer", err);
  }
  pad_image(m, img);
  const uint8_t *src[1] = {m->pad};
  const int stride[1] = {m->cc->width * 4};
  ff.sws_scale(m->sws, src, stride, 0, m->cc->height, m->frame->data, m->frame->linesize);
  m->frame->pts = m->n++;
  err = ff.avcodec_send_frame(m->cc, m->frame);
  return err < 0 ? av_fail("movie", "cannot encode", err) : drain(m);
}

gw_status gw_movie_close(gw_movie *m, int ok)
{
  if (!m) {
    return GW_OK;
  }
  gw_status st = GW_OK;
  if (ok && m->cc && ff.avcodec_send_frame(m->cc, NULL) >= 0) { /* flush the encoder */
    st = drain(m);
  }
  if (ok && st == GW_OK) {
    int err = ff.av_write_trailer(m->oc);
    st = err < 0 ? av_fail(m->af.path, "cannot finish the movie", err) : GW_OK;
  }
  if (m->oc && m->oc->pb) {
    ff.avio_flush(m->oc->pb);
    ff.av_freep(&m->oc->pb->buffer);
    ff.avio_context_free(&m->oc->pb);
  }
  ff.avformat_free_context(m->oc);
  ff.avcodec_free_context(&m->cc);
  ff.av_frame_free(&m->frame);
  ff.av_packet_free(&m->pkt);
  ff.sws_freeContext(m->sws);
  free(m->pad);
  gw_status sf = m->af.fp ? gw_afile_finish(&m->af, ok && st == GW_OK) : GW_OK;
  free(m);
  return st != GW_OK ? st : sf;
}
