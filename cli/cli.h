/* cli/cli.h -- shared pieces of the granwave command line: option parsing,
 * help text and exit codes.  Each subcommand lives in cli/cmd_<name>.c and is
 * listed once in the table in cli/main.c.
 */
#ifndef GW_CLI_H
#define GW_CLI_H

#include "gw_core.h"

struct cJSON; /* from <cjson/cJSON.h>, needed only by commands that write JSON */

/* Exit statuses of every subcommand. */
enum { GW_EXIT_OK = 0, GW_EXIT_RUNTIME = 1, GW_EXIT_USAGE = 2 };

/* One long option of a subcommand; the parser fills value. */
typedef struct gw_opt {
  const char *name;    /* long name without the dashes ("amplitude") */
  char short_name;     /* single-letter alias ('o'), 0 for none */
  const char *metavar; /* argument name in help ("A"); NULL for a flag */
  const char *def;     /* default shown in help; NULL for none */
  const char *help;    /* one line */
  const char *value;   /* out: the argument, "1" for a flag given, NULL if absent */
} gw_opt;

/* What a subcommand is, for its --help. */
typedef struct gw_cmd_info {
  const char *name;    /* "convert", "sim shake", ... */
  const char *usage;   /* "[options] FILE" */
  const char *summary; /* one line */
  const char *details; /* paragraph after the options, NULL for none */
} gw_cmd_info;

/* Parse argv[1..argc-1] (argv[0] is the command name).  Options take "--name value",
 * "--name=value" or "-x value"; "--" ends options.  Positional arguments are moved to
 * pos[0..*npos-1] (pos must hold argc entries).  Returns -1 to continue, or an exit status
 * to return at once: GW_EXIT_OK after printing --help, GW_EXIT_USAGE after printing a usage
 * error (an unknown option names the valid ones). */
int gw_cli_parse(const gw_cmd_info *cmd, gw_opt *opts, int argc, char **argv, int *npos,
                 char **pos);

/* Refuse (usage error, GW_EXIT_USAGE) an output path that is the same file as other, by device
 * and inode; -1 when they differ or either is NULL or "none".  what and other_what name them
 * in the message ("output --log").  gw_cli_parse already checks the options that name files;
 * commands call this for paths they derive or read from elsewhere (a default log, a scene). */
int gw_cli_check_output(const gw_cmd_info *cmd, const char *what, const char *path,
                        const char *other_what, const char *other);

/* Refuse "-" (standard output) for a binary output when standard output is a terminal;
 * -1 to go on, else GW_EXIT_USAGE. */
int gw_cli_binary_output(const gw_cmd_info *cmd, const char *path);

/* Print a subcommand's help to fp. */
void gw_cli_help(FILE *fp, const gw_cmd_info *cmd, const gw_opt *opts);

/* The option named name (it must exist in opts). */
gw_opt *gw_cli_opt(gw_opt *opts, const char *name);

/* Value of option name, or its default, or NULL. */
const char *gw_cli_str(gw_opt *opts, const char *name);

/* True if flag name was given. */
int gw_cli_flag(gw_opt *opts, const char *name);

/* Option value (or default) as a finite double into *out; on a bad value prints a usage
 * error and returns GW_EXIT_USAGE, else -1.  Absent with no default leaves *out alone. */
int gw_cli_double(const gw_cmd_info *cmd, gw_opt *opts, const char *name, double *out);

/* As gw_cli_double for integers, with an inclusive range check. */
int gw_cli_long(const gw_cmd_info *cmd, gw_opt *opts, const char *name, long long lo, long long hi,
                long long *out);

/* ------------------------------------------------ the grammar every command shares */

/* Print "granwave CMD: message" on stderr, one line: the one prefix of every message
 * (cmd NULL: "granwave: message").  Control bytes are escaped. */
