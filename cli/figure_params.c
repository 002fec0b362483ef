/* cli/figure_params.c -- the parameters of each sample: embedded defaults, and the
 * sample's params.ini (read with libinih) on top of them.
 *
 * params.ini has two sections, [full] (the paper's sizes) and [small] (the CI sizes,
 * chosen by --small); only the chosen one is applied.  Every key must be one of the
 * sample's keys below; anything else is an error naming file and line.  The embedded
 * defaults are the same values as the committed params.ini files, so a figure runs the
 * same pipeline from anywhere, with or without samples/ at hand.
 */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include <ini.h>

#include "cli.h"
#include "figure.h"

/* one key of a sample: full and small defaults */
typedef struct fig_default {
  const char *sample, *key, *full, *small;
} fig_default;

#define FIG5_AT "0.3,0.6,0.9,0.8,0.5,0.2,0.15,0.45,0.75"

static const fig_default defaults[] = {
    {"fig1-3", "n", "1300", "325"},
    {"fig1-3", "box", "10x10", "5x5"},
    {"fig1-3", "realizations", "8", "8"},
    {"fig1-3", "seed", "13", "13"},
    {"fig1-3", "amplitudes", "0.05,0.5", "0.05,0.5"},
    {"fig1-3", "shakes", "1200,300", "400,120"},
    {"fig1-3", "every", "4,1", "4,1"},
    {"fig1-3", "late", "50", "25"},
    {"fig4", "n", "1300", "325"},
    {"fig4", "box", "10x10", "5x5"},
    {"fig4", "seed", "4", "4"},
    {"fig4", "ramp", "0.05,1.0,0.05,1.0", "0.05,1.0,0.05,1.0"},
    {"fig4", "step", "0.002", "0.01"},
    {"fig4", "every", "5", "1"},
    {"fig4", "at", FIG5_AT, FIG5_AT},
    {"fig4", "realizations", "8", "8"},
    {"front", "dz", "0.5", "0.5"},
    {"front", "speed_window", "50", "20"},
    {"front", "min_signif", "5", "3"}, /* small beds and ensembles: weaker steps */
    {"front", "order_fields", "q6,class", "q6,class"},
    {"front", "order_dz", "1", "1"},
    {"front", "layer_fields", "psi6,psi4", "psi6,psi4"},
    {"front", "layer_cut", "auto", "auto"},
};

/* what the INI handler needs */
typedef struct parse_ctx {
  fig_params *p;
  const char *want; /* "full" or "small" */
  char err[256];
} parse_ctx;

/* set key of p; -1 when p has no such key */
static int set_key(fig_params *p, const char *key, const char *value)
{
  for (int k = 0; k < p->n; k++) {
    if (!strcmp(p->key[k], key)) {
      snprintf(p->val[k], sizeof p->val[k], "%s", value);
      return 0;
    }
  }
  return -1;
}

/* the keys of p as a comma list, for error messages */
static void key_list(const fig_params *p, char *buf, size_t size)
{
  size_t m = 0;
  buf[0] = '\0';
  for (int k = 0; k < p->n && m < size; k++) {
    m += (size_t)snprintf(buf + m, size - m, "%s%s", k ? ", " : "", p->key[k]);
  }
}

static int on_entry(void *user, const char *section, const char *name, const char *value)
{
  parse_ctx *c = user;
  if (strcmp(section, "full") && strcmp(section, "small")) {
    snprintf(c->err, sizeof c->err, "unknown section [%s] (valid: [full], [small])", section);
    return 0;
  }
  if (strcmp(section, c->want)) {
    char keys[200];
    fig_params probe = *c->p;
    key_list(&probe, keys, sizeof keys);
    if (set_key(&probe, name, value) != 0) {
      snprintf(c->err, sizeof c->err, "unknown key \"%s\" (valid: %s)", name, keys);
      return 0;
    }
    return 1;
  }
  if (set_key(c->p, name, value) != 0) {
    char keys[200];
    key_list(c->p, keys, sizeof keys);
    snprintf(c->err, sizeof c->err, "unknown key \"%s\" (valid: %s)", name, keys);
    return 0;
  }
  return 1;
}

int fig_params_load(fig_params *p, const char *samples, const char *sample, int small)
{
  memset(p, 0, sizeof *p);
  p->sample = sample;
  for (size_t k = 0; k < sizeof defaults / sizeof defaults[0]; k++) {
    if (!strcmp(defaults[k].sample, sample) && p->n < FIG_MAX_PARAMS) {
      p->key[p->n] = defaults[k].key;
      snprintf(p->val[p->n++], sizeof p->val[0], "%s", small ? defaults[k].small : defaults[k].full);
    }
  }
  char path[512];
  snprintf(path, sizeof path, "%s/%s/params.ini", samples, sample);
  struct stat sb;
  if (stat(path, &sb) != 0) {
    snprintf(p->source, sizeof p->source, "built-in defaults (no %s)", path);
    return 0;
  }
  parse_ctx c = {p, small ? "small" : "full", ""};
  int line = ini_parse(path, on_entry, &c);
  if (line != 0) {
    fprintf(stderr, "granwave figure: %s:%d: %s\n", path, line < 0 ? 0 : line,
            line < 0 ? "cannot open" : (c.err[0] ? c.err : "not an INI line (key = value)"));
    return GW_EXIT_USAGE;
  }
  snprintf(p->source, sizeof p->source, "%s [%s]", path, c.want);
  return 0;
}

const char *fig_param(const fig_params *p, const char *key)
{
  for (int k = 0; k < p->n; k++) {
    if (!strcmp(p->key[k], key)) {
      return p->val[k];
    }
  }
  return "";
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
