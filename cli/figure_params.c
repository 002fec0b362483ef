/* cli/figure_params.c -- the samples' data files, read with libinih: stages.ini (the
 * stage templates, kept as key = value lines with their line numbers) and params.ini.
 *
 * params.ini has two sections, [full] (the paper's sizes) and [small] (the CI sizes,
 * chosen by --small); only the chosen one is applied.  Every key of the sample's own file
 * must be used by some stage (checked once every stage is made: an unused key is an error
 * naming file and line, so a typo never passes in silence).  Both files are built into granwave from samples/ (figure_builtin.c), so a
 * figure runs the same pipeline from anywhere; a file under --samples DIR replaces the
 * built-in stages.ini, and overrides the built-in params.ini key by key.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <ini.h>

#include "cli.h"
#include "figure.h"

/* a line reader for inih over a file or a string that knows the line number */
typedef struct reader {
  FILE *fp;
  const char *str;
  int line, header, too_long, cont, max;
} reader;

static char *read_line(char *buf, int num, void *stream)
{
  reader *r = stream;
  if (r->fp && !fgets(buf, num, r->fp)) {
    return NULL;
  }
  if (!r->fp) {
    if (!*r->str) {
      return NULL;
    }
    size_t n = strcspn(r->str, "\n") + (r->str[strcspn(r->str, "\n")] == '\n');
    n = n < (size_t)num - 1 ? n : (size_t)num - 1;
    memcpy(buf, r->str, n);
    buf[n] = '\0';
    r->str += n;
  }
  r->max = num - 2;    /* and a newline */
  r->line += !r->cont; /* a piece of an over-long line is not a new line */
  size_t len = strlen(buf);
  r->cont = len > 0 && buf[len - 1] != '\n' && len == (size_t)num - 1;
  if (r->cont && !r->too_long) {
    r->too_long = r->line;
  }
  if (buf[strspn(buf, " \t")] == '[') {
    r->header = r->line;
  }
  return buf;
}

/* parse path (or text when not NULL) with handler; user's first member is the reader.
 * Returns inih's result (0, a line number, -1 when the file cannot be opened). */
static int parse(const char *path, const char *text, ini_handler handler, reader *r)
{
  r->str = text;
  r->fp = text ? NULL : fopen(path, "r");
  if (!text && !r->fp) {
    return -1;
  }
  int rc = ini_parse_stream(read_line, r, handler, r);
  if (r->fp) {
    fclose(r->fp);
  }
  return r->too_long ? r->too_long : rc;
}

/* the built-in copy of NAME/FILE, or NULL */
static const char *builtin(const char *name, const char *file)
{
  char path[160];
  snprintf(path, sizeof path, "%s/%s", name, file);
  for (const fig_builtin *b = fig_builtins; b->path; b++) {
    if (!strcmp(b->path, path)) {
      return b->text;
    }
  }
  return NULL;
}

static int exists(const char *path)
{
  struct stat sb;
  return stat(path, &sb) == 0;
}

/* ------------------------------------------------------------------ stages.ini */

/* what the stages handler needs (the reader first: the handler gets it as user) */
typedef struct stage_ctx {
  reader r;
  fig_sample *s;
  char err[300];
} stage_ctx;

static const char *const stage_keys[] = {"command", "arg+in", "in",      "out",
                                         "foreach", "when",   "figures", "scene"};