void gw_cli_say(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The summary line of a command that wrote files, unless quiet: "granwave CMD: wrote WHAT
 * in S s", WHAT from fmt ("run.xyz (201 frames) and run.csv"), S since t0 (gw_clock()). */
void gw_cli_wrote(const gw_cmd_info *cmd, int quiet, double t0, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* gw_cli_wrote for the outputs opts gives among names (NULL-terminated option names), in
 * that order, "a (DETAIL), b and c": DETAIL from fmt follows the first; quiet is --quiet. */
void gw_cli_wrote_outputs(const gw_cmd_info *cmd, gw_opt *opts, const char *const *names, double t0,
                          const char *fmt, ...) __attribute__((format(printf, 5, 6)));

/* A path as messages name it: "standard output" for "-". */
const char *gw_cli_shown(const char *path);

/* The one input of a command: --in FILE or one positional FILE ("-": standard input) into
 * *in; -1 to go on, else a usage error. */
int gw_cli_input(const gw_cmd_info *cmd, gw_opt *opts, int npos, char **pos, const char **in);

/* --threads T into *threads: 0 (the default) means all cores; -1 to go on, else a usage
 * error.  Every command with --threads lists it as GW_CLI_THREADS_OPT("what runs"). */
int gw_cli_threads(const gw_cmd_info *cmd, gw_opt *opts, long long *threads);
#define GW_CLI_THREADS_OPT(what)                                                                   \
  {                                                                                                \
    "threads", 0, "T", "0", what " on T threads (0: all cores)", NULL                              \
  }

/* Print "granwave CMD: message (see 'granwave CMD --help')", one line; returns GW_EXIT_USAGE. */
int gw_cli_usage_error(const gw_cmd_info *cmd, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Print the current core error as "granwave CMD: message"; returns GW_EXIT_RUNTIME,
 * or GW_EXIT_USAGE when status is GW_ERR_ARG. */
int gw_cli_fail(const gw_cmd_info *cmd, gw_status status);

/* Add the frame-selection options (--frames, --shake, --amplitude, --branch, --ramp, --tol)
 * are listed in GW_CLI_SELECT_OPTS; fill s from them (usage error on bad text). */
/* clang-format off */
#define GW_CLI_SELECT_OPTS                                                                   \
  {"frames", 0, "I:J[:K]", NULL, "frame index range (0-based, J exclusive)", NULL},         \
  {"shake", 0, "LIST", NULL, "frames with these shake numbers (comma list)", NULL},         \
  {"amplitude", 0, "LIST", NULL, "frames nearest these amplitudes A (comma list)", NULL},   \
  {"branch", 0, "NAME", NULL, "with --amplitude: irreversible or reversible", NULL},        \
  {"ramp", 0, "DIR", NULL, "with --amplitude: up or down", NULL},                           \
  {"tol", 0, "DA", "1e-6", "with --amplitude: largest accepted |A - A_frame|", NULL}
/* clang-format on */

/* Fill a selection from the GW_CLI_SELECT_OPTS options; returns -1 or GW_EXIT_USAGE. */
int gw_cli_select(const gw_cmd_info *cmd, gw_opt *opts, gw_select *s);

/* The read options (--format, --diameter) listed in GW_CLI_READ_OPTS. */
/* clang-format off */
#define GW_CLI_READ_OPTS                                                                     \
  {"format", 0, "FMT", "auto", "input format: auto, xyz or lammps", NULL},                  \
  {"diameter", 0, "D", NULL, "LAMMPS input: sphere diameter in file units", NULL}
/* clang-format on */

/* Fill read options from GW_CLI_READ_OPTS; returns -1 or GW_EXIT_USAGE. */
int gw_cli_read_opts(const gw_cmd_info *cmd, gw_opt *opts, gw_read_opts *ro);

/* ------------------------------------------------ streaming over selected frames */

/* Where frames come from: an input file, read options and the selected frame indices. */
typedef struct gw_cli_source {
  const char *in;
  gw_read_opts ro;
  long *idx; /* selected frame indices, NULL for all */
  long nidx;
  int quiet;
} gw_cli_source;

/* Called for every selected frame with its index in the file. */
typedef gw_status (*gw_cli_visit)(const gw_frame *f, long index, void *ctx);

/* Fill src from --in/FILE, the read options and the selection options; -1 to continue,
 * else an exit status (a usage error, or 1 when the selection matches nothing). */
int gw_cli_source_open(const gw_cmd_info *cmd, gw_opt *opts, int npos, char **pos,
                       gw_cli_source *src);

/* Copy standard input to a temporary file (removed at exit) and point *path at it: for
 * commands that must read their input more than once. */
gw_status gw_cli_spool_stdin(const char **path);

/* A new empty temporary file TMPDIR (else /tmp)/granwave-STEM.XXXXXX, its name in buf; the
 * open descriptor (mkstemp's), or -1 with errno set. */
int gw_cli_temp_file(char *buf, size_t size, const char *stem);

/* Read every selected frame of src and hand it to fn; errors are prefixed with the frame. */
gw_status gw_cli_stream(const gw_cli_source *src, const char *label, gw_cli_visit fn, void *ctx,
                        long *nframes);

/* The current error prefixed "IN: frame INDEX: " (the frame it came from). */
gw_status gw_cli_frame_error(gw_status st, const char *in, long index);

/* ------------------------------------ selected frames in parallel (cli/frames.c, docs/MPI.md) */

enum { GW_CLI_FRAMES_OUT = 4 }; /* outputs a frame stream writes at most */

/* Where one frame's work writes: its rows of output k into out[k] (NULL where the command
 * has no such output) and what commit adds up into aux, all in memory. */
typedef struct gw_cli_work {
  FILE *out[GW_CLI_FRAMES_OUT];
  FILE *aux;
  void *scratch; /* this thread's, from scratch_new (NULL without) */
  int threads;   /* threads the frame's own work may take: 1 when frames run at once, else
                    the command's --threads (one frame selected in all) */
} gw_cli_work;

/* A command's work on every selected frame, split so frames can run at once: compute on
 * any thread (it must not touch what other frames share but read), commit on rank 0's
 * main thread in frame order with the aux bytes compute wrote.  Errors of both are
 * prefixed with the frame. */
typedef struct gw_cli_frames {
  const char *label;            /* the progress line */
  int nout;                     /* outputs */
  FILE *out[GW_CLI_FRAMES_OUT]; /* the files the rows go to, NULL for none */
  int threads;                  /* --threads: 0 the node's cores (shared by its ranks) */
  void *ctx;                    /* the command's */
  gw_status (*compute)(void *ctx, const gw_frame *f, long index, const gw_cli_work *w);
  gw_status (*commit)(void *ctx, long index, const char *aux, size_t n); /* NULL: none */
  gw_status (*scratch_new)(void *ctx, void **scratch); /* per thread; NULL: none */
  void (*scratch_free)(void *scratch);
} gw_cli_frames;

/* Run job over the selected frames of src: over its threads and, under MPI, over the
 * ranks (selected frame k on rank k mod P); the outputs get the bytes of one thread in
 * frame order.  ready: how the command's preparations went, agreed by every rank first
 * (a failure stops all before any work).  Collective under MPI; ranks above 0 end the
 * process when their frames are sent (rank 0 writes every output and summary). */
gw_status gw_cli_frames_run(const gw_cli_source *src, const gw_cli_frames *job, gw_status ready,
                            long *nframes);

/* The exit status rc of a command that ran gw_cli_frames_run: under MPI, a run that stopped
 * part way (reported by rank 0) ends the job, as other ranks are still at work. */
int gw_cli_frames_finish(int rc);

/* Collective under MPI: GW_OK when st is on every rank, else the error of the lowest rank
 * that failed, its message (prefixed "rank K: ") carried to rank 0. */
gw_status gw_cli_agree(gw_status st);

/* The aux bytes of a frame as the struct compute wrote (size bytes into dst); an error
 * naming what if they are not that size. */
gw_status gw_cli_aux_take(const char *aux, size_t n, void *dst, size_t size, const char *what);

/* A frame's JSON object (NULL: none) as aux bytes, and back into array at commit: cJSON
 * prints every number so that it reads back to the same double. */
gw_status gw_cli_json_to_aux(FILE *aux, const struct cJSON *o);
gw_status gw_cli_json_from_aux(struct cJSON *array, const char *aux, size_t n);

/* An output path as this rank writes it: itself on rank 0, /dev/null elsewhere. */
const char *gw_cli_out_path(const char *path);

/* Print the current error as "granwave CMD: message" and return GW_EXIT_RUNTIME. */
int gw_cli_runtime_fail(const gw_cmd_info *cmd);

/* Time of a frame: its shake, or its index when the file records none. */
long long gw_cli_frame_time(const gw_frame *f, long index);

/* Realization of a frame (0 when not recorded). */
long long gw_cli_frame_realization(const gw_frame *f);

/* Option name as a positive number into *x; -1 to continue or GW_EXIT_USAGE. */
int gw_cli_positive(const gw_cmd_info *cmd, gw_opt *opts, const char *name, double *x);

/* Write a cJSON document atomically to path. */
gw_status gw_cli_write_json(const char *path, struct cJSON *root);

/* Add a number to a JSON object, null when it is not finite (JSON has no NaN). */
void gw_cli_json_num(struct cJSON *o, const char *key, double x);

/* A JSON summary object with command, input, version and frame count. */
struct cJSON *gw_cli_summary_begin(const char *command, const gw_cli_source *src, long nframes);

/* Write summary o to the --json option's path if given, and free it. */
gw_status gw_cli_summary_finish(gw_opt *opts, struct cJSON *o);

/* A command's work on one input once its options are parsed (analyze bulk, front): the exit
 * status. */
typedef int (*gw_cli_point_fn)(gw_opt *opts, int npos, char **pos);

/* --sweep TABLE (sweep_table.c): fn on the trajectory of every point of a sweep's table (sim
 * sweep's PREFIX.csv) in turn, each output option of outputs (NULL-terminated; "json" a JSON
 * summary, the others CSV tables) written once: a table's rows with the point's label as a
 * leading column, the summaries as {"command", "sweep", "points": [...]}.  The exit status. */
int gw_cli_sweep_run(const gw_cmd_info *cmd, gw_opt *opts, int npos, gw_cli_point_fn fn,
                     const char *const *outputs);

/* clang-format off */
#define GW_CLI_SWEEP_OPT                                                                    \
  {"sweep", 0, "TABLE", NULL, "a sweep's table (PREFIX.csv): every point's trajectory instead of --in", NULL}
/* clang-format on */

/* The options of every streaming subcommand: input, output, reading, selection, quiet. */
/* clang-format off */
#define GW_CLI_STREAM_OPTS                                                                  \
  {"in", 'i', "FILE", NULL, "input trajectory, '-' for stdin (or give it as an argument)", NULL},          \
  {"out", 'o', "FILE", NULL, "output CSV table ('-' for stdout)", NULL}, GW_CLI_READ_OPTS,  \
  GW_CLI_SELECT_OPTS, {"quiet", 'q', NULL, NULL, "no progress or summary line", NULL}
/* clang-format on */

/* Subcommands (argv[0] is the subcommand name). */
int gw_cmd_info_main(int argc, char **argv);
int gw_cmd_convert_main(int argc, char **argv);
int gw_cmd_analyze_voronoi_main(int argc, char **argv);
int gw_cmd_analyze_order_main(int argc, char **argv);

#endif /* GW_CLI_H */
