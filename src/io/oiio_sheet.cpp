#include "io/image_library.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "texbake/error.h"
#include "io/read.h"

namespace texbake::io {

void oiioContactSheet(const std::filesystem::path& file, const std::string& label, int width, int height, int cellW,
                      int cellH, const std::vector<SheetCell>& cells) {
    OIIO::ImageBuf sheet(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8));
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
    if (!sheet.write(file.string())) throw Error(label, "cannot write: " + oneLine(sheet.geterror()));
}

}  // namespace texbake::io
