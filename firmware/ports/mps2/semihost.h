/* ARM semihosting (BKPT 0xAB) for the PIL program: file I/O on the host and exit status. */
#ifndef OSCNAV_SEMIHOST_H
#define OSCNAV_SEMIHOST_H
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

int32_t semihost_open(const char* path, int32_t mode);            /* mode 1 = "rb", 5 = "wb" */
int32_t semihost_read(int32_t fd, void* buf, int32_t len);        /* bytes NOT read */
int32_t semihost_write(int32_t fd, const void* buf, int32_t len); /* bytes NOT written */
int32_t semihost_close(int32_t fd);
void semihost_write0(const char* s);
__attribute__((noreturn)) void semihost_exit(int32_t code);

#ifdef __cplusplus
}
#endif

#endif
