// libFuzzer target: the CAN packer on arbitrary solutions and diagnostics (any double,
// NaN and infinities included). Every frame must come out with dlc 8, an identifier of the
// DBC, a rolling counter 0..15 and a CRC that verifies.
#include <cstdint>
#include <cstdlib>
#include <cstring>

extern "C" {
#include "oscnav/on_can.h"
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  on_solution s;
  on_diagnostics d;
  std::memset(&s, 0, sizeof s);
  std::memset(&d, 0, sizeof d);
  const size_t ns = size < sizeof s ? size : sizeof s;
  std::memcpy(&s, data, ns);
  if (size > ns) std::memcpy(&d, data + ns, size - ns < sizeof d ? size - ns : sizeof d);
  static on_can_encoder enc;
  static bool init = false;
  if (!init) {
    on_can_init(&enc);
    init = true;
  }
  on_can_frame fr[ON_CAN_NUM_FRAMES];
  int32_t n = 0;
  if (on_can_encode(&enc, &s, &d, fr, ON_CAN_NUM_FRAMES, &n) != ON_OK) std::abort();
  if (n != ON_CAN_NUM_FRAMES) std::abort();
  for (int i = 0; i < n; ++i) {
    if (fr[i].dlc != 8u || fr[i].id < ON_CAN_ID_POS_LAT || fr[i].id > ON_CAN_ID_INTEGRITY)
      std::abort();
    if ((fr[i].data[6] & 0xF0u) != 0u) std::abort();
    if (on_can_crc8(fr[i].id, fr[i].data, 7) != fr[i].data[7]) std::abort();
  }
  on_can_frame small[2];
  if (on_can_encode(&enc, &s, &d, small, 2, &n) != ON_ERR_BUFFER) std::abort();
  return 0;
}
