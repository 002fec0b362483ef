/* cli/main.c -- the granwave program: dispatch to one subcommand per stage. */
#include <stdio.h>
#include <string.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli.h"

int gw_cmd_sim_main(int argc, char **argv);
int gw_cmd_render_main(int argc, char **argv);
int gw_cmd_figure_main(int argc, char **argv);
int gw_cmd_analyze_main(int argc, char **argv);
int gw_cmd_plot_main(int argc, char **argv);

typedef struct command {
  const char *name;
  int (*run)(int argc, char **argv);
  const char *summary;
} command;

static const command commands[] = {
    {"info", gw_cmd_info_main,
     "summarise a trajectory: format, frames, N, box, shake and A ranges"},
    {"convert", gw_cmd_convert_main,
     "convert LAMMPS dumps or extended XYZ to extended XYZ, selecting frames"},
    {"sim", gw_cmd_sim_main, "simulate: deposit a loose bed, shake it, anneal it"},
    {"analyze", gw_cmd_analyze_main,
     "measure: layer profiles, bulk density, fronts, fits, the wave model"},
    {"plot", gw_cmd_plot_main, "draw PNG figures of analysis tables"},
    {"figure", gw_cmd_figure_main,
     "reproduce a figure of the paper end to end: sim, analyze, plot, render"},
    {"render", gw_cmd_render_main,
     "draw PNG snapshots and Fig. 5-style strips headless (OSMesa or EGL)"},
};

static void usage(FILE *fp)
{
  fprintf(fp, "usage: granwave COMMAND [options]\n\n"
              "Simulate, analyse and draw vibrated beds of hard spheres.\n\ncommands:\n");
  for (size_t k = 0; k < sizeof commands / sizeof commands[0]; k++) {
    fprintf(fp, "  %-10s %s\n", commands[k].name, commands[k].summary);
  }
  fprintf(fp, "\noptions:\n  -h, --help     show this help\n  --version      print the version\n"
              "\nRun 'granwave COMMAND --help' for a command's options.\n"
              "Exit status: 0 success, 1 runtime error, 2 usage error.\n");
}

/* The commands are batch jobs whose large stages (a Voronoi slab, a frame) free tens of
 * megabytes and allocate them again: glibc would hand the top of the heap back to the
 * kernel after each and fault it in again page by page (a 10^6-sphere Voronoi run: 1.1 s
 * of system time in 420 000 faults).  A 64 MB pad keeps it for reuse; untouched pad is not
 * resident, and the measured peak grows by 1-2 %. */
static void keep_freed_memory(void)
{
#if defined(__GLIBC__)
  mallopt(M_TOP_PAD, 64 << 20);
#endif
}

int main(int argc, char **argv)
{
  keep_freed_memory();
  if (argc < 2) {
    gw_cli_say(NULL, "missing command; see 'granwave --help'");
    return GW_EXIT_USAGE;
  }
  const char *name = argv[1];
  if (!strcmp(name, "-h") || !strcmp(name, "--help") || !strcmp(name, "help")) {
    usage(stdout);
    return GW_EXIT_OK;
  }
  if (!strcmp(name, "--version")) {
    printf("granwave %s\n", gw_version());
    return GW_EXIT_OK;
  }
  for (size_t k = 0; k < sizeof commands / sizeof commands[0]; k++) {
    if (!strcmp(name, commands[k].name)) {
      return commands[k].run(argc - 1, argv + 1);
    }
  }
  char valid[256] = "";
  for (size_t k = 0, m = 0; k < sizeof commands / sizeof commands[0] && m < sizeof valid; k++) {
    m += (size_t)snprintf(valid + m, sizeof valid - m, " %s", commands[k].name);
  }
  gw_cli_say(NULL, "unknown command '%s' (valid:%s); see 'granwave --help'", name, valid);
  return GW_EXIT_USAGE;
}
