#include "vergence/recording/mcap.h"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

#include "vergence/recording/file_stream.h"
#include "vergence/util/error.h"

namespace vergence::recording {
namespace {

using internal::ByteBuffer;
using internal::FileStream;

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr std::uint64_t kRecordHeader = 1 + 8;       // opcode, content length
constexpr std::uint64_t kFooterContent = 8 + 8 + 4;  // summary_start, summary_offset_start, crc
constexpr std::uint64_t kFooterRecord = kRecordHeader + kFooterContent;
// The most a chunk may claim to decompress to: 4 GiB, and no more than these ratios to its
// compressed size (zstd's densest block, a run-length block, expands 3 bytes to 128 KiB; an
// LZ4 sequence at most 255-fold), so a forged uncompressed_size cannot reserve memory.
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 32;
constexpr std::uint64_t kZstdMaxRatio = 65536, kLz4MaxRatio = 256;

std::string OpcodeName(std::uint8_t op) {
  static const char* const kNames[] = {
      "",         "Header",        "Footer",        "Schema",     "Channel",         "Message",
      "Chunk",    "MessageIndex",  "ChunkIndex",    "Attachment", "AttachmentIndex", "Statistics",
      "Metadata", "MetadataIndex", "SummaryOffset", "DataEnd"};
  if (op >= kHeader && op <= kDataEnd) return kNames[op];
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "opcode 0x%02x", op);
  return buffer;
}

std::uint32_t Crc(std::uint32_t crc, const char* p, std::uint64_t n) {
  while (n > 0) {  // zlib's crc32 takes a uInt length
    const uInt k = static_cast<uInt>(n < (1u << 30) ? n : (1u << 30));
    crc = static_cast<std::uint32_t>(::crc32(crc, reinterpret_cast<const Bytef*>(p), k));
    p += k;
    n -= k;
  }
  return crc;
}

// Where a record lies, for error messages: the file, the record's offset (of the chunk that
// holds it, for a record inside a chunk, with its offset among the chunk's records).
struct Place {
  const std::string* file = nullptr;
  std::uint64_t offset = 0;
  std::int64_t in_chunk = -1;
  std::uint8_t op = 0;

  std::string Describe() const {
    std::string s = *file + ": byte " + std::to_string(offset) + ": ";
    if (in_chunk >= 0) {
      return s + "Chunk record, its " + OpcodeName(op) + " record at byte " +
             std::to_string(in_chunk) + " of the decompressed records: ";
    }
    return s + OpcodeName(op) + " record: ";
  }
};

[[noreturn]] void Fail(const Place& place, const std::string& what) {
  throw InputError(place.Describe() + what);
}

// Little-endian fields of one record's content, bounds-checked.
class Cursor {
 public:
  Cursor(std::string_view content, const Place& place) : s_(content), place_(place) {}

  std::uint8_t U8(const char* field) { return static_cast<std::uint8_t>(Int(1, field)); }
  std::uint16_t U16(const char* field) { return static_cast<std::uint16_t>(Int(2, field)); }
  std::uint32_t U32(const char* field) { return static_cast<std::uint32_t>(Int(4, field)); }
  std::uint64_t U64(const char* field) { return Int(8, field); }
  std::string_view Take(std::uint64_t n, const char* field) {
    Need(n, field);
    const std::string_view v = s_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  std::string_view String(const char* field) { return Take(U32(field), field); }
  std::string_view Bytes64(const char* field) { return Take(U64(field), field); }
  // A Map<string, string> or Map<uint16, uint64>: its uint32 byte length, then the entries.
  Cursor Map(const char* field) { return Cursor(Take(U32(field), field), place_); }
  std::string_view Rest() {
    const std::string_view v = s_.substr(pos_);
    pos_ = s_.size();
    return v;
  }
  bool AtEnd() const { return pos_ == s_.size(); }
  std::uint64_t position() const { return pos_; }

 private:
  void Need(std::uint64_t n, const char* field) const {
    if (s_.size() - pos_ < n) {
      Fail(place_, "field '" + std::string(field) + "': " + std::to_string(n) +
                       " bytes expected, the record has " + std::to_string(s_.size() - pos_) +
                       " left");
    }
  }
  std::uint64_t Int(int n, const char* field) {
    Need(static_cast<std::uint64_t>(n), field);
    std::uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s_[pos_ + i]);
    pos_ += static_cast<std::uint64_t>(n);
    return v;
  }

