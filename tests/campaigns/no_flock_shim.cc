// LD_PRELOAD shim for camp_lock_fallback_test: flock(2) fails with ENOSYS, as it does on a Lustre
// filesystem mounted without -o flock (issue 18, item 6). Everything else is the real libc.
#include <cerrno>

extern "C" int flock(int fd, int operation) {
  (void)fd;
  (void)operation;
  errno = ENOSYS;
  return -1;
}
