// Reads every message of a recording with vergence's reader (recording::OpenContainer) and
// prints what it read, how long it took and the process's peak resident memory, as one JSON
// line (scripts/bench_recording.sh).
//
//   bench_recording_read FILE
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "vergence/recording/container.h"
#include "vergence/util/error.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bench_recording_read FILE\n");
    return 2;
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    auto c = vergence::recording::OpenContainer(argv[1]);
    vergence::recording::Message m;
    std::uint64_t messages = 0, payload = 0;
    unsigned checksum = 0;
    while (c->Next(&m)) {
      ++messages;
      payload += m.data.size();
      checksum += m.data.empty() ? 0u : static_cast<unsigned char>(m.data.back());
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double size = static_cast<double>(std::filesystem::file_size(argv[1]));
    std::printf(
        "{\"reader\": \"vergence\", \"messages\": %llu, \"payload_bytes\": %llu, \"seconds\": "
        "%.4f, \"file_mb_per_s\": %.1f, \"max_rss_mb\": %.1f, \"checksum\": %u}\n",
        static_cast<unsigned long long>(messages), static_cast<unsigned long long>(payload),
        seconds, size / 1e6 / seconds, usage.ru_maxrss / 1024.0, checksum);
  } catch (const vergence::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  return 0;
}
