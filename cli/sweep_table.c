/* cli/sweep_table.c -- `analyze bulk|front --sweep PREFIX.csv`: a command run on every point
 * of a sweep (the table `sim sweep` writes, cli/sim_sweep.c) instead of on one trajectory.
 *
 * The command runs as it would alone on each point's trajectory, its outputs going to
 * temporary files; each CSV output is then appended to the one named on the command line
 * with the point's label as a leading column (one header, "point," first), and the JSON
 * summaries are gathered into {"command", "sweep", "points": [summary + "point", ...]}.  So
 * a point's rows are, but for that column, the bytes of the command on its file alone.  The
 * outputs are written whole or not at all.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli.h"
#include "gw_analyze.h"

/* One point of the table: its label and its trajectory (resolved against the table's folder). */
typedef struct sweep_point {
  char *label, *traj;
} sweep_point;

typedef struct sweep_table {
  sweep_point *pts;
  int n;
} sweep_table;

static void table_free(sweep_table *t)
{
  for (int k = 0; k < t->n; k++) {
    free(t->pts[k].label);
    free(t->pts[k].traj);
  }
  free(t->pts);
}

/* path, or the table's folder joined with it when it is relative */
static char *beside(const char *table, const char *path)
{
  const char *slash = strrchr(table, '/');
  size_t dir = path[0] == '/' || !slash ? 0 : (size_t)(slash - table + 1);
  char *p = malloc(dir + strlen(path) + 1);
  if (p) {
    memcpy(p, table, dir);
    strcpy(p + dir, path);
  }
  return p;
}

/* Row r of the table csv (read from path) into t: its point label and its trajectory,
 * which must be readable. */
static gw_status table_add(const char *path, const gw_table *csv, size_t r, int ip, int it,
                           sweep_table *t)
{
  const char *label = gw_table_str(csv, r, ip), *traj = gw_table_str(csv, r, it);
  long line = csv->line[r];
  if (!*label || !*traj) {
    return gw_error_at(GW_ERR_FORMAT, path, line, "a point without a label or a trajectory");
  }
  sweep_point *p = &t->pts[t->n++];
  p->label = strdup(label);
  p->traj = beside(path, traj);
  if (!p->label || !p->traj) {
    return gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
  }
  if (access(p->traj, R_OK) != 0) {
    return gw_error_at(GW_ERR_IO, path, line, "point %s: cannot read %s: %s", p->label, p->traj,
                       strerror(errno));
  }
  return GW_OK;
}

/* The table at path (analyze's CSV reader): the columns point and trajectory of every row,
 * each trajectory readable. */
static gw_status table_read(const char *path, sweep_table *t)
{
  memset(t, 0, sizeof *t);
  gw_table *csv = NULL;
  gw_status st = gw_table_read(path, &csv);
  int ip = st == GW_OK ? gw_table_col(csv, "point") : -1;
  int it = st == GW_OK ? gw_table_col(csv, "trajectory") : -1;
  if (st == GW_OK && (ip < 0 || it < 0)) {
    st = gw_error_at(GW_ERR_FORMAT, path, 1,
                     "no point and trajectory columns: not the table of a sweep (sim sweep's "
                     "PREFIX.csv)");
  }
  if (st == GW_OK && csv->nrow == 0) {
    st = gw_error_at(GW_ERR_FORMAT, path, 0, "a sweep table without points");
  }
  if (st == GW_OK && !(t->pts = calloc(csv->nrow, sizeof *t->pts))) {
    st = gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
  }
  for (size_t r = 0; st == GW_OK && r < csv->nrow; r++) {
    st = table_add(path, csv, r, ip, it, t);
  }
  gw_table_free(csv);
  return st;
}

/* ------------------------------------------------------------- outputs */

/* One output option of the command: the file it names, and this point's temporary. */
typedef struct sweep_out {
  gw_opt *opt;
  const char *path; /* as given */
  int json;
  gw_afile af; /* the final CSV */
  char tmp[4096];
  int headed; /* the header line is written */
} sweep_out;

/* A fresh temporary file name for a point's output (removed by the caller). */
static gw_status temp_name(char *buf, size_t size)
{
  int fd = gw_cli_temp_file(buf, size, "sweep");
  if (fd < 0) {
    return gw_error_at(GW_ERR_IO, buf, 0, "cannot create a temporary file: %s", strerror(errno));
  }
  close(fd);
  return GW_OK;
}

/* Append the CSV at o->tmp to the final output, the label as a leading column. */
static gw_status append_csv(sweep_out *o, const char *label)
{
  FILE *fp = fopen(o->tmp, "r");
  if (!fp) {
    return gw_error_at(GW_ERR_IO, o->tmp, 0, "cannot open: %s", strerror(errno));
  }
  char *line = NULL;
  size_t cap = 0;
  long no = 0;
  while (getline(&line, &cap, fp) >= 0) {
    if (++no == 1) { /* every point's header is the same: write it once */
      if (!o->headed) {
        fprintf(o->af.fp, "point,%s", line);
      }
      o->headed = 1;
    } else {
      fprintf(o->af.fp, "%s,%s", label, line);
    }
  }
  gw_status st = ferror(fp) ? gw_error_at(GW_ERR_IO, o->tmp, no, "error reading") : GW_OK;
  free(line);
  fclose(fp);
  return st;
}

