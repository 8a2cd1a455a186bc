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

std::string didYouMean(const std::string& suggestion) {
    return suggestion.empty() ? std::string() : "; did you mean \"" + suggestion + "\"?";
}

}  // namespace texbake