static int on_stage_key(void *user, const char *section, const char *name, const char *value)
{
  stage_ctx *c = user;
  fig_sample *s = c->s;
  size_t k = 0;
  while (k < sizeof stage_keys / sizeof stage_keys[0] && strcmp(stage_keys[k], name)) {
    k++;
  }
  if (!*section) {
    snprintf(c->err, sizeof c->err, "\"%s\" outside a [stage] section", name);
    return 0;
  }
  if (k == sizeof stage_keys / sizeof stage_keys[0]) {
    snprintf(c->err, sizeof c->err,
             "unknown key \"%s\" (valid: command, arg+in, in, out, "
             "foreach, when, figures, scene)",
             name);
    return 0;
  }
  fig_tmpl *t = s->ntmpl ? &s->tmpl[s->ntmpl - 1] : NULL;
  if (!t || t->line != c->r.header) { /* the first key of a new section */
    if (s->ntmpl == FIG_MAX_TMPL) {
      snprintf(c->err, sizeof c->err, "more than %d stages", FIG_MAX_TMPL);
      return 0;
    }
    t = &s->tmpl[s->ntmpl++];
    snprintf(t->title, sizeof t->title, "%s", section);
    t->line = c->r.header;
    t->first = s->nline;
    t->n = 0;
  }
  for (int j = t->first; k >= 4 && k != 6 && j < s->nline; j++) {
    if (!strcmp(s->line[j].key, name)) {
      snprintf(c->err, sizeof c->err, "\"%s\" given twice in [%s]", name, section);
      return 0;
    }
  }
  fig_line *l = s->nline < FIG_MAX_LINES ? &s->line[s->nline] : NULL;
  if (!l || !(l->value = strdup(value))) {
    snprintf(c->err, sizeof c->err, "more than %d lines", FIG_MAX_LINES);
    return 0;
  }
  l->line = c->r.line;
  snprintf(l->key, sizeof l->key, "%s", name);
  s->nline++;
  t->n++;
  return 1;
}

/* read sample name's stages from path (or the built-in text); -1 after a message */
static int load_stages(fig_sample *s, const char *name, const char *path, const char *text)
{
  memset(s, 0, sizeof *s);
  snprintf(s->name, sizeof s->name, "%s", name);
  snprintf(s->file, sizeof s->file, "%s%s", text ? "built-in " : "", path);
  stage_ctx c = {.s = s};
  int line = parse(path, text, on_stage_key, &c.r);
  if (c.r.too_long && line == c.r.too_long) {
    snprintf(c.err, sizeof c.err, "line too long (at most %d characters)", c.r.max);
  }
  if (line != 0) {
    gw_error_at(GW_ERR_FORMAT, s->file, line < 0 ? 0 : line, "%s",
                line < 0   ? "cannot open"
                : c.err[0] ? c.err
                           : "not an INI line (key = value or [stage])");
    gw_cli_say("figure", "%s", gw_error_message());
    return -1;
  }
  return 0;
}

int fig_samples_load(fig_sample *all, int max, const char *samples, const char *name)
{
  int n = 0, builtin_name = 0;
  char path[700], sample[64];
  for (const fig_builtin *b = fig_builtins; b->path; b++) {
    const char *slash = strchr(b->path, '/');
    if (!strcmp(slash, "/stages.ini") && n < max) {
      snprintf(sample, sizeof sample, "%.*s", (int)(slash - b->path), b->path);
      snprintf(path, sizeof path, "%s/%s/stages.ini", samples, sample);
      builtin_name |= !strcmp(sample, name);
      if (load_stages(&all[n++], sample, path, exists(path) ? NULL : b->text) != 0) {
        fig_samples_free(all, n);
        return -1;
      }
    }
  }
  snprintf(path, sizeof path, "%s/%s/stages.ini", samples, name);
  if (!builtin_name && strcmp(name, "all") && n < max && strlen(name) < sizeof sample &&
      exists(path) && load_stages(&all[n++], name, path, NULL) != 0) {
    fig_samples_free(all, n);
    return -1;
  }
  return n;
}

void fig_samples_free(fig_sample *all, int n)
{
  for (int k = 0; k < n; k++) {
    for (int j = 0; j < all[k].nline; j++) {
      free(all[k].line[j].value);
    }
  }
}

/* ------------------------------------------------------------------ params.ini */

static int find_key(const fig_params *p, const char *key)
{
  for (int k = 0; k < p->n; k++) {
    if (!strcmp(p->key[k], key)) {
      return k;
    }
  }
  return -1;
}

const char *fig_param(fig_sample *s, const char *key)
{
  int k = find_key(&s->params, key);
  if (k < 0 || !s->params.set[k]) {
    return NULL;
  }
  s->params.used[k] = 1;
  return s->params.val[k];
}

