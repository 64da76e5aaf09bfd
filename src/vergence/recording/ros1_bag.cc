#include "vergence/recording/ros1_bag.h"

#include <bzlib.h>
#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <utility>
#include <vector>

#include "vergence/util/error.h"

namespace vergence::recording {

namespace {

constexpr std::uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpIndexData = 0x04, kOpChunk = 0x05,
                       kOpChunkInfo = 0x06, kOpConnection = 0x07;
constexpr std::size_t kPiece = 1 << 20;  // compressed bytes read at a time
// Record headers are a few fields (the writers' largest is a chunk info's, under 100 bytes);
// a length beyond this is a corrupt one, refused before it is allocated.
constexpr std::uint32_t kMaxHeader = 1 << 20;

std::string Hex(std::uint8_t op) {
  const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[op >> 4] + digits[op & 15];
}

// The bytes of the bag: a file read with pread, or a buffer in memory.
class Source {
 public:
  Source(const std::string& path) : name_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    if (fd_ < 0 || ::fstat(fd_, &st) != 0) {
      throw InputError(path + ": cannot open: " + std::strerror(errno));
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  Source(std::string_view bytes, const std::string& name)
      : name_(name), memory_(bytes), size_(bytes.size()) {}
  ~Source() {
    if (fd_ >= 0) ::close(fd_);
  }
  Source(const Source&) = delete;
  Source& operator=(const Source&) = delete;

  const std::string& name() const { return name_; }
  std::uint64_t size() const { return size_; }

  // `n` bytes at `offset` into `out` (the caller has checked they lie within the file).
  void Read(std::uint64_t offset, std::size_t n, char* out) const {
    if (fd_ < 0) {
      std::memcpy(out, memory_.data() + offset, n);
      return;
    }
    while (n > 0) {
      const ssize_t got = ::pread(fd_, out, n, static_cast<off_t>(offset));
      if (got <= 0) {
        throw InputError(name_ + ": byte " + std::to_string(offset) + ": cannot read: " +
                         (got == 0 ? "unexpected end of file" : std::strerror(errno)));
      }
      out += got;
      offset += static_cast<std::uint64_t>(got);
      n -= static_cast<std::size_t>(got);
    }
  }

 private:
  std::string name_;
  int fd_ = -1;
  std::string_view memory_;
  std::uint64_t size_ = 0;
};

// A record's header fields ("name=value"), views into the header bytes.
struct Fields {
  std::vector<std::pair<std::string_view, std::string_view>> items;
  const std::string_view* Find(std::string_view name) const {
    for (const auto& [k, v] : items) {
      if (k == name) return &v;
    }
    return nullptr;
  }
};

// Where a record lies, for messages: "FILE: record at byte N" or "..., chunk at byte N, byte
// M of its data".
struct Place {
  const std::string* file;
  std::uint64_t offset;        // the record's offset in the file, or of its chunk
  std::int64_t in_chunk = -1;  // the record's offset within the decompressed chunk
  std::string Text() const {
    std::string s = *file + ": ";
    if (in_chunk < 0) return s + "record at byte " + std::to_string(offset);
    return s + "record at byte " + std::to_string(in_chunk) + " of the chunk at byte " +
           std::to_string(offset);
  }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(Text() + ": " + what); }
};

Fields ParseFields(std::string_view bytes, const Place& where) {
  Fields f;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 4)
      where.Fail("header field length cut short at header byte " + std::to_string(pos));
    std::uint32_t len;
    std::memcpy(&len, bytes.data() + pos, 4);
    pos += 4;
    if (len > bytes.size() - pos) {
      where.Fail("header field length " + std::to_string(len) + " at header byte " +
                 std::to_string(pos - 4) + " runs past the header's " +
                 std::to_string(bytes.size()) + " bytes");
    }
    const std::string_view field = bytes.substr(pos, len);
    pos += len;
    const std::size_t eq = field.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      where.Fail("expected a header field 'name=value' at header byte " +
                 std::to_string(pos - len) + ", got " + std::to_string(len) + " bytes without '='");
    }
    f.items.emplace_back(field.substr(0, eq), field.substr(eq + 1));
  }
  return f;
}

std::string_view Need(const Fields& f, std::string_view name, const Place& where) {
  const std::string_view* v = f.Find(name);
  if (v == nullptr) where.Fail("expected the header field '" + std::string(name) + "'");
  return *v;
}

