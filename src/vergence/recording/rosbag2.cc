#include "vergence/recording/rosbag2.h"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <unordered_map>
#include <vector>

#include "vergence/recording/file_stream.h"
#include "vergence/recording/mcap.h"
#include "vergence/util/error.h"

namespace vergence::recording {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// One .db3 file.

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& file) : file_(file) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw InputError(file + ": " + sqlite3_errmsg(db) + " (in \"" + sql + "\")");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // True for a row, false at the end; InputError for a damaged database.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw InputError(file_ + ": " + sqlite3_errmsg(sqlite3_db_handle(stmt_)));
  }
  std::int64_t Int(int column) const { return sqlite3_column_int64(stmt_, column); }
  std::string Text(int column) const {
    const unsigned char* p = sqlite3_column_text(stmt_, column);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  std::string_view Blob(int column) const {
    const void* p = sqlite3_column_blob(stmt_, column);
    const int n = sqlite3_column_bytes(stmt_, column);
    return p ? std::string_view(static_cast<const char*>(p), static_cast<std::size_t>(n))
             : std::string_view();
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  std::string file_;
};

class SqliteContainer : public Container {
 public:
  SqliteContainer(const std::string& path, bool count_messages) : path_(path) {
    if (internal::ReadPrefix(path, kSqliteMagic.size()) != kSqliteMagic) {
      throw InputError(path +
                       ": byte 0: not a SQLite database (it does not start with "
                       "\"SQLite format 3\")");
    }
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr) !=
        SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw InputError(path + ": cannot open as SQLite: " + why);
    }
    try {
      RequireTables();
      ReadTopics();
      ReadDefinitions();
      if (count_messages) CountMessages();
      PrepareMessages();
    } catch (...) {
      messages_.reset();
      sqlite3_close(db_);
      throw;
    }
  }
  ~SqliteContainer() override {
    messages_.reset();
    sqlite3_close(db_);
  }

  std::string Kind() const override { return "rosbag2-sqlite"; }
  const std::vector<Topic>& Topics() const override { return topics_; }
  const std::vector<Notice>& Notices() const override { return notices_; }
  bool Next(Message* out) override;

 private:
  bool HasTable(const std::string& name);
  void RequireTables();
  void ReadTopics();
  void ReadDefinitions();
  void CountMessages();
  void PrepareMessages();

  std::string path_;
  sqlite3* db_ = nullptr;
  std::vector<Topic> topics_;
  std::unordered_map<std::int64_t, int> topic_index_;  // topics.id -> index in topics_
  std::vector<Notice> notices_;
  std::unique_ptr<Statement> messages_;
};

bool SqliteContainer::HasTable(const std::string& name) {
  Statement s(db_, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = '" + name + "'",
              path_);
  return s.Step();
}

void SqliteContainer::RequireTables() {
  for (const char* table : {"topics", "messages"}) {
    if (!HasTable(table)) {
      throw InputError(path_ + ": not a rosbag2 SQLite file: it has no table '" + table +
                       "' (rosbag2 writes tables topics and messages)");
    }
  }
}

void SqliteContainer::ReadTopics() {
  Statement s(db_, "SELECT id, name, type, serialization_format FROM topics ORDER BY id", path_);
  while (s.Step()) {
    Topic t;
    t.name = s.Text(1);
    t.type = s.Text(2);
    t.encoding_name = s.Text(3);
    t.encoding = t.encoding_name == "cdr" ? Encoding::kCdr : Encoding::kOther;
    if (t.encoding == Encoding::kOther) {
      notices_.push_back({path_, 0,
                          "topic '" + t.name + "': serialization_format '" + t.encoding_name +
                              "' is not cdr; its messages are not decoded"});
    }
    if (!topic_index_.emplace(s.Int(0), static_cast<int>(topics_.size())).second) {
      throw InputError(path_ + ": table topics: id " + std::to_string(s.Int(0)) + " twice");
    }
    topics_.push_back(std::move(t));
  }
}

