/* tests/test_xyz.c -- extended XYZ: bitwise round trips, streaming, and bad input. */
#include <math.h>

#include "gw_test.h"

static char *dir;

static int setup(void **state)
{
  (void)state;
  dir = gw_test_tmpdir();
  return 0;
}

static int teardown(void **state)
{
  (void)state;
  char cmd[4200];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  int rc = system(cmd);
  free(dir);
  return rc;
}

static const char *tmp(const char *name)
{
  static char p[4200];
  snprintf(p, sizeof p, "%s/%s", dir, name);
  return p;
}

static unsigned long long xs = 0x2545F4914F6CDD1DULL;
static double rnd(void)
{
  xs ^= xs << 13;
  xs ^= xs >> 7;
  xs ^= xs << 17;
  return (double)(xs >> 11) * 0x1.0p-53;
}

/* a frame exercising every column type, awkward doubles and metadata */
static gw_frame *make_frame(size_t n, long long shake)
{
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, n);
  f->box = (gw_box){10.0, 8.660254037844386, 40.0, {1, 1, 0}};
  double odd[] = {0.1, 1.0 / 3.0, 5e-324, 1e300, -0.0, 0.5, 9.999999999999998};
  for (size_t i = 0; i < n; i++) {
    for (int k = 0; k < 3; k++) {
      f->pos[3 * i + k] = i < 7 ? odd[(i + (size_t)k) % 7] : 10.0 * rnd();
    }
    f->id[i] = (long long)(n - i) * 7;
  }
  int q = gw_frame_add_column(f, "q6", GW_COL_REAL, 1);
  int v = gw_frame_add_column(f, "vel", GW_COL_REAL, 3);
  int c = gw_frame_add_column(f, "class", GW_COL_STR, 1);
  int s = gw_frame_add_column(f, "surface", GW_COL_BOOL, 1);
  int z = gw_frame_add_column(f, "nsup", GW_COL_INT, 1);
  for (size_t i = 0; i < n; i++) {
    f->col[q].real[i] = rnd();
    for (int k = 0; k < 3; k++) {
      f->col[v].real[3 * i + k] = rnd() - 0.5;
    }
    strcpy(gw_column_str(&f->col[c], i, 0), i % 2 ? "fcc" : "hcp");
    f->col[s].integer[i] = (long long)(i % 3 == 0);
    f->col[z].integer[i] = (long long)(i % 4) - 1;
  }
  gw_meta *m = &f->meta;
  m->set = GW_META_SHAKE | GW_META_A | GW_META_BRANCH | GW_META_RAMP | GW_META_REALIZATION |
           GW_META_SEED;
  m->shake = shake;
  m->amplitude = 0.1 + 0.2;
  strcpy(m->branch, "irreversible");
  strcpy(m->ramp, "up");
  m->realization = 3;
  m->seed = 18446744073709551615ULL;
  gw_meta_set(m, "comment", "a \"quoted\" value with spaces");
  gw_meta_set(m, "flag", "T");
  return f;
}

static void write_frames(const char *path, gw_frame **f, int nf)
{
  FILE *fp = fopen(path, "wb");
  assert_non_null(fp);
  for (int k = 0; k < nf; k++) {
    assert_int_equal(gw_xyz_write(fp, f[k]), GW_OK);
  }
  fclose(fp);
}

