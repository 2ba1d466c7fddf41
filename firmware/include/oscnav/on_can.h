/* CAN frame encoder for the navigation output (DESIGN 7), layout in firmware/dbc/oscnav.dbc.
 * Classic CAN, 8 bytes, Intel (little-endian) signals. Byte 6 low nibble: rolling counter
 * (0..15, per frame id); byte 7: CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, xorout 0xFF) over
 * the two id bytes (little-endian) followed by data bytes 0..6. */
#ifndef OSCNAV_ON_CAN_H
#define OSCNAV_ON_CAN_H

#include "oscnav/on_filter.h"
#include "oscnav/on_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ON_CAN_ID_POS_LAT 0x100u   /* latitude, altitude */
#define ON_CAN_ID_POS_LON 0x101u   /* longitude, position sigmas */
#define ON_CAN_ID_VEL 0x102u       /* NED velocity */
#define ON_CAN_ID_ATT 0x103u       /* roll, pitch, yaw */
#define ON_CAN_ID_CLOCK 0x104u     /* clock bias, drift */
#define ON_CAN_ID_STATUS 0x105u    /* health, status, satellites, gate rejections, GDOP */
#define ON_CAN_ID_INTEGRITY 0x106u /* HPL, VPL, health flags, excluded satellites */
#define ON_CAN_NUM_FRAMES 7

typedef struct {
  uint32_t id;     /* [-] 11-bit identifier */
  uint8_t dlc;     /* [bytes] 8 */
  uint8_t data[8]; /* [-] payload */
} on_can_frame;

typedef struct {
  uint8_t counter[ON_CAN_NUM_FRAMES]; /* [-] rolling counters, one per frame */
} on_can_encoder;

void on_can_init(on_can_encoder* enc);
uint8_t on_can_crc8(uint32_t id, const uint8_t* data, int32_t len);
/* Encodes the seven frames of a solution. Out-of-range values saturate. */
on_status on_can_encode(on_can_encoder* enc, const on_solution* sol, const on_diagnostics* diag,
                        on_can_frame* frames, int32_t max_frames, int32_t* num_frames);

#ifdef __cplusplus
}
#endif

#endif