  std::string_view s_;
  std::uint64_t pos_ = 0;
  Place place_;
};

struct SchemaRecord {
  std::string name, encoding, data;
};

struct ChannelRecord {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
};

SchemaRecord ParseSchema(std::string_view content, const Place& place, std::uint16_t* id) {
  Cursor c(content, place);
  *id = c.U16("id");
  if (*id == 0) Fail(place, "field 'id': 0 is not a schema id (0 means no schema)");
  SchemaRecord s;
  s.name = c.String("name");
  s.encoding = c.String("encoding");
  s.data = c.String("data");
  return s;
}

ChannelRecord ParseChannel(std::string_view content, const Place& place) {
  Cursor c(content, place);
  ChannelRecord ch;
  ch.id = c.U16("id");
  ch.schema_id = c.U16("schema_id");
  ch.topic = c.String("topic");
  ch.message_encoding = c.String("message_encoding");
  Cursor metadata = c.Map("metadata");
  while (!metadata.AtEnd()) {
    metadata.String("metadata key");
    metadata.String("metadata value");
  }
  return ch;
}

// A Schema, Channel or Message record handed out by the scanner, in file order.
struct InnerRecord {
  std::uint8_t op = 0;
  std::string_view content;
  Place place;
};

// Walks the data section from the Header to DataEnd: top-level records, and the records of
// each chunk once decompressed. Keeps the data section's CRC as it reads.
class Scanner {
 public:
  Scanner(FileStream& file, const OpenOptions& options) : file_(file), options_(options) {
    zstd_ = ZSTD_createDCtx();
    if (LZ4F_isError(LZ4F_createDecompressionContext(&lz4_, LZ4F_VERSION))) lz4_ = nullptr;
    VERGENCE_CHECK(zstd_ != nullptr && lz4_ != nullptr, "cannot create the decompressors");
  }
  ~Scanner() {
    ZSTD_freeDCtx(zstd_);
    LZ4F_freeDecompressionContext(lz4_);
  }
  Scanner(const Scanner&) = delete;
  Scanner& operator=(const Scanner&) = delete;

  // Starts after the Header record, which ends at `offset`; the CRC so far is `crc`.
  // `has_footer`: whether the file ends with its footer.
  void Start(std::uint64_t offset, std::uint32_t crc, bool has_footer) {
    position_ = offset;
    data_crc_ = crc;
    has_footer_ = has_footer;
  }
  // The next Schema, Channel or Message record, or false at DataEnd (or, for a truncated file
  // with allow_truncated, at the end of its complete records).
  bool Next(InnerRecord* out);

  bool truncated() const { return truncated_; }
  std::uint64_t stop_offset() const { return stop_offset_; }
  const std::string& stop_text() const { return stop_text_; }
  std::uint64_t messages_seen() const { return messages_seen_; }
  std::uint64_t data_end() const { return data_end_; }

 private:
  bool NextInChunk(InnerRecord* out);
  // Reads the top-level record at position_; true when it is one to hand out.
  bool ReadTopLevel(InnerRecord* out);
  void LoadChunk(const Place& place, std::string_view content);
  void Decompress(const Place& place, const std::string& compression, std::string_view in,
                  char* out, std::uint64_t size);
  void SkipRecord(const Place& place, std::uint64_t length);
  void CheckAttachment(const Place& place, std::uint64_t length);
  void CheckDataEnd(const Place& place, std::string_view content);
  // The file stops here: a Notice-worthy end when allowed, an InputError when not.
  bool Stop(const std::string& text);
  // Opcode 0x00 is reserved (no record has it): in a file without its footer whose remaining
  // bytes are all zero (a file cut off by a crash often ends zero-filled) the recording
  // stops there; anywhere else it is damage.
  bool ZeroOpcode(const Place& place);
  void ReadContent(std::uint64_t length) {
    char* p = record_.Resize(static_cast<std::size_t>(length));
    file_.Read(p, static_cast<std::size_t>(length));
    data_crc_ = Crc(data_crc_, p, length);
  }

