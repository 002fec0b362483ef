/* tests/fuzz/replay.c -- a main() for a fuzz target without libFuzzer: runs it once on
 * every file named (directories: every file in them), so the seed corpus and every past
 * crash are replayed by plain ctest, with any compiler. */
#include <dirent.h>
#include <sys/stat.h>

#include "fuzz.h"

static int run_file(const char *path)
{
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    perror(path);
    return 1;
  }
  size_t cap = 1 << 16, n = 0;
  uint8_t *buf = malloc(cap);
  while (buf) {
    n += fread(buf + n, 1, cap - n, fp);
    if (n < cap) {
      break;
    }
    uint8_t *b = realloc(buf, cap *= 2);
    if (!b) {
      free(buf);
    }
    buf = b;
  }
  fclose(fp);
  if (!buf) {
    fprintf(stderr, "%s: out of memory\n", path);
    return 1;
  }
  LLVMFuzzerTestOneInput(buf, n);
  free(buf);
  return 0;
}

static int cmp(const void *a, const void *b)
{
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* every regular file of dir, in name order */
static int run_dir(const char *dir, long *count)
{
  DIR *d = opendir(dir);
  if (!d) {
    perror(dir);
    return 1;
  }
  char **names = NULL;
  size_t n = 0;
  int bad = 0;
  for (struct dirent *e; (e = readdir(d));) {
    if (e->d_name[0] == '.') {
      continue;
    }
    char **g = realloc(names, (n + 1) * sizeof *names);
    if (!g || !(g[n] = malloc(strlen(dir) + strlen(e->d_name) + 2))) {
      bad = 1;
      names = g ? g : names;
      break;
    }
    names = g;
    sprintf(names[n++], "%s/%s", dir, e->d_name);
  }
  closedir(d);
  qsort(names, n, sizeof *names, cmp);
  for (size_t k = 0; k < n; k++) {
    struct stat st;
    if (!bad && stat(names[k], &st) == 0 && S_ISREG(st.st_mode)) {
      bad |= run_file(names[k]);
      ++*count;
    }
    free(names[k]);
  }
  free(names);
  return bad;
}

int main(int argc, char **argv)
{
  long count = 0;
  int bad = 0;
  for (int i = 1; i < argc; i++) {
    struct stat st;
    if (stat(argv[i], &st) != 0) {
      continue; /* a target with no past crashes has no crashes/ folder */
    }
    if (S_ISDIR(st.st_mode)) {
      bad |= run_dir(argv[i], &count);
    } else {
      bad |= run_file(argv[i]);
      count++;
    }
  }
  fprintf(stderr, "%s: replayed %ld inputs\n", argv[0], count);
  return bad || count == 0; /* no input at all: the corpus went missing */
}
