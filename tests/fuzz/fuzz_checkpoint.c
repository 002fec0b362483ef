/* tests/fuzz/fuzz_checkpoint.c -- the checkpoint reader (sim/checkpoint.c) against a fixed
 * small run.  The first byte chooses: odd, the rest is the file as it is (the integrity
 * check is fuzzed); even, the rest gets a valid checksum line appended, so the parser
 * behind the check is fuzzed too.  A checkpoint that loads must save and load again to
 * the same bytes.  With GW_FUZZ_WRITE_SEEDS=DIR it writes its seed inputs into DIR. */
#include <inttypes.h>

#include "fuzz.h"
#include "gw_sim.h"

static gw_sim_params params;
static gw_run run;
static gw_sim_state *state;

static uint64_t fnv(const uint8_t *b, size_t len)
{
  uint64_t h = 0xcbf29ce484222325ULL;
  for (size_t i = 0; i < len; i++) {
    h = (h ^ b[i]) * 0x100000001b3ULL;
  }
  return h;
}

static uint8_t *slurp(const char *path, size_t *len)
{
  FILE *fp = fopen(path, "rb");
  uint8_t *b = malloc(1 << 20);
  if (!fp || !b) {
    abort();
  }
  *len = fread(b, 1, 1 << 20, fp);
  fclose(fp);
  return b;
}

static void put(const char *dir, const char *name, uint8_t first, const uint8_t *b, size_t len)
{
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *fp = fopen(path, "wb");
  if (!fp || fputc(first, fp) == EOF || fwrite(b, 1, len, fp) != len || fclose(fp) != 0) {
    abort();
  }
}

/* a checkpoint of the fixed run, as both kinds of input */
static void write_seeds(const char *dir)
{
  char path[4096];
  snprintf(path, sizeof path, "%s/.ckpt", dir);
  if (gw_sim_checkpoint_save(path, &params, state, &run, 1234, 56) != GW_OK) {
    abort();
  }
  size_t len;
  uint8_t *b = slurp(path, &len);
  remove(path);
  put(dir, "raw", 1, b, len);
  size_t body = len - 26; /* "checksum " + 16 digits + newline */
  put(dir, "body", 0, b, body);
  free(b);
}

static void setup(void)
{
  gw_sim_params_default(&params);
  params.n = 4;
  params.seed = 7;
  gw_frame *f = gw_frame_alloc();
  if (!f || gw_frame_reserve(f, 4) != GW_OK) {
    abort();
  }
  f->n = 4;
  f->box.lx = f->box.ly = 4;
  const double xy[4][2] = {{0.5, 0.5}, {2, 0.5}, {0.5, 2}, {2.5, 2.5}};
  for (int i = 0; i < 4; i++) {
    f->pos[3 * i] = xy[i][0];
    f->pos[3 * i + 1] = xy[i][1];
    f->pos[3 * i + 2] = 0.5;
    f->id[i] = i + 1;
  }
  if (gw_sim_from_frame(&params, f, &state) != GW_OK) {
    fprintf(stderr, "fuzz_checkpoint: %s\n", gw_error_message());
    abort();
  }
  gw_frame_free(f);
  memset(&run, 0, sizeof run);
  gw_schedule_constant(&run.sched, 0.3, 10);
  run.every = 1;
  run.seed = params.seed;
  const char *dir = getenv("GW_FUZZ_WRITE_SEEDS");
  if (dir) {
    write_seeds(dir);
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  if (!state) {
    setup();
  }
  if (size == 0) {
    return 0;
  }
  uint8_t *b = malloc(size + 32);
  if (!b) {
    abort();
  }
  size_t len = size - 1;
  memcpy(b, data + 1, len);
  if (data[0] % 2 == 0) {
    len += (size_t)snprintf((char *)b + len, 32, "checksum %016" PRIx64 "\n", fnv(b, len));
  }
  char path[4200];
  snprintf(path, sizeof path, "%s", gw_fuzz_file(b, len, ".ckpt"));
  free(b);
  long tb, lb;
  gw_status st = gw_sim_checkpoint_load(path, &params, state, &run, &tb, &lb);
  if (st == GW_OK) {
    /* what loaded saves and loads back to the same bytes */
    char again[4300];
    snprintf(again, sizeof again, "%s.again", path);
    size_t l1, l2;
    if (gw_sim_checkpoint_save(again, &params, state, &run, tb, lb) != GW_OK ||
        gw_sim_checkpoint_load(again, &params, state, &run, &tb, &lb) != GW_OK) {
      fprintf(stderr, "reload failed: %s\n", gw_error_message());
      abort();
    }
    uint8_t *x = slurp(again, &l1);
    if (gw_sim_checkpoint_save(again, &params, state, &run, tb, lb) != GW_OK) {
      abort();
    }
    uint8_t *y = slurp(again, &l2);
    if (l1 != l2 || memcmp(x, y, l1) != 0) {
      abort();
    }
    free(x);
    free(y);
    remove(again);
  } else if (strncmp(gw_error_message(), path, strlen(path)) != 0 && st != GW_ERR_NOMEM) {
    fprintf(stderr, "message without the file name: %s\n", gw_error_message());
    abort();
  }
  return 0;
}
