/* tests/fuzz/fuzz_xyz.c -- the extended-XYZ reader (core/xyz.c, linereader.c, reader.c). */
#include "reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  gw_fuzz_reader(data, size, GW_FORMAT_XYZ);
  return 0;
}