template <class T>
T NeedInt(const Fields& f, std::string_view name, const Place& where) {
  const std::string_view v = Need(f, name, where);
  if (v.size() != sizeof(T)) {
    where.Fail("header field '" + std::string(name) + "': expected " + std::to_string(sizeof(T)) +
               " bytes, got " + std::to_string(v.size()));
  }
  T x;
  std::memcpy(&x, v.data(), sizeof(T));
  return x;
}

std::int64_t NeedTime(const Fields& f, std::string_view name, const Place& where) {
  const std::uint64_t t = NeedInt<std::uint64_t>(f, name, where);
  return static_cast<std::int64_t>(t & 0xffffffffu) * 1000000000LL +
         static_cast<std::int64_t>(t >> 32);
}

// A record of the file: its header fields (owning their bytes) and where its data lies.
struct Record {
  std::uint64_t offset = 0;
  std::uint8_t op = 0;
  std::string header;
  Fields fields;
  std::uint64_t data_offset = 0;
  std::uint32_t data_length = 0;
  std::uint64_t end() const { return data_offset + data_length; }
};

// A record inside a decompressed chunk (views into it).
struct ChunkRecord {
  std::uint8_t op = 0;
  Fields fields;
  std::string_view data;
};

std::uint8_t OpOf(const Fields& f, const Place& where) {
  return NeedInt<std::uint8_t>(f, "op", where);
}

class Ros1Bag final : public Container {
 public:
  Ros1Bag(std::unique_ptr<Source> source, const OpenOptions& options)
      : source_(std::move(source)), options_(options) {
    ReadMagicAndHeader();
    if (index_pos_ != 0) {
      try {
        ReadIndex();
        data_end_ = index_pos_;
      } catch (const InputError& e) {
        if (!options_.allow_truncated) throw;
        Reset();
        ScanChunks(std::string("the index is unreadable (") + e.what() + ")");
      }
    } else {
      if (!options_.allow_truncated) RefuseUnindexed();
      ScanChunks(
          "the bag has no index (index_pos 0 in the bag header: a recording cut off "
          "before it was closed)");
    }
    file_pos_ = data_start_;
  }

  std::string Kind() const override { return "ros1-bag"; }
  const std::vector<Topic>& Topics() const override { return topics_; }
  const std::vector<Notice>& Notices() const override { return notices_; }

  bool Next(Message* out) override {
    while (true) {
      if (chunk_pos_ < chunk_.size()) {
        const Place where{&source_->name(), chunk_offset_, static_cast<std::int64_t>(chunk_pos_)};
        const std::size_t start = chunk_pos_;
        const ChunkRecord r = ChunkRecordAt(&chunk_pos_, where);
        // Connections: the index or the scan has listed them (a message of any other is
        // refused), so that the topics stay as they were before the first message.
        if (r.op == kOpConnection) continue;
        if (r.op != kOpMessage) {
          where.Fail(
              "expected a message (op 0x02) or connection (op 0x07) record in a chunk, "
              "got op " +
              Hex(r.op));
        }
        out->topic = TopicOf(NeedInt<std::uint32_t>(r.fields, "conn", where), where);
        out->log_time_ns = NeedTime(r.fields, "time", where);
        out->offset = chunk_compressed_ ? chunk_offset_ : chunk_data_offset_ + start;
        out->data = r.data;
        return true;
      }
      if (file_pos_ >= data_end_) return false;
      const Record rec = RecordAt(file_pos_);
      file_pos_ = rec.end();
      if (rec.op == kOpChunk) {
        LoadChunk(rec);
      } else if (rec.op != kOpIndexData) {
        Place{&source_->name(), rec.offset}.Fail(
            "expected a chunk (op 0x05) or index data (op 0x04) record, got op " + Hex(rec.op));
      }
    }
  }

 private:
  void Reset() {
    topics_.clear();
    conn_topic_.clear();
  }

