#pragma once
// texbake's one exception type. Every error the user can cause is thrown as
// texbake::Error and carries where it happened: a file, a JSON Pointer into
// the graph (e.g. "/nodes/checks/aamode"), or a file with line:column for
// JSON syntax errors. main() prints "texbake: error: <where>: <what>".

#include <stdexcept>
#include <string>
#include <vector>

namespace texbake {

class Error : public std::runtime_error {
  public:
    /// `where` may be empty; `what` is one sentence without a trailing period.
    Error(std::string where, const std::string& what)
        : std::runtime_error(where.empty() ? what : where + ": " + what),
          where_(std::move(where)), message_(what) {}

    const std::string& where() const { return where_; }
    const std::string& message() const { return message_; }

  private:
    std::string where_;
    std::string message_;
};

/// The candidate closest to `word` by edit distance, or "" when none is
/// close enough to be a plausible misspelling.
std::string closestMatch(const std::string& word, const std::string* candidates, size_t count);

template <typename Container>
std::string closestMatch(const std::string& word, const Container& c) {
    std::vector<std::string> v(std::begin(c), std::end(c));
    return closestMatch(word, v.data(), v.size());
}

/// "; did you mean \"x\"?" or "" — ready to append to a message.
std::string didYouMean(const std::string& suggestion);

/// didYouMean of the candidate closest to `word` (closestMatch).
template <typename Container>
std::string didYouMean(const std::string& word, const Container& candidates) {
    return didYouMean(closestMatch(word, candidates));
}

}  // namespace texbake