static void assert_frames_equal(const gw_frame *a, const gw_frame *b)
{
  assert_int_equal(a->n, b->n);
  assert_memory_equal(a->pos, b->pos, a->n * 3 * sizeof(double));
  assert_memory_equal(a->id, b->id, a->n * sizeof(long long));
  assert_true(a->box.lx == b->box.lx && a->box.ly == b->box.ly && a->box.lz == b->box.lz);
  assert_memory_equal(a->box.pbc, b->box.pbc, sizeof a->box.pbc);
  assert_int_equal(a->meta.set, b->meta.set);
  assert_int_equal(a->meta.shake, b->meta.shake);
  assert_memory_equal(&a->meta.amplitude, &b->meta.amplitude, sizeof(double));
  assert_string_equal(a->meta.branch, b->meta.branch);
  assert_true(a->meta.seed == b->meta.seed);
  assert_string_equal(gw_meta_get(&a->meta, "comment"), gw_meta_get(&b->meta, "comment"));
  /* the writer always writes species (X when the frame has none) */
  int extra = gw_frame_find_column(a, "species") < 0 && gw_frame_find_column(b, "species") >= 0;
  assert_int_equal(a->ncol + extra, b->ncol);
  for (int k = 0; k < a->ncol; k++) {
    const gw_column *x = &a->col[k], *y = &b->col[gw_frame_find_column(b, a->col[k].name)];
    assert_string_equal(x->name, y->name);
    assert_int_equal(x->type, y->type);
    size_t w = (size_t)x->width * a->n;
    if (x->type == GW_COL_REAL) {
      assert_memory_equal(x->real, y->real, w * sizeof(double));
    } else if (x->type == GW_COL_STR) {
      assert_memory_equal(x->str, y->str, w * GW_STR_MAX);
    } else {
      assert_memory_equal(x->integer, y->integer, w * sizeof(long long));
    }
  }
}

static void test_round_trip_is_bitwise(void **state)
{
  (void)state;
  gw_frame *f[3] = {make_frame(500, 0), make_frame(1, 10), make_frame(0, 20)};
  write_frames(tmp("a.xyz"), f, 3);
  gw_reader *r;
  assert_int_equal(gw_reader_open(tmp("a.xyz"), NULL, &r), GW_OK);
  assert_int_equal(gw_reader_format(r), GW_FORMAT_XYZ);
  gw_frame *g[3];
  for (int k = 0; k < 3; k++) {
    g[k] = gw_frame_alloc();
    assert_int_equal(gw_reader_next(r, g[k]), GW_OK);
    /* the writer adds program=granwave; everything else must match exactly */
    assert_string_equal(gw_meta_get(&g[k]->meta, "program"), "granwave");
    assert_frames_equal(f[k], g[k]);
  }
  assert_int_equal(gw_reader_next(r, g[0]), GW_END);
  gw_reader_close(r);
  /* and writing what was read gives the same bytes */
  gw_reader_open(tmp("a.xyz"), NULL, &r);
  for (int k = 0; k < 3; k++) {
    gw_reader_next(r, g[k]);
  }
  gw_reader_close(r);
  write_frames(tmp("b.xyz"), g, 3);
  size_t la, lb;
  char *ta = gw_test_slurp(tmp("a.xyz"), &la), *tb = gw_test_slurp(tmp("b.xyz"), &lb);
  assert_int_equal(la, lb);
  assert_memory_equal(ta, tb, la);
  free(ta);
  free(tb);
  for (int k = 0; k < 3; k++) {
    gw_frame_free(f[k]);
    gw_frame_free(g[k]);
  }
}

static void test_header_is_ase_and_ovito_style(void **state)
{
  (void)state;
  gw_frame *f = make_frame(2, 120);
  write_frames(tmp("h.xyz"), &f, 1);
  size_t len;
  char *t = gw_test_slurp(tmp("h.xyz"), &len);
  assert_non_null(
      strstr(t, "2\nLattice=\"10 0 0 0 8.660254037844386 0 0 0 40\" "
                "Properties=species:S:1:pos:R:3:id:I:1:q6:R:1:vel:R:3:class:S:1:"
                "surface:L:1:nsup:I:1 pbc=\"T T F\" shake=120 A=0.30000000000000004 "
                "branch=irreversible ramp=up realization=3 seed=18446744073709551615 "
                "comment=\"a \\\"quoted\\\" value with spaces\" flag=T program=granwave\n"));
  /* 17 significant digits for positions */
  assert_non_null(
      strstr(t, "\nX 0.10000000000000001 0.33333333333333331 4.9406564584124654e-324 14 "));
  free(t);
  gw_frame_free(f);
}