  void ReadMagicAndHeader() {
    const std::uint64_t n = std::min<std::uint64_t>(source_->size(), kRos1BagMagic.size());
    std::string head(n, '\0');
    source_->Read(0, n, head.data());
    if (head != kRos1BagMagic) {
      std::string shown;
      for (char c : head) shown += (c >= 32 && c < 127) ? c : '?';
      throw InputError(source_->name() + ": byte 0: expected the ROS bag 2.0 magic '#ROSBAG " +
                       "V2.0' and a newline, got '" + shown + "'");
    }
    const Record h = RecordAt(kRos1BagMagic.size());
    const Place where{&source_->name(), h.offset};
    if (h.op != kOpBagHeader)
      where.Fail("expected the bag header record (op 0x03), got op " + Hex(h.op));
    if (const std::string_view* e = h.fields.Find("encryptor")) {
      where.Fail("the bag is encrypted (encryptor '" + std::string(*e) +
                 "'); expected an unencrypted bag (rosbag decrypt writes one)");
    }
    index_pos_ = NeedInt<std::uint64_t>(h.fields, "index_pos", where);
    conn_count_ = NeedInt<std::uint32_t>(h.fields, "conn_count", where);
    chunk_count_ = NeedInt<std::uint32_t>(h.fields, "chunk_count", where);
    data_start_ = h.end();
  }

  // The record at `offset`, its header read and its data's extent checked against the file.
  Record RecordAt(std::uint64_t offset) const {
    Record r;
    r.offset = offset;
    const Place where{&source_->name(), offset};
    const std::uint64_t size = source_->size();
    if (offset > size || size - offset < 4) {
      where.Fail("expected a record header length (4 bytes), " +
                 std::to_string(offset > size ? 0 : size - offset) + " bytes left in the file");
    }
    const std::uint32_t header_length = ReadU32(offset);
    if (header_length > kMaxHeader) {
      where.Fail("header length " + std::to_string(header_length) + " (expected a record header " +
                 "of at most " + std::to_string(kMaxHeader) + " bytes)");
    }
    if (header_length > size - offset - 4 || size - offset - 4 - header_length < 4) {
      where.Fail("header length " + std::to_string(header_length) +
                 " runs past the end of the file (" + std::to_string(size) + " bytes)");
    }
    r.header.resize(header_length);
    source_->Read(offset + 4, header_length, r.header.data());
    r.fields = ParseFields(r.header, where);
    r.op = OpOf(r.fields, where);
    r.data_offset = offset + 8 + header_length;
    r.data_length = ReadU32(offset + 4 + header_length);
    if (r.data_length > size - r.data_offset) {
      where.Fail("data length " + std::to_string(r.data_length) + " at byte " +
                 std::to_string(r.data_offset - 4) + " runs past the end of the file (" +
                 std::to_string(size) + " bytes)");
    }
    return r;
  }

  std::uint32_t ReadU32(std::uint64_t offset) const {
    char b[4];
    source_->Read(offset, 4, b);
    std::uint32_t v;
    std::memcpy(&v, b, 4);
    return v;
  }

  std::string ReadData(const Record& r) const {
    std::string data(r.data_length, '\0');
    source_->Read(r.data_offset, r.data_length, data.data());
    return data;
  }

  // The record at `*pos` of the decompressed chunk; advances `*pos` past it.
  ChunkRecord ChunkRecordAt(std::size_t* pos, const Place& where) const {
    const std::string_view c(chunk_);
    const auto u32 = [&](std::size_t at, const char* what) {
      if (at > c.size() || c.size() - at < 4) {
        where.Fail(std::string("expected ") + what + " (4 bytes) at byte " + std::to_string(at) +
                   " of the chunk's " + std::to_string(c.size()) + " bytes");
      }
      std::uint32_t v;
      std::memcpy(&v, c.data() + at, 4);
      return v;
    };
    const std::uint32_t header_length = u32(*pos, "a record header length");
    if (header_length > c.size() - *pos - 4) {
      where.Fail("header length " + std::to_string(header_length) + " runs past the chunk's end");
    }
    ChunkRecord r;
    r.fields = ParseFields(c.substr(*pos + 4, header_length), where);
    r.op = OpOf(r.fields, where);
    const std::size_t data_at = *pos + 8 + header_length;
    const std::uint32_t data_length = u32(data_at - 4, "a record data length");
    if (data_length > c.size() - data_at) {
      where.Fail("data length " + std::to_string(data_length) + " runs past the chunk's end (" +
                 std::to_string(c.size()) + " bytes)");
    }
    r.data = c.substr(data_at, data_length);
    *pos = data_at + data_length;
    return r;
  }

