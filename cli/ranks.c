/* cli/ranks.c -- the MPI calls granwave makes, and the only file that includes mpi.h.
 *
 * MPI is joined only when a launcher says so through its environment: MPI_Init on a
 * singleton would start Open MPI's runtime for nothing (and fails in some containers), and
 * a plain `granwave` must behave as it always has.  Gathering streams goes in chunks so a
 * rank never holds more than one chunk of another's output in memory.
 *
 * Open MPI is not linked but loaded by gw_ranks_init, and only under a launcher: every
 * other run of granwave neither maps libmpi, hwloc, PMIx and libevent nor pays for their
 * start.  mpi.h gives types and constants; the functions go through the table mpi, and
 * the predefined handles (MPI_COMM_WORLD, MPI_BYTE...), which Open MPI defines as
 * addresses of its globals, are those globals' addresses looked up in the library.
 */
#include <dlfcn.h>
#include <fcntl.h>
#include <mpi.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "ranks.h"

enum { TAG_DATA = 1, TAG_END = 2, TAG_FAILED = 3, TAG_SIZE = 4, TAG_PART = 5, CHUNK = 1 << 20 };
enum { PART = 1 << 30 }; /* a message's bytes go in pieces an int can count */

static int joined, left, rank, size = 1, local_size = 1;
static int saved_stderr = -1; /* ranks above 0: the real standard error while quiet */

/* Did an MPI launcher start this process?  Open MPI, PMIx (srun --mpi=pmix), PMI-1/2
 * (MPICH's hydra, srun --mpi=pmi2) and MVAPICH each leave a variable. */
static int launched_by_mpi(void)
{
  const char *force = getenv("GW_MPI");
  if (force && *force) {
    return strcmp(force, "0") != 0;
  }
  static const char *vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE",
                               "MV2_COMM_WORLD_SIZE"};
  for (size_t k = 0; k < sizeof vars / sizeof *vars; k++) {
    if (getenv(vars[k])) {
      return 1;
    }
  }
  return 0;
}

#ifndef OPEN_MPI
#error "cli/ranks.c loads Open MPI at run time: its mpi.h is needed"
#endif
#ifndef GW_MPI_SONAME
#define GW_MPI_SONAME "libmpi.so.40" /* Debian's Open MPI 4 */
#endif

/* X(function) for every MPI function called, through mpi */
#define GW_MPI_FUNCS(X)                                                                            \
  X(MPI_Init_thread)                                                                               \
  X(MPI_Comm_rank)                                                                                 \
  X(MPI_Comm_size)                                                                                 \
  X(MPI_Comm_split_type)                                                                           \
  X(MPI_Comm_free)                                                                                 \
  X(MPI_Finalize)                                                                                  \
  X(MPI_Allreduce)                                                                                 \
  X(MPI_Bcast)                                                                                     \
  X(MPI_Barrier)                                                                                   \
  X(MPI_Abort)                                                                                     \
  X(MPI_Send)                                                                                      \
  X(MPI_Ssend)                                                                                     \
  X(MPI_Probe)                                                                                     \
  X(MPI_Get_count)                                                                                 \
  X(MPI_Recv)
/* X(global) for every predefined handle used (a missing one fails to compile) */
#define GW_MPI_HANDLES(X)                                                                          \
  X(ompi_mpi_comm_world)                                                                           \
  X(ompi_mpi_info_null)                                                                            \
  X(ompi_mpi_byte)                                                                                 \
  X(ompi_mpi_int)                                                                                  \
  X(ompi_mpi_uint64_t)                                                                             \
  X(ompi_mpi_op_min)

#define GW_MPI_FN(f) __typeof__(f) *f;
#define GW_MPI_HANDLE(h) void *h;
static struct {
  GW_MPI_FUNCS(GW_MPI_FN)
  GW_MPI_HANDLES(GW_MPI_HANDLE)
} mpi;
#undef GW_MPI_FN
#undef GW_MPI_HANDLE

/* mpi.h's handle macros expand through this at each use: the global's address, as loaded */
#undef OMPI_PREDEFINED_GLOBAL
#define OMPI_PREDEFINED_GLOBAL(type, global) ((type)mpi.global)