static void test_skip_reads_header_only(void **state)
{
  (void)state;
  gw_frame *f[2] = {make_frame(50, 5), make_frame(60, 6)};
  write_frames(tmp("s.xyz"), f, 2);
  gw_reader *r;
  gw_frame *g = gw_frame_alloc();
  gw_reader_open(tmp("s.xyz"), NULL, &r);
  assert_int_equal(gw_reader_skip(r, g), GW_OK);
  assert_int_equal(g->meta.shake, 5);
  assert_int_equal(g->n, 0);
  assert_int_equal(gw_reader_index(r), 1);
  assert_int_equal(gw_reader_next(r, g), GW_OK);
  assert_frames_equal(f[1], g);
  gw_reader_close(r);
  gw_frame_free(g);
  gw_frame_free(f[0]);
  gw_frame_free(f[1]);
}

static void test_foreign_files_parse(void **state)
{
  (void)state;
  /* ASE style without ids, CRLF line ends, lower-case keys, a bare flag, blank trailing lines */
  const char *text = "2\r\nlattice=\"5 0 0 0 6 0 0 0 7\" properties=species:S:1:pos:R:3 "
                     "energy=-1.5 free\r\nH 1 2 3\r\nO 4.5 5.5 6.5\r\n\r\n\n";
  gw_test_write(tmp("ase.xyz"), text, strlen(text));
  gw_reader *r;
  gw_frame *g = gw_frame_alloc();
  assert_int_equal(gw_reader_open(tmp("ase.xyz"), NULL, &r), GW_OK);
  assert_int_equal(gw_reader_next(r, g), GW_OK);
  assert_int_equal(g->n, 2);
  assert_true(g->box.lx == 5 && g->box.ly == 6 && g->box.lz == 7);
  assert_true(g->pos[3] == 4.5 && g->pos[5] == 6.5);
  assert_int_equal(g->id[1], 1);
  assert_string_equal(gw_column_str(&g->col[0], 1, 0), "O");
  assert_string_equal(gw_meta_get(&g->meta, "energy"), "-1.5");
  assert_string_equal(gw_meta_get(&g->meta, "free"), "T");
  assert_int_equal(gw_reader_next(r, g), GW_END);
  gw_reader_close(r);
  gw_frame_free(g);
}

/* a bad file: the reader must fail with status and a message naming file:line */
/* every frame of path read in full (or skipped); the first failure, GW_END if none */
static gw_status read_all(const char *path, int full)
{
  gw_reader *r = NULL;
  gw_frame *g = gw_frame_alloc();
  gw_status st = gw_reader_open(path, NULL, &r);
  while (st == GW_OK) {
    st = full ? gw_reader_next(r, g) : gw_reader_skip(r, g);
  }
  gw_reader_close(r);
  gw_frame_free(g);
  return st;
}

/* skipping frames finds every fault outside the sphere values, and says it as reading does */
static void expect_skip_agrees(const char *name, gw_status full_st)
{
  char full_msg[4400];
  snprintf(full_msg, sizeof full_msg, "%s", gw_error_message());
  gw_status st = read_all(tmp(name), 0);
  int in_values = strstr(full_msg, "bad or missing") || strstr(full_msg, "non-finite value in") ||
                  strstr(full_msg, "more columns than");
  if (st == GW_END && in_values) {
    return; /* the sphere values of a skipped frame are not read */
  }
  if (st != full_st || strcmp(gw_error_message(), full_msg) != 0) {
    fail_msg("%s: skipping says %d \"%s\", reading %d \"%s\"", name, st, gw_error_message(),
             full_st, full_msg);
  }
}

