#include "io/image_library.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "texbake/error.h"
#include "io/read.h"

namespace texbake::io {

namespace {

/// One axis of the resampling: out[i] for i < n from in's m values (stride
/// `step` between them), each the tent-weighted mean of the source values
/// within max(1, m/n) texels of its centre (the edges clamped).
void resampleAxis(const float* in, int m, size_t step, float* out, int n, size_t outStep) {
    const double scale = double(n) / m, radius = std::max(1.0, 1.0 / scale);
    for (int i = 0; i < n; ++i) {
        const double centre = (i + 0.5) / scale - 0.5;
        double sum = 0, wsum = 0;
        for (int k = int(std::ceil(centre - radius)); k <= int(std::floor(centre + radius)); ++k) {
            const double w = 1 - std::fabs(k - centre) / radius;
            if (w <= 0) continue;
            sum += w * in[size_t(std::clamp(k, 0, m - 1)) * step];
            wsum += w;
        }
        out[size_t(i) * outStep] = float(sum / wsum);
    }
}

/// `src` (w×h RGB floats) fitted into cellW×cellH keeping its aspect,
/// centred, the rest black (as OpenImageIO's fit letterboxes). Resampled
/// here, in texbake's own arithmetic, so the sheet has the same bits on
/// every architecture (Debian's aarch64 OpenImageIO contracts its filter's
/// arithmetic into FMA).
std::vector<float> fitCell(const std::vector<float>& src, int w, int h, int cellW, int cellH) {
    const double scale = std::min(double(cellW) / w, double(cellH) / h);
    const int ow = std::clamp(int(std::lround(w * scale)), 1, cellW), oh = std::clamp(int(std::lround(h * scale)), 1, cellH);
    std::vector<float> rows(size_t(ow) * h * 3), fitted(size_t(ow) * oh * 3);
    for (int y = 0; y < h; ++y)
        for (int c = 0; c < 3; ++c) resampleAxis(&src[size_t(y) * w * 3 + c], w, 3, &rows[size_t(y) * ow * 3 + c], ow, 3);
    for (int x = 0; x < ow; ++x)
        for (int c = 0; c < 3; ++c)
            resampleAxis(&rows[size_t(x) * 3 + c], h, size_t(ow) * 3, &fitted[size_t(x) * 3 + c], oh, size_t(ow) * 3);
    std::vector<float> cell(size_t(cellW) * cellH * 3, 0.0f);
    const int x0 = (cellW - ow) / 2, y0 = (cellH - oh) / 2;
    for (int y = 0; y < oh; ++y)
        std::copy(&fitted[size_t(y) * ow * 3], &fitted[size_t(y) * ow * 3] + size_t(ow) * 3,
                  &cell[(size_t(y0 + y) * cellW + x0) * 3]);
    return cell;
}

}  // namespace

void oiioContactSheet(const std::filesystem::path& file, const std::string& label, int width, int height, int cellW,
                      int cellH, const std::vector<SheetCell>& cells) {
    // Composed in float, converted to 8 bits once, here (as in writeTexture:
    // Debian's aarch64 OpenImageIO rounds some ties of its own conversion
    // the other way from x86-64's, so the sheet would differ by architecture).
    OIIO::ImageBuf sheet(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT));
    const float grey[3] = {0.12f, 0.12f, 0.13f}, white[3] = {0.92f, 0.92f, 0.92f};
    OIIO::ImageBufAlgo::fill(sheet, grey);
    for (const SheetCell& cell : cells) {
        OIIO::ImageBuf img(cell.file.string());
        if (!img.read(0, 0, true, OIIO::TypeDesc::FLOAT))
            throw Error(cell.file.string(), "cannot read image: " + oneLine(img.geterror()));
        // Grey images show as grey; four or more channels keep RGB.
        OIIO::ImageBuf rgb = img.nchannels() >= 3 ? OIIO::ImageBufAlgo::channels(img, 3, {})
                                                  : OIIO::ImageBufAlgo::channels(img, 3, {0, 0, 0});
        const int w = rgb.spec().width, h = rgb.spec().height;
        std::vector<float> pixels(size_t(w) * h * 3);
        rgb.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, pixels.data());
        const std::vector<float> fitted = fitCell(pixels, w, h, cellW, cellH);
        sheet.set_pixels(OIIO::ROI(cell.x, cell.x + cellW, cell.y, cell.y + cellH, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT,
                         fitted.data());
        if (!cell.caption.empty())
            OIIO::ImageBufAlgo::render_text(sheet, cell.x, cell.y + cellH + 14, cell.caption, 12, "DejaVuSans", white);
    }
    std::vector<float> values(size_t(width) * height * 3);
    sheet.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, values.data());
    std::vector<uint8_t> codes(values.size());
    for (size_t k = 0; k < values.size(); ++k) {
        float s = values[k] * 255.0f;  // x86-64 OpenImageIO's rule: v·255 + 0.5, clamped, truncated
        s += 0.5f;
        codes[k] = uint8_t(s < 0 ? 0 : s > 255 ? 255 : s);
    }
    OIIO::ImageBuf out(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8));
    out.set_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 3), OIIO::TypeDesc::UINT8, codes.data());
    if (!out.write(file.string())) throw Error(label, "cannot write: " + oneLine(out.geterror()));
}

}  // namespace texbake::io
