/* A full disk on demand, for the full-disk sweep tests (tests/test_full_disk_sweep.cpp):
 * loaded with LD_PRELOAD into the chute binary, it makes the Nth write call to a file whose
 * path contains CHUTE_TEST_ENOSPC_PATH, and every such call after it, fail with ENOSPC, as
 * a disk that filled at that moment would. Writes to any other file pass through.
 *
 *   CHUTE_TEST_ENOSPC_PATH=s   which files: those whose /proc/self/fd path contains s
 *   CHUTE_TEST_ENOSPC_AT=N     the first failing call (1-based); unset: none fails
 *   CHUTE_TEST_ENOSPC_COUNT=f  at exit, append the number of matching calls to file f
 *
 * Test support only: it is built as its own shared library and linked into nothing. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

static unsigned long calls;

static int matches(int fd) {
  const char* want = getenv("CHUTE_TEST_ENOSPC_PATH");
  if (want == NULL || *want == '\0') return 0;
  char link[64], path[4096];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof path - 1);
  if (n <= 0) return 0;
  path[n] = '\0';
  return strstr(path, want) != NULL;
}

/* 1 if this call must fail (and counts it). */
static int full(int fd) {
  if (!matches(fd)) return 0;
  ++calls;
  const char* at = getenv("CHUTE_TEST_ENOSPC_AT");
  if (at == NULL || *at == '\0') return 0;
  return calls >= strtoul(at, NULL, 10);
}

#define NEXT(name) ((__typeof__(&name))dlsym(RTLD_NEXT, #name))

ssize_t write(int fd, const void* buf, size_t count) {
  if (full(fd)) return errno = ENOSPC, -1;
  return NEXT(write)(fd, buf, count);
}

ssize_t pwrite(int fd, const void* buf, size_t count, off_t offset) {
  if (full(fd)) return errno = ENOSPC, -1;
  return NEXT(pwrite)(fd, buf, count, offset);
}

ssize_t pwrite64(int fd, const void* buf, size_t count, off_t offset) {
  if (full(fd)) return errno = ENOSPC, -1;
  return NEXT(pwrite64)(fd, buf, count, offset);
}

ssize_t writev(int fd, const struct iovec* iov, int n) {
  if (full(fd)) return errno = ENOSPC, -1;
  return NEXT(writev)(fd, iov, n);
}

__attribute__((destructor)) static void report(void) {
  const char* file = getenv("CHUTE_TEST_ENOSPC_COUNT");
  if (file == NULL || *file == '\0') return;
  FILE* f = fopen(file, "a");
  if (f == NULL) return;
  fprintf(f, "%lu\n", calls);
  fclose(f);
}
