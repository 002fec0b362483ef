/* cli/figure_scene.c -- the Fig. 5 scene files of `granwave figure` (a stage's scene =
 * key): does a sample's scene point at the trajectory this run makes, and if not, a copy
 * of it that does (only its input = lines differ). */
#define _XOPEN_SOURCE 700 /* realpath */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "cli.h"
#include "figure.h"

/* what the scene's [scene] input key says */
typedef struct scene_input {
  char input[512];
} scene_input;

static int on_scene(void *user, const char *section, const char *name, const char *value)
{
  scene_input *si = user;
  if (!strcmp(section, "scene") && !strcmp(name, "input")) {
    snprintf(si->input, sizeof si->input, "%s", value);
  }
  return 1;
}

/* path with its folder resolved (the file itself need not exist yet) into out */
static int resolve(const char *path, char *out, size_t size)
{
  char dir[PATH_MAX], real[PATH_MAX];
  const char *slash = strrchr(path, '/');
  snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) : 1, slash ? path : ".");
  if (!realpath(dir[0] ? dir : "/", real)) {
    return -1;
  }
  return snprintf(out, size, "%s/%s", real, slash ? slash + 1 : path) < (int)size ? 0 : -1;
}

/* 1 when the scene's input (relative to the scene's folder) is the file want */
static int points_at(const char *scene, const char *want)
{
  scene_input si = {""};
  if (ini_parse(scene, on_scene, &si) != 0 || !si.input[0]) {
    return 0;
  }
  char path[1200], a[PATH_MAX + 8], b[PATH_MAX + 8];
  const char *slash = strrchr(scene, '/');
  snprintf(path, sizeof path, "%.*s%s%s", slash ? (int)(slash - scene) : 0, scene, slash ? "/" : "",
           si.input);
  return !resolve(path, a, sizeof a) && !resolve(want, b, sizeof b) && !strcmp(a, b);
}

/* the scene's text with every input = line pointing at absdir/<same file name>, in a
 * malloc'ed string (NULL on error) */
static char *scene_text(const char *scene, const char *absdir)
{
  FILE *in = fopen(scene, "r");
  if (!in) {
    gw_error(GW_ERR_IO, "%s: cannot open the scene", scene);
    return NULL;
  }
  char *text = NULL, line[1024];
  size_t len = 0;
  FILE *out = open_memstream(&text, &len);
  if (!out) {
    fclose(in);
    gw_error(GW_ERR_NOMEM, "out of memory for a scene");
    return NULL;
  }
  fprintf(out, "; written by granwave figure from %s: only the input paths differ\n", scene);
  while (fgets(line, sizeof line, in)) {
    const char *v = line + strspn(line, " \t"), *eq = strchr(v, '=');
    if (!strncmp(v, "input", 5) && eq && strspn(v + 5, " \t") == (size_t)(eq - v - 5)) {
      char file[512];
      snprintf(file, sizeof file, "%s", eq + 1 + strspn(eq + 1, " \t"));
      file[strcspn(file, " \t;\r\n")] = '\0';
      const char *base = strrchr(file, '/') ? strrchr(file, '/') + 1 : file;
      fprintf(out, "input = %s/%s\n", absdir, base);
    } else {
      fputs(line, out);
    }
  }
  fclose(in);
  fclose(out);
  return text;
}

/* write the rewritten scene to copy unless it already holds that text (keeps its mtime,
 * so the render stage stays up to date) */
static int rewrite(const char *scene, const char *copy, const char *dir)
{
  char absdir[PATH_MAX];
  if (!realpath(dir, absdir)) {
    gw_error(GW_ERR_IO, "%s: cannot resolve the trajectory folder", dir);
    return -1;
  }
  char *text = scene_text(scene, absdir);
  if (!text) {
    return -1;
  }
  char old[16384];
  size_t n = 0;
  FILE *fp = fopen(copy, "r");
  if (fp) {
    n = fread(old, 1, sizeof old - 1, fp);
    fclose(fp);
  }
  old[n] = '\0';
  int rc = 0;
  if (!fp || strcmp(old, text)) {
    gw_afile af;
    rc = gw_afile_open(copy, &af) == GW_OK && fputs(text, af.fp) != EOF &&
                 gw_afile_commit(&af) == GW_OK
             ? 0
             : -1;
  }
  free(text);
  return rc;
}

int fig_scene_for(const char *scene, const char *traj, const char *copydir, char *use, size_t size)
{
  char dir[PATH_MAX];
  const char *slash = strrchr(traj, '/');
  snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - traj) : 1, slash ? traj : ".");
  if (fig_mkdirs(dir) != 0) { /* so that the trajectory's folder resolves */
    return -1;
  }
  if (points_at(scene, traj)) {
    snprintf(use, size, "%s", scene);
    return 0;
  }
  const char *base = strrchr(scene, '/') ? strrchr(scene, '/') + 1 : scene;
  if (fig_mkdirs(copydir) != 0 || snprintf(use, size, "%s/%s", copydir, base) >= (int)size) {
    return -1;
  }
  return rewrite(scene, use, dir);
}