/* Add the JSON summary at o->tmp, with the point's label, to points. */
static gw_status append_json(const sweep_out *o, const char *label, cJSON *points)
{
  FILE *fp = fopen(o->tmp, "r");
  char *text = NULL;
  size_t size = 0;
  FILE *mem = open_memstream(&text, &size);
  char buf[1 << 14];
  size_t got;
  while (fp && mem && (got = fread(buf, 1, sizeof buf, fp)) > 0) {
    fwrite(buf, 1, got, mem);
  }
  if (fp) {
    fclose(fp);
  }
  if (mem) {
    fclose(mem);
  }
  cJSON *one = text ? cJSON_Parse(text) : NULL;
  free(text);
  if (!one) {
    return gw_error_at(GW_ERR_IO, o->tmp, 0, "cannot read a point's summary");
  }
  cJSON_AddItemToArray(points, one);
  return cJSON_AddStringToObject(one, "point", label) ? GW_OK
                                                      : gw_error(GW_ERR_NOMEM, "out of memory");
}

/* Run fn on point p with its outputs in temporaries, then append them; the exit status. */
static int run_point(const gw_cmd_info *cmd, gw_opt *opts, const sweep_point *p, gw_cli_point_fn fn,
                     sweep_out *outs, int nout, cJSON *points)
{
  gw_status st = GW_OK;
  for (int k = 0; st == GW_OK && k < nout; k++) {
    st = temp_name(outs[k].tmp, sizeof outs[k].tmp);
    outs[k].opt->value = st == GW_OK ? outs[k].tmp : NULL;
  }
  gw_cli_opt(opts, "in")->value = p->traj;
  int rc = st == GW_OK ? fn(opts, 0, NULL) : gw_cli_runtime_fail(cmd);
  for (int k = 0; k < nout; k++) {
    if (rc == GW_EXIT_OK && st == GW_OK) {
      st = outs[k].json ? append_json(&outs[k], p->label, points) : append_csv(&outs[k], p->label);
    }
    if (outs[k].opt->value) {
      unlink(outs[k].tmp);
    }
  }
  if (rc == GW_EXIT_OK && st != GW_OK) {
    rc = gw_cli_runtime_fail(cmd);
  }
  return rc;
}

/* The output options given, each refused if it names the table or a trajectory. */
static int outputs_of(const gw_cmd_info *cmd, gw_opt *opts, const char *const *names,
                      const sweep_table *t, sweep_out *outs, int *nout)
{
  *nout = 0;
  for (int k = 0; names[k]; k++) {
    gw_opt *o = gw_cli_opt(opts, names[k]);
    if (!o->value) {
      continue;
    }
    char what[64], other[160];
    snprintf(what, sizeof what, "output --%s", names[k]);
    for (int q = 0; q < t->n; q++) {
      snprintf(other, sizeof other, "the trajectory of point %s", t->pts[q].label);
      if (gw_cli_check_output(cmd, what, o->value, other, t->pts[q].traj) >= 0) {
        return GW_EXIT_USAGE;
      }
    }
    sweep_out *s = memset(&outs[(*nout)++], 0, sizeof *outs);
    s->opt = o;
    s->path = o->value;
    s->json = !strcmp(names[k], "json");
  }
  return -1;
}

int gw_cli_sweep_run(const gw_cmd_info *cmd, gw_opt *opts, int npos, gw_cli_point_fn fn,
                     const char *const *outputs)
{
  const char *path = gw_cli_str(opts, "sweep");
  if (npos > 0 || gw_cli_opt(opts, "in")->value) {
    return gw_cli_usage_error(cmd, "give --sweep TABLE or an input trajectory, not both");
  }
  sweep_table t;
  if (table_read(path, &t) != GW_OK) {
    table_free(&t);
    return gw_cli_runtime_fail(cmd);
  }
  sweep_out outs[8];
  int nout = 0, rc = outputs_of(cmd, opts, outputs, &t, outs, &nout);
  cJSON *root = cJSON_CreateObject();
  cJSON_AddStringToObject(root, "command", cmd->name);
  cJSON_AddStringToObject(root, "sweep", path);
  cJSON *points = cJSON_AddArrayToObject(root, "points");
  gw_status st = points ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory");
  for (int k = 0; rc < 0 && st == GW_OK && k < nout; k++) {
    st = outs[k].json ? GW_OK : gw_afile_open(outs[k].path, &outs[k].af);
  }
  rc = rc < 0 && st != GW_OK ? gw_cli_runtime_fail(cmd) : rc;
  double t0 = gw_clock();
  gw_opt *quiet = gw_cli_opt(opts, "quiet");
  const char *was_quiet = quiet ? quiet->value : NULL;
  if (quiet) {
    quiet->value = "1"; /* the points write temporaries: one summary line for the whole sweep */
  }
  for (int k = 0; rc < 0 && k < t.n; k++) {
    rc = run_point(cmd, opts, &t.pts[k], fn, outs, nout, points);
    rc = rc == GW_EXIT_OK ? -1 : rc;
  }
  if (quiet) {
    quiet->value = was_quiet;
  }
  for (int k = 0; k < nout; k++) { /* the tables, then the summary */
    if (outs[k].af.fp && rc < 0) {
      rc = gw_afile_commit(&outs[k].af) == GW_OK ? -1 : gw_cli_runtime_fail(cmd);
    } else if (outs[k].af.fp) {
      gw_afile_abort(&outs[k].af);
    }
  }
  for (int k = 0; rc < 0 && k < nout; k++) {
    if (outs[k].json && gw_cli_write_json(outs[k].path, root) != GW_OK) {
      rc = gw_cli_runtime_fail(cmd);
    }
  }
  for (int k = 0; k < nout; k++) {
    outs[k].opt->value = outs[k].path; /* the names given, for the summary line */
  }
  if (rc < 0) {
    gw_cli_wrote_outputs(cmd, opts, outputs, t0, "%d point%s of %s", t.n, t.n == 1 ? "" : "s",
                         path);
  }
  cJSON_Delete(root);
  table_free(&t);
  return rc < 0 ? GW_EXIT_OK : rc;
}
