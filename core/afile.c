/* core/afile.c -- atomic output: a temporary file beside the target, renamed on success. */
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

gw_status gw_afile_commit(gw_afile *af)
{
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
  if (af->tmp) {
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