  FileStream& file_;
  OpenOptions options_;
  ZSTD_DCtx* zstd_ = nullptr;
  LZ4F_dctx* lz4_ = nullptr;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_ = 0;
  ByteBuffer record_;  // the content of the current top-level record
  ByteBuffer chunk_;   // a compressed chunk's records, decompressed
  std::string_view chunk_records_;
  std::uint64_t chunk_position_ = 0, chunk_offset_ = 0;
  bool done_ = false, truncated_ = false, has_footer_ = false;
  std::uint64_t stop_offset_ = 0, data_end_ = 0, messages_seen_ = 0;
  std::string stop_text_;
};

bool Scanner::Next(InnerRecord* out) {
  while (true) {
    if (chunk_position_ < chunk_records_.size()) {
      if (NextInChunk(out)) break;
      continue;
    }
    if (done_) return false;
    if (ReadTopLevel(out)) break;
  }
  if (out->op == kMessage) ++messages_seen_;
  return true;
}

bool Scanner::NextInChunk(InnerRecord* out) {
  const std::uint64_t at = chunk_position_;
  Place place{&file_.path(), chunk_offset_, static_cast<std::int64_t>(at), 0};
  const std::uint64_t left = chunk_records_.size() - at;
  if (left < kRecordHeader) {
    Fail(place, std::to_string(left) + " bytes left, a record header needs 9");
  }
  Cursor c(chunk_records_.substr(at, kRecordHeader), place);
  place.op = c.U8("opcode");
  const std::uint64_t length = c.U64("length");
  if (length > left - kRecordHeader) {
    Fail(place, "its length " + std::to_string(length) + " runs past the chunk's records (" +
                    std::to_string(left - kRecordHeader) + " bytes left)");
  }
  chunk_position_ = at + kRecordHeader + length;
  if (place.op != kSchema && place.op != kChannel && place.op != kMessage) return false;
  out->op = place.op;
  out->content = chunk_records_.substr(at + kRecordHeader, length);
  out->place = place;
  return true;
}

bool Scanner::Stop(const std::string& text) {
  done_ = true;
  truncated_ = true;
  stop_offset_ = position_;
  stop_text_ = text;
  if (!options_.allow_truncated) {
    throw InputError(file_.path() + ": byte " + std::to_string(position_) + ": " + text +
                     ": the recording was cut off (no footer); " + Param("allow_truncated") +
                     " reads the " + std::to_string(messages_seen_) +
                     " messages of its complete records");
  }
  return false;
}

bool Scanner::ReadTopLevel(InnerRecord* out) {
  const std::uint64_t size = file_.size();
  if (position_ >= size) {
    return Stop("the file ends without a DataEnd record");
  }
  if (size - position_ < kRecordHeader) {
    return Stop("the file ends inside a record header (" + std::to_string(size - position_) +
                " of its 9 bytes)");
  }
  char header[kRecordHeader];
  file_.Seek(position_);
  file_.Read(header, kRecordHeader);
  Place place{&file_.path(), position_, -1, static_cast<std::uint8_t>(header[0])};
  if (place.op == 0) return ZeroOpcode(place);
  std::uint64_t length = 0;
  std::memcpy(&length, header + 1, 8);  // little-endian hosts only (x86-64, aarch64)
  if (length > size - position_ - kRecordHeader) {
    return Stop("the file ends inside a " + OpcodeName(place.op) + " record of " +
                std::to_string(length) + " bytes (" +
                std::to_string(size - position_ - kRecordHeader) + " of them written)");
  }
  // The data section's CRC covers every byte before the DataEnd record.
  if (place.op != kDataEnd) data_crc_ = Crc(data_crc_, header, kRecordHeader);
  const std::uint64_t start = position_;
  position_ += kRecordHeader + length;
  switch (place.op) {
    case kSchema:
    case kChannel:
    case kMessage:
      ReadContent(length);
      out->op = place.op;
      out->content = std::string_view(record_.data(), static_cast<std::size_t>(length));
      out->place = place;
      return true;
    case kChunk:  // LoadChunk adds the content to the data section's CRC
      file_.Read(record_.Resize(static_cast<std::size_t>(length)),
                 static_cast<std::size_t>(length));
      LoadChunk(place, std::string_view(record_.data(), static_cast<std::size_t>(length)));
      return false;
    case kDataEnd:
      file_.Read(record_.Resize(static_cast<std::size_t>(length)), length);
      CheckDataEnd(place, std::string_view(record_.data(), static_cast<std::size_t>(length)));
      data_end_ = start;
      done_ = true;
      return false;
    case kFooter:
      Fail(place, "a Footer before the DataEnd record");
    case kHeader:
      Fail(place, "a second Header record");
    case kAttachment:
      CheckAttachment(place, length);
      return false;
    default:  // indexes, metadata, statistics and opcodes this reader does not know
      SkipRecord(place, length);
      return false;
  }
}

bool Scanner::ZeroOpcode(const Place& place) {
  bool zeros = !has_footer_;
  if (zeros) {
    file_.Seek(position_);
    file_.Pass(file_.size() - position_, [&](const char* p, std::size_t n) {
      for (std::size_t i = 0; i < n && zeros; ++i) zeros = p[i] == 0;
    });
  }
  if (!zeros) Fail(place, "opcode 0x00 is reserved: no record starts with it");
  return Stop("the file is zero-filled from here to its end");
}

void Scanner::SkipRecord(const Place& place, std::uint64_t length) {
  (void)place;
  file_.Pass(length, [&](const char* p, std::size_t n) { data_crc_ = Crc(data_crc_, p, n); });
}

void Scanner::CheckAttachment(const Place& place, std::uint64_t length) {
  // log_time, create_time, name, media_type, data, crc (of all the fields before it).
  std::uint32_t crc = 0;
  std::uint64_t left = length;
  auto take = [&](std::uint64_t n, const char* field, char* into) {
    if (n > left) {
      Fail(place, "field '" + std::string(field) + "': " + std::to_string(n) +
                      " bytes expected, the record has " + std::to_string(left) + " left");
    }
    left -= n;
    file_.Pass(n, [&](const char* p, std::size_t k) {
      data_crc_ = Crc(data_crc_, p, k);
      if (into) std::memcpy(into, p, k), into += k;
      if (std::strcmp(field, "crc") != 0) crc = Crc(crc, p, k);
    });
  };
  auto u32 = [&](const char* field) {
    char b[4];
    take(4, field, b);
    std::uint32_t v;
    std::memcpy(&v, b, 4);
    return v;
  };
  auto u64 = [&](const char* field) {
    char b[8];
    take(8, field, b);
    std::uint64_t v;
    std::memcpy(&v, b, 8);
    return v;
  };
  take(16, "log_time, create_time", nullptr);
  take(u32("name"), "name", nullptr);
  take(u32("media_type"), "media_type", nullptr);
  take(u64("data"), "data", nullptr);
  const std::uint32_t computed = crc;
  const std::uint32_t stored = u32("crc");
  take(left, "the fields after crc", nullptr);
  if (stored != 0 && stored != computed) {
    Fail(place, "CRC mismatch: the record says " + std::to_string(stored) + ", its fields give " +
                    std::to_string(computed));
  }
}

void Scanner::CheckDataEnd(const Place& place, std::string_view content) {
  Cursor c(content, place);
  const std::uint32_t stored = c.U32("data_section_crc");
  if (stored != 0 && stored != data_crc_) {
    Fail(place, "data_section_crc mismatch: the record says " + std::to_string(stored) +
                    ", the data section gives " + std::to_string(data_crc_));
  }
}

void Scanner::LoadChunk(const Place& place, std::string_view content) {
  Cursor c(content, place);
  c.U64("message_start_time");
  c.U64("message_end_time");
  const std::uint64_t uncompressed_size = c.U64("uncompressed_size");
  const std::uint32_t uncompressed_crc = c.U32("uncompressed_crc");
  const std::string compression(c.String("compression"));
  const std::string_view records = c.Bytes64("records");
  std::string_view out;
  // The data section's CRC covers the whole record; an uncompressed chunk's records are summed
  // once for it and for uncompressed_crc (joined by crc32_combine), a compressed chunk's bytes
  // once for it and its decompressed records once for uncompressed_crc.
  std::uint32_t out_crc = 0;
  if (compression.empty()) {
    const std::size_t at = static_cast<std::size_t>(records.data() - content.data());
    out_crc = Crc(0, records.data(), records.size());
    data_crc_ = Crc(data_crc_, content.data(), at);
    data_crc_ = static_cast<std::uint32_t>(
        ::crc32_combine(data_crc_, out_crc, static_cast<z_off_t>(records.size())));
    data_crc_ =
        Crc(data_crc_, records.data() + records.size(), content.size() - at - records.size());
    if (uncompressed_size != records.size()) {
      Fail(place, "uncompressed_size " + std::to_string(uncompressed_size) +
                      " differs from the size of its uncompressed records (" +
                      std::to_string(records.size()) + ")");
    }
    out = records;
  } else {
    data_crc_ = Crc(data_crc_, content.data(), content.size());
    const std::uint64_t ratio = compression == "zstd" ? kZstdMaxRatio : kLz4MaxRatio;
    if (uncompressed_size > kMaxChunkBytes || uncompressed_size > records.size() * ratio + 4096) {
      Fail(place, "uncompressed_size " + std::to_string(uncompressed_size) + " cannot come from " +
                      std::to_string(records.size()) + " bytes of " + compression);
    }
    if (compression == "zstd") {  // the frame's own size, where it has one, before reserving
      const unsigned long long declared = ZSTD_getFrameContentSize(records.data(), records.size());
      if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != ZSTD_CONTENTSIZE_ERROR &&
          declared != uncompressed_size) {
        Fail(place, "zstd: the frame holds " + std::to_string(declared) +
                        " bytes, uncompressed_size says " + std::to_string(uncompressed_size));
      }
    }
    char* p = chunk_.Resize(static_cast<std::size_t>(uncompressed_size));
    Decompress(place, compression, records, p, uncompressed_size);
    out = std::string_view(p, static_cast<std::size_t>(uncompressed_size));
    if (uncompressed_crc != 0) out_crc = Crc(0, out.data(), out.size());
  }
  if (uncompressed_crc != 0) {
    const std::uint32_t computed = out_crc;
    if (computed != uncompressed_crc) {
      Fail(place, "uncompressed_crc mismatch: the record says " + std::to_string(uncompressed_crc) +
                      ", its records give " + std::to_string(computed) + " (a damaged chunk)");
    }
  }
  chunk_records_ = out;
  chunk_position_ = 0;
  chunk_offset_ = place.offset;
}