  void AddConnection(const Fields& header, std::string_view data, const Place& where) {
    const std::uint32_t conn = NeedInt<std::uint32_t>(header, "conn", where);
    const Fields info = ParseFields(data, where);
    Topic t;
    t.name = std::string(Need(header, "topic", where));
    t.type = std::string(Need(info, "type", where));
    t.encoding = Encoding::kRos1;
    t.encoding_name = "ros1";
    if (const std::string_view* d = info.Find("message_definition")) t.definition = std::string(*d);
    for (std::size_t i = 0; i < topics_.size(); ++i) {
      if (topics_[i].name == t.name && topics_[i].type == t.type) {
        conn_topic_[conn] = static_cast<int>(i);
        return;
      }
    }
    conn_topic_[conn] = static_cast<int>(topics_.size());
    topics_.push_back(std::move(t));
  }

  int TopicOf(std::uint32_t conn, const Place& where) const {
    const auto it = conn_topic_.find(conn);
    if (it == conn_topic_.end()) {
      where.Fail("message of connection " + std::to_string(conn) +
                 ", which no connection record defines");
    }
    return it->second;
  }

  // The index section: every connection, then one chunk info per chunk.
  void ReadIndex() {
    if (index_pos_ < data_start_ || index_pos_ >= source_->size()) {
      Place{&source_->name(), kRos1BagMagic.size()}.Fail(
          "bag header field 'index_pos': expected an offset from " + std::to_string(data_start_) +
          " to the file's size " + std::to_string(source_->size()) + ", got " +
          std::to_string(index_pos_) + " (a bag cut short)");
    }
    std::uint32_t chunks = 0;
    for (std::uint64_t pos = index_pos_; pos < source_->size();) {
      const Record r = RecordAt(pos);
      const Place where{&source_->name(), r.offset};
      pos = r.end();
      if (r.op == kOpConnection) {
        AddConnection(r.fields, ReadData(r), where);
      } else if (r.op == kOpChunkInfo) {
        ++chunks;
        AddChunkCounts(r, where);
      } else {
        where.Fail(
            "expected a connection (op 0x07) or chunk info (op 0x06) record in the "
            "index section, got op " +
            Hex(r.op));
      }
    }
    if (conn_topic_.size() != conn_count_ || chunks != chunk_count_) {
      Place{&source_->name(), index_pos_}.Fail(
          "the index section holds " + std::to_string(conn_topic_.size()) + " connections and " +
          std::to_string(chunks) + " chunk infos; the bag header says " +
          std::to_string(conn_count_) + " and " + std::to_string(chunk_count_));
    }
  }

  void AddChunkCounts(const Record& r, const Place& where) {
    const std::uint32_t count = NeedInt<std::uint32_t>(r.fields, "count", where);
    if (r.data_length != std::uint64_t{count} * 8) {
      where.Fail("chunk info of " + std::to_string(count) + " connections: expected " +
                 std::to_string(std::uint64_t{count} * 8) + " data bytes, got " +
                 std::to_string(r.data_length));
    }
    const std::string data = ReadData(r);
    for (std::uint32_t i = 0; i < count; ++i) {
      std::uint32_t pair[2];
      std::memcpy(pair, data.data() + 8 * i, 8);
      topics_[TopicOf(pair[0], where)].message_count += pair[1];
    }
  }

  // A chunk whose sizes are still 0: the writers (rosbag's Python and C++ ones) write a
  // chunk's header before its records and its sizes after them.
  bool BeingWritten(const Record& r) const {
    if (r.op != kOpChunk || r.data_length != 0) return false;
    const std::string_view* size = r.fields.Find("size");
    return size != nullptr && size->size() == 4 && *size == std::string_view("\0\0\0\0", 4);
  }

