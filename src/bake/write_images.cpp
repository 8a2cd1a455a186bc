// texbake/bake.h's image writers: every file of a set or none
// (core/atomic_files.h), each written by io::writeImage.

#include <stdexcept>

#include "core/atomic_files.h"
#include "io/write.h"
#include "texbake/bake.h"

namespace texbake {

void writeImagesAtomic(const std::vector<std::filesystem::path>& paths, const std::vector<BakedImage>& images,
                       const std::vector<WriteOptions>& options, const Metadata& metadata,
                       const std::vector<Metadata>& perImage) {
    if (options.size() != images.size()) throw std::logic_error("writeImagesAtomic: one WriteOptions per image");
    writeFilesAtomic(paths, [&](size_t i, const std::filesystem::path& temp) {
        Metadata md = metadata;
        if (i < perImage.size()) md.insert(md.end(), perImage[i].begin(), perImage[i].end());
        io::writeImage(temp, images[i], options[i], md, paths[i].string());
    });
}

void writeImageAtomic(const std::filesystem::path& path, const BakedImage& image, const WriteOptions& options,
                      const std::vector<std::pair<std::string, std::string>>& metadata) {
    writeImagesAtomic({path}, {image}, {options}, metadata);
}

}  // namespace texbake
