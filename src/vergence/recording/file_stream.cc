#include "vergence/recording/file_stream.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "vergence/util/error.h"

namespace vergence::recording::internal {

char* ByteBuffer::Resize(std::size_t n) {
  if (n > capacity_) {
    data_.reset(new char[n]);
    capacity_ = n;
  }
  size_ = n;
  return data_.get();
}

FileStream::FileStream(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw InputError(path + ": not a regular file");
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  ::posix_fadvise(fd_, 0, 0, POSIX_FADV_SEQUENTIAL);
  buffer_.reset(new char[kReadAhead]);
}

FileStream::~FileStream() {
  if (fd_ >= 0) ::close(fd_);
}

void FileStream::Seek(std::uint64_t offset) { position_ = offset; }

void FileStream::PRead(std::uint64_t offset, char* dst, std::size_t n) {
  while (n > 0) {
    const ssize_t got = ::pread(fd_, dst, n, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      throw InputError(path_ + ": byte " + std::to_string(offset) + ": " +
                       (got < 0 ? std::string("read failed: ") + std::strerror(errno)
                                : std::string("the file ended early (did it shrink while read?)")));
    }
    dst += got;
    offset += static_cast<std::uint64_t>(got);
    n -= static_cast<std::size_t>(got);
  }
}

void FileStream::Read(char* dst, std::size_t n) {
  while (n > 0) {
    if (position_ >= buffer_start_ && position_ < buffer_start_ + buffer_length_) {
      const std::size_t at = static_cast<std::size_t>(position_ - buffer_start_);
      const std::size_t k = std::min(n, buffer_length_ - at);
      std::memcpy(dst, buffer_.get() + at, k);
      dst += k;
      n -= k;
      position_ += k;
      continue;
    }
    if (n >= kReadAhead) {  // large: straight into the caller's memory
      PRead(position_, dst, n);
      position_ += n;
      return;
    }
    const std::uint64_t left = position_ < size_ ? size_ - position_ : 0;
    const std::size_t fill = static_cast<std::size_t>(std::min<std::uint64_t>(kReadAhead, left));
    if (fill < n) {
      throw InputError(path_ + ": byte " + std::to_string(position_) + ": " + std::to_string(n) +
                       " bytes expected, the file has " + std::to_string(left));
    }
    PRead(position_, buffer_.get(), fill);
    buffer_start_ = position_;
    buffer_length_ = fill;
  }
}

std::string ReadPrefix(const std::string& path, std::size_t n) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  struct stat st {};
  std::string out;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    out.resize(n);
    const ssize_t got = ::pread(fd, out.data(), n, 0);
    out.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
  }
  ::close(fd);
  return out;
}

}  // namespace vergence::recording::internal
