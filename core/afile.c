/* core/afile.c -- atomic output: a temporary file beside the target, renamed on success.
 *
 * Two kinds of temporary: a unique one (mkstemp) for outputs written in one go, and a part
 * file PATH.part with a fixed name for outputs a checkpoint can resume -- the checkpoint
 * records its length, so a rerun finds it, cuts it back and goes on writing. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gw_core.h"

/* the temporary lives in the target's folder so rename() never crosses file systems */
static char *temp_name(const char *path)
{
  const char *slash = strrchr(path, '/');
  size_t dir = slash ? (size_t)(slash - path + 1) : 0;
  size_t size = strlen(path) + 16;
  char *t = malloc(size);
  if (t) {
    snprintf(t, size, "%.*s.%s.XXXXXX", (int)dir, path, path + dir);
  }
  return t;
}

/* dev and inode of path; of a file not yet made, those of its folder with *missing set */
static int identity(const char *path, struct stat *st, int *missing)
{
  *missing = 0;
  if (stat(path, st) == 0) {
    return 0;
  }
  if (errno != ENOENT) {
    return -1;
  }
  *missing = 1;
  const char *slash = strrchr(path, '/');
  if (!slash) {
    return stat(".", st);
  }
  if (slash == path) {
    return stat("/", st);
  }
  char *dir = strndup(path, (size_t)(slash - path));
  int rc = dir ? stat(dir, st) : -1;
  free(dir);
  return rc;
}

static const char *base_name(const char *path)
{
  const char *slash = strrchr(path, '/');
  return slash ? slash + 1 : path;
}

/* Device and inode, not strings: "./a", "a" and a hard link to a are the same file.  Devices
 * such as /dev/null may be shared by several outputs; "-" is a stream, equal only to "-". */
int gw_path_same(const char *a, const char *b)
{
  int ia = !strcmp(a, "-"), ib = !strcmp(b, "-");
  if (ia || ib) {
    return ia && ib;
  }
  struct stat sa, sb;
  int ma, mb;
  if (identity(a, &sa, &ma) != 0 || identity(b, &sb, &mb) != 0) {
    return 0;
  }
  if (sa.st_dev != sb.st_dev || sa.st_ino != sb.st_ino || ma != mb) {
    return 0;
  }
  if (ma) { /* neither exists yet: the same folder, so the same name */
    return !strcmp(base_name(a), base_name(b));
  }
  return S_ISREG(sa.st_mode) || S_ISDIR(sa.st_mode);
}

/* renaming a temporary over /dev/null or a FIFO would replace the device: write those in place */
int gw_path_is_special(const char *path)
{
  struct stat st;
  return strcmp(path, "-") != 0 && stat(path, &st) == 0 && !S_ISREG(st.st_mode);
}

gw_status gw_afile_open(const char *path, gw_afile *af)
{
  memset(af, 0, sizeof *af);
  if (!strcmp(path, "-")) {
    af->fp = stdout;
    return GW_OK;
  }
  if (gw_path_is_special(path)) {
    af->fp = fopen(path, "wb");
    return af->fp ? GW_OK : gw_error_at(GW_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
  }
  af->path = strdup(path);
  af->tmp = temp_name(path);
  if (!af->path || !af->tmp) {
    gw_afile_abort(af);
    return gw_error(GW_ERR_NOMEM, "out of memory opening %s", path);
  }
  int fd = mkstemp(af->tmp);
  if (fd < 0) {
    gw_status st = gw_error_at(GW_ERR_IO, path, 0, "cannot create: %s", strerror(errno));
    free(af->tmp);
    af->tmp = NULL;
    gw_afile_abort(af);
    return st;
  }
  /* mkstemp makes 0600; outputs should have the usual permissions */
  mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  af->fp = fdopen(fd, "wb");
  if (!af->fp) {
    close(fd);
    gw_afile_abort(af);
    return gw_error_at(GW_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
  }
  return GW_OK;
}

/* Open name for writing: fresh when resume_bytes < 0, else at resume_bytes, cut back there. */
static FILE *open_at(const char *name, long resume_bytes)
{
  if (resume_bytes < 0) {
    return fopen(name, "wb");
  }
  FILE *fp = fopen(name, "r+b");
  if (fp && (ftruncate(fileno(fp), resume_bytes) != 0 || fseek(fp, 0, SEEK_END) != 0)) {
    fclose(fp);
    fp = NULL;
  }
  return fp;
}

gw_status gw_afile_open_part(const char *path, long resume_bytes, int keep, gw_afile *af)
{
  memset(af, 0, sizeof *af);
  if (!strcmp(path, "-")) { /* never resumed: checkpoints refuse standard output */
    af->fp = stdout;
    return GW_OK;
  }
  const char *name = path;
  if (!gw_path_is_special(path)) {
    size_t n = strlen(path) + 6;
    af->path = strdup(path);
    af->tmp = malloc(n);
    if (!af->path || !af->tmp) {
      gw_afile_abort(af);
      return gw_error(GW_ERR_NOMEM, "out of memory opening %s", path);
    }
    snprintf(af->tmp, n, "%s.part", path);
    name = af->tmp;
  }
  af->keep = keep;
  af->fp = open_at(name, resume_bytes);
  if (!af->fp) {
    gw_status st =
        gw_error_at(resume_bytes < 0 ? GW_ERR_IO : GW_ERR_ARG, name, 0, "cannot %s: %s",
                    resume_bytes < 0 ? "create" : "reopen for resuming", strerror(errno));
    af->keep = 1; /* what could not be opened is not ours to remove */
    gw_afile_abort(af);
    return st;
  }
  return GW_OK;
}

gw_status gw_afile_keep(gw_afile *af)
{
  if (!af->fp) {
    return GW_OK;
  }
  int bad = af->fp == stdout ? fflush(af->fp) != 0 : fclose(af->fp) != 0;
  gw_status st = bad ? gw_error_at(GW_ERR_IO,
                                   af->tmp    ? af->tmp
                                   : af->path ? af->path
                                              : "-",
                                   0, "error writing")
                     : GW_OK;
  free(af->tmp);
  free(af->path);
  memset(af, 0, sizeof *af);
  return st;
}

gw_status gw_afile_commit(gw_afile *af)
{
  if (!af->fp && !af->tmp) { /* never opened, or already closed */
    return GW_OK;
  }
  if (!af->tmp) { /* standard output or a special file, written in place */
    int bad = fflush(af->fp) != 0 || ferror(af->fp);
    if (af->fp != stdout) {
      bad |= fclose(af->fp) != 0;
    }
    af->fp = NULL;
    return bad ? gw_error(GW_ERR_IO, "error writing output") : GW_OK;
  }
  int bad = fflush(af->fp) != 0 || ferror(af->fp);
  bad |= fclose(af->fp) != 0;
  af->fp = NULL;
  if (bad || rename(af->tmp, af->path) != 0) {
    gw_status st = gw_error_at(GW_ERR_IO, af->path, 0, "cannot write: %s", strerror(errno));
    gw_afile_abort(af);
    return st;
  }
  free(af->tmp);
  free(af->path);
  af->tmp = af->path = NULL;
  return GW_OK;
}

void gw_afile_abort(gw_afile *af)
{
  if (af->fp && af->fp != stdout) {
    fclose(af->fp);
  }
  if (af->tmp && !af->keep) {
    unlink(af->tmp);
  }
  free(af->tmp);
  free(af->path);
  memset(af, 0, sizeof *af);
}

gw_status gw_afile_finish(gw_afile *af, int ok)
{
  if (ok) {
    return gw_afile_commit(af);
  }
  gw_afile_abort(af);
  return GW_OK;
}
