#include "vergence/io/json_text.h"

#include <algorithm>
#include <set>
#include <vector>

#include "vergence/util/error.h"

namespace vergence::io {

using nlohmann::json;

json ParseJson(const std::string& text, const std::string& source) {
  // Per open object: the keys seen so far and the key being read (for the path).
  struct Open {
    std::set<std::string> keys;
    std::string key;
  };
  std::vector<Open> open;
  std::string duplicate;
  json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    if (ev == json::parse_event_t::object_start) open.emplace_back();
    if (ev == json::parse_event_t::object_end && !open.empty()) open.pop_back();
    if (ev == json::parse_event_t::key && !open.empty() && duplicate.empty()) {
      const std::string k = parsed.get<std::string>();
      open.back().key = k;
      if (!open.back().keys.insert(k).second) {
        for (const Open& o : open) duplicate += (duplicate.empty() ? "" : ".") + o.key;
      }
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, cb, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    int line = 1;
    for (size_t i = 0; i < std::min<size_t>(e.byte, text.size()); ++i) line += text[i] == '\n';
    const std::string what = e.what();
    const size_t p = what.find("error");
    throw InputError(Where(source, line) + "not valid JSON (" +
                     (p == std::string::npos ? what : what.substr(p)) + ")");
  } catch (const json::out_of_range& e) {
    // A number beyond double's range ("1e999"): nlohmann refuses it without a position.
    const std::string what = e.what();
    const size_t p = what.find("] ");
    throw InputError(Where(source) + "not valid JSON (" +
                     (p == std::string::npos ? what : what.substr(p + 2)) +
                     "; every number must be finite)");
  }
  if (!duplicate.empty()) {
    throw InputError(Where(source, 0, duplicate) + "duplicate key (an object names it twice)");
  }
  return j;
}

}  // namespace vergence::io
