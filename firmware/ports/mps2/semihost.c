#include "semihost.h"

static int32_t call(int32_t op, void* arg) {
  register int32_t r0 __asm("r0") = op;
  register void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

static int32_t length(const char* s) {
  int32_t n = 0;
  while (n < 4096 && s[n] != '\0') ++n;
  return n;
}

int32_t semihost_open(const char* path, int32_t mode) {
  uint32_t a[3] = {(uint32_t)path, (uint32_t)mode, (uint32_t)length(path)};
  return call(0x01, a);
}
int32_t semihost_read(int32_t fd, void* buf, int32_t len) {
  uint32_t a[3] = {(uint32_t)fd, (uint32_t)buf, (uint32_t)len};
  return call(0x06, a);
}
int32_t semihost_write(int32_t fd, const void* buf, int32_t len) {
  uint32_t a[3] = {(uint32_t)fd, (uint32_t)buf, (uint32_t)len};
  return call(0x05, a);
}
int32_t semihost_close(int32_t fd) {
  uint32_t a[1] = {(uint32_t)fd};
  return call(0x02, a);
}
void semihost_write0(const char* s) { (void)call(0x04, (void*)s); }
void semihost_exit(int32_t code) {
  /* SYS_EXIT_EXTENDED (0x20): block {ADP_Stopped_ApplicationExit, exit code}. */
  uint32_t a[2] = {0x20026u, (uint32_t)code};
  (void)call(0x20, a);
  for (;;) {
  }
}
