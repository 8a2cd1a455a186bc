#pragma once
// pbrt's scene format as tokens: quoted strings, numbers, [ ], bare words,
// # comments; each token with the file:line:column it starts at.

#include <string>
#include <vector>

namespace texbake::pbrt {

/// Where a token or directive is.
struct Loc {
    std::string file;
    int line = 0, col = 0;
    std::string str() const { return file + ":" + std::to_string(line) + ":" + std::to_string(col); }
    /// file:line, for errors that concern a whole directive.
    std::string at() const { return file + ":" + std::to_string(line); }
};

struct Token {
    enum Kind { String, Number, Word, Open, Close } kind;
    std::string text;
    double number = 0;
    Loc loc;
};

/// A token as an error names it: `the string "x"`, `the number 3`, ...
std::string describe(const Token& t);

/// The tokens of `text`; `file` labels their locations. Throws a syntax
/// error (file:line:column) on an unclosed string, a string that is not
/// UTF-8, a malformed number or a stray character.
std::vector<Token> tokenize(const std::string& text, const std::string& file);

}  // namespace texbake::pbrt
