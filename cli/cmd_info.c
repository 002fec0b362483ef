/* cli/cmd_info.c -- granwave info: what a trajectory holds, read in full (so it validates). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cli.h"

static const gw_cmd_info cmd = {
    "info", "[options] FILE",
    "Read a trajectory (extended XYZ or LAMMPS dump) frame by frame and summarise it:\n"
    "format, frame count, sphere counts, box, shake and amplitude ranges, branches.",
    "Every frame is parsed, so a clean exit also means the file is well formed."};

/* What info accumulates over frames. */
typedef struct summary {
  long frames;
  size_t nmin, nmax;
  gw_box box;
  int box_varies;
  double zmin, zmax;
  long long shake_lo, shake_hi;
  long with_shake;
  double a_lo, a_hi;
  long with_a;
  char branches[128];
  char columns[512];
} summary;

static void add_word(char *list, size_t size, const char *w)
{
  char pad[GW_KEY_MAX + 2];
  snprintf(pad, sizeof pad, " %s ", w);
  char have[256];
  snprintf(have, sizeof have, " %s ", list);
  if (w[0] && !strstr(have, pad) && strlen(list) + strlen(w) + 2 < size) {
    strcat(list, list[0] ? " " : "");
    strcat(list, w);
  }
}

static void account(summary *s, const gw_frame *f)
{
  if (s->frames == 0) {
    s->nmin = s->nmax = f->n;
    s->box = f->box;
    s->zmin = INFINITY;
    s->zmax = -INFINITY;
    for (int k = 0; k < f->ncol; k++) {
      add_word(s->columns, sizeof s->columns, f->col[k].name);
    }
  }
  s->frames++;
  s->nmin = f->n < s->nmin ? f->n : s->nmin;
  s->nmax = f->n > s->nmax ? f->n : s->nmax;
  s->box_varies |= f->box.lx != s->box.lx || f->box.ly != s->box.ly;
  for (size_t i = 0; i < f->n; i++) {
    s->zmin = fmin(s->zmin, f->pos[3 * i + 2]);
    s->zmax = fmax(s->zmax, f->pos[3 * i + 2]);
  }
  const gw_meta *m = &f->meta;
  if (m->set & GW_META_SHAKE) {
    s->shake_lo = s->with_shake && s->shake_lo < m->shake ? s->shake_lo : m->shake;
    s->shake_hi = s->with_shake && s->shake_hi > m->shake ? s->shake_hi : m->shake;
    s->with_shake++;
  }
  if (m->set & GW_META_A) {
    s->a_lo = s->with_a ? fmin(s->a_lo, m->amplitude) : m->amplitude;
    s->a_hi = s->with_a ? fmax(s->a_hi, m->amplitude) : m->amplitude;
    s->with_a++;
  }
  if (m->set & GW_META_BRANCH) {
    add_word(s->branches, sizeof s->branches, m->branch);
  }
}

static void print_text(const summary *s, const char *path, gw_format fmt)
{
  char shown[1024]; /* a name with control bytes must not drive the terminal */
  gw_error_escape(shown, sizeof shown, path);
  printf("file:      %s\nformat:    %s\nframes:    %ld\n", shown, gw_format_name(fmt), s->frames);
  if (s->nmin == s->nmax) {
    printf("spheres:   %zu\n", s->nmin);
  } else {
    printf("spheres:   %zu to %zu (varies)\n", s->nmin, s->nmax);
  }
  printf("box:       %.10g x %.10g (pbc %c%c%c)%s\n", s->box.lx, s->box.ly,
         s->box.pbc[0] ? 'T' : 'F', s->box.pbc[1] ? 'T' : 'F', s->box.pbc[2] ? 'T' : 'F',
         s->box_varies ? ", varies between frames" : "");
  if (s->zmin <= s->zmax) {
    printf("z range:   %.10g to %.10g\n", s->zmin, s->zmax);
  }
  if (s->with_shake) {
    printf("shakes:    %lld to %lld (%ld frames)\n", s->shake_lo, s->shake_hi, s->with_shake);
  }
  if (s->with_a) {
    printf("amplitude: %.10g to %.10g (%ld frames)\n", s->a_lo, s->a_hi, s->with_a);
  }
  if (s->branches[0]) {
    printf("branches:  %s\n", s->branches);
  }
  if (s->columns[0]) {
    printf("columns:   %s\n", s->columns);
  }
}

static int print_json(const summary *s, const char *path, gw_format fmt)
{
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "file", path);
  cJSON_AddStringToObject(o, "format", gw_format_name(fmt));
  cJSON_AddNumberToObject(o, "frames", (double)s->frames);
  cJSON_AddNumberToObject(o, "n_min", (double)s->nmin);
  cJSON_AddNumberToObject(o, "n_max", (double)s->nmax);
  cJSON *box = cJSON_AddObjectToObject(o, "box");
  cJSON_AddNumberToObject(box, "lx", s->box.lx);
  cJSON_AddNumberToObject(box, "ly", s->box.ly);
  cJSON_AddBoolToObject(box, "varies", s->box_varies);
  if (s->zmin <= s->zmax) {
    cJSON_AddNumberToObject(o, "z_min", s->zmin);
    cJSON_AddNumberToObject(o, "z_max", s->zmax);
  }
  if (s->with_shake) {
    cJSON_AddNumberToObject(o, "shake_min", (double)s->shake_lo);
    cJSON_AddNumberToObject(o, "shake_max", (double)s->shake_hi);
  }
  if (s->with_a) {
    cJSON_AddNumberToObject(o, "A_min", s->a_lo);
    cJSON_AddNumberToObject(o, "A_max", s->a_hi);
  }
  cJSON_AddStringToObject(o, "branches", s->branches);
  cJSON_AddStringToObject(o, "columns", s->columns);
  char *text = cJSON_Print(o);
  int ok = text != NULL;
  if (ok) {
    puts(text);
  }
  free(text);
  cJSON_Delete(o);
  return ok ? GW_EXIT_OK : GW_EXIT_RUNTIME;
}

int gw_cmd_info_main(int argc, char **argv)
{
  gw_opt opts[] = {{"in", 'i', "FILE", NULL,
                    "input trajectory, '-' for stdin (or give it as an argument)", NULL},
                   GW_CLI_READ_OPTS,
                   {"json", 0, NULL, NULL, "print the summary as JSON", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&cmd, opts, argc, argv, &npos, pos);
  gw_read_opts ro;
  const char *in = NULL;
  if (rc >= 0 || (rc = gw_cli_read_opts(&cmd, opts, &ro)) >= 0 ||
      (rc = gw_cli_input(&cmd, opts, npos, pos, &in)) >= 0) {
    return rc;
  }
  gw_reader *r;
  gw_status st = gw_reader_open(in, &ro, &r);
  if (st != GW_OK) {
    return gw_cli_fail(&cmd, st);
  }
  gw_frame *f = gw_frame_alloc();
  summary s;
  memset(&s, 0, sizeof s);
  while (f && (st = gw_reader_next(r, f)) == GW_OK) {
    account(&s, f);
  }
  gw_format fmt = gw_reader_format(r);
  gw_reader_close(r);
  gw_frame_free(f);
  if (st != GW_END) {
    return gw_cli_fail(&cmd, f ? st : GW_ERR_NOMEM);
  }
  if (gw_cli_flag(opts, "json")) {
    return print_json(&s, in, fmt);
  }
  print_text(&s, in, fmt);
  return GW_EXIT_OK;
}