void Scanner::Decompress(const Place& place, const std::string& compression, std::string_view in,
                         char* out, std::uint64_t size) {
  if (compression == "zstd") {
    const std::size_t got = ZSTD_decompressDCtx(zstd_, out, size, in.data(), in.size());
    if (ZSTD_isError(got)) Fail(place, std::string("zstd: ") + ZSTD_getErrorName(got));
    if (got != size) {
      Fail(place, "zstd: " + std::to_string(got) + " bytes decompressed, uncompressed_size says " +
                      std::to_string(size));
    }
    return;
  }
  if (compression == "lz4") {
    LZ4F_resetDecompressionContext(lz4_);
    const char* src = in.data();
    std::size_t src_left = in.size(), dst_left = size;
    char* dst = out;
    while (true) {
      std::size_t src_n = src_left, dst_n = dst_left;
      const std::size_t hint = LZ4F_decompress(lz4_, dst, &dst_n, src, &src_n, nullptr);
      if (LZ4F_isError(hint)) Fail(place, std::string("lz4: ") + LZ4F_getErrorName(hint));
      src += src_n;
      src_left -= src_n;
      dst += dst_n;
      dst_left -= dst_n;
      if (hint == 0) break;
      if (src_n == 0 && dst_n == 0) {
        Fail(place, dst_left == 0 ? "lz4: the frame holds more than uncompressed_size " +
                                        std::to_string(size) + " bytes"
                                  : std::string("lz4: the frame ends early"));
      }
    }
    if (dst_left != 0 || src_left != 0) {
      Fail(place, "lz4: the frame gives " + std::to_string(size - dst_left) +
                      " bytes, uncompressed_size says " + std::to_string(size) +
                      (src_left ? " (with " + std::to_string(src_left) + " bytes after the frame)"
                                : std::string()));
    }
    return;
  }
  Fail(place, "unknown compression '" + compression + "' (this reader knows '', 'zstd', 'lz4')");
}

