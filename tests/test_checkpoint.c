/* tests/test_checkpoint.c -- a checkpoint that was cut short or edited is reported as
 * corrupt (exit 1 in the CLI), not as the checkpoint of another run (exit 2). */
#include <unistd.h>

#include "gw_sim.h"
#include "gw_test.h"

static gw_sim_params params;
static gw_run run;
static gw_sim_state *state;
static char *dir;

static int setup(void **st)
{
  (void)st;
  dir = gw_test_tmpdir();
  gw_sim_params_default(&params);
  params.n = 3;
  params.seed = 5;
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_frame_reserve(f, 3), GW_OK);
  f->n = 3;
  f->box.lx = f->box.ly = 4;
  for (int i = 0; i < 3; i++) {
    f->pos[3 * i] = 0.5 + 1.25 * i;
    f->pos[3 * i + 1] = 0.5 + i;
    f->pos[3 * i + 2] = 0.5;
    f->id[i] = 10 + i;
  }
  assert_int_equal(gw_sim_from_frame(&params, f, &state), GW_OK);
  gw_frame_free(f);
  memset(&run, 0, sizeof run);
  gw_schedule_constant(&run.sched, 0.3, 10);
  run.every = 1;
  run.seed = params.seed;
  return 0;
}

static int teardown(void **st)
{
  (void)st;
  gw_sim_state_free(state);
  rmdir(dir);
  free(dir);
  return 0;
}

static const char *path_of(const char *name)
{
  static char p[4200];
  snprintf(p, sizeof p, "%s/%s", dir, name);
  return p;
}

/* write text as checkpoint name and load it; the status and message must be as expected */
static void expect_load(const char *name, const char *text, size_t len, gw_status want,
                        const char *words)
{
  const char *path = path_of(name);
  gw_test_write(path, text, len);
  long tb = -1, lb = -1;
  gw_status st = gw_sim_checkpoint_load(path, &params, state, &run, &tb, &lb);
  char where[4300];
  snprintf(where, sizeof where, "%s:", path);
  if (st != want || (want != GW_OK && (strncmp(gw_error_message(), where, strlen(where)) != 0 ||
                                       !strstr(gw_error_message(), words)))) {
    fail_msg("%s: status %d, message \"%s\"; expected %d and \"%s\"", name, st, gw_error_message(),
             want, words);
  }
  remove(path);
}

static char *saved(size_t *len)
{
  const char *path = path_of("good");
  assert_int_equal(gw_sim_checkpoint_save(path, &params, state, &run, 100, 20), GW_OK);
  char *text = gw_test_slurp(path, len);
  remove(path);
  return text;
}

static void test_round_trip(void **st)
{
  (void)st;
  size_t len;
  char *text = saved(&len);
  expect_load("same", text, len, GW_OK, "");
  assert_int_equal(state->id[2], 12);
  free(text);
}

static void test_truncated_or_edited_is_corrupt(void **st)
{
  (void)st;
  size_t len;
  char *text = saved(&len);
  const char *corrupt = "corrupt or truncated checkpoint file";
  /* cut anywhere: in the spheres, inside the checksum line, after the first line */
  expect_load("cut-spheres", text, len / 2, GW_ERR_FORMAT, corrupt);
  expect_load("cut-checksum", text, len - 5, GW_ERR_FORMAT, corrupt);
  expect_load("cut-newline", text, len - 1, GW_ERR_FORMAT, corrupt);
  expect_load("cut-magic", text, 10, GW_ERR_FORMAT, corrupt);
  expect_load("empty", text, 0, GW_ERR_FORMAT, corrupt);
  /* one sphere's position edited, one fingerprint digit edited: both are corruption */
  char *edit = malloc(len);
  memcpy(edit, text, len);
  char *end = strstr(edit, "\nend\n");
  assert_non_null(end);
  end[-1] = end[-1] == '1' ? '0' : '1'; /* the last support of the last sphere */
  expect_load("edited", edit, len, GW_ERR_FORMAT, "checksum does not match");
  memcpy(edit, text, len);
  char *fp = strstr(edit, "fingerprint ") + 12;
  *fp = *fp == 'a' ? 'b' : 'a';
  expect_load("edited-fp", edit, len, GW_ERR_FORMAT, corrupt);
  /* a NUL byte */
  memcpy(edit, text, len);
  edit[len / 3] = '\0';
  expect_load("nul", edit, len, GW_ERR_FORMAT, corrupt);
  free(edit);
  free(text);
}

static void test_other_run_is_a_mismatch(void **st)
{
  (void)st;
  size_t len;
  char *text = saved(&len);
  const char *path = path_of("other");
  gw_test_write(path, text, len);
  gw_run other = run;
  other.every = 2;
  long tb, lb;
  assert_int_equal(gw_sim_checkpoint_load(path, &params, state, &other, &tb, &lb), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), "does not match this run"));
  remove(path);
  free(text);
  /* the format before checksums, and no checkpoint at all */
  const char old[] = "granwave-checkpoint 2\nfingerprint 0\n";
  expect_load("old", old, sizeof old - 1, GW_ERR_FORMAT, "another granwave version");
  const char junk[] = "hello\n";
  expect_load("junk", junk, sizeof junk - 1, GW_ERR_FORMAT, "not a granwave checkpoint");
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_round_trip),
      cmocka_unit_test(test_truncated_or_edited_is_corrupt),
      cmocka_unit_test(test_other_run_is_a_mismatch),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