static void expect_bad(const char *name, const char *text, size_t len, gw_status want, long line,
                       const char *words)
{
  gw_test_write(tmp(name), text, len);
  gw_status st = read_all(tmp(name), 1);
  assert_int_equal(st, want);
  char where[4300];
  if (line > 0) {
    snprintf(where, sizeof where, "%s:%ld: ", tmp(name), line);
  } else {
    snprintf(where, sizeof where, "%s: ", tmp(name));
  }
  if (strncmp(gw_error_message(), where, strlen(where)) != 0 ||
      !strstr(gw_error_message(), words)) {
    fail_msg("%s: message \"%s\" lacks \"%s\" or \"%s\"", name, gw_error_message(), where, words);
  }
  expect_skip_agrees(name, st);
}

/* frames of different N and extra columns, one larger than the read buffer: skipping any
 * subset leaves the reader exactly where reading would, at the same line */
static void test_skip_any_subset_matches_reading(void **state)
{
  (void)state;
  gw_frame *f[4] = {make_frame(3000, 1), make_frame(7, 2), make_frame(1, 3), make_frame(400, 4)};
  write_frames(tmp("mix.xyz"), f, 4);
  gw_frame *g = gw_frame_alloc();
  for (int mask = 0; mask < 16; mask++) {
    gw_reader *r;
    assert_int_equal(gw_reader_open(tmp("mix.xyz"), NULL, &r), GW_OK);
    for (int k = 0; k < 4; k++) {
      int full = mask >> k & 1;
      assert_int_equal(full ? gw_reader_next(r, g) : gw_reader_skip(r, g), GW_OK);
      assert_int_equal(g->meta.shake, k + 1);
      if (full) {
        assert_frames_equal(f[k], g);
      } else {
        assert_int_equal(g->n, 0);
        assert_int_equal(g->ncol, 0);
      }
    }
    assert_int_equal(gw_reader_skip(r, g), GW_END);
    gw_reader_close(r);
  }
  /* cut off inside the last frame: the same truncation, at the same line, either way */
  size_t len;
  char *t = gw_test_slurp(tmp("mix.xyz"), &len);
  size_t cut = len - 1;
  while (t[cut - 1] != '\n') { /* drop the last line */
    cut--;
  }
  gw_test_write(tmp("cut.xyz"), t, cut);
  assert_int_equal(read_all(tmp("cut.xyz"), 1), GW_ERR_FORMAT);
  assert_non_null(
      strstr(gw_error_message(), "the count says 400 spheres, the file ends after 399"));
  expect_skip_agrees("cut.xyz", GW_ERR_FORMAT);
  /* a NUL byte deep inside a skipped frame */
  t[len / 2] = '\0';
  gw_test_write(tmp("nul.xyz"), t, len);
  assert_int_equal(read_all(tmp("nul.xyz"), 1), GW_ERR_FORMAT);
  assert_non_null(strstr(gw_error_message(), "NUL byte"));
  expect_skip_agrees("nul.xyz", GW_ERR_FORMAT);
  free(t);
  gw_frame_free(g);
  for (int k = 0; k < 4; k++) {
    gw_frame_free(f[k]);
  }
}

#define HDR "Lattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:3\n"
#define BAD(name, text, want, line, words)                                                         \
  expect_bad(name, text, sizeof(text) - 1, want, line, words)

