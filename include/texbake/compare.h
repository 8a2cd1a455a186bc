#pragma once
// Image comparison with idiff's metrics, thresholds and verdicts.

#include <cmath>
#include <string>
#include <vector>

namespace texbake {

/// An image read as float, channels interleaved (values as stored: no colour
/// conversion, integer formats normalised to [0, 1], as idiff does).
struct FloatImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> values;
    std::vector<std::string> channelNames;
};

/// Reads any image texbake can (docs/format.md lists the formats); throws Error naming the file on failure.
FloatImage readFloatImage(const std::string& path);

struct CompareThresholds {
    double fail = 1e-6, failPercent = 0, hardFail = HUGE_VAL;
    double warn = 1e-6, warnPercent = 0, hardWarn = HUGE_VAL;
    long long allowFailures = 0;  ///< idiff's -allowfailures: this many failing pixels pass
};

struct CompareResult {
    double meanError = 0, rmsError = 0, psnr = 0, maxError = 0;
    int maxX = 0, maxY = 0, maxChannel = 0;
    long long pixels = 0, warnPixels = 0, failPixels = 0;
    enum Verdict { Pass = 0, Warn = 1, Fail = 2 } verdict = Pass;
};

/// Compares two images of equal size and channel count. A pixel fails (or
/// warns) when any channel differs by more than the threshold. The verdict
/// is idiff's (OpenImageIO 2.4, Debian 12's, checked against it by
/// test_cli.cpp): PASS when at most allowFailures pixels fail — so with no
/// failing pixel the warning tests are not made, as idiff does; else
/// FAILURE when more than failPercent of the pixels fail or the largest
/// error exceeds hardFail; else WARNING when more than warnPercent warn or
/// the largest error exceeds hardWarn; else PASS.
CompareResult compareImages(const FloatImage& a, const FloatImage& b, const CompareThresholds& t);

}  // namespace texbake
