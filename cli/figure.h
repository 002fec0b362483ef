/* cli/figure.h -- the pieces of `granwave figure` (not a public header).
 *
 * A figure is a list of stages.  Each stage is one existing subcommand called in process
 * with a built argv (sim, analyze, plot, render), together with the files it reads and the
 * files it writes.  The runner (figure_run.c) skips a stage whose stamp file records the
 * same argv and the same size and mtime of every input, and whose outputs all exist;
 * otherwise it deletes the stamp, runs the stage and writes a new stamp on success.
 * The samples and their parameters are in cmd_figure.c and figure_params.c, the Fig. 5
 * scene files in figure_scene.c.
 */
#ifndef GW_FIGURE_H
#define GW_FIGURE_H

#include <stddef.h>

enum { FIG_MAX_ARGS = 64, FIG_MAX_FILES = 8, FIG_MAX_STAGES = 48, FIG_TEXT = 8192 };

/* One stage: a subcommand call and the files it reads and writes. */
typedef struct fig_stage {
  char name[96];                  /* shown in progress lines, "fig1-3: shake A = 0.05" */
  char stamp[512];                /* stamp file path */
  int (*run)(int argc, char **argv); /* subcommand entry point; NULL: skipped stage */
  const char *skip_reason;        /* why run is NULL (printed) */
  int argc;
  char *argv[FIG_MAX_ARGS + 1];   /* argv[0] is the subcommand name */
  int nin, nout;
  char *in[FIG_MAX_FILES];        /* files read (their size and mtime go in the stamp) */
  char *out[FIG_MAX_FILES];       /* files written (all must exist to skip) */
  char text[FIG_TEXT];            /* storage for the strings above */
  size_t used;
} fig_stage;

/* A pipeline: the stages in order and how to run them. */
typedef struct fig_plan {
  int n;
  fig_stage *st[FIG_MAX_STAGES];
  int quiet;  /* no progress lines of our own; --quiet passed to stages that take it */
  int force;  /* run every stage even when its stamp matches */
} fig_plan;

/* Start a stage in plan: name, the directory of its stamp, the entry point (NULL to skip
 * with reason) and argv[0].  Returns NULL (error set) when out of room. */
fig_stage *fig_stage_new(fig_plan *plan, const char *name, const char *dir,
                         int (*run)(int, char **), const char *reason, const char *cmd);

/* Append one argument, printf style. */
void fig_arg(fig_stage *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Append an input / output file path, printf style (not an argument). */
void fig_in(fig_stage *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void fig_out(fig_stage *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Run the plan in order; prints progress.  Returns an exit status (0, 1 or 2). */
int fig_plan_run(fig_plan *plan);

/* Free the stages. */
void fig_plan_free(fig_plan *plan);

/* mkdir -p; 0 on success (error set otherwise). */
int fig_mkdirs(const char *path);

/* 1 when the scene's input = file (relative to the scene's folder) is the file want. */
int fig_scene_points_at(const char *scene, const char *want);

/* Write scene to copy with every input = line pointing at the same file name in dir,
 * unless copy already holds that text (so its mtime, and the render stamp, stay). */
int fig_scene_rewrite(const char *scene, const char *copy, const char *dir);

/* ------------------------------------------------------------------ parameters */

/* The parameters of one sample: key = value strings, embedded defaults overridden by
 * the sample's params.ini ([full] or [small] section). */
enum { FIG_MAX_PARAMS = 24 };
typedef struct fig_params {
  const char *sample;
  int n;
  const char *key[FIG_MAX_PARAMS];
  char val[FIG_MAX_PARAMS][256];
  char source[700]; /* the file read, or "built-in defaults (no FILE)" */
} fig_params;

/* Fill p with sample's defaults (small: the --small set), then read
 * SAMPLES/SAMPLE/params.ini if it exists.  Returns 0, or an exit status after an error
 * message naming file:line (unknown key or section, a line inih cannot parse). */
int fig_params_load(fig_params *p, const char *samples, const char *sample, int small);

/* The value of key (it must be one of the sample's keys). */
const char *fig_param(const fig_params *p, const char *key);

/* Item k (0-based) of a comma list into buf; the last item repeats. */
const char *fig_list_item(const char *list, int k, char *buf, size_t size);

/* Number of items of a comma list. */
int fig_list_count(const char *list);

#endif /* GW_FIGURE_H */