  // No index: the first record that is not complete (for the refusal's message).
  [[noreturn]] void RefuseUnindexed() const {
    std::uint64_t pos = data_start_;
    std::uint32_t chunks = 0;
    try {
      while (pos < source_->size()) {
        const Record r = RecordAt(pos);
        if ((r.op != kOpChunk && r.op != kOpIndexData) || BeingWritten(r)) break;
        if (r.op == kOpChunk) ++chunks;
        pos = r.end();
      }
    } catch (const InputError&) {
    }
    throw InputError(source_->name() + ": byte " + std::to_string(kRos1BagMagic.size()) +
                     ": the bag has no index (index_pos 0 in the bag header: a recording cut "
                     "off before it was closed); its complete records end at byte " +
                     std::to_string(pos) + " of " + std::to_string(source_->size()) + " (" +
                     std::to_string(chunks) + " chunks); " + Param("allow_truncated") +
                     " reads them");
  }

  // Without an index: every complete chunk, for its connections and message counts; stops at
  // the first record that is cut off or not a chunk or index data record, with a Notice.
  void ScanChunks(const std::string& why) {
    std::uint64_t pos = data_start_;
    std::uint32_t chunks = 0;
    std::uint64_t messages = 0;
    std::string stop = "the end of the file";
    while (pos < source_->size()) {
      const std::vector<Topic> topics = topics_;
      const std::map<std::uint32_t, int> conn_topic = conn_topic_;
      try {
        const Record r = RecordAt(pos);
        if (BeingWritten(r)) {
          stop = "the chunk being written when the recording stopped (sizes 0)";
          break;
        }
        if (r.op == kOpChunk) {
          LoadChunk(r);
          messages += CountChunk();
          ++chunks;
        } else if (r.op != kOpIndexData) {
          stop = "a record of op " + Hex(r.op) + " (expected a chunk or index data record)";
          break;
        }
        pos = r.end();
      } catch (const InputError& e) {
        topics_ = topics;  // the chunk's connections and counts are not kept
        conn_topic_ = conn_topic;
        stop = std::string("a record that does not read: ") + e.what();
        break;
      }
    }
    chunk_.clear();
    chunk_pos_ = 0;
    data_end_ = pos;
    notices_.push_back({source_->name(), pos,
                        why + "; read " + std::to_string(chunks) + " complete chunks (" +
                            std::to_string(messages) + " messages) up to byte " +
                            std::to_string(pos) + " of " + std::to_string(source_->size()) +
                            ", stopping at " + stop});
  }

  // The loaded chunk's connections (added) and messages (counted), all checked.
  std::uint64_t CountChunk() {
    std::uint64_t n = 0;
    std::size_t pos = 0;
    while (pos < chunk_.size()) {
      const Place where{&source_->name(), chunk_offset_, static_cast<std::int64_t>(pos)};
      const ChunkRecord r = ChunkRecordAt(&pos, where);
      if (r.op == kOpConnection) {
        const std::uint32_t conn = NeedInt<std::uint32_t>(r.fields, "conn", where);
        if (!conn_topic_.count(conn)) AddConnection(r.fields, r.data, where);
      } else if (r.op == kOpMessage) {
        NeedTime(r.fields, "time", where);
        ++topics_[TopicOf(NeedInt<std::uint32_t>(r.fields, "conn", where), where)].message_count;
        ++n;
      } else {
        where.Fail(
            "expected a message (op 0x02) or connection (op 0x07) record in a chunk, "
            "got op " +
            Hex(r.op));
      }
    }
    return n;
  }

  void LoadChunk(const Record& r);
  void Inflate(const Record& r, const std::string& compression, std::uint32_t size);

  std::unique_ptr<Source> source_;
  OpenOptions options_;
  std::vector<Topic> topics_;
  std::map<std::uint32_t, int> conn_topic_;
  std::vector<Notice> notices_;
  std::uint64_t index_pos_ = 0;
  std::uint32_t conn_count_ = 0, chunk_count_ = 0;
  std::uint64_t data_start_ = 0, data_end_ = 0, file_pos_ = 0;
  // The loaded chunk.
  std::string chunk_;
  std::size_t chunk_pos_ = 0;
  std::uint64_t chunk_offset_ = 0, chunk_data_offset_ = 0;
  bool chunk_compressed_ = false;
  std::string piece_;
};

