/* tests/fuzz/fuzz_select.c -- the frame selection parsers (core/select.c): the first byte
 * picks --frames, --shake or --amplitude, the rest is the text. */
#include <math.h>

#include "fuzz.h"
#include "gw_core.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  if (size == 0) {
    return 0;
  }
  char *text = gw_fuzz_string(data + 1, size - 1);
  gw_select s;
  gw_select_init(&s);
  gw_status st;
  switch (data[0] % 3) {
    case 0:
      st = gw_select_parse_range(&s, text);
      /* what the resolver relies on: a start, a positive step, an empty or later stop */
      if (st == GW_OK && (s.start < 0 || s.step <= 0 || (s.stop >= 0 && s.stop <= s.start))) {
        abort();
      }
      break;
    case 1:
      st = gw_select_parse_shakes(&s, text);
      if (st == GW_OK && (s.nshake < 1 || !s.shakes)) {
        abort();
      }
      break;
    default:
      st = gw_select_parse_amps(&s, text);
      for (int k = 0; st == GW_OK && k < s.namp; k++) {
        if (!isfinite(s.amps[k])) {
          abort();
        }
      }
      break;
  }
  if (st != GW_OK && !gw_error_message()[0]) {
    abort();
  }
  gw_select_free(&s);
  free(text);
  return 0;
}