// ---------------------------------------------------------------------------------------------

Topic MakeTopic(const ChannelRecord& channel, const SchemaRecord* schema) {
  Topic t;
  t.name = channel.topic;
  t.encoding_name = channel.message_encoding;
  if (schema) {
    t.type = schema->name;
    t.encoding_name += "/" + schema->encoding;
  }
  if (schema && channel.message_encoding == "cdr" && schema->encoding == "ros2msg") {
    t.encoding = Encoding::kCdr;
    t.definition = schema->data;
  } else if (schema && channel.message_encoding == "ros1" && schema->encoding == "ros1msg") {
    t.encoding = Encoding::kRos1;
    t.definition = schema->data;
  } else {
    t.encoding = Encoding::kOther;
  }
  return t;
}

class McapContainer : public Container {
 public:
  McapContainer(const std::string& path, const OpenOptions& options, std::string kind)
      : file_(path), options_(options), kind_(std::move(kind)), scanner_(file_, options) {
    const std::uint64_t header_end = ReadHeader();
    const bool indexed = ReadFooterAndSummary(header_end);
    if (!indexed) PrePass(header_end);
    for (const Topic& t : topics_) NoteEncoding(t);
    scanner_.Start(header_end, header_crc_, footer_);
  }

  std::string Kind() const override { return kind_; }
  const std::vector<Topic>& Topics() const override { return topics_; }
  const std::vector<Notice>& Notices() const override { return notices_; }
  bool Next(Message* out) override;

