/* cli/opts.c -- long-option parsing and help text shared by every subcommand. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

static gw_opt help_opt = {"help", 'h', NULL, NULL, "show this help and exit", NULL};

gw_opt *gw_cli_opt(gw_opt *opts, const char *name)
{
  for (gw_opt *o = opts; o->name; o++) {
    if (!strcmp(o->name, name)) {
      return o;
    }
  }
  return NULL;
}

const char *gw_cli_str(gw_opt *opts, const char *name)
{
  gw_opt *o = gw_cli_opt(opts, name);
  return !o ? NULL : (o->value ? o->value : o->def);
}

int gw_cli_flag(gw_opt *opts, const char *name)
{
  gw_opt *o = gw_cli_opt(opts, name);
  return o && o->value != NULL;
}

void gw_cli_help(FILE *fp, const gw_cmd_info *cmd, const gw_opt *opts)
{
  fprintf(fp, "usage: granwave %s %s\n\n%s\n\noptions:\n", cmd->name, cmd->usage, cmd->summary);
  for (const gw_opt *o = opts;; o++) {
    const gw_opt *x = o->name ? o : &help_opt;
    char left[64];
    snprintf(left, sizeof left, "%s%c%s--%s%s%s", x->short_name ? "-" : "",
             x->short_name ? x->short_name : ' ', x->short_name ? ", " : " ", x->name,
             x->metavar ? " " : "", x->metavar ? x->metavar : "");
    fprintf(fp, "  %-28s %s", left, x->help);
    if (x->def) {
      fprintf(fp, " [default: %s]", x->def);
    }
    fputc('\n', fp);
    if (!o->name) {
      break;
    }
  }
  if (cmd->details) {
    fprintf(fp, "\n%s\n", cmd->details);
  }
}

/* the one place a message is printed: its prefix, and no raw control byte on a terminal */
static void say(const char *cmd, const char *fmt, va_list ap)
{
  char raw[4096], shown[8192];
  vsnprintf(raw, sizeof raw, fmt, ap);
  gw_error_escape(shown, sizeof shown, raw); /* escaping twice changes nothing */
  fprintf(stderr, "granwave%s%s: %s\n", cmd ? " " : "", cmd ? cmd : "", shown);
}

void gw_cli_say(const char *cmd, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  say(cmd, fmt, ap);
  va_end(ap);
}

void gw_cli_wrote(const gw_cmd_info *cmd, int quiet, double t0, const char *fmt, ...)
{
  if (quiet) {
    return;
  }
  char what[3072];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  gw_cli_say(cmd->name, "wrote %s in %.1f s", what, gw_clock() - t0);
}

void gw_cli_wrote_outputs(const gw_cmd_info *cmd, gw_opt *opts, const char *const *names, double t0,
                          const char *fmt, ...)
{
  char detail[1024], list[3072] = "";
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(detail, sizeof detail, fmt, ap);
  va_end(ap);
  int n = 0, given = 0;
  for (const char *const *p = names; *p; p++) {
    const char *v = gw_cli_str(opts, *p);
    given += v && strcmp(v, "none");
  }
  size_t m = 0;
  for (const char *const *p = names; *p && m < sizeof list; p++) {
    const char *v = gw_cli_str(opts, *p);
    if (!v || !strcmp(v, "none")) {
      continue;
    }
    n++;
    m += (size_t)snprintf(list + m, sizeof list - m, "%s%s%s%s%s",
                          n == 1 ? "" : (n == given ? " and " : ", "), gw_cli_shown(v),
                          n == 1 && detail[0] ? " (" : "", n == 1 ? detail : "",
                          n == 1 && detail[0] ? ")" : "");
  }
  gw_cli_wrote(cmd, gw_cli_flag(opts, "quiet"), t0, "%s", list);
}

const char *gw_cli_shown(const char *path)
{
  return path && !strcmp(path, "-") ? "standard output" : path;
}