static void test_bad_input_fails_cleanly(void **state)
{
  (void)state;
  BAD("empty.xyz", "", GW_ERR_FORMAT, 0, "empty file");
  BAD("blank.xyz", "\n\n  \n", GW_ERR_FORMAT, 0, "empty file");
  BAD("truncated.xyz", "3\n" HDR "X 1 1 1\nX 2 2 2\n", GW_ERR_FORMAT, 4, "truncated frame");
  BAD("nohdr.xyz", "3\n", GW_ERR_FORMAT, 1, "truncated frame");
  BAD("toomany.xyz", "1\n" HDR "X 1 1 1\nX 2 2 2\n", GW_ERR_FORMAT, 4, "sphere count");
  BAD("second.xyz", "1\n" HDR "X 1 1 1\n2\n" HDR "X 1 1 1\n", GW_ERR_FORMAT, 6, "truncated");
  BAD("word.xyz", "2\n" HDR "X 1 1 1\nX 2 two 2\n", GW_ERR_FORMAT, 4, "pos");
  BAD("nan.xyz", "2\n" HDR "X 1 1 1\nX 2 nan 2\n", GW_ERR_FORMAT, 4, "non-finite");
  BAD("inf.xyz", "1\n" HDR "X inf 1 1\n", GW_ERR_FORMAT, 3, "non-finite");
  BAD("short.xyz", "1\n" HDR "X 1 1\n", GW_ERR_FORMAT, 3, "missing");
  BAD("long.xyz", "1\n" HDR "X 1 1 1 1\n", GW_ERR_FORMAT, 3, "more columns");
  BAD("nolattice.xyz", "1\nProperties=species:S:1:pos:R:3\nX 1 1 1\n", GW_ERR_FORMAT, 2, "Lattice");
  BAD("tilted.xyz", "1\nLattice=\"10 0 0 1 10 0 0 0 10\" Properties=species:S:1:pos:R:3\nX 1 1 1\n",
      GW_ERR_FORMAT, 2, "orthorhombic");
  BAD("noprops.xyz", "1\nLattice=\"10 0 0 0 10 0 0 0 10\"\nX 1 1 1\n", GW_ERR_FORMAT, 2,
      "Properties");
  BAD("nopos.xyz", "1\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1\nX\n", GW_ERR_FORMAT,
      2, "pos");
  BAD("quote.xyz", "1\nLattice=\"10 0 0 0 10 0 0 0 10 Properties=species:S:1:pos:R:3\nX 1 1 1\n",
      GW_ERR_FORMAT, 2, "quote");
  BAD("badA.xyz",
      "1\n"
      "Lattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3 A=big\nX 1 1 1\n",
      GW_ERR_FORMAT, 2, "A=big");
  BAD("negative.xyz", "-1\n" HDR, GW_ERR_FORMAT, 1, "sphere count");
  /* a header claiming 10^12 spheres fails on the data, after no huge allocation */
  BAD("huge.xyz", "1000000000000\n" HDR "X 1 1 1\nX 2 2 2\n", GW_ERR_FORMAT, 4, "1000000000000");
  const char garbage[] = "\x7f"
                         "ELF\x02\x01\x01\0\0\0\x03\x00>\x00\x01\x00\x00\x00\xff\xfe";
  expect_bad("garbage.bin", garbage, sizeof garbage - 1, GW_ERR_FORMAT, 1, "NUL byte");
  /* random bytes without NULs still fail, as a bad count */
  char noise[5000];
  for (size_t i = 0; i < sizeof noise; i++) {
    noise[i] = (char)(1 + (int)(rnd() * 254));
  }
  noise[0] = 'Q';
  expect_bad("noise.bin", noise, sizeof noise, GW_ERR_FORMAT, 1, "sphere count");
  /* a missing file */
  gw_reader *r;
  assert_int_equal(gw_reader_open(tmp("missing.xyz"), NULL, &r), GW_ERR_IO);
  assert_non_null(strstr(gw_error_message(), "missing.xyz: cannot open"));
}

#define LAT "Lattice=\"10 0 0 0 10 0 0 0 10\" "