 private:
  std::uint64_t ReadHeader();
  bool ReadFooterAndSummary(std::uint64_t header_end);
  // Reads the summary section's records; true when its channels (with their schemas) are
  // complete enough to serve as the topics.
  bool ReadSummary(std::uint64_t start, std::uint64_t end, std::uint32_t* crc);
  void PrePass(std::uint64_t header_end);
  // Schema and Channel records, wherever they appear: the topics they make.
  void AddSchema(const InnerRecord& r);
  void AddChannel(const ChannelRecord& channel, const Place& place);
  void NoteEncoding(const Topic& t);

  FileStream file_;
  OpenOptions options_;
  std::string kind_;
  Scanner scanner_;
  std::uint32_t header_crc_ = 0;
  bool footer_ = false;  // the file ends with a well-formed Footer and the magic
  std::map<std::uint16_t, SchemaRecord> schemas_;
  std::vector<int> channel_topic_;  // channel id -> index in topics_, -1 unknown
  int TopicOf(std::uint16_t channel) const {
    return channel < channel_topic_.size() ? channel_topic_[channel] : -1;
  }
  std::vector<Topic> topics_;
  std::vector<Notice> notices_;
};

std::uint64_t McapContainer::ReadHeader() {
  const std::string& path = file_.path();
  char start[8 + kRecordHeader];
  const std::uint64_t n = std::min<std::uint64_t>(file_.size(), sizeof start);
  file_.Read(start, static_cast<std::size_t>(n));
  if (n < 8 || std::string_view(start, 8) != kMcapMagic) {
    throw InputError(path +
                     ": byte 0: not an MCAP file (it does not start with the MCAP magic "
                     "bytes 89 4D 43 41 50 30 0D 0A)");
  }
  Place place{&path, 8, -1, kHeader};
  if (n < sizeof start) {
    throw InputError(path + ": byte 8: the file ends before its Header record");
  }
  if (static_cast<std::uint8_t>(start[8]) != kHeader) {
    Fail(place, "the first record is " + OpcodeName(static_cast<std::uint8_t>(start[8])) +
                    ", a Header was expected");
  }
  std::uint64_t length = 0;
  std::memcpy(&length, start + 9, 8);
  if (length > file_.size() - sizeof start) {
    throw InputError(path + ": byte 8: the file ends inside its Header record");
  }
  ByteBuffer content;
  file_.Read(content.Resize(static_cast<std::size_t>(length)), static_cast<std::size_t>(length));
  Cursor c(std::string_view(content.data(), static_cast<std::size_t>(length)), place);
  c.String("profile");
  c.String("library");
  header_crc_ = Crc(Crc(0, start, sizeof start), content.data(), length);
  return sizeof start + length;
}

