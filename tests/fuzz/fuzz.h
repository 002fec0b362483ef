/* tests/fuzz/fuzz.h -- what the fuzz targets share: the libFuzzer entry point and a
 * scratch file to hand an input to readers that take a path. */
#ifndef GW_FUZZ_H
#define GW_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Write data to this process's scratch file and return its path (abort on failure: a
 * fuzz run must not mistake a full disk for a clean input). */
static char gw_fuzz_path[4096];

static inline void gw_fuzz_cleanup(void)
{
  remove(gw_fuzz_path);
}

static inline const char *gw_fuzz_file(const uint8_t *data, size_t size, const char *suffix)
{
  char *path = gw_fuzz_path;
  if (!path[0]) {
    const char *t = getenv("TMPDIR");
    snprintf(path, sizeof gw_fuzz_path, "%s/gw_fuzz_%ld%s", t && *t ? t : "/tmp", (long)getpid(),
             suffix);
    atexit(gw_fuzz_cleanup);
  }
  FILE *fp = fopen(path, "wb");
  if (!fp || fwrite(data, 1, size, fp) != size || fclose(fp) != 0) {
    perror(path);
    abort();
  }
  return path;
}

/* The input as a NUL-terminated string (the caller frees it). */
static inline char *gw_fuzz_string(const uint8_t *data, size_t size)
{
  char *s = malloc(size + 1);
  if (!s) {
    abort();
  }
  memcpy(s, data, size);
  s[size] = '\0';
  return s;
}

#endif
