// The text formats of core/text_formats.h: sizes WxH, windows X0,Y0,X1,Y1,
// parts K/N. The expected values are the texts' own numbers, read by the
// rules the header states (decimal digits only, the separators, the bounds).

#include <doctest/doctest.h>

#include "core/text_formats.h"

using namespace texbake;

TEST_CASE("sizes: WxH or WXH, positive, each side at most 2^20; formatted as WxH") {
    PixelSize s;
    std::string why;
    CHECK(parseSize("256x128", s, why));
    CHECK((s.width == 256 && s.height == 128));
    CHECK(parseSize("256X128", s, why));
    CHECK((s.width == 256 && s.height == 128));
    CHECK(parseSize("1048576x1", s, why));
    CHECK(formatSize({640, 480}) == "640x480");
    for (const char* bad : {"", "x", "256", "256x", "x128", "0x5", "5x0", "-5x5", "+5x5", " 5x5", "5x5 ", "5x5x5",
                            "5,5", "1e3x5", "999999999999999999999x5"}) {
        INFO(bad);
        CHECK_FALSE(parseSize(bad, s, why));
        CHECK(why == std::string(bad) + " is not WxH with positive integers, e.g. 512x512");
    }
    CHECK_FALSE(parseSize("1048577x4", s, why));
    CHECK(why == "each side must be at most 1048576 pixels, as in /resolution (1048577 is larger)");
    CHECK_FALSE(parseSize("4x99999999999", s, why));  // read whole, not wrapped to an int
    CHECK(why == "each side must be at most 1048576 pixels, as in /resolution (99999999999 is larger)");
}

TEST_CASE("windows: X0,Y0,X1,Y1 with 0 <= X0 < X1, 0 <= Y0 < Y1; formatted as written") {
    PixelRect r;
    std::string why;
    CHECK(parseRect("0,8,16,24", r, why));
    CHECK((r.x0 == 0 && r.y0 == 8 && r.x1 == 16 && r.y1 == 24));
    CHECK(formatRect({1, 2, 3, 4}) == "1,2,3,4");
    CHECK(parseRect(formatRect({7, 0, 9, 2147483647}), r, why));
    CHECK(r.y1 == 2147483647);
    for (const char* bad : {"", "1,2,3", "1,2,3,4,5", "5,5,5,9", "5,9,6,9", "-1,0,4,4", "1,2,3,4x", "1, 2,3,4",
                            "0,0,2147483648,4"}) {
        INFO(bad);
        CHECK_FALSE(parseRect(bad, r, why));
        CHECK(why == std::string(bad) +
                         " is not X0,Y0,X1,Y1 with 0 <= X0 < X1 and 0 <= Y0 < Y1 (pixels, X1 and Y1 exclusive)");
    }
}

TEST_CASE("parts: K/N with 0 <= K < N") {
    Part p;
    std::string why;
    CHECK(parsePart("0/1", p, why));
    CHECK((p.k == 0 && p.n == 1));
    CHECK(parsePart("3/4", p, why));
    CHECK((p.k == 3 && p.n == 4));
    for (const char* bad : {"", "1", "/2", "2/2", "0/0", "-1/2", "1/2/3", "1/x"}) {
        INFO(bad);
        CHECK_FALSE(parsePart(bad, p, why));
        CHECK(why == std::string(bad) + " is not K/N with 0 <= K < N");
    }
}