bool McapContainer::ReadFooterAndSummary(std::uint64_t header_end) {
  const std::string& path = file_.path();
  const std::uint64_t size = file_.size();
  if (size < header_end + kFooterRecord + 8) return false;
  const std::uint64_t footer_at = size - kFooterRecord - 8;
  char tail[kFooterRecord + 8];
  file_.Seek(footer_at);
  file_.Read(tail, sizeof tail);
  std::uint64_t length = 0;
  std::memcpy(&length, tail + 1, 8);
  if (std::string_view(tail + kFooterRecord, 8) != kMcapMagic ||
      static_cast<std::uint8_t>(tail[0]) != kFooter || length != kFooterContent) {
    return false;  // no footer: cut off (or not finished); the pre-pass finds where
  }
  Place place{&path, footer_at, -1, kFooter};
  Cursor c(std::string_view(tail + kRecordHeader, kFooterContent), place);
  const std::uint64_t summary_start = c.U64("summary_start");
  const std::uint64_t summary_offset_start = c.U64("summary_offset_start");
  const std::uint32_t summary_crc = c.U32("summary_crc");
  if (summary_start != 0 && (summary_start < header_end || summary_start > footer_at)) {
    Fail(place, "summary_start " + std::to_string(summary_start) + " lies outside the file's " +
                    "records (" + std::to_string(header_end) + " to " + std::to_string(footer_at) +
                    ")");
  }
  if (summary_offset_start != 0 &&
      (summary_offset_start < summary_start || summary_offset_start > footer_at)) {
    Fail(place, "summary_offset_start " + std::to_string(summary_offset_start) +
                    " lies outside the summary section");
  }
  footer_ = true;
  std::uint32_t crc = 0;
  const bool complete = summary_start != 0 && ReadSummary(summary_start, footer_at, &crc);
  if (summary_crc != 0) {
    crc = Crc(crc, tail, kRecordHeader + 16);
    if (crc != summary_crc) {
      Fail(place, "summary_crc mismatch: the footer says " + std::to_string(summary_crc) +
                      ", the summary section gives " + std::to_string(crc));
    }
  }
  if (!complete) {  // no channels in the summary: the pre-pass finds them
    topics_.clear();
    schemas_.clear();
    channel_topic_.clear();
  }
  return complete;
}

bool McapContainer::ReadSummary(std::uint64_t start, std::uint64_t end, std::uint32_t* crc) {
  const std::string& path = file_.path();
  std::vector<ChannelRecord> channels;
  std::vector<Place> channel_places;
  std::map<std::uint16_t, std::uint64_t> counts;
  bool have_counts = false;
  ByteBuffer content;
  file_.Seek(start);
  for (std::uint64_t at = start; at < end;) {
    Place place{&path, at, -1, 0};
    if (end - at < kRecordHeader) Fail(place, "a record header runs into the footer");
    char header[kRecordHeader];
    file_.Read(header, kRecordHeader);
    place.op = static_cast<std::uint8_t>(header[0]);
    std::uint64_t length = 0;
    std::memcpy(&length, header + 1, 8);
    if (length > end - at - kRecordHeader) {
      Fail(place, "its length " + std::to_string(length) + " runs into the footer at byte " +
                      std::to_string(end));
    }
    char* p = content.Resize(static_cast<std::size_t>(length));
    file_.Read(p, static_cast<std::size_t>(length));
    *crc = Crc(Crc(*crc, header, kRecordHeader), p, length);
    const std::string_view body(p, static_cast<std::size_t>(length));
    if (place.op == kSchema) {
      AddSchema(InnerRecord{kSchema, body, place});
    } else if (place.op == kChannel) {
      channels.push_back(ParseChannel(body, place));
      channel_places.push_back(place);
    } else if (place.op == kStatistics) {
      Cursor s(body, place);
      s.U64("message_count");
      s.U16("schema_count");
      s.U32("channel_count");
      s.U32("attachment_count");
      s.U32("metadata_count");
      s.U32("chunk_count");
      s.U64("message_start_time");
      s.U64("message_end_time");
      Cursor m = s.Map("channel_message_counts");
      while (!m.AtEnd()) {
        const std::uint16_t id = m.U16("channel_message_counts channel_id");
        counts[id] = m.U64("channel_message_counts count");
      }
      have_counts = true;
    }
    at += kRecordHeader + length;
  }
  for (const ChannelRecord& ch : channels) {
    if (ch.schema_id != 0 && schemas_.count(ch.schema_id) == 0) return false;
  }
  for (std::size_t i = 0; i < channels.size(); ++i) AddChannel(channels[i], channel_places[i]);
  if (have_counts) {
    for (const auto& [id, count] : counts) {
      if (TopicOf(id) >= 0) topics_[TopicOf(id)].message_count = count;
    }
  }
  return !channels.empty();
}

void McapContainer::AddSchema(const InnerRecord& r) {
  std::uint16_t id = 0;
  SchemaRecord s = ParseSchema(r.content, r.place, &id);
  schemas_.emplace(id, std::move(s));
}

