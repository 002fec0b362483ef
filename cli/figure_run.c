/* cli/figure_run.c -- run the stages of a figure, reusing the ones already done.
 *
 * A stage's stamp file (one per stage, beside its outputs) holds the program version,
 * the exact argv, one per line, and "in PATH SIZE MTIME" for every input.  The stage is
 * up to date when the stamp just computed equals the stored one byte for byte and every
 * output exists.  Before a stage runs its old stamp is removed, so an interrupted or
 * failed run is never taken for a finished one; the new stamp is written atomically after
 * the subcommand returned 0 and its outputs were found.  Since a stage's inputs are the
 * outputs of earlier stages, re-running one invalidates everything downstream by mtime.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "figure.h"

int fig_stage_add(fig_stage *s, fig_what what, const char *str)
{
  char **list = what == FIG_ARG ? s->argv : what == FIG_IN ? s->in : s->out;
  int *n = what == FIG_ARG ? &s->argc : what == FIG_IN ? &s->nin : &s->nout;
  int max = what == FIG_ARG ? FIG_MAX_ARGS : FIG_MAX_FILES;
  size_t len = strlen(str) + 1;
  if (*n == max || len > sizeof s->text - s->used) {
    gw_error(GW_ERR_ARG, "too many %s (at most %d) or too much text",
             what == FIG_ARG ? "arguments" : "files", max);
    return -1;
  }
  list[(*n)++] = memcpy(s->text + s->used, str, len);
  if (what == FIG_ARG) {
    s->argv[s->argc] = NULL;
  }
  s->used += len;
  return 0;
}

void fig_stage_name(fig_stage *s, const char *name, const char *dir)
{
  snprintf(s->name, sizeof s->name, "%s", name);
  char slug[96];
  size_t k = 0;
  for (const char *c = name; *c && k + 1 < sizeof slug; c++) {
    slug[k++] = (*c == ' ' || *c == '/' || *c == ':' || *c == '=') ? '-' : *c;
  }
  slug[k] = '\0';
  snprintf(s->stamp, sizeof s->stamp, "%s/.stamps/%s.stamp", dir, slug);
}

int fig_mkdirs(const char *path)
{
  char buf[1024];
  if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf) {
    gw_error(GW_ERR_ARG, "%s: path too long", path);
    return -1;
  }
  for (char *p = buf + 1;; p++) {
    if (*p == '/' || *p == '\0') {
      char c = *p;
      *p = '\0';
      if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
        gw_error(GW_ERR_IO, "%s: cannot create directory: %s", buf, strerror(errno));
        return -1;
      }
      *p = c;
      if (!c) {
        return 0;
      }
    }
  }
}

/* the stamp text of s into buf (size and mtime of every input); -1 when an input is
 * missing (error set) */
static int stamp_text(const fig_stage *s, char *buf, size_t size)
{
  size_t m = (size_t)snprintf(buf, size, "granwave %s\n", gw_version());
  for (int k = 0; k < s->argc && m < size; k++) {
    m += (size_t)snprintf(buf + m, size - m, "arg %s\n", s->argv[k]);
  }
  for (int k = 0; k < s->nin && m < size; k++) {
    struct stat sb;
    if (stat(s->in[k], &sb) != 0) {
      gw_error(GW_ERR_IO, "%s: input of stage \"%s\" is missing: %s", s->in[k], s->name,
               strerror(errno));
      return -1;
    }
    m += (size_t)snprintf(buf + m, size - m, "in %s %lld %lld.%09ld\n", s->in[k],
                          (long long)sb.st_size, (long long)sb.st_mtim.tv_sec,
                          (long)sb.st_mtim.tv_nsec);
  }
  if (m >= size) {
    gw_error(GW_ERR_ARG, "stage \"%s\": stamp too long", s->name);
    return -1;
  }
  return 0;
}

/* 1 when the stored stamp equals text and every output exists */
static int up_to_date(const fig_stage *s, const char *text)
{
  for (int k = 0; k < s->nout; k++) {
    struct stat sb;
    if (stat(s->out[k], &sb) != 0) {
      return 0;
    }
  }
  FILE *fp = fopen(s->stamp, "r");
  if (!fp) {
    return 0;
  }
  char old[FIG_TEXT + 1024];
  size_t n = fread(old, 1, sizeof old - 1, fp);
  fclose(fp);
  old[n] = '\0';
  return !strcmp(old, text);
}

