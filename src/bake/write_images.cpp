// texbake/bake.h's image writers: every file of a set or none
// (core/atomic_files.h), each written by io::writeImage.

#include "core/atomic_files.h"
#include "io/write.h"
#include "texbake/bake.h"

namespace texbake {

void writeImagesAtomic(const std::vector<std::filesystem::path>& paths, const std::vector<BakedImage>& images,
                       const Metadata& metadata, const std::vector<Metadata>& perImage) {
    writeFilesAtomic(paths, [&](size_t i, const std::filesystem::path& temp) {
        Metadata md = metadata;
        if (i < perImage.size()) md.insert(md.end(), perImage[i].begin(), perImage[i].end());
        io::writeImage(temp, images[i], md, paths[i].string());
    });
}

void writeImageAtomic(const std::filesystem::path& path, const BakedImage& image,
                      const std::vector<std::pair<std::string, std::string>>& metadata) {
    writeImagesAtomic({path}, {image}, metadata);
}

}  // namespace texbake