/* libmpi into the table; global scope, for the components Open MPI itself loads */
static int load_mpi(void)
{
  void *h = dlopen(GW_MPI_SONAME, RTLD_NOW | RTLD_GLOBAL);
  const char *missing = NULL;
#define GW_MPI_SYM(f)                                                                              \
  if (h && !missing && !(*(void **)&mpi.f = dlsym(h, #f))) {                                       \
    missing = #f;                                                                                  \
  }
  GW_MPI_FUNCS(GW_MPI_SYM)
  GW_MPI_HANDLES(GW_MPI_SYM)
#undef GW_MPI_SYM
  if (!h || missing) {
    gw_cli_say(NULL, "cannot load %s: %s%s", GW_MPI_SONAME, h ? "it has no " : "",
               h ? missing : dlerror());
    return 0;
  }
  return 1;
}

void gw_ranks_init(int *argc, char ***argv)
{
  if (joined || left || !launched_by_mpi()) { /* MPI cannot be joined twice (figure's stages) */
    return;
  }
  if (!load_mpi()) {
    exit(1); /* started as a rank: running alone instead would give wrong results */
  }
  int provided;
  mpi.MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  joined = 1;
  mpi.MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  mpi.MPI_Comm_size(MPI_COMM_WORLD, &size);
  MPI_Comm node;
  mpi.MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  mpi.MPI_Comm_size(node, &local_size);
  mpi.MPI_Comm_free(&node);
  if (rank > 0) {
    int null = open("/dev/null", O_WRONLY);
    saved_stderr = null >= 0 ? dup(STDERR_FILENO) : -1;
    if (saved_stderr >= 0) {
      fflush(stderr);
      dup2(null, STDERR_FILENO);
    }
    if (null >= 0) {
      close(null);
    }
  }
}

void gw_ranks_speak(void)
{
  if (saved_stderr >= 0) {
    fflush(stderr);
    dup2(saved_stderr, STDERR_FILENO);
    close(saved_stderr);
    saved_stderr = -1;
  }
}

void gw_ranks_end(void)
{
  gw_ranks_speak();
  if (joined) {
    mpi.MPI_Finalize();
    joined = 0;
    left = 1;
    rank = 0; /* from here on a process of its own */
    size = local_size = 1;
  }
}

int gw_ranks_rank(void)
{
  return rank;
}

int gw_ranks_size(void)
{
  return size;
}

int gw_ranks_local_size(void)
{
  return local_size;
}

int gw_ranks_agree(int code, int *who)
{
  if (!joined) {
    *who = code ? 0 : -1;
    return code;
  }
  int mine = code ? rank : size, first;
  mpi.MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == size) {
    *who = -1;
    return 0;
  }
  mpi.MPI_Bcast(&code, 1, MPI_INT, first, MPI_COMM_WORLD);
  *who = first;
  return code;
}

void gw_ranks_barrier(void)
{
  if (joined) {
    mpi.MPI_Barrier(MPI_COMM_WORLD);
  }
}

void gw_ranks_abort(int code)
{
  fflush(NULL);
  if (joined) {
    mpi.MPI_Abort(MPI_COMM_WORLD, code ? code : 1);
  }
  exit(code ? code : 1);
}

/* Rank > 0: send mine to rank 0 in chunks, then an end mark (TAG_FAILED if reading failed). */
static gw_status send_stream(FILE *mine, char *buf)
{
  int failed = 0;
  if (mine) {
    rewind(mine);
    size_t got;
    while ((got = fread(buf, 1, CHUNK, mine)) > 0) {
      mpi.MPI_Send(buf, (int)got, MPI_BYTE, 0, TAG_DATA, MPI_COMM_WORLD);
    }
    failed = ferror(mine) != 0;
  }
  mpi.MPI_Send(buf, 0, MPI_BYTE, 0, failed ? TAG_FAILED : TAG_END, MPI_COMM_WORLD);
  return failed ? gw_error(GW_ERR_IO, "rank %d: error reading its output", rank) : GW_OK;
}

/* Rank 0: append what rank k sends to dst; keeps receiving after a write error. */
static gw_status receive_stream(int k, FILE *dst, char *buf)
{
  gw_status st = GW_OK;
  for (;;) {
    MPI_Status ms;
    int n;
    mpi.MPI_Probe(k, MPI_ANY_TAG, MPI_COMM_WORLD, &ms);
    mpi.MPI_Get_count(&ms, MPI_BYTE, &n);
    mpi.MPI_Recv(buf, n, MPI_BYTE, k, ms.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (ms.MPI_TAG == TAG_FAILED && st == GW_OK) {
      st = gw_error(GW_ERR_IO, "rank %d could not read its output", k);
    }
    if (ms.MPI_TAG != TAG_DATA) {
      return st;
    }
    if (st == GW_OK && fwrite(buf, 1, (size_t)n, dst) != (size_t)n) {
      st = gw_error(GW_ERR_IO, "error writing the gathered output");
    }
  }
}

gw_status gw_ranks_gather(FILE *mine, FILE *dst)
{
  char *buf = malloc(CHUNK);
  if (!buf) {
    gw_ranks_abort(1); /* the others would wait for this rank for ever */
  }
  gw_status st = GW_OK;
  if (rank > 0) {
    st = send_stream(mine, buf);
  } else {
    if (mine) {
      rewind(mine);
      size_t got;
      while (st == GW_OK && (got = fread(buf, 1, CHUNK, mine)) > 0) {
        st = fwrite(buf, 1, got, dst) == got
                 ? GW_OK
                 : gw_error(GW_ERR_IO, "error writing the gathered output");
      }
    }
    for (int k = 1; k < size; k++) {
      gw_status sk = receive_stream(k, dst, buf);
      st = st == GW_OK ? sk : st;
    }
  }
  free(buf);
  return st;
}

void gw_ranks_send(int dst, const void *buf, size_t n)
{
  uint64_t len = n;
  mpi.MPI_Ssend(&len, 1, MPI_UINT64_T, dst, TAG_SIZE, MPI_COMM_WORLD);
  for (size_t at = 0; at < n; at += PART) {
    size_t part = n - at < PART ? n - at : PART;
    mpi.MPI_Send((const char *)buf + at, (int)part, MPI_BYTE, dst, TAG_PART, MPI_COMM_WORLD);
  }
}

gw_status gw_ranks_recv(int src, char **buf, size_t *cap, size_t *n)
{
  uint64_t len;
  mpi.MPI_Recv(&len, 1, MPI_UINT64_T, src, TAG_SIZE, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (len > *cap) {
    char *b = realloc(*buf, (size_t)len);
    if (!b) { /* the sender is waiting with the bytes: nobody can go on */
      fprintf(stderr, "granwave: out of memory for %llu bytes from rank %d\n",
              (unsigned long long)len, src);
      gw_ranks_abort(1);
    }
    *buf = b;
    *cap = (size_t)len;
  }
  for (size_t at = 0; at < len; at += PART) {
    size_t part = len - at < PART ? (size_t)len - at : PART;
    mpi.MPI_Recv(*buf + at, (int)part, MPI_BYTE, src, TAG_PART, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  *n = (size_t)len;
  return GW_OK;
}

void gw_ranks_hold(void)
{
  for (;;) {
    sleep(1);
  }
}