void SqliteContainer::ReadDefinitions() {
  if (!HasTable("message_definitions")) return;  // rosbag2 before Iron: no definitions
  std::map<std::string, std::pair<std::string, std::string>> by_type;  // encoding, text
  Statement s(db_,
              "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions",
              path_);
  while (s.Step()) by_type[s.Text(0)] = {s.Text(1), s.Text(2)};
  for (Topic& t : topics_) {
    const auto it = by_type.find(t.type);
    if (it == by_type.end() || t.encoding != Encoding::kCdr) continue;
    if (it->second.first == "ros2msg") {
      t.definition = it->second.second;
    } else if (!it->second.second.empty()) {
      notices_.push_back({path_, 0,
                          "topic '" + t.name + "': its definition is in encoding '" +
                              it->second.first + "', not ros2msg; not used"});
    }
  }
}

void SqliteContainer::CountMessages() {
  Statement s(db_, "SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id", path_);
  while (s.Step()) {
    const auto it = topic_index_.find(s.Int(0));
    if (it != topic_index_.end()) topics_[it->second].message_count = s.Int(1);
  }
}

void SqliteContainer::PrepareMessages() {
  // rosbag2's index timestamp_idx gives (timestamp, id) order row by row; without it SQLite
  // would sort the whole table (blobs included) first, so read in id order instead.
  const std::string ordered =
      "SELECT topic_id, timestamp, data, id FROM messages "
      "ORDER BY timestamp, id";
  bool sorts = false;
  {
    Statement plan(db_, "EXPLAIN QUERY PLAN " + ordered, path_);
    while (plan.Step()) sorts = sorts || plan.Text(3).find("TEMP B-TREE") != std::string::npos;
  }
  if (sorts) {
    notices_.push_back({path_, 0,
                        "the messages table has no timestamp index: messages are read in the "
                        "order they were written (id), which rosbag2 keeps in time order"});
  }
  messages_ = std::make_unique<Statement>(
      db_, sorts ? "SELECT topic_id, timestamp, data, id FROM messages ORDER BY id" : ordered,
      path_);
}

