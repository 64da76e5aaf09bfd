// Reading a binary file in order without holding it: pread(2) through a small read-ahead
// buffer for record headers, straight into the caller's memory for large reads. Used by the
// MCAP reader; errors are InputError naming the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace vergence::recording::internal {

// A byte buffer that grows without zero-filling (a chunk's records are overwritten at once).
class ByteBuffer {
 public:
  // Room for `n` bytes (the old content is lost when it grows).
  char* Resize(std::size_t n);
  char* data() { return data_.get(); }
  const char* data() const { return data_.get(); }
  std::size_t size() const { return size_; }

 private:
  std::unique_ptr<char[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

class FileStream {
 public:
  explicit FileStream(const std::string& path);  // throws InputError when it cannot be opened
  ~FileStream();
  FileStream(const FileStream&) = delete;
  FileStream& operator=(const FileStream&) = delete;

  const std::string& path() const { return path_; }
  std::uint64_t size() const { return size_; }
  std::uint64_t position() const { return position_; }
  void Seek(std::uint64_t offset);

  // Reads exactly `n` bytes at the position and advances; the caller has checked that the
  // file holds them (a short read means the file shrank while read: InputError).
  void Read(char* dst, std::size_t n);
  // Reads `n` bytes in pieces of at most 1 MiB, handing each to `piece(data, length)`.
  template <class F>
  void Pass(std::uint64_t n, F&& piece) {
    while (n > 0) {
      const std::size_t k = static_cast<std::size_t>(n < kPiece ? n : kPiece);
      char* p = scratch_.Resize(k);
      Read(p, k);
      piece(p, k);
      n -= k;
    }
  }

 private:
  static constexpr std::size_t kReadAhead = 64 * 1024;
  static constexpr std::size_t kPiece = 1 << 20;
  void PRead(std::uint64_t offset, char* dst, std::size_t n);

  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::uint64_t position_ = 0;
  // buffer_ holds the file's bytes [buffer_start_, buffer_start_ + buffer_length_).
  std::unique_ptr<char[]> buffer_;
  std::uint64_t buffer_start_ = 0;
  std::size_t buffer_length_ = 0;
  ByteBuffer scratch_;
};

// The first `n` bytes of a regular file (fewer when it is shorter; empty when it is not a
// regular file or cannot be read): what kind detection looks at.
std::string ReadPrefix(const std::string& path, std::size_t n);

}  // namespace vergence::recording::internal