/* write the stamp atomically */
static gw_status write_stamp(const fig_stage *s, const char *text)
{
  char dir[600];
  snprintf(dir, sizeof dir, "%s", s->stamp);
  char *slash = strrchr(dir, '/');
  if (slash) {
    *slash = '\0';
    if (fig_mkdirs(dir) != 0) {
      return GW_ERR_IO;
    }
  }
  gw_afile af;
  gw_status st = gw_afile_open(s->stamp, &af);
  if (st == GW_OK && fputs(text, af.fp) == EOF) {
    st = gw_error(GW_ERR_IO, "%s: cannot write the stamp", s->stamp);
  }
  return st == GW_OK ? gw_afile_commit(&af) : (gw_afile_abort(&af), st);
}

static double now_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the command line of s as one line, for the progress output */
static void print_argv(const fig_stage *s)
{
  char line[8192] = "";
  for (int k = 0, m = 0; k < s->argc && m < (int)sizeof line; k++) {
    const char *a = s->argv[k];
    m += snprintf(line + m, sizeof line - (size_t)m,
                  strpbrk(a, " \t'\"()*?$;&|<>") ? " '%s'" : " %s", a);
  }
  gw_cli_say("figure", "  $ granwave%s", line);
}

/* print the current error; returns GW_EXIT_RUNTIME */
static int fail(void)
{
  gw_cli_say("figure", "%s", gw_error_message());
  return GW_EXIT_RUNTIME;
}

/* create the directory of every output */
static int make_out_dirs(const fig_stage *s)
{
  for (int k = 0; k < s->nout; k++) {
    char dir[1024];
    snprintf(dir, sizeof dir, "%s", s->out[k]);
    char *slash = strrchr(dir, '/');
    if (slash && slash != dir) {
      *slash = '\0';
      if (fig_mkdirs(dir) != 0) {
        return -1;
      }
    }
  }
  return 0;
}

/* run one stage (k of n); returns an exit status */
static int run_stage(const fig_plan *plan, fig_stage *s, int k)
{
  char text[FIG_TEXT + 1024];
  if (!s->run) {
    gw_cli_say("figure", "[%d/%d] %s: skipped: %s", k + 1, plan->n, s->name,
               s->skip_reason ? s->skip_reason : "not available");
    return GW_EXIT_OK;
  }
  if (stamp_text(s, text, sizeof text) != 0 || make_out_dirs(s) != 0) {
    return fail();
  }
  if (!plan->force && up_to_date(s, text)) {
    if (!plan->quiet) {
      gw_cli_say("figure", "[%d/%d] %s: up to date", k + 1, plan->n, s->name);
    }
    return GW_EXIT_OK;
  }
  unlink(s->stamp);
  if (!plan->quiet) {
    gw_cli_say("figure", "[%d/%d] %s: running", k + 1, plan->n, s->name);
    print_argv(s);
  }
  double t0 = now_s();
  int rc = s->run(s->argc, s->argv);
  if (rc != GW_EXIT_OK) {
    gw_cli_say("figure", "stage \"%s\" failed (exit %d)", s->name, rc);
    return rc;
  }
  for (int j = 0; j < s->nout; j++) {
    struct stat sb;
    if (stat(s->out[j], &sb) != 0) {
      gw_error(GW_ERR_IO, "%s: stage \"%s\" succeeded but did not write it", s->out[j], s->name);
      return fail();
    }
  }
  if (write_stamp(s, text) != GW_OK) {
    return fail();
  }
  if (!plan->quiet) {
    gw_cli_say("figure", "%s: done in %.1f s", s->name, now_s() - t0);
  }
  return GW_EXIT_OK;
}

int fig_plan_run(fig_plan *plan)
{
  for (int k = 0; k < plan->n; k++) {
    int rc = run_stage(plan, plan->st[k], k);
    if (rc != GW_EXIT_OK) {
      return rc;
    }
  }
  return GW_EXIT_OK;
}
