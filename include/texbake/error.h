#pragma once
// texbake's one exception type. Every error the user can cause is thrown as
// texbake::Error and carries where it happened: a file, a JSON Pointer into
// the graph (e.g. "/nodes/checks/aamode"), or a file with line:column for
// JSON syntax errors, or a run option. main() prints
// "texbake: error: <where>: <what>".

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace texbake {

/// A run option named in an error's where or message, by the library's name
/// for it (RenderOptions' field: "region", "node" with the value "NAME"). A
/// front end spells it its own way (Error::spelled: the command line writes
/// --region, --node NAME); what(), where() and message() spell it
/// "NAME VALUE". The library names no command-line flag itself.
std::string option(const std::string& name, const std::string& value = "");

/// How a front end writes a run option (name, value as option() took them).
using OptionSpelling = std::function<std::string(const std::string& name, const std::string& value)>;
/// TEXT (an Error's rawWhere or rawMessage) with its options spelled by `spell`.
std::string spellOptions(const std::string& text, const OptionSpelling& spell);

class Error : public std::runtime_error {
  public:
    /// `where` may be empty; `what` is one sentence without a trailing period.
    Error(std::string where, const std::string& what);

    const std::string& where() const { return where_; }
    const std::string& message() const { return message_; }
    /// "<where>: <what>" with its run options spelled by `spell`.
    std::string spelled(const OptionSpelling& spell) const;
    /// Where and what as thrown, their options unspelled (to wrap in another Error).
    const std::string& rawWhere() const { return rawWhere_; }
    const std::string& rawMessage() const { return rawMessage_; }

  private:
    std::string rawWhere_, rawMessage_;
    std::string where_, message_;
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