static void test_bad_values_and_repeats(void **state)
{
  (void)state;
  /* a column name of 64 characters: was "file:2: file:2: " and nothing else */
  BAD("longname.xyz",
      "1\n" LAT "Properties=pos:R:3:"
      "cccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccc:R:1\n1 1 1 1\n",
      GW_ERR_FORMAT, 2, "bad column 'cccc");
  /* integers out of range were clamped to 2^63 - 1 */
  BAD("bigid.xyz", "1\n" LAT "Properties=pos:R:3:id:I:1\n1 1 1 99999999999999999999\n",
      GW_ERR_FORMAT, 3, "bad or missing id value");
  BAD("bigint.xyz", "1\n" LAT "Properties=pos:R:3:n:I:1\n1 1 1 -99999999999999999999\n",
      GW_ERR_FORMAT, 3, "bad or missing n value");
  BAD("bigseed.xyz", "1\n" LAT "Properties=pos:R:3 seed=99999999999999999999\n1 1 1\n",
      GW_ERR_FORMAT, 2, "bad value seed=");
  /* repeated Properties entries and header keys were accepted, the last one winning */
  BAD("twopos.xyz", "1\n" LAT "Properties=pos:R:3:pos:R:3\n1 1 1 1 1 1\n", GW_ERR_FORMAT, 2,
      "Properties names pos twice");
  BAD("twoid.xyz", "1\n" LAT "Properties=pos:R:3:id:I:1:id:I:1\n1 1 1 1 1\n", GW_ERR_FORMAT, 2,
      "Properties names id twice");
  BAD("twoq.xyz", "1\n" LAT "Properties=pos:R:3:q:R:1:q:R:1\n1 1 1 1 1\n", GW_ERR_FORMAT, 2,
      "Properties names q twice");
  BAD("twolat.xyz", "1\n" LAT "Properties=pos:R:3 lattice=\"9 0 0 0 9 0 0 0 9\"\n1 1 1\n",
      GW_ERR_FORMAT, 2, "header key lattice given twice");
  BAD("twoprops.xyz", "1\n" LAT "Properties=pos:R:3 Properties=pos:R:3\n1 1 1\n", GW_ERR_FORMAT, 2,
      "header key Properties given twice");
  BAD("twopbc.xyz", "1\n" LAT "Properties=pos:R:3 pbc=\"T T F\" pbc=\"T T T\"\n1 1 1\n",
      GW_ERR_FORMAT, 2, "header key pbc given twice");
  BAD("twoA.xyz", "1\n" LAT "Properties=pos:R:3 A=0.1 A=0.2\n1 1 1\n", GW_ERR_FORMAT, 2,
      "header key A given twice");
  BAD("twoextra.xyz", "1\n" LAT "Properties=pos:R:3 note=a note=b\n1 1 1\n", GW_ERR_FORMAT, 2,
      "header key note given twice");
  /* control bytes of a quoted line are escaped, never printed raw */
  BAD("esc.xyz", "\x1b[2J\x1b]0;x\x07\r\f\n", GW_ERR_FORMAT, 1,
      "got \"\\x1b[2J\\x1b]0;x\\a\\r\\f\"");
  BAD("c1.xyz",
      "\xc2\x9b"
      "31m\xff\xc3\xa9\n",
      GW_ERR_FORMAT, 1, "got \"\\xc2\\x9b31m\\xff\xc3\xa9\"");
}

static void test_binary_without_newlines_is_bounded(void **state)
{
  (void)state;
  /* 3 MB with no newline: refused as a too-long line, not read whole into memory */
  size_t n = 3u << 20;
  char *big = malloc(n);
  memset(big, '7', n);
  expect_bad("oneline.xyz", big, n, GW_ERR_FORMAT, 1, "longer than");
  free(big);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_round_trip_is_bitwise),
      cmocka_unit_test(test_header_is_ase_and_ovito_style),
      cmocka_unit_test(test_skip_reads_header_only),
      cmocka_unit_test(test_skip_any_subset_matches_reading),
      cmocka_unit_test(test_foreign_files_parse),
      cmocka_unit_test(test_bad_input_fails_cleanly),
      cmocka_unit_test(test_bad_values_and_repeats),
      cmocka_unit_test(test_binary_without_newlines_is_bounded),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
