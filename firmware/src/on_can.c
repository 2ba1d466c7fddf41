#include "oscnav/on_can.h"

#include <math.h>

#define RAD2DEG 57.295779513082320876

void on_can_init(on_can_encoder* enc) {
  for (int i = 0; i < ON_CAN_NUM_FRAMES; ++i) enc->counter[i] = 0u;
}

uint8_t on_can_crc8(uint32_t id, const uint8_t* data, int32_t len) {
  uint8_t crc = 0xFFu;
  const uint8_t head[2] = {(uint8_t)(id & 0xFFu), (uint8_t)((id >> 8) & 0xFFu)};
  for (int32_t i = 0; i < 2 + len; ++i) {
    crc ^= (i < 2) ? head[i] : data[i - 2];
    for (int b = 0; b < 8; ++b) {
      const unsigned shifted = (unsigned)crc << 1u;
      crc = (uint8_t)((crc & 0x80u) ? (shifted ^ 0x1Du) : shifted);
    }
  }
  return (uint8_t)(crc ^ 0xFFu);
}

/* Rounds value/scale to an integer saturated to [lo, hi]; NaN encodes as lo. */
static int64_t quantize(double value, double scale, int64_t lo, int64_t hi) {
  if (!isfinite(value)) return lo;
  const double q = floor(value / scale + 0.5);
  if (q < (double)lo) return lo;
  if (q > (double)hi) return hi;
  return (int64_t)q;
}

static void put(uint8_t* d, int start_byte, int bytes, int64_t v) {
  const uint64_t u = (uint64_t)v;
  for (int i = 0; i < bytes; ++i) d[start_byte + i] = (uint8_t)((u >> (8 * i)) & 0xFFu);
}

static void finish(on_can_encoder* enc, int slot, uint32_t id, on_can_frame* fr) {
  fr->id = id;
  fr->dlc = 8u;
  fr->data[6] = (uint8_t)(enc->counter[slot] & 0x0Fu);
  enc->counter[slot] = (uint8_t)((enc->counter[slot] + 1u) & 0x0Fu);
  fr->data[7] = on_can_crc8(id, fr->data, 7);
}

on_status on_can_encode(on_can_encoder* enc, const on_solution* s, const on_diagnostics* dg,
                        on_can_frame* fr, int32_t max_frames, int32_t* num_frames) {
  if (!enc || !s || !dg || !fr || !num_frames) return ON_ERR_NULL;
  if (max_frames < ON_CAN_NUM_FRAMES) return ON_ERR_BUFFER;
  for (int i = 0; i < ON_CAN_NUM_FRAMES; ++i)
    for (int b = 0; b < 8; ++b) fr[i].data[b] = 0u;
  const int64_t i32lo = -2147483647LL - 1, i32hi = 2147483647LL;
  /* 0x100: lat [1e-7 deg] int32 @0, altitude [0.1 m, offset -1000 m] uint16 @32 */
  put(fr[0].data, 0, 4, quantize(s->lat * RAD2DEG, 1e-7, i32lo, i32hi));
  put(fr[0].data, 4, 2, quantize(s->h + 1000.0, 0.1, 0, 65535));
  finish(enc, 0, ON_CAN_ID_POS_LAT, &fr[0]);
  /* 0x101: lon [1e-7 deg] int32 @0, sigma horizontal [0.1 m] uint8 @32, vertical uint8 @40 */
  put(fr[1].data, 0, 4, quantize(s->lon * RAD2DEG, 1e-7, i32lo, i32hi));
  put(fr[1].data, 4, 1,
      quantize(sqrt(s->sigma_pos[0] * s->sigma_pos[0] + s->sigma_pos[1] * s->sigma_pos[1]), 0.1, 0,
               255));
  put(fr[1].data, 5, 1, quantize(s->sigma_pos[2], 0.1, 0, 255));
  finish(enc, 1, ON_CAN_ID_POS_LON, &fr[1]);
  /* 0x102: v_n, v_e, v_d [0.01 m/s] int16 @0, @16, @32 */
  for (int i = 0; i < 3; ++i) put(fr[2].data, 2 * i, 2, quantize(s->v_ned[i], 0.01, -32768, 32767));
  finish(enc, 2, ON_CAN_ID_VEL, &fr[2]);
  /* 0x103: roll, pitch [1e-4 rad] int16, yaw [1e-4 rad] uint16 in [0, 2 pi) */
  put(fr[3].data, 0, 2, quantize(s->attitude[0], 1e-4, -32768, 32767));
  put(fr[3].data, 2, 2, quantize(s->attitude[1], 1e-4, -32768, 32767));
  double yaw = s->attitude[2];
  if (yaw < 0.0) yaw += 6.283185307179586;
  put(fr[3].data, 4, 2, quantize(yaw, 1e-4, 0, 65535));
  finish(enc, 3, ON_CAN_ID_ATT, &fr[3]);
  /* 0x104: clock bias [0.01 m] int32 @0, drift [0.001 m/s] int16 @32 */
  put(fr[4].data, 0, 4, quantize(s->clock_bias, 0.01, i32lo, i32hi));
  put(fr[4].data, 4, 2, quantize(s->clock_drift, 0.001, -32768, 32767));
  finish(enc, 4, ON_CAN_ID_CLOCK, &fr[4]);
  /* 0x105: health uint8 @0, status int8 @8, used SVs uint8 @16, gate rejects uint16 @24,
   * GDOP [0.1] uint8 @40 */
  put(fr[5].data, 0, 1, s->health);
  put(fr[5].data, 1, 1, quantize((double)s->status, 1.0, -128, 127));
  put(fr[5].data, 2, 1, dg->num_used_prn);
  put(fr[5].data, 3, 2,
      quantize((double)dg->rejected[ON_REJ_GATE_PR] + (double)dg->rejected[ON_REJ_GATE_PRR], 1.0, 0,
               65535)); /* summed in double: counters from a caller may be anything */
  put(fr[5].data, 5, 1, quantize((double)dg->gdop, 0.1, 0, 255));
  finish(enc, 5, ON_CAN_ID_STATUS, &fr[5]);
  /* 0x106: HPL [0.1 m] uint16 @0, VPL [0.1 m] uint16 @16, flags uint8 @32 (ON_FLAG_*),
   * excluded satellites uint8 @40; a protection level beyond 6553.5 m (or none) saturates */
  put(fr[6].data, 0, 2, quantize(s->hpl, 0.1, 0, 65535));
  put(fr[6].data, 2, 2, quantize(s->vpl, 0.1, 0, 65535));
  put(fr[6].data, 4, 1, quantize((double)s->flags, 1.0, 0, 255));
  put(fr[6].data, 5, 1, quantize((double)dg->num_excluded, 1.0, 0, 12));
  finish(enc, 6, ON_CAN_ID_INTEGRITY, &fr[6]);
  *num_frames = ON_CAN_NUM_FRAMES;
  return ON_OK;
}