int gw_cli_input(const gw_cmd_info *cmd, gw_opt *opts, int npos, char **pos, const char **in)
{
  const char *v = gw_cli_str(opts, "in");
  if ((v && npos > 0) || (!v && npos != 1)) {
    return gw_cli_usage_error(cmd, "give exactly one input (--in FILE or FILE; '-' reads "
                                   "standard input)");
  }
  *in = v ? v : pos[0];
  return -1;
}

int gw_cli_threads(const gw_cmd_info *cmd, gw_opt *opts, long long *threads)
{
  *threads = 0;
  return gw_cli_long(cmd, opts, "threads", 0, 4096, threads);
}

int gw_cli_usage_error(const gw_cmd_info *cmd, const char *fmt, ...)
{
  char raw[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(raw, sizeof raw, fmt, ap);
  va_end(ap);
  gw_cli_say(cmd->name, "%s (see 'granwave %s --help')", raw, cmd->name);
  return GW_EXIT_USAGE;
}

static int unknown_option(const gw_cmd_info *cmd, const gw_opt *opts, const char *arg)
{
  char valid[1024] = "";
  size_t len = 0;
  for (const gw_opt *o = opts; o->name && len < sizeof valid - 64; o++) {
    len += (size_t)snprintf(valid + len, sizeof valid - len, "%s--%s", len ? ", " : "", o->name);
  }
  snprintf(valid + len, sizeof valid - len, "%s--help", len ? ", " : "");
  return gw_cli_usage_error(cmd, "unknown option %s (valid: %s)", arg, valid);
}

static gw_opt *lookup(gw_opt *opts, const char *arg, const char **inline_value)
{
  *inline_value = NULL;
  if (arg[1] != '-') { /* -x */
    for (gw_opt *o = opts; o->name; o++) {
      if (o->short_name && arg[1] == o->short_name && arg[2] == '\0') {
        return o;
      }
    }
    return arg[1] == 'h' && arg[2] == '\0' ? &help_opt : NULL;
  }
  const char *name = arg + 2;
  const char *eq = strchr(name, '=');
  size_t len = eq ? (size_t)(eq - name) : strlen(name);
  if (eq) {
    *inline_value = eq + 1;
  }
  for (gw_opt *o = opts; o->name; o++) {
    if (strlen(o->name) == len && !strncmp(o->name, name, len)) {
      return o;
    }
  }
  return len == 4 && !strncmp(name, "help", 4) ? &help_opt : NULL;
}

/* Options that name files a command reads, and files it writes, in every subcommand. */
static const char *const input_opts[] = {"in",   "scene",   "resume", "sim", "front",
                                         "font", "samples", "sweep",  NULL};
static const char *const output_opts[] = {"out",     "log",      "json",  "xyz-out",    "layers",
                                          "summary", "ensemble", "curve", "checkpoint", NULL};

static int listed(const char *const *names, const char *name)
{
  for (; *names; names++) {
    if (!strcmp(*names, name)) {
      return 1;
    }
  }
  return 0;
}

/* A checkpoint is both: --resume F keeps checkpointing to F (and --checkpoint F --resume F). */
static int may_share(const gw_opt *in, const gw_opt *out)
{
  return in && !strcmp(in->name, "resume") && !strcmp(out->name, "checkpoint");
}

int gw_cli_check_output(const gw_cmd_info *cmd, const char *what, const char *path,
                        const char *other_what, const char *other)
{
  if (path && other && !strcmp(path, "-") && !strcmp(other, "-")) {
    return gw_cli_usage_error(cmd, "%s and %s both write standard output ('-'); only one may", what,
                              other_what);
  }
  if (path && other && strcmp(path, "none") && strcmp(other, "none") && gw_path_same(path, other)) {
    return gw_cli_usage_error(cmd,
                              "%s \"%s\" is the same file as %s \"%s\"; refusing to "
                              "overwrite it",
                              what, path, other_what, other);
  }
  return -1;
}

int gw_cli_binary_output(const gw_cmd_info *cmd, const char *path)
{
  if (path && !strcmp(path, "-") && isatty(STDOUT_FILENO)) {
    return gw_cli_usage_error(cmd, "refusing to write a PNG to a terminal: redirect standard "
                                   "output or give a file name");
  }
  return -1;
}

/* True if output path is the regular file standard input was redirected from. */
static int is_stdin_file(const char *path)
{
  struct stat a, b;
  return strcmp(path, "-") && fstat(STDIN_FILENO, &a) == 0 && S_ISREG(a.st_mode) &&
         stat(path, &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

/* Output path against input in: "-" reads standard input, a stream apart from standard output
 * unless that was redirected from the output file itself. */
static int check_input(const gw_cmd_info *cmd, const char *what, const char *path,
                       const char *in_what, const char *in)
{
  if (!strcmp(in, "-")) {
    return is_stdin_file(path) ? gw_cli_usage_error(cmd,
                                                    "%s \"%s\" is the file standard input "
                                                    "comes from; refusing to overwrite it",
                                                    what, path)
                               : -1;
  }
  return gw_cli_check_output(cmd, what, path, in_what, in);
}

/* Standard input can be read once: at most one input may be "-". */
static int check_stdin(const gw_cmd_info *cmd, gw_opt *opts, int npos, char **pos)
{
  int n = 0;
  for (int k = 0; k < npos; k++) {
    n += !strcmp(pos[k], "-");
  }
  for (gw_opt *q = opts; q->name; q++) {
    n += q->value && q->metavar && listed(input_opts, q->name) && !strcmp(q->value, "-");
  }
  return n > 1 ? gw_cli_usage_error(cmd, "standard input ('-') can be read only once: give the "
                                         "other inputs as files")
               : -1;
}

/* Before any work: no output may be an input, or another output. */
static int check_paths(const gw_cmd_info *cmd, gw_opt *opts, int npos, char **pos)
{
  char a[64], b[64];
  if (check_stdin(cmd, opts, npos, pos) >= 0) {
    return GW_EXIT_USAGE;
  }
  for (gw_opt *o = opts; o->name; o++) {
    if (!o->value || !o->metavar || !listed(output_opts, o->name)) {
      continue;
    }
    snprintf(a, sizeof a, "output --%s", o->name);
    for (int k = 0; k < npos; k++) {
      if (check_input(cmd, a, o->value, "input", pos[k]) >= 0) {
        return GW_EXIT_USAGE;
      }
    }
    for (gw_opt *q = opts; q->name; q++) {
      int in = listed(input_opts, q->name), out = q > o && listed(output_opts, q->name);
      if (!q->value || !q->metavar || (!in && !out) || (in && may_share(q, o))) {
        continue;
      }
      snprintf(b, sizeof b, "%s --%s", in ? "input" : "output", q->name);
      if ((in ? check_input : gw_cli_check_output)(cmd, a, o->value, b, q->value) >= 0) {
        return GW_EXIT_USAGE;
      }
    }
  }
  return -1;
}

int gw_cli_parse(const gw_cmd_info *cmd, gw_opt *opts, int argc, char **argv, int *npos, char **pos)
{
  *npos = 0;
  int only_pos = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (only_pos || a[0] != '-' || a[1] == '\0') {
      pos[(*npos)++] = argv[i];
      continue;
    }
    if (!strcmp(a, "--")) {
      only_pos = 1;
      continue;
    }
    const char *inl;
    gw_opt *o = lookup(opts, a, &inl);
    if (!o) {
      return unknown_option(cmd, opts, a);
    }
    if (o == &help_opt) {
      gw_cli_help(stdout, cmd, opts);
      return GW_EXIT_OK;
    }
    if (!o->metavar) {
      if (inl) {
        return gw_cli_usage_error(cmd, "option --%s takes no value", o->name);
      }
      o->value = "1";
    } else if (inl) {
      o->value = inl;
    } else if (i + 1 < argc) {
      o->value = argv[++i];
    } else {
      return gw_cli_usage_error(cmd, "option --%s needs a value (%s)", o->name, o->metavar);
    }
  }
  return check_paths(cmd, opts, *npos, pos);
}

int gw_cli_double(const gw_cmd_info *cmd, gw_opt *opts, const char *name, double *out)
{
  const char *v = gw_cli_str(opts, name);
  if (!v) {
    return -1;
  }
  if (gw_parse_double(v, out) != GW_OK) {
    return gw_cli_usage_error(cmd, "--%s needs a finite number, got \"%s\"", name, v);
  }
  return -1;
}

int gw_cli_long(const gw_cmd_info *cmd, gw_opt *opts, const char *name, long long lo, long long hi,
                long long *out)
{
  const char *v = gw_cli_str(opts, name);
  long long x;
  if (!v) {
    return -1;
  }
  if (gw_parse_ll(v, &x) != GW_OK) {
    return gw_cli_usage_error(cmd, "--%s needs an integer, got \"%s\"", name, v);
  }
  if (x < lo || x > hi) {
    return gw_cli_usage_error(cmd, "--%s must be between %lld and %lld, got %lld", name, lo, hi, x);
  }
  *out = x;
  return -1;
}

int gw_cli_fail(const gw_cmd_info *cmd, gw_status status)
{
  gw_cli_say(cmd->name, "%s", gw_error_message());
  return status == GW_ERR_ARG ? GW_EXIT_USAGE : GW_EXIT_RUNTIME;
}

static int fill_select(const gw_cmd_info *cmd, gw_opt *opts, gw_select *s)
{
  const char *v;
  gw_status st = GW_OK;
  if ((v = gw_cli_str(opts, "frames"))) {
    st = gw_select_parse_range(s, v);
  }
  if (st == GW_OK && (v = gw_cli_str(opts, "shake"))) {
    st = gw_select_parse_shakes(s, v);
  }
  if (st == GW_OK && (v = gw_cli_str(opts, "amplitude"))) {
    st = gw_select_parse_amps(s, v);
  }
  if (st != GW_OK) {
    return gw_cli_usage_error(cmd, "%s", gw_error_message());
  }
  const char *b = gw_cli_str(opts, "branch"), *r = gw_cli_str(opts, "ramp");
  if (b && strcmp(b, "irreversible") && strcmp(b, "reversible")) {
    return gw_cli_usage_error(cmd, "--branch must be irreversible or reversible, got \"%s\"", b);
  }
  if (r && strcmp(r, "up") && strcmp(r, "down")) {
    return gw_cli_usage_error(cmd, "--ramp must be up or down, got \"%s\"", r);
  }
  snprintf(s->branch, sizeof s->branch, "%s", b ? b : "");
  snprintf(s->ramp, sizeof s->ramp, "%s", r ? r : "");
  if (gw_cli_double(cmd, opts, "tol", &s->tol) >= 0) {
    return GW_EXIT_USAGE;
  }
  if (!(s->tol >= 0)) {
    return gw_cli_usage_error(cmd, "--tol must be >= 0");
  }
  if ((b || r) && s->namp == 0) {
    return gw_cli_usage_error(cmd, "--branch and --ramp only apply with --amplitude");
  }
  return -1;
}

int gw_cli_select(const gw_cmd_info *cmd, gw_opt *opts, gw_select *s)
{
  gw_select_init(s);
  int rc = fill_select(cmd, opts, s);
  if (rc >= 0) {
    gw_select_free(s);
  }
  return rc;
}

int gw_cli_read_opts(const gw_cmd_info *cmd, gw_opt *opts, gw_read_opts *ro)
{
  *ro = gw_read_opts_default();
  const char *f = gw_cli_str(opts, "format");
  if (!f || !strcmp(f, "auto")) {
    ro->format = GW_FORMAT_AUTO;
  } else if (!strcmp(f, "xyz") || !strcmp(f, "extxyz")) {
    ro->format = GW_FORMAT_XYZ;
  } else if (!strcmp(f, "lammps")) {
    ro->format = GW_FORMAT_LAMMPS;
  } else {
    return gw_cli_usage_error(cmd, "--format must be auto, xyz or lammps, got \"%s\"", f);
  }
  if (gw_cli_double(cmd, opts, "diameter", &ro->diameter) >= 0) {
    return GW_EXIT_USAGE;
  }
  if (gw_cli_str(opts, "diameter") && !(ro->diameter > 0)) {
    return gw_cli_usage_error(cmd, "--diameter must be positive");
  }
  return -1;
}
