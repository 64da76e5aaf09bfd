#include "vergence/util/memory.h"

#include <unistd.h>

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

}  // namespace vergence::util
