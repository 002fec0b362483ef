/* cli/figure.h -- the pieces of `granwave figure` (not a public header).
 *
 * A figure is data: samples/NAME/stages.ini lists its stages, each one granwave command
 * (sim, analyze, plot, render, ...) with ${param} substitutions from params.ini, the
 * files it reads and the files it writes (format: samples/README.md).  figure_params.c
 * reads both files (the copies built into granwave when samples/ is not at hand),
 * cmd_figure.c turns the stage templates into stages and picks a figure's, and the one
 * runner (figure_run.c) skips a stage whose stamp file records the same argv and the
 * same size and mtime of every input, and whose outputs all exist; otherwise it deletes
 * the stamp, runs the stage and writes a new stamp on success.  figure_scene.c points the
 * Fig. 5 scene files at this run's trajectories.
 */
#ifndef GW_FIGURE_H
#define GW_FIGURE_H

#include <stddef.h>

enum { FIG_MAX_ARGS = 64, FIG_MAX_FILES = 16, FIG_MAX_STAGES = 160, FIG_TEXT = 8192 };

/* What a string added to a stage is. */
typedef enum fig_what { FIG_ARG, FIG_IN, FIG_OUT } fig_what;

/* One stage: a subcommand call and the files it reads and writes. */
typedef struct fig_stage {
  char name[96];                     /* shown in progress lines, "fig1-3: shake A = 0.05" */
  char stamp[512];                   /* stamp file path */
  int (*run)(int argc, char **argv); /* subcommand entry point; NULL: skipped stage */
  const char *skip_reason;           /* why run is NULL (printed) */
  int argc;
  char *argv[FIG_MAX_ARGS + 1]; /* argv[0] is the subcommand name */
  int nin, nout;
  char *in[FIG_MAX_FILES];  /* files read (their size and mtime go in the stamp) */
  char *out[FIG_MAX_FILES]; /* files written (all must exist to skip) */
  char text[FIG_TEXT];      /* storage for the strings above */
  size_t used;
  int sample, tmpl, item; /* the template it was made from (cmd_figure.c) */
  int mark;               /* picking: 0 new, 1 visiting, 2 picked */
} fig_stage;

/* A pipeline: the stages in order and how to run them. */
typedef struct fig_plan {
  int n;
  fig_stage *st[FIG_MAX_STAGES];
  int quiet; /* no progress lines of our own */
  int force; /* run every stage even when its stamp matches */
} fig_plan;

/* Append s (copied) to the stage's arguments, inputs or outputs; -1 when full (error set). */
int fig_stage_add(fig_stage *s, fig_what what, const char *str);

/* Name the stage and put its stamp in dir/.stamps/. */
void fig_stage_name(fig_stage *s, const char *name, const char *dir);

/* Run the plan in order; prints progress.  Returns an exit status (0, 1 or 2). */
int fig_plan_run(fig_plan *plan);

/* mkdir -p; 0 on success (error set otherwise). */
int fig_mkdirs(const char *path);

/* The scene file to render for trajectory traj: scene itself when its input = line points
 * at traj, else a copy in copydir (written when its text changed) that does.  use gets
 * the path; -1 on error (set). */
int fig_scene_for(const char *scene, const char *traj, const char *copydir, char *use, size_t size);

/* ------------------------------------------------------------------ samples */

/* The samples' files built into granwave (figure_builtin.c, made from samples/ by
 * cli/embed_samples.cmake): "fig4/stages.ini" and its text; ends with {NULL, NULL}. */
typedef struct fig_builtin {
  const char *path, *text;
} fig_builtin;
extern const fig_builtin fig_builtins[];

/* The parameters of one sample: the built-in params.ini, then the sample's own on top
 * ([full] or [small] section). */
enum { FIG_MAX_PARAMS = 48 };
typedef struct fig_params {
  int n;
  char key[FIG_MAX_PARAMS][48];
  char val[FIG_MAX_PARAMS][256];
  int set[FIG_MAX_PARAMS];  /* a value in the chosen section */
  int line[FIG_MAX_PARAMS]; /* its line in the sample's own file (0: built in only) */
  int used[FIG_MAX_PARAMS]; /* read by a stage */
  char file[700];           /* SAMPLES/NAME/params.ini */
  char source[1024];        /* the file read, or "built-in defaults (no FILE)" */
} fig_params;

/* One line of a stages file: key = value, where it was. */
typedef struct fig_line {
  int line;
  char key[12];
  char *value;
} fig_line;

/* One [section] of a stages file: the template of one stage (or one per foreach item). */
typedef struct fig_tmpl {
  char title[96];
  int line, first, n; /* header line; its lines are line[first .. first+n-1] */
} fig_tmpl;

enum { FIG_MAX_SAMPLES = 16, FIG_MAX_TMPL = 64, FIG_MAX_LINES = 512 };

/* One sample: a folder of samples/ with a stages.ini. */
typedef struct fig_sample {
  char name[64];
  char file[600]; /* the stages file, as named in messages */
  int ntmpl, nline;
  fig_tmpl tmpl[FIG_MAX_TMPL];
  fig_line line[FIG_MAX_LINES];
  fig_params params;
} fig_sample;

/* The samples: the built-in ones in their order (SAMPLES/NAME/stages.ini replacing the
 * built-in copy when it exists), and SAMPLES/name/stages.ini when name is another.
 * Returns the count, or -1 after an error message naming file:line. */
int fig_samples_load(fig_sample *all, int max, const char *samples, const char *name);

/* Read s's params (built-in copy, then SAMPLES/NAME/params.ini; [small] when small).
 * Returns 0, or an exit status after a message naming file:line (a section other than
 * [full] and [small], a bad line). */
int fig_params_load(fig_sample *s, const char *samples, int small);

/* The value of key (now marked used), or NULL when it has none. */
const char *fig_param(fig_sample *s, const char *key);

/* 0, or an exit status after "FILE:LINE: unknown key" for a key of the sample's own
 * params.ini that no stage used. */
int fig_params_unused(const fig_sample *s);

/* Free the values of the samples' lines. */
void fig_samples_free(fig_sample *all, int n);

/* Item k (0-based) of a comma list into buf; the last item repeats. */
const char *fig_list_item(const char *list, int k, char *buf, size_t size);

/* Number of items of a comma list. */
int fig_list_count(const char *list);

#endif /* GW_FIGURE_H */
