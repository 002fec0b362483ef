/* tests/fuzz/fuzz_scene.c -- the INI scene parser (cli/scene.c, scene_keys.c): the file
 * is read and applied; no trajectory is opened and nothing is rendered. */
#include "fuzz.h"
#include "scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  const char *path = gw_fuzz_file(data, size, ".ini");
  gw_scene s;
  gw_status st = gw_scene_load(path, &s);
  if (st == GW_OK) {
    if (s.strip.npanel < 0 || s.strip.npanel > GW_STRIP_MAX_PANELS) {
      abort();
    }
    gw_scene_free(&s);
  } else if (strncmp(gw_error_message(), path, strlen(path)) != 0 && st != GW_ERR_NOMEM) {
    fprintf(stderr, "message without the file name: %s\n", gw_error_message());
    abort();
  }
  return 0;
}
