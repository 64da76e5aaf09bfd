#include "vergence/io/json_text.h"

#include <algorithm>
#include <set>
#include <vector>

#include "vergence/util/error.h"

namespace vergence::io {

using nlohmann::json;

json ParseJson(const std::string& text, const std::string& source) {
  // Per open object or array: the keys seen so far and the key being read, or the index of
  // the element being read (for the path, "experiments[2].params.x").
  struct Open {
    bool array = false;
    int index = -1;
    std::set<std::string> keys;
    std::string key;
  };
  std::vector<Open> open;
  std::string duplicate;
  // A value, object or array starting inside an array is its next element.
  auto element = [&] {
    if (!open.empty() && open.back().array) ++open.back().index;
  };
  json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    if (ev == json::parse_event_t::object_start || ev == json::parse_event_t::array_start) {
      element();
      open.emplace_back();
      open.back().array = ev == json::parse_event_t::array_start;
    }
    if ((ev == json::parse_event_t::object_end || ev == json::parse_event_t::array_end) &&
        !open.empty()) {
      open.pop_back();
    }
    if (ev == json::parse_event_t::value) element();
    if (ev == json::parse_event_t::key && !open.empty() && duplicate.empty()) {
      const std::string k = parsed.get<std::string>();
      open.back().key = k;
      if (!open.back().keys.insert(k).second) {
        for (const Open& o : open) {
          if (o.array) {
            duplicate += "[" + std::to_string(o.index) + "]";
          } else {
            duplicate += (duplicate.empty() ? "" : ".") + o.key;
          }
        }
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
    // e.what() is "[json.exception.parse_error.101] parse error at ...": without the tag.
    const std::string what = e.what();
    const size_t p = what.find("] ");
    throw InputError(Where(source, line) + "not valid JSON (" +
                     (p == std::string::npos ? what : what.substr(p + 2)) + ")");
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
