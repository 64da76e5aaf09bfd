// Fuzz target: MCAP files (recording::OpenMcap), read to the end with and without
// allow_truncated. Invariants beyond "no crash, InputError only":
//   - every message names a listed topic, and its offset lies inside the input;
//   - a message outside any chunk (its offset is a Message record) hands out exactly the
//     input's bytes after that record's fixed fields;
//   - a file read whole without allow_truncated reads the same with it, with no Notice that
//     it was cut off.
#include <sys/mman.h>
#include <unistd.h>

#include <cstring>
#include <vector>

#include "fuzz_common.h"
#include "vergence/recording/mcap.h"

namespace {

struct Read {
  int topic;
  std::int64_t log_time;
  std::uint64_t offset;
  std::string data;
};

// The input as a file (the reader reads paths): one memory file, rewritten for each input.
const std::string& InputPath(const uint8_t* data, size_t size) {
  static const int fd = memfd_create("mcap_reader_fuzz", 0);
  static const std::string path = "/proc/self/fd/" + std::to_string(fd);
  FUZZ_CHECK(fd >= 0, "memfd_create");
  FUZZ_CHECK(ftruncate(fd, 0) == 0 && pwrite(fd, data, size, 0) == static_cast<ssize_t>(size),
             "cannot write the input");
  return path;
}

std::vector<Read> ReadAll(const std::string& path, const uint8_t* data, size_t size,
                          bool allow_truncated, bool* cut) {
  vergence::recording::OpenOptions options;
  options.allow_truncated = allow_truncated;
  auto c = vergence::recording::OpenMcap(path, options);
  std::vector<Read> out;
  vergence::recording::Message m;
  while (c->Next(&m)) {
    FUZZ_CHECK(m.topic >= 0 && static_cast<size_t>(m.topic) < c->Topics().size(),
               "message of an unlisted topic " + std::to_string(m.topic));
    FUZZ_CHECK(m.offset < size, "message offset outside the input");
    if (data[m.offset] == 0x05) {  // a Message record outside any chunk
      const size_t fixed = 9 + 2 + 4 + 8 + 8;
      FUZZ_CHECK(m.offset + fixed + m.data.size() <= size &&
                     std::memcmp(data + m.offset + fixed, m.data.data(), m.data.size()) == 0,
                 "message bytes are not the input's");
    }
    out.push_back({m.topic, m.log_time_ns, m.offset, std::string(m.data)});
  }
  *cut = false;
  for (const auto& n : c->Notices()) *cut = *cut || n.text.find("cut off") != std::string::npos;
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = InputPath(data, size);
  std::vector<Read> strict;
  bool strict_ok = false, cut = false;
  vergence::fuzz::RunParser([&] {
    strict = ReadAll(path, data, size, false, &cut);
    strict_ok = true;
  });
  vergence::fuzz::RunParser([&] {
    bool lenient_cut = false;
    const std::vector<Read> lenient = ReadAll(path, data, size, true, &lenient_cut);
    if (!strict_ok) return;
    FUZZ_CHECK(!lenient_cut, "a file read whole is said to be cut off");
    FUZZ_CHECK(lenient.size() == strict.size(), "allow_truncated changed the message count");
    for (size_t i = 0; i < strict.size(); ++i) {
      FUZZ_CHECK(lenient[i].topic == strict[i].topic && lenient[i].data == strict[i].data &&
                     lenient[i].log_time == strict[i].log_time,
                 "allow_truncated changed message " + std::to_string(i));
    }
  });
  return 0;
}
