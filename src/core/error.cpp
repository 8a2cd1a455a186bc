#include "texbake/error.h"

#include <algorithm>
#include <cctype>
#include <cstdint>

namespace texbake {

// Optimal string alignment distance: insertions, deletions, substitutions and
// transpositions of neighbours ("drak" is one edit from "dark"), ignoring case.
static size_t editDistance(const std::string& a, const std::string& b) {
    const size_t n = a.size(), m = b.size();
    std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
    auto same = [](char x, char y) { return std::tolower(uint8_t(x)) == std::tolower(uint8_t(y)); };
    for (size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (size_t i = 1; i <= n; ++i)
        for (size_t j = 1; j <= m; ++j) {
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
            if (i > 1 && j > 1 && same(a[i - 1], b[j - 2]) && same(a[i - 2], b[j - 1]))
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    return d[n][m];
}

std::string closestMatch(const std::string& word, const std::string* candidates, size_t count) {
    std::string best;
    size_t bestDist = std::string::npos;
    for (size_t i = 0; i < count; ++i) {
        size_t d = editDistance(word, candidates[i]);
        if (d < bestDist) {
            bestDist = d;
            best = candidates[i];
        }
    }
    // A plausible misspelling: at most a third of the letters wrong (min 1, max 3).
    size_t allowed = std::clamp<size_t>(word.size() / 3, 1, 3);
    // Never suggest a word that shares no letter in place ("q" → "m").
    return bestDist <= allowed && bestDist < word.size() ? best : std::string();
}

// An option in a where or message: kOpen NAME kSep VALUE kClose.
namespace {
constexpr char kOpen = '\x1e', kSep = '\x1f', kClose = '\x1d';
}  // namespace

std::string spellOptions(const std::string& text, const OptionSpelling& spell) {
    std::string out;
    size_t i = 0;
    for (size_t open; (open = text.find(kOpen, i)) != std::string::npos;) {
        const size_t sep = text.find(kSep, open), close = text.find(kClose, open);
        if (sep == std::string::npos || close == std::string::npos || sep > close) break;
        out += text.substr(i, open - i);
        out += spell(text.substr(open + 1, sep - open - 1), text.substr(sep + 1, close - sep - 1));
        i = close + 1;
    }
    return out + text.substr(i);
}

namespace {
std::string plainSpelling(const std::string& name, const std::string& value) {
    return value.empty() ? name : name + " " + value;
}

std::string joined(const std::string& where, const std::string& what) { return where.empty() ? what : where + ": " + what; }
}  // namespace

std::string option(const std::string& name, const std::string& value) {
    return kOpen + name + kSep + value + kClose;
}

Error::Error(std::string where, const std::string& what)
    : std::runtime_error(joined(spellOptions(where, plainSpelling), spellOptions(what, plainSpelling))),
      rawWhere_(std::move(where)), rawMessage_(what),
      where_(spellOptions(rawWhere_, plainSpelling)), message_(spellOptions(rawMessage_, plainSpelling)) {}

std::string Error::spelled(const OptionSpelling& spell) const {
    return joined(spellOptions(rawWhere_, spell), spellOptions(rawMessage_, spell));
}

std::string didYouMean(const std::string& suggestion) {
    return suggestion.empty() ? std::string() : "; did you mean \"" + suggestion + "\"?";
}

}  // namespace texbake
