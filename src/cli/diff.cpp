// texbake diff: idiff's comparison, metrics, verdict and exit codes (0
// match, 1 warning, 2 failure or a malformed command line, 3 size mismatch,
// 4 a file that cannot be read or written).

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <iostream>

#include "cli/cli.h"
#include "core/atomic_files.h"
#include "io/formats.h"
#include "texbake/bake.h"
#include "texbake/compare.h"
#include "texbake/error.h"

namespace texbake::cli {

namespace {

struct DiffArgs {
    std::string a, b, output;
    CompareThresholds t;
    double scale = 1;
    bool abs = false, json = false, quiet = false;
};

std::string channelName(const FloatImage& img, int c) {
    return c < int(img.channelNames.size()) && !img.channelNames[c].empty() ? img.channelNames[c] : std::to_string(c);
}

/// Writes a float image: as float where the format holds it, else as 8-bit
/// linear values clamped to [0, 1].
void writeDiffImage(const std::string& path, const BakedImage& d) {
    const io::ImageFormat* f = io::formatForPath(path);
    if (f && io::holds(*f, DType::Float)) {
        writeImageAtomic(path, d, WriteOptions{}, {{"Software", "texbake diff"}});
        return;
    }
    BakedImage q = d;
    q.dtype = DType::UInt8;
    q.bytes.resize(d.bytes.size() / 4);
    for (size_t i = 0; i < q.bytes.size(); ++i) {
        float v = d.valueAsFloat(i);
        q.bytes[i] = uint8_t(std::clamp(v == v ? v : 0.0f, 0.0f, 1.0f) * 255.0f + 0.5f);
    }
    writeImageAtomic(path, q, WriteOptions{}, {{"Software", "texbake diff"}});
}

const char* verdictName(const CompareResult& r) {
    return r.verdict == CompareResult::Pass ? "PASS" : r.verdict == CompareResult::Warn ? "WARNING" : "FAILURE";
}

nlohmann::ordered_json metricsJson(const std::string& a, const std::string& b, const FloatImage& ia,
                                   const FloatImage& ib, const CompareThresholds& t, const CompareResult& r) {
    const size_t at = (size_t(r.maxY) * ia.width + r.maxX) * ia.channels;
    std::vector<float> va(ia.values.begin() + at, ia.values.begin() + at + ia.channels);
    std::vector<float> vb(ib.values.begin() + at, ib.values.begin() + at + ib.channels);
    return {{"a", a}, {"b", b}, {"width", ia.width}, {"height", ia.height}, {"channels", ia.channels},
            {"mean_error", r.meanError}, {"rms_error", r.rmsError},
            {"psnr", std::isfinite(r.psnr) ? nlohmann::ordered_json(r.psnr) : nlohmann::ordered_json(nullptr)},  // null: identical
            {"max_error", r.maxError},
            {"max_error_at", {{"x", r.maxX}, {"y", r.maxY}, {"channel", channelName(ia, r.maxChannel)}}},
            {"max_error_values", {{"a", va}, {"b", vb}}},
            {"pixels", r.pixels}, {"warn_pixels", r.warnPixels}, {"fail_pixels", r.failPixels},
            {"warn_threshold", t.warn}, {"fail_threshold", t.fail}, {"result", verdictName(r)}, {"exit", int(r.verdict)}};
}

nlohmann::ordered_json sizeMismatchJson(const std::string& a, const std::string& b) {
    return {{"a", a}, {"b", b}, {"result", "size mismatch"}, {"exit", 3}};
}

int run(const DiffArgs& a) {
    // -o is checked first: a format texbake writes and a folder that takes
    // the file, else a usage error (2) before anything is compared — a
    // comparison's verdict must never be followed by a weaker exit code.
    if (!a.output.empty()) {
        if (!io::formatForPath(a.output)) {
            std::fprintf(stderr, "texbake: error: diff -o %s: unknown image format \"%s\" (texbake writes %s)\n",
                         a.output.c_str(), io::lowerExtension(a.output).c_str(), io::extensionList().c_str());
            return 2;
        }
        try {
            checkWritable({a.output});
        } catch (const Error& e) {
            std::fprintf(stderr, "texbake: error: diff -o %s\n", flagged(e).c_str());
            return 2;
        }
    }
    FloatImage ia, ib;
    try {
        ia = readFloatImage(a.a);
        ib = readFloatImage(a.b);
    } catch (const Error& e) {
        std::fprintf(stderr, "texbake: error: %s\n", flagged(e).c_str());
        return 4;
    }
    if (ia.width != ib.width || ia.height != ib.height || ia.channels != ib.channels) {
        std::fprintf(stderr, "texbake: error: images differ in size: %s is %dx%d with %s, %s is %dx%d with %s\n",
                     a.a.c_str(), ia.width, ia.height, counted(size_t(ia.channels), "channel").c_str(), a.b.c_str(),
                     ib.width, ib.height, counted(size_t(ib.channels), "channel").c_str());
        if (a.json)
            std::cout << sizeMismatchJson(a.a, a.b).dump(2) << "\n";
        return 3;
    }
    CompareResult r = compareImages(ia, ib, a.t);
    const char* verdict = verdictName(r);
    size_t at = (size_t(r.maxY) * ia.width + r.maxX) * ia.channels;
    if (a.json) {
        std::cout << metricsJson(a.a, a.b, ia, ib, a.t, r).dump(2) << "\n";
    } else if (!a.quiet) {
        std::printf("Comparing \"%s\" and \"%s\"\n", a.a.c_str(), a.b.c_str());
        std::printf("  Mean error = %.6g\n", r.meanError);
        std::printf("  RMS error = %.6g\n", r.rmsError);
        if (std::isfinite(r.psnr)) std::printf("  Peak SNR = %.6g\n", r.psnr);
        else std::printf("  Peak SNR = inf\n");
        std::printf("  Max error  = %.6g @ (%d, %d, %s)  values are", r.maxError, r.maxX, r.maxY,
                    channelName(ia, r.maxChannel).c_str());
        for (int c = 0; c < ia.channels; ++c) std::printf("%s %.6g", c ? "," : "", ia.values[at + c]);
        std::printf(" vs");
        for (int c = 0; c < ib.channels; ++c) std::printf("%s %.6g", c ? "," : "", ib.values[at + c]);
        std::printf("\n");
        auto pct = [&](long long k) { return r.pixels ? 100.0 * double(k) / double(r.pixels) : 0.0; };
        std::printf("  %lld pixels (%.3g%%) over %g (warn)\n", r.warnPixels, pct(r.warnPixels), a.t.warn);
        std::printf("  %lld pixels (%.3g%%) over %g (fail)\n", r.failPixels, pct(r.failPixels), a.t.fail);
        std::printf("%s\n", verdict);
    }
    if (!a.output.empty()) {
        BakedImage d;
        d.width = ia.width;
        d.height = ia.height;
        d.channels = ia.channels;
        d.dtype = DType::Float;
        d.bytes.resize(ia.values.size() * 4);
        for (size_t i = 0; i < ia.values.size(); ++i) {
            float v = float((double(ia.values[i]) - ib.values[i]) * a.scale);
            if (a.abs) v = std::abs(v);
            std::memcpy(&d.bytes[i * 4], &v, 4);
        }
        // Integer files hold [0, 1]: write the values as they are (linear).
        // A write that fails all the same (a full disk) keeps a failure's
        // code and turns a pass or a warning into 4, never into 1 or 0.
        try {
            writeDiffImage(a.output, d);
        } catch (const Error& e) {
            std::fprintf(stderr, "texbake: error: %s\n", flagged(e).c_str());
            return r.verdict == CompareResult::Fail ? 2 : 4;
        }
    }
    return int(r.verdict);
}

}  // namespace

nlohmann::ordered_json diffJson(const std::string& a, const std::string& b, const CompareThresholds& t) {
    const FloatImage ia = readFloatImage(a), ib = readFloatImage(b);
    if (ia.width != ib.width || ia.height != ib.height || ia.channels != ib.channels) return sizeMismatchJson(a, b);
    return metricsJson(a, b, ia, ib, t, compareImages(ia, ib, t));
}

std::string idiffSpellings(std::vector<std::string>& args) {
    // idiff spells its long options with one dash. These are idiff's (as its
    // --help lists them) that texbake diff implements, by the same meaning.
    static const char* const same[] = {"fail", "failpercent", "hardfail", "warn", "warnpercent", "hardwarn",
                                       "allowfailures", "abs", "scale"};
    // idiff options texbake diff does not implement: refused by name rather
    // than read as a file or silently ignored.
    static const char* const unsupported[] = {"p", "perceptual", "a", "v", "od", "failrelative", "warnrelative",
                                              "fovcutoff", "luminance", "threads"};
    for (size_t i = 2; i < args.size(); ++i) {
        const std::string& s = args[i];
        if (s.size() < 2 || s[0] != '-' || s[1] == '-') continue;
        const std::string name = s.substr(1);
        for (const char* n : same)
            if (name == n) args[i] = "--" + name;
        for (const char* n : unsupported)
            if (name == n)
                return "diff: idiff's option " + s + " is not supported by texbake diff (supported: -fail, "
                       "-failpercent, -hardfail, -allowfailures, -warn, -warnpercent, -hardwarn, -abs, -scale, -o, -q)";
    }
    return {};
}

void addDiff(CLI::App& app, int& status) {
    auto a = std::make_shared<DiffArgs>();
    CLI::App* c = app.add_subcommand("diff", "compare two images the way idiff does");
    c->footer(
        "Verdict (idiff 2.4's): PASS when at most --allowfailures pixels fail (with none failing, the warning tests\n"
        "are not made); else FAILURE when more than --failpercent % fail or an error exceeds --hardfail; else WARNING\n"
        "when more than --warnpercent % warn or an error exceeds --hardwarn; else PASS.\n"
        "Exit status:\n"
        "  0  PASS\n"
        "  1  WARNING\n"
        "  2  FAILURE, or a malformed command line (an unknown option, -o in a format or folder texbake cannot write)\n"
        "  3  the images differ in size or channel count\n"
        "  4  an image cannot be read, or -o cannot be written after a PASS or WARNING");
    c->add_option("a", a->a, "first image")->required();
    c->add_option("b", a->b, "second image")->required();
    c->add_option("--fail", a->t.fail, "a pixel fails when a channel differs by more than this (default 1e-6)");
    c->add_option("--failpercent", a->t.failPercent, "fail only when more than this % of pixels fail (default 0)");
    c->add_option("--hardfail", a->t.hardFail, "fail when any channel differs by more than this");
    c->add_option("--allowfailures", a->t.allowFailures, "pass when at most this many pixels fail (default 0)")
        ->check(CLI::NonNegativeNumber);
    c->add_option("--warn", a->t.warn, "a pixel warns when a channel differs by more than this (default 1e-6)");
    c->add_option("--warnpercent", a->t.warnPercent, "warn only when more than this % of pixels warn (default 0)");
    c->add_option("--hardwarn", a->t.hardWarn, "warn when any channel differs by more than this");
    c->add_option("-o", a->output, "write the difference image (A − B) to this file");
    c->add_option("--scale", a->scale, "multiply the difference image by this");
    c->add_flag("--abs", a->abs, "write the absolute difference");
    c->add_flag("--json", a->json, "print the metrics as JSON");
    c->add_flag("-q,--quiet", a->quiet, "print nothing; the exit status tells");
    c->callback([a, &status] { status = run(*a); });
}

}  // namespace texbake::cli
