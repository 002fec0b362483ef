/* tests/fuzz/fuzz_lammps.c -- the LAMMPS text dump reader (core/lammps.c). */
#include "reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  gw_fuzz_reader(data, size, GW_FORMAT_LAMMPS);
  return 0;
}