void Ros1Bag::LoadChunk(const Record& r) {
  const Place where{&source_->name(), r.offset};
  const std::string compression(Need(r.fields, "compression", where));
  const std::uint32_t size = NeedInt<std::uint32_t>(r.fields, "size", where);
  chunk_offset_ = r.offset;
  chunk_data_offset_ = r.data_offset;
  chunk_pos_ = 0;
  chunk_compressed_ = compression != "none";
  if (compression == "none") {
    if (size != r.data_length) {
      where.Fail("uncompressed chunk of size " + std::to_string(size) + " holds " +
                 std::to_string(r.data_length) + " data bytes");
    }
    chunk_.resize(size);
    source_->Read(r.data_offset, size, chunk_.data());
    return;
  }
  if (compression != "bz2" && compression != "lz4") {
    where.Fail("unknown chunk compression '" + compression + "' (expected none, bz2 or lz4)");
  }
  Inflate(r, compression, size);
}

// Decompresses the chunk's data, read in pieces, into chunk_ (grown as output arrives, up to
// the chunk's declared size, so a false size costs no memory it does not fill).
void Ros1Bag::Inflate(const Record& r, const std::string& compression, std::uint32_t size) {
  const Place where{&source_->name(), r.offset};
  chunk_.clear();
  std::size_t filled = 0;
  const auto grow = [&] {
    if (filled < chunk_.size() || chunk_.size() >= size) return;
    chunk_.resize(std::min<std::size_t>(size, std::max<std::size_t>(2 * chunk_.size(), kPiece)));
  };
  bz_stream bz{};
  LZ4F_dctx* lz = nullptr;
  const bool is_bz2 = compression == "bz2";
  if (is_bz2 ? BZ2_bzDecompressInit(&bz, 0, 0) != BZ_OK
             : LZ4F_isError(LZ4F_createDecompressionContext(&lz, LZ4F_VERSION))) {
    throw InputError(source_->name() + ": cannot start the " + compression + " decompressor");
  }
  bool ended = false;
  std::string failure;
  for (std::uint64_t done = 0; done < r.data_length && !ended && failure.empty();) {
    const std::size_t n = std::min<std::uint64_t>(kPiece, r.data_length - done);
    piece_.resize(n);
    source_->Read(r.data_offset + done, n, piece_.data());
    done += n;
    std::size_t used = 0;
    while (used < n && !ended && failure.empty()) {
      grow();
      const std::size_t used_before = used, filled_before = filled;
      if (is_bz2) {
        bz.next_in = piece_.data() + used;
        bz.avail_in = static_cast<unsigned>(n - used);
        bz.next_out = chunk_.data() + filled;
        bz.avail_out = static_cast<unsigned>(chunk_.size() - filled);
        const int rc = BZ2_bzDecompress(&bz);
        used = n - bz.avail_in;
        filled = chunk_.size() - bz.avail_out;
        if (rc == BZ_STREAM_END)
          ended = true;
        else if (rc != BZ_OK)
          failure = "bz2 error " + std::to_string(rc);
      } else {
        std::size_t in = n - used, out = chunk_.size() - filled;
        const std::size_t rc =
            LZ4F_decompress(lz, chunk_.data() + filled, &out, piece_.data() + used, &in, nullptr);
        used += in;
        filled += out;
        if (LZ4F_isError(rc))
          failure = std::string("lz4 error: ") + LZ4F_getErrorName(rc);
        else if (rc == 0)
          ended = true;
      }
      if (!ended && failure.empty() && used == used_before && filled == filled_before) {
        failure = filled == size ? "the data decompresses to more than the chunk's size " +
                                       std::to_string(size)
                                 : "no progress";
      }
    }
  }
  if (is_bz2)
    BZ2_bzDecompressEnd(&bz);
  else
    LZ4F_freeDecompressionContext(lz);
  if (!failure.empty()) where.Fail(compression + " chunk data does not decompress: " + failure);
  if (!ended || filled != size) {
    where.Fail(compression + " chunk: expected " + std::to_string(size) +
               " bytes of decompressed data, got " + std::to_string(filled) +
               (ended ? "" : " and no end of the compressed stream"));
  }
  chunk_.resize(filled);
}

}  // namespace

std::unique_ptr<Container> OpenRos1Bag(const std::string& path, const OpenOptions& options) {
  return std::make_unique<Ros1Bag>(std::make_unique<Source>(path), options);
}

std::unique_ptr<Container> OpenRos1BagBytes(std::string_view bytes, const std::string& name,
                                            const OpenOptions& options) {
  return std::make_unique<Ros1Bag>(std::make_unique<Source>(bytes, name), options);
}

}  // namespace vergence::recording
