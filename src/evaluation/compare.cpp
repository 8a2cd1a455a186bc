#include "texbake/compare.h"

#include <cmath>
#include <filesystem>

#include "texbake/error.h"
#include "io/read.h"

namespace texbake {

FloatImage readFloatImage(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error(path, "is a directory, not an image");
    io::ImageReader in(path, path, "cannot read image");
    const io::ImageHeader& h = in.header();
    FloatImage img;
    img.width = h.width;
    img.height = h.height;
    img.channels = h.channels;
    img.channelNames = h.channelNames;
    if (double(img.width) * img.height * img.channels > 4e9) throw Error(path, "image too large to compare");
    img.values.resize(size_t(img.width) * img.height * img.channels);
    in.read(img.channels, DType::Float, img.values.data());
    return img;
}

CompareResult compareImages(const FloatImage& a, const FloatImage& b, const CompareThresholds& t) {
    CompareResult r;
    const size_t pixels = size_t(a.width) * a.height;
    r.pixels = (long long)pixels;
    double sumAbs = 0, sum2 = 0;
    r.maxError = -1;
    for (size_t p = 0; p < pixels; ++p) {
        bool warn = false, fail = false;
        for (int c = 0; c < a.channels; ++c) {
            double va = a.values[p * a.channels + c], vb = b.values[p * a.channels + c];
            double e = std::abs(va - vb);
            if (std::isnan(va) != std::isnan(vb)) e = HUGE_VAL;  // NaN against a number
            else if (std::isnan(e)) e = 0;                       // NaN against NaN, or inf − inf
            sumAbs += e;
            sum2 += e * e;
            if (e > r.maxError) {
                r.maxError = e;
                r.maxX = int(p % a.width);
                r.maxY = int(p / a.width);
                r.maxChannel = c;
            }
            warn |= e > t.warn;
            fail |= e > t.fail;
        }
        r.warnPixels += warn;
        r.failPixels += fail;
    }
    if (r.maxError < 0) r.maxError = 0;
    const double n = double(pixels) * a.channels;
    r.meanError = n > 0 ? sumAbs / n : 0;
    r.rmsError = n > 0 ? std::sqrt(sum2 / n) : 0;
    r.psnr = r.rmsError > 0 ? 20 * std::log10(1 / r.rmsError) : HUGE_VAL;
    auto over = [&](long long count, double percent) { return double(count) > percent / 100.0 * double(pixels); };
    if (r.failPixels <= t.allowFailures) r.verdict = CompareResult::Pass;
    else if (over(r.failPixels, t.failPercent) || r.maxError > t.hardFail) r.verdict = CompareResult::Fail;
    else if (over(r.warnPixels, t.warnPercent) || r.maxError > t.hardWarn) r.verdict = CompareResult::Warn;
    else r.verdict = CompareResult::Pass;
    return r;
}

}  // namespace texbake
