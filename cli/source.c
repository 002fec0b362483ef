/* cli/source.c -- what streaming subcommands share: the input and frame selection from
 * the options, one pass over the selected frames, JSON summaries. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli.h"
#include "ranks.h"

/* A data error is the input's fault, not the command line's: exit 1, not 2. */
int gw_cli_runtime_fail(const gw_cmd_info *cmd)
{
  gw_cli_say(cmd->name, "%s", gw_error_message());
  return GW_EXIT_RUNTIME;
}

/* read every selected frame of src and hand it to fn */
gw_status gw_cli_stream(const gw_cli_source *src, const char *label, gw_cli_visit fn, void *ctx,
                        long *nframes)
{
  gw_reader *r = NULL;
  gw_status st = gw_reader_open(src->in, &src->ro, &r);
  gw_frame *f = st == GW_OK ? gw_frame_alloc() : NULL;
  if (st == GW_OK && !f) {
    st = GW_ERR_NOMEM;
  }
  gw_progress p;
  gw_progress_begin(&p, label, src->idx ? (double)src->nidx : 0, src->quiet);
  long k = 0;
  *nframes = 0;
  while (st == GW_OK && (!src->idx || k < src->nidx)) {
    long at = gw_reader_index(r);
    int take = !src->idx || src->idx[k] == at;
    st = take ? gw_reader_next(r, f) : gw_reader_skip(r, f);
    if (st == GW_OK && take) {
      st = fn(f, at, ctx);
      if (st != GW_OK) {
        st = gw_cli_frame_error(st, src->in, at);
      }
      k++;
      gw_progress_update(&p, (double)++*nframes);
    }
  }
  gw_progress_end(&p);
  gw_frame_free(f);
  gw_reader_close(r);
  if (st == GW_END) {
    st = GW_OK;
  }
  if (st == GW_OK && *nframes == 0) {
    st = gw_error(GW_ERR_RANGE, "%s: the selection matched no frames", src->in);
  }
  return st;
}

static char spool_path[4096];

static void remove_spool(void)
{
  if (spool_path[0]) {
    unlink(spool_path);
  }
}

int gw_cli_temp_file(char *buf, size_t size, const char *stem)
{
  const char *dir = getenv("TMPDIR");
  snprintf(buf, size, "%s/granwave-%s.XXXXXX", dir && *dir ? dir : "/tmp", stem);
  return mkstemp(buf);
}

/* Standard input copied to a temporary file, for commands that read their input twice (a
 * selection is resolved on the headers first); removed when the program exits. */
gw_status gw_cli_spool_stdin(const char **path)
{
  if (spool_path[0]) {
    *path = spool_path;
    return GW_OK;
  }
  int fd = gw_cli_temp_file(spool_path, sizeof spool_path, "stdin");
  FILE *fp = fd >= 0 ? fdopen(fd, "wb") : NULL;
  if (!fp) {
    gw_status st =
        gw_error_at(GW_ERR_IO, spool_path, 0, "cannot hold standard input: %s", strerror(errno));
    if (fd >= 0) {
      close(fd);
      unlink(spool_path);
    }
    spool_path[0] = '\0';
    return st;
  }
  atexit(remove_spool);
  char buf[1 << 16];
  size_t got;
  int bad = 0;
  while (!bad && (got = fread(buf, 1, sizeof buf, stdin)) > 0) {
    bad = fwrite(buf, 1, got, fp) != got;
  }
  bad |= ferror(stdin) != 0;
  bad |= fclose(fp) != 0;
  if (bad) {
    return gw_error_at(GW_ERR_IO, spool_path, 0, "cannot hold standard input: %s", strerror(errno));
  }
  *path = spool_path;
  return GW_OK;
}

/* --in FILE or one positional FILE, read and selection options */
int gw_cli_source_open(const gw_cmd_info *cmd, gw_opt *opts, int npos, char **pos,
                       gw_cli_source *src)
{
  memset(src, 0, sizeof *src);
  src->quiet = gw_cli_flag(opts, "quiet");
  int rc = gw_cli_input(cmd, opts, npos, pos, &src->in);
  if (rc >= 0 || (rc = gw_cli_read_opts(cmd, opts, &src->ro)) >= 0) {
    return rc;
  }
  gw_select sel;
  if ((rc = gw_cli_select(cmd, opts, &sel)) >= 0) {
    gw_select_free(&sel);
    return rc;
  }
  if (gw_ranks_size() > 1 && !strcmp(src->in, "-")) { /* only rank 0 has it */
    gw_select_free(&sel);
    return gw_cli_usage_error(cmd, "under MPI every rank reads the input: give a file, not -");
  }
  gw_status st = GW_OK;
  if (!gw_select_is_all(&sel) && !strcmp(src->in, "-")) {
    st = gw_cli_spool_stdin(&src->in);
  }
  if (st == GW_OK && !gw_select_is_all(&sel)) {
    st = gw_select_resolve(&sel, src->in, &src->ro, &src->idx, &src->nidx);
  }
  gw_select_free(&sel);
  st = gw_cli_agree(st); /* a file one node cannot read stops every rank */
  return st == GW_OK ? -1 : gw_cli_runtime_fail(cmd);
}

/* time of a frame: its shake, or its index when the file records none */
long long gw_cli_frame_time(const gw_frame *f, long index)
{
  return (f->meta.set & GW_META_SHAKE) ? f->meta.shake : (long long)index;
}

/* realization of a frame (0 when not recorded) */
long long gw_cli_frame_realization(const gw_frame *f)
{
  return (f->meta.set & GW_META_REALIZATION) ? f->meta.realization : 0;
}

/* write a JSON document atomically */
gw_status gw_cli_write_json(const char *path, cJSON *root)
{
  char *text = cJSON_Print(root);
  if (!text) {
    return gw_error(GW_ERR_NOMEM, "out of memory printing JSON");
  }
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st == GW_OK) {
    fputs(text, af.fp);
    fputc('\n', af.fp);
    st = gw_afile_commit(&af);
  }
  free(text);
  return st;
}

/* add a number that may be NaN (JSON has no NaN: null instead) */
void gw_cli_json_num(cJSON *o, const char *key, double x)
{
  if (isfinite(x)) {
    cJSON_AddNumberToObject(o, key, x);
  } else {
    cJSON_AddNullToObject(o, key);
  }
}

/* the start of every streaming command's JSON summary */
cJSON *gw_cli_summary_begin(const char *command, const gw_cli_source *src, long nframes)
{
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "command", command);
  cJSON_AddStringToObject(o, "input", src->in);
  cJSON_AddStringToObject(o, "version", gw_version());
  cJSON_AddNumberToObject(o, "frames", (double)nframes);
  return o;
}

/* write the summary o to the --json path if one was given, and free it */
gw_status gw_cli_summary_finish(gw_opt *opts, cJSON *o)
{
  const char *path = gw_cli_out_path(gw_cli_str(opts, "json"));
  gw_status st = path ? gw_cli_write_json(path, o) : GW_OK;
  cJSON_Delete(o);
  return st;
}

/* parse an option that must be a positive number */
int gw_cli_positive(const gw_cmd_info *cmd, gw_opt *opts, const char *name, double *x)
{
  if (gw_cli_double(cmd, opts, name, x) >= 0) {
    return GW_EXIT_USAGE;
  }
  if (!(*x > 0.0)) {
    return gw_cli_usage_error(cmd, "--%s must be positive, got %g", name, *x);
  }
  return -1;
}