void McapContainer::AddChannel(const ChannelRecord& channel, const Place& place) {
  if (TopicOf(channel.id) >= 0) return;  // repeated (in the summary, in later chunks)
  const SchemaRecord* schema = nullptr;
  if (channel.schema_id != 0) {
    const auto it = schemas_.find(channel.schema_id);
    if (it == schemas_.end()) {
      Fail(place, "channel " + std::to_string(channel.id) + " ('" + channel.topic +
                      "') names schema " + std::to_string(channel.schema_id) +
                      ", which no Schema record before it defines");
    }
    schema = &it->second;
  }
  if (channel.id >= channel_topic_.size()) channel_topic_.resize(channel.id + 1u, -1);
  channel_topic_[channel.id] = static_cast<int>(topics_.size());
  topics_.push_back(MakeTopic(channel, schema));
}

void McapContainer::PrePass(std::uint64_t header_end) {
  Scanner pre(file_, options_);
  pre.Start(header_end, header_crc_, footer_);
  std::map<std::uint16_t, std::uint64_t> counts;
  InnerRecord r;
  while (pre.Next(&r)) {
    if (r.op == kSchema) {
      AddSchema(r);
    } else if (r.op == kChannel) {
      AddChannel(ParseChannel(r.content, r.place), r.place);
    } else {
      Cursor c(r.content, r.place);
      ++counts[c.U16("channel_id")];
    }
  }
  for (const auto& [id, count] : counts) {
    if (TopicOf(id) >= 0) topics_[TopicOf(id)].message_count = count;
  }
  if (pre.truncated()) {
    notices_.push_back({file_.path(), pre.stop_offset(),
                        pre.stop_text() + ": the recording was cut off (no footer); read " +
                            std::to_string(pre.messages_seen()) +
                            " messages, those of every complete record before byte " +
                            std::to_string(pre.stop_offset())});
  } else if (!footer_) {
    // The data section is whole but the summary and footer after it are not.
    if (!options_.allow_truncated) {
      throw InputError(file_.path() + ": byte " + std::to_string(file_.size()) +
                       ": the file ends without its footer (the recording was cut off after "
                       "its data section); " +
                       Param("allow_truncated") + " reads its " +
                       std::to_string(pre.messages_seen()) + " messages");
    }
    notices_.push_back({file_.path(), file_.size(),
                        "the file ends without its footer (cut off after the data section "
                        "ended at byte " +
                            std::to_string(pre.data_end()) + "); read all " +
                            std::to_string(pre.messages_seen()) + " messages"});
  }
}

void McapContainer::NoteEncoding(const Topic& t) {
  if (t.encoding != Encoding::kOther) return;
  notices_.push_back({file_.path(), 0,
                      "topic '" + t.name + "': message encoding '" + t.encoding_name +
                          "' is neither ROS 2 CDR with a ros2msg schema nor ROS 1; its " +
                          "messages are not decoded"});
}

bool McapContainer::Next(Message* out) {
  InnerRecord r;
  while (scanner_.Next(&r)) {
    if (r.op == kSchema) {
      std::uint16_t id = 0;
      Cursor c(r.content, r.place);
      id = c.U16("id");
      if (schemas_.count(id) == 0) AddSchema(r);
      continue;
    }
    if (r.op == kChannel) {
      const std::size_t before = topics_.size();
      AddChannel(ParseChannel(r.content, r.place), r.place);
      if (topics_.size() != before) NoteEncoding(topics_.back());
      continue;
    }
    Cursor c(r.content, r.place);
    const std::uint16_t channel = c.U16("channel_id");
    c.U32("sequence");
    const std::uint64_t log_time = c.U64("log_time");
    c.U64("publish_time");
    const int topic = TopicOf(channel);
    if (topic < 0) {
      Fail(r.place, "channel_id " + std::to_string(channel) +
                        ": no Channel record before this message defines it");
    }
    out->topic = topic;
    out->log_time_ns = static_cast<std::int64_t>(log_time);
    out->offset = r.place.offset;
    out->data = c.Rest();
    return true;
  }
  return false;
}

}  // namespace

std::unique_ptr<Container> OpenMcap(const std::string& path, const OpenOptions& options,
                                    const std::string& kind) {
  return std::make_unique<McapContainer>(path, options, kind);
}

}  // namespace vergence::recording