bool SqliteContainer::Next(Message* out) {
  if (!messages_->Step()) return false;
  const std::int64_t topic_id = messages_->Int(0);
  const auto it = topic_index_.find(topic_id);
  if (it == topic_index_.end()) {
    throw InputError(path_ + ": table messages, id " + std::to_string(messages_->Int(3)) +
                     ": topic_id " + std::to_string(topic_id) + " is not in the topics table");
  }
  out->topic = it->second;
  out->log_time_ns = messages_->Int(1);
  out->offset = static_cast<std::uint64_t>(messages_->Int(3));
  out->data = messages_->Blob(2);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Split files read one after the other, their topics merged by name and type.

class SplitContainer : public Container {
 public:
  SplitContainer(std::string kind, std::vector<std::unique_ptr<Container>> parts,
                 std::vector<Notice> notices)
      : kind_(std::move(kind)), parts_(std::move(parts)), notices_(std::move(notices)) {
    maps_.resize(parts_.size());
    for (std::size_t i = 0; i < parts_.size(); ++i) MapTopics(i);
  }

  std::string Kind() const override { return kind_; }
  const std::vector<Topic>& Topics() const override { return topics_; }
  const std::vector<Notice>& Notices() const override {
    all_notices_ = notices_;
    for (const auto& part : parts_) {
      all_notices_.insert(all_notices_.end(), part->Notices().begin(), part->Notices().end());
    }
    return all_notices_;
  }
  bool Next(Message* out) override {
    while (current_ < parts_.size()) {
      if (parts_[current_]->Next(out)) {
        if (static_cast<std::size_t>(out->topic) >= maps_[current_].size()) MapTopics(current_);
        out->topic = maps_[current_][out->topic];
        return true;
      }
      ++current_;
    }
    return false;
  }
  // metadata.yaml's topics_with_message_count, where it has them, for topics of that name.
  void SetCounts(const std::map<std::string, std::uint64_t>& counts) {
    for (Topic& t : topics_) {
      const auto it = counts.find(t.name);
      if (it != counts.end()) t.message_count = it->second;
    }
  }

 private:
  // Maps part i's topics (those not mapped yet) onto the merged list.
  void MapTopics(std::size_t i) {
    const auto& topics = parts_[i]->Topics();
    for (std::size_t k = maps_[i].size(); k < topics.size(); ++k) {
      const Topic& t = topics[k];
      int merged = -1;
      for (std::size_t m = 0; m < topics_.size(); ++m) {
        if (topics_[m].name == t.name && topics_[m].type == t.type) merged = static_cast<int>(m);
      }
      if (merged < 0) {
        merged = static_cast<int>(topics_.size());
        topics_.push_back(t);
      } else {
        topics_[merged].message_count += t.message_count;
        if (topics_[merged].definition.empty()) topics_[merged].definition = t.definition;
      }
      maps_[i].push_back(merged);
    }
  }

  std::string kind_;
  std::vector<std::unique_ptr<Container>> parts_;
  std::vector<std::vector<int>> maps_;
  std::vector<Topic> topics_;
  std::vector<Notice> notices_;
  mutable std::vector<Notice> all_notices_;
  std::size_t current_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Folders.

// "rosbag2-sqlite" / "rosbag2-mcap" by a file's first bytes, else "".
std::string FileKind(const std::string& path) {
  const std::string prefix = internal::ReadPrefix(path, 16);
  if (prefix.size() >= kMcapMagic.size() && prefix.compare(0, 8, kMcapMagic) == 0) {
    return "rosbag2-mcap";
  }
  if (prefix == kSqliteMagic) return "rosbag2-sqlite";
  return "";
}

std::unique_ptr<Container> OpenPart(const std::string& path, const std::string& kind,
                                    const OpenOptions& options, bool count) {
  if (kind == "rosbag2-mcap") return OpenMcap(path, options, "rosbag2-mcap");
  return std::make_unique<SqliteContainer>(path, count);
}

struct Metadata {
  std::string storage;
  std::vector<std::string> files;  // resolved paths, in order
  std::map<std::string, std::uint64_t> counts;
};

std::string Field(const YAML::Node& map, const char* key, const std::string& file,
                  const std::string& where) {
  const YAML::Node node = map[key];
  if (!node || !node.IsScalar()) {
    throw InputError(Where(file, node ? node.Mark().line + 1 : map.Mark().line + 1, where + key) +
                     "a string expected");
  }
  return node.as<std::string>();
}

Metadata ReadMetadata(const std::string& folder) {
  const std::string file = (fs::path(folder) / "metadata.yaml").string();
  const std::string info = "rosbag2_bagfile_information.";
  Metadata meta;
  try {
    const YAML::Node root = YAML::LoadFile(file)["rosbag2_bagfile_information"];
    if (!root || !root.IsMap()) {
      throw InputError(Where(file, 1, "rosbag2_bagfile_information") + "a map expected");
    }
    meta.storage = Field(root, "storage_identifier", file, info);
    for (const char* key : {"compression_format", "compression_mode"}) {
      if (root[key] && root[key].IsScalar() && !root[key].as<std::string>().empty()) {
        throw InputError(Where(file, root[key].Mark().line + 1, info + key) + "'" +
                         root[key].as<std::string>() +
                         "': compressed rosbag2 recordings are not read; decompress it first");
      }
    }
    const YAML::Node paths = root["relative_file_paths"];
    if (!paths || !paths.IsSequence() || paths.size() == 0) {
      throw InputError(Where(file, root.Mark().line + 1, info + "relative_file_paths") +
                       "a non-empty list of the recording's files expected");
    }
    for (std::size_t i = 0; i < paths.size(); ++i) {
      const std::string name = paths[i].as<std::string>();
      fs::path p = fs::path(folder) / name;
      // rosbag2 before Galactic wrote the folder's own name in front of each file.
      if (!fs::exists(p) && fs::exists(fs::path(folder) / fs::path(name).filename())) {
        p = fs::path(folder) / fs::path(name).filename();
      }
      if (!fs::is_regular_file(p)) {
        throw InputError(Where(file, paths[i].Mark().line + 1,
                               info + "relative_file_paths[" + std::to_string(i) + "]") +
                         "split file '" + name + "' is missing (looked for " + p.string() + ")");
      }
      meta.files.push_back(p.string());
    }
    const YAML::Node topics = root["topics_with_message_count"];
    if (topics && topics.IsSequence()) {
      for (const YAML::Node& t : topics) {
        if (t["topic_metadata"] && t["topic_metadata"]["name"] && t["message_count"]) {
          meta.counts[t["topic_metadata"]["name"].as<std::string>()] +=
              t["message_count"].as<std::uint64_t>();
        }
      }
    }
  } catch (const YAML::Exception& e) {
    throw InputError(Where(file, e.mark.line + 1) + e.msg);
  }
  return meta;
}

// The split index of a rosbag2 file name: "rec_12.db3" -> 12 (-1 when it has none).
long SplitIndex(const std::string& name) {
  const std::size_t dot = name.rfind('.');
  const std::string stem = name.substr(0, dot);
  const std::size_t underscore = stem.rfind('_');
  if (underscore == std::string::npos || underscore + 1 == stem.size()) return -1;
  const std::string digits = stem.substr(underscore + 1);
  if (!std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return -1;
  }
  return digits.size() > 9 ? -1 : std::stol(digits);
}

// The recording files of a folder without metadata.yaml, in split order, all of one kind.
std::vector<std::string> FilesWithoutMetadata(const std::string& folder, std::string* kind) {
  std::vector<std::pair<long, std::string>> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string k = FileKind(entry.path().string());
    if (k.empty()) continue;
    if (!kind->empty() && k != *kind) {
      throw InputError(folder +
                       ": holds both .db3 and .mcap recording files and no "
                       "metadata.yaml to say which belong to the recording");
    }
    *kind = k;
    files.emplace_back(SplitIndex(entry.path().filename().string()), entry.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> out;
  for (auto& f : files) out.push_back(std::move(f.second));
  return out;
}

}  // namespace

std::unique_ptr<Container> OpenRosbag2Sqlite(const std::string& path, const OpenOptions& options) {
  (void)options;  // SQLite keeps a file whole; a damaged one is an InputError
  return std::make_unique<SqliteContainer>(path, true);
}

std::optional<std::string> Rosbag2FolderKind(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return std::nullopt;
  const fs::path meta = fs::path(folder) / "metadata.yaml";
  if (fs::is_regular_file(meta, ec)) {
    try {
      const YAML::Node root = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
      const std::string id = root["storage_identifier"].as<std::string>();
      if (id == "sqlite3") return "rosbag2-sqlite";
      if (id == "mcap") return "rosbag2-mcap";
    } catch (const YAML::Exception&) {
    }
    return std::nullopt;
  }
  std::string kind;
  try {
    if (FilesWithoutMetadata(folder, &kind).empty()) return std::nullopt;
  } catch (const InputError&) {
    return std::nullopt;
  }
  return kind;
}

std::unique_ptr<Container> OpenRosbag2Folder(const std::string& folder,
                                             const OpenOptions& options) {
  std::vector<Notice> notices;
  std::vector<std::string> files;
  std::string kind;
  Metadata meta;
  const bool has_metadata = fs::is_regular_file(fs::path(folder) / "metadata.yaml");
  if (has_metadata) {
    meta = ReadMetadata(folder);
    if (meta.storage != "sqlite3" && meta.storage != "mcap") {
      throw InputError(Where((fs::path(folder) / "metadata.yaml").string(), 0,
                             "rosbag2_bagfile_information.storage_identifier") +
                       "'" + meta.storage + "': the storage plugins read are sqlite3 and mcap");
    }
    kind = meta.storage == "mcap" ? "rosbag2-mcap" : "rosbag2-sqlite";
    files = meta.files;
  } else {
    files = FilesWithoutMetadata(folder, &kind);
    if (files.empty()) {
      throw InputError(folder +
                       ": not a rosbag2 recording: no metadata.yaml and no .db3 or .mcap "
                       "recording files");
    }
    notices.push_back({folder, 0,
                       "no metadata.yaml (rosbag2 writes it when a recording ends): read its " +
                           std::to_string(files.size()) +
                           " recording files in the order of their split index"});
  }
  std::vector<std::unique_ptr<Container>> parts;
  for (const std::string& f : files) {
    const std::string k = FileKind(f);
    if (k != kind) {
      throw InputError(f + ": byte 0: not " +
                       std::string(kind == "rosbag2-mcap" ? "an MCAP file" : "a SQLite database") +
                       " as the recording's storage says");
    }
    parts.push_back(OpenPart(f, kind, options, !has_metadata));
  }
  auto out = std::make_unique<SplitContainer>(kind, std::move(parts), std::move(notices));
  if (has_metadata) out->SetCounts(meta.counts);
  return out;
}

}  // namespace vergence::recording
