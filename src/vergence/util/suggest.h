// "Did you mean ...?": the nearest known words to a mistyped one, and the one parser of
// enumerated values ("model sampeld") that every command and file format uses.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace vergence::util {

// Optimal-string-alignment edit distance: insertions, deletions, substitutions and
// transpositions of adjacent characters each cost 1 ("sampeld" -> "sampled" is 1).
// ASCII case-insensitive.
std::size_t EditDistance(const std::string& a, const std::string& b);

// The candidates close enough to `word` to be what was meant, nearest first (ties in the
// candidates' order): distance at most max(1, (length of word) / 4), or `word` a prefix
// of the candidate of at least 3 characters ("stab" -> "stability-map"). At most
// `max_count`; none when `word` is itself a candidate.
std::vector<std::string> Suggestions(const std::string& word,
                                     const std::vector<std::string>& candidates,
                                     std::size_t max_count = 4);

// "; did you mean 'a'?", "; did you mean 'a' or 'b'?" or "" (no candidate is close).
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

// "a, b or c".
std::string OneOf(const std::vector<std::string>& choices);

// The index of `text` in `choices`; otherwise throws InputError
// "WHAT: expected a, b or c, got 'TEXT'; did you mean 'b'?" (no "WHAT: " when empty). A
// parameter's name as WHAT ("dictionary", "camera-frame": a word) makes it the error's
// parameter (util/error.h; '-' as '_').
std::size_t ParseChoice(const std::string& what, const std::string& text,
                        const std::vector<std::string>& choices);

}  // namespace vergence::util