/* what the params handler needs (the reader first) */
typedef struct param_ctx {
  reader r;
  fig_params *p;
  const char *want; /* "full" or "small" */
  int own;          /* the sample's own file, not the built-in copy */
  char err[300];
} param_ctx;

static int on_param(void *user, const char *section, const char *name, const char *value)
{
  param_ctx *c = user;
  fig_params *p = c->p;
  int k = find_key(p, name);
  if (strcmp(section, "full") && strcmp(section, "small")) {
    snprintf(c->err, sizeof c->err, "unknown section [%s] (valid: [full], [small])", section);
    return 0;
  }
  if (k < 0 && (p->n == FIG_MAX_PARAMS || strlen(name) >= sizeof p->key[0])) {
    snprintf(c->err, sizeof c->err, "more than %d keys, or too long a name", FIG_MAX_PARAMS);
    return 0;
  }
  if (k < 0) {
    snprintf(p->key[k = p->n++], sizeof p->key[0], "%s", name);
  }
  if (c->own && !p->line[k]) {
    p->line[k] = c->r.line;
  }
  if (!strcmp(section, c->want)) {
    snprintf(p->val[k], sizeof p->val[k], "%s", value);
    p->set[k] = 1;
  }
  return 1;
}

int fig_params_load(fig_sample *s, const char *samples, int small)
{
  fig_params *p = &s->params;
  param_ctx c = {.p = p, .want = small ? "small" : "full"};
  const char *text = builtin(s->name, "params.ini");
  if (text && parse(NULL, text, on_param, &c.r) != 0) {
    gw_cli_say("figure", "built-in %s/params.ini: cannot parse", s->name);
    return GW_EXIT_RUNTIME;
  }
  snprintf(p->file, sizeof p->file, "%s/%s/params.ini", samples, s->name);
  if (!exists(p->file)) {
    snprintf(p->source, sizeof p->source, "built-in defaults (no %s)", p->file);
    return 0;
  }
  c = (param_ctx){.p = p, .want = c.want, .own = 1};
  int line = parse(p->file, NULL, on_param, &c.r);
  if (c.r.too_long && line == c.r.too_long) {
    snprintf(c.err, sizeof c.err, "line too long (at most %d characters)", c.r.max);
  }
  if (line != 0) {
    gw_cli_say("figure", "%s:%d: %s", p->file, line < 0 ? 0 : line,
               line < 0   ? "cannot open"
               : c.err[0] ? c.err
                          : "not an INI line (key = value)");
    return GW_EXIT_USAGE;
  }
  snprintf(p->source, sizeof p->source, "%s [%s]", p->file, c.want);
  return 0;
}

int fig_params_unused(const fig_sample *s)
{
  const fig_params *p = &s->params;
  for (int k = 0; k < p->n; k++) {
    if (p->line[k] && !p->used[k]) {
      char valid[2048] = "";
      for (int j = 0, m = 0, first = 1; j < p->n && m < (int)sizeof valid; j++) {
        if (p->used[j]) {
          m += snprintf(valid + m, sizeof valid - (size_t)m, "%s %s", first ? "" : ",", p->key[j]);
          first = 0;
        }
      }
      gw_cli_say("figure", "%s:%d: unknown key \"%s\" (valid:%s)", p->file, p->line[k], p->key[k],
                 valid);
      return GW_EXIT_USAGE;
    }
  }
  return 0;
}

const char *fig_list_item(const char *list, int k, char *buf, size_t size)
{
  const char *p = list;
  for (int j = 0; j < k; j++) {
    const char *c = strchr(p, ',');
    if (!c) {
      break;
    }
    p = c + 1;
  }
  size_t len = strcspn(p, ",");
  snprintf(buf, size, "%.*s", (int)len, p);
  return buf;
}

int fig_list_count(const char *list)
{
  int n = *list ? 1 : 0;
  for (const char *c = list; *c; c++) {
    n += *c == ',';
  }
  return n;
}
