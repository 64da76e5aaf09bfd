// Atomic output files: content is written to a temporary file in the destination's
// folder and renamed over the destination only when complete, so a failing or killed
// command never leaves a partial file that looks finished.
//
// Durable writes also survive a crash of the machine: the temporary file is fsync'ed
// before the rename and the folder after it (batch records that a resumed run trusts).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vergence {

enum class Durability {
  kAtomic,   // temporary file + rename: readers see the old or the new file, never a part
  kDurable,  // also fsync the file before the rename and the folder after it
};

// Writes `content` to `path` atomically. The path "-" writes to standard output.
// Throws InputError when the folder does not exist or cannot be written.
void WriteFileAtomic(const std::string& path, std::string_view content,
                     Durability durability = Durability::kAtomic);
// The same for binary content (PNG bytes).
void WriteFileAtomic(const std::string& path, const std::vector<uint8_t>& bytes,
                     Durability durability = Durability::kAtomic);

// WriteFileAtomic(path, content, Durability::kDurable).
void WriteFileDurable(const std::string& path, std::string_view content);

// Reads a whole file; throws InputError naming the path when it cannot be read.
std::string ReadFile(const std::string& path);

// A temporary path next to `path` (same folder, unique per process and call).
std::string TemporaryPathFor(const std::string& path);

// Renames `from` over `to`; throws InputError on failure (and removes `from`).
void CommitFile(const std::string& from, const std::string& to);

}  // namespace vergence
