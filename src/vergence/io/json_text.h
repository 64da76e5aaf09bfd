// The one reader of JSON text that users write or other tools produce (rigs, covariance
// documents, batch manifests): strict where nlohmann is lenient, clear where it is terse.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace vergence::io {

// Parses JSON text from `source` (a file name, for messages). `//` and `/* */` comments are
// allowed (manifests carry them); unknown keys are the caller's business. Throws InputError
//   "SOURCE:LINE: not valid JSON (...)" for malformed text, and
//   "SOURCE: field 'a.b.key': duplicate key (an object names it twice)" where nlohmann would
//   silently keep the last of two equal keys.
nlohmann::json ParseJson(const std::string& text, const std::string& source);

}  // namespace vergence::io
