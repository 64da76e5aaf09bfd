#include "vergence/util/suggest.h"

#include <algorithm>
#include <cctype>
#include <numeric>

#include "vergence/util/error.h"

namespace vergence::util {
namespace {

char Lower(char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); }

bool IsPrefixOf(const std::string& word, const std::string& of) {
  if (word.size() > of.size()) return false;
  for (std::size_t i = 0; i < word.size(); ++i) {
    if (Lower(word[i]) != Lower(of[i])) return false;
  }
  return true;
}

}  // namespace

std::size_t EditDistance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  // Three rows of the dynamic programme: i-2, i-1, i (the transposition looks two back).
  std::vector<std::size_t> two(m + 1), prev(m + 1), cur(m + 1);
  std::iota(prev.begin(), prev.end(), std::size_t{0});
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const bool same = Lower(a[i - 1]) == Lower(b[j - 1]);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
      if (i > 1 && j > 1 && Lower(a[i - 1]) == Lower(b[j - 2]) &&
          Lower(a[i - 2]) == Lower(b[j - 1])) {
        cur[j] = std::min(cur[j], two[j - 2] + 1);
      }
    }
    std::swap(two, prev);
    std::swap(prev, cur);
  }
  return prev[m];
}

std::vector<std::string> Suggestions(const std::string& word,
                                     const std::vector<std::string>& candidates,
                                     std::size_t max_count) {
  if (word.empty()) return {};
  const std::size_t limit = std::max<std::size_t>(1, word.size() / 4);
  struct Scored {
    std::size_t distance, order;
    const std::string* text;
  };
  std::vector<Scored> close;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const std::string& c = candidates[k];
    if (c == word) return {};
    std::size_t d = EditDistance(word, c);
    // A long enough prefix is as good as one typo: "--thr" for "--threads".
    if (word.size() >= 3 && IsPrefixOf(word, c)) d = std::min<std::size_t>(d, 1);
    if (d <= limit && d < c.size()) close.push_back({d, k, &c});
  }
  std::stable_sort(close.begin(), close.end(),
                   [](const Scored& x, const Scored& y) { return x.distance < y.distance; });
  std::vector<std::string> out;
  for (const Scored& s : close) {
    if (out.size() == max_count) break;
    if (std::find(out.begin(), out.end(), *s.text) == out.end()) out.push_back(*s.text);
  }
  return out;
}

std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::vector<std::string> near = Suggestions(word, candidates);
  if (near.empty()) return "";
  std::vector<std::string> quoted;
  for (const std::string& s : near) quoted.push_back("'" + s + "'");
  return "; did you mean " + OneOf(quoted) + "?";
}

std::string OneOf(const std::vector<std::string>& choices) {
  std::string out;
  for (std::size_t k = 0; k < choices.size(); ++k) {
    if (k > 0) out += k + 1 == choices.size() ? " or " : ", ";
    out += choices[k];
  }
  return out;
}

std::size_t ParseChoice(const std::string& what, const std::string& text,
                        const std::vector<std::string>& choices) {
  for (std::size_t k = 0; k < choices.size(); ++k) {
    if (choices[k] == text) return k;
  }
  const std::string expected =
      "expected " + OneOf(choices) + ", got '" + text + "'" + DidYouMean(text, choices);
  // A parameter's name ("dictionary", "camera-frame") is a parameter reference (util/error.h).
  if (!what.empty() &&
      what.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos) {
    std::string name = what;
    std::replace(name.begin(), name.end(), '-', '_');
    throw InputError(Parameter{name}, expected);
  }
  throw InputError((what.empty() ? "" : what + ": ") + expected);
}

}  // namespace vergence::util
