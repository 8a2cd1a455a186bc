#include "texbake/error.h"

#include <algorithm>
#include <cctype>

namespace texbake {

static size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            size_t up = row[j];
            bool same = std::tolower(a[i - 1]) == std::tolower(b[j - 1]);
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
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
    return bestDist <= allowed ? best : std::string();
}

std::string didYouMean(const std::string& suggestion) {
    return suggestion.empty() ? std::string() : "; did you mean \"" + suggestion + "\"?";
}

}  // namespace texbake
