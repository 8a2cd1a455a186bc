#include "io/image_library.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cstdint>
#include <vector>

#include "texbake/error.h"
#include "io/read.h"

namespace texbake::io {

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
        OIIO::ImageBuf fit = OIIO::ImageBufAlgo::fit(rgb, "", 0, true, OIIO::ROI(0, cellW, 0, cellH, 0, 1, 0, 3));
        OIIO::ImageBufAlgo::paste(sheet, cell.x, cell.y, 0, 0, fit);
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
