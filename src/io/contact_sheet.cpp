#include "io/contact_sheet.h"

#include "io/image_library.h"

namespace texbake::io {

void writeContactSheet(const std::filesystem::path& file, const std::string& label, int width, int height, int cellW,
                       int cellH, const std::vector<SheetCell>& cells) {
    // Resampling and text need the image library.
    imageLibrary().contactSheet(file, label, width, height, cellW, cellH, cells);
}

}  // namespace texbake::io
