#include "pbrt/lexer.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "texbake/error.h"

namespace texbake::pbrt {

std::string describe(const Token& t) {
    switch (t.kind) {
        case Token::String: return "the string \"" + t.text + "\"";
        case Token::Number: return "the number " + t.text;
        case Token::Word: return "\"" + t.text + "\"";
        case Token::Open: return "\"[\"";
        case Token::Close: return "\"]\"";
    }
    return "?";
}

namespace {

/// True if `s` is well-formed UTF-8 (names and file names go into JSON).
bool validUtf8(const std::string& s) {
    for (size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        size_t n = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : 9;
        if (n == 9 || i + n >= s.size()) return false;
        if (n == 1 && c < 0xC2) return false;  // overlong
        uint32_t cp = n == 0 ? c : n == 1 ? c & 0x1F : n == 2 ? c & 0x0F : c & 0x07;
        for (size_t k = 1; k <= n; ++k) {
            const unsigned char d = static_cast<unsigned char>(s[i + k]);
            if ((d >> 6) != 0x2) return false;
            cp = (cp << 6) | (d & 0x3F);
        }
        if ((n == 2 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) || (n == 3 && (cp < 0x10000 || cp > 0x10FFFF)))
            return false;
        i += n + 1;
    }
    return true;
}

}  // namespace

std::vector<Token> tokenize(const std::string& text, const std::string& file) {
    std::vector<Token> out;
    int line = 1, col = 1;
    size_t i = 0;
    auto advance = [&](size_t k) {
        for (size_t j = 0; j < k && i < text.size(); ++j, ++i) {
            if (text[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
    };
    while (i < text.size()) {
        const char c = text[i];
        if (std::isspace(static_cast<unsigned char>(c))) {
            advance(1);
            continue;
        }
        if (c == '#') {
            while (i < text.size() && text[i] != '\n') advance(1);
            continue;
        }
        Token t{Token::Word, "", 0, {file, line, col}};
        if (c == '[' || c == ']') {
            t.kind = c == '[' ? Token::Open : Token::Close;
            t.text = std::string(1, c);
            advance(1);
        } else if (c == '"') {
            t.kind = Token::String;
            advance(1);
            for (;;) {
                if (i >= text.size() || text[i] == '\n')
                    throw Error(t.loc.str(), "syntax error: string not closed on its line (a \" is missing)");
                char d = text[i];
                if (d == '"') {
                    advance(1);
                    break;
                }
                if (d == '\\' && i + 1 < text.size()) {
                    const char e = text[i + 1];
                    d = e == 'n' ? '\n' : e == 't' ? '\t' : e;
                    advance(1);
                }
                t.text.push_back(d);
                advance(1);
            }
            if (!validUtf8(t.text)) throw Error(t.loc.str(), "syntax error: the string is not valid UTF-8");
        } else {
            const size_t start = i;
            while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])) && text[i] != '[' &&
                   text[i] != ']' && text[i] != '"' && text[i] != '#')
                advance(1);
            t.text = text.substr(start, i - start);
            const char first = t.text[0];
            if (std::isdigit(static_cast<unsigned char>(first)) || first == '-' || first == '+' || first == '.') {
                char* end = nullptr;
                t.number = std::strtod(t.text.c_str(), &end);
                if (end != t.text.c_str() + t.text.size() || !std::isfinite(t.number))
                    throw Error(t.loc.str(), "syntax error: \"" + t.text + "\" is not a finite number");
                t.kind = Token::Number;
            } else {
                for (char d : t.text)
                    if (!(std::isalnum(static_cast<unsigned char>(d)) || d == '_'))
                        throw Error(t.loc.str(), "syntax error: unexpected \"" + t.text + "\"");
            }
        }
        out.push_back(std::move(t));
    }
    return out;
}

}  // namespace texbake::pbrt
