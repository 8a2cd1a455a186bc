#pragma once
// Drawing a contact sheet (texbake sheet): swatch images scaled into cells
// of one image, each with a caption. Here because it needs the image
// library's resampling and text rendering.

#include <filesystem>
#include <string>
#include <vector>

namespace texbake::io {

struct SheetCell {
    std::filesystem::path file;  ///< the swatch
    int x = 0, y = 0;            ///< the cell's top-left corner in the sheet
    std::string caption;         ///< drawn under the cell; "" for none
};

/// A width × height 8-bit RGB sheet on dark grey, each cell's image (grey
/// shown as grey, four or more channels as their RGB) fitted into cellW ×
/// cellH at its corner, its caption 14 pixels below the cell in 12-pixel
/// DejaVu Sans; written to FILE (its format by extension). Errors name the
/// swatch that failed, or LABEL for the write.
void writeContactSheet(const std::filesystem::path& file, const std::string& label, int width, int height, int cellW,
                       int cellH, const std::vector<SheetCell>& cells);

}  // namespace texbake::io
