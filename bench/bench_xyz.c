/* bench/bench_xyz.c -- write and read one extended XYZ frame of N spheres.
 *
 * usage: bench_xyz [N] [REPEATS]   (defaults 1000000 and 5)
 * Prints the median and spread of spheres/s and MB/s for writing and reading, plus the
 * cost of the bare number conversion (strtod over the same text) as the floor a parser
 * bound by conversion should approach.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gw_core.h"
#include "bench_util.h"

static gw_frame *make_bed(size_t n)
{
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, n);
  f->box = (gw_box){100.0, 86.60254037844386, 0.0, {1, 1, 0}};
  unsigned long long s = 12345;
  for (size_t i = 0; i < 3 * n; i++) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    f->pos[i] = (double)(s >> 11) * 0x1.0p-53 * (i % 3 == 2 ? 130.0 : 100.0);
  }
  f->meta.set = GW_META_SHAKE | GW_META_A;
  f->meta.shake = 1000;
  f->meta.amplitude = 0.3;
  return f;
}

/* time strtod alone over the sphere lines: the conversion floor */
static double strtod_seconds(const char *path)
{
  FILE *fp = fopen(path, "rb");
  fseek(fp, 0, SEEK_END);
  long size = ftell(fp);
  rewind(fp);
  char *buf = malloc((size_t)size + 1);
  size_t got = fread(buf, 1, (size_t)size, fp);
  buf[got] = '\0';
  fclose(fp);
  double t0 = gw_clock(), sum = 0;
  char *p = strchr(strchr(buf, '\n') + 1, '\n') + 1;
  while (*p) {
    p += 2; /* species "X " */
    for (int k = 0; k < 3; k++) {
      sum += strtod(p, &p);
    }
    p = strchr(p, '\n') + 1;
  }
  double t = gw_clock() - t0;
  free(buf);
  return sum == -1 ? 0 : t;
}

int main(int argc, char **argv)
{
  size_t n = argc > 1 ? (size_t)atol(argv[1]) : 1000000;
  int reps = argc > 2 ? atoi(argv[2]) : 5;
  const char *dir = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
  char path[4096];
  snprintf(path, sizeof path, "%s/gw_bench_%d.xyz", dir, (int)getpid());
  gw_frame *f = make_bed(n), *g = gw_frame_alloc();
  double tw[64], tr[64], tc[64];
  long bytes = 0;
  reps = reps > 64 ? 64 : (reps < 1 ? 1 : reps);
  for (int r = 0; r < reps; r++) {
    double t0 = gw_clock();
    FILE *fp = fopen(path, "wb");
    if (!fp || gw_xyz_write(fp, f) != GW_OK || fclose(fp) != 0) {
      fprintf(stderr, "bench_xyz: cannot write %s\n", path);
      return 1;
    }
    tw[r] = gw_clock() - t0;
    gw_reader *rd;
    t0 = gw_clock();
    if (gw_reader_open(path, NULL, &rd) != GW_OK || gw_reader_next(rd, g) != GW_OK) {
      fprintf(stderr, "bench_xyz: %s\n", gw_error_message());
      return 1;
    }
    tr[r] = gw_clock() - t0;
    gw_reader_close(rd);
    if (g->n != n || memcmp(g->pos, f->pos, 3 * n * sizeof(double)) != 0) {
      fprintf(stderr, "bench_xyz: read back differs\n");
      return 1;
    }
    tc[r] = strtod_seconds(path);
    FILE *fp2 = fopen(path, "rb");
    fseek(fp2, 0, SEEK_END);
    bytes = ftell(fp2);
    fclose(fp2);
  }
  remove(path);
  double mw = bench_median(tw, reps), mr = bench_median(tr, reps), mc = bench_median(tc, reps);
  double mb = (double)bytes / 1e6;
  printf("extended XYZ, one frame of %zu spheres (%.1f MB), median of %d runs\n", n, mb, reps);
  printf("| step | median s | min s | max s | spheres/s | MB/s |\n|---|---|---|---|---|---|\n");
  printf("| write | %.3f | %.3f | %.3f | %.3g | %.1f |\n", mw, tw[0], tw[reps - 1], n / mw,
         mb / mw);
  printf("| read | %.3f | %.3f | %.3f | %.3g | %.1f |\n", mr, tr[0], tr[reps - 1], n / mr, mb / mr);
  printf("| strtod alone (floor) | %.3f | %.3f | %.3f | %.3g | %.1f |\n", mc, tc[0], tc[reps - 1],
         n / mc, mb / mc);
  printf("read / strtod-alone time ratio: %.2f\n", mr / mc);
  gw_frame_free(f);
  gw_frame_free(g);
  return 0;
}
