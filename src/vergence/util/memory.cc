#include "vergence/util/memory.h"

#include <unistd.h>
#ifdef __linux__
#include <sys/mman.h>
#endif

#include <cstdio>

#include "vergence/util/error.h"

namespace vergence::util {

uint64_t PhysicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return static_cast<uint64_t>(pages) * static_cast<uint64_t>(page);
}

std::string FormatBytes(double bytes) {
  const char* units[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000 && u < 6) {
    bytes /= 1000;
    ++u;
  }
  char text[64];
  std::snprintf(text, sizeof(text), u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return text;
}

void RequireMemory(const std::string& what, double count, double bytes_each,
                   const std::string& advice) {
  const double need = count * bytes_each;
  const uint64_t have = PhysicalMemoryBytes();
  if (have == 0 || need <= static_cast<double>(have)) return;
  char counts[96];
  std::snprintf(counts, sizeof(counts), "%.0f x %.0f bytes", count, bytes_each);
  throw InputError(what + " needs about " + FormatBytes(need) + " of memory (" + counts +
                   "); this machine has " + FormatBytes(static_cast<double>(have)) +
                   (advice.empty() ? "" : ": " + advice));
}

void AdviseHugePages(const void* data, size_t bytes) {
#ifdef __linux__
  constexpr uintptr_t kHugePage = uintptr_t{2} << 20;  // x86-64 and arm64 with 4 KiB pages
  if (bytes < kHugePage) return;
  const uintptr_t page = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE));
  const uintptr_t first = reinterpret_cast<uintptr_t>(data);
  const uintptr_t begin = (first + page - 1) & ~(page - 1), end = (first + bytes) & ~(page - 1);
  madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice: result unused
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace vergence::util
