#pragma once
// How texbake writes files (internal: the command line's other writers use
// it too; the public API writes images with writeImageAtomic /
// writeImagesAtomic of texbake/bake.h, which are built on it).

#include <filesystem>
#include <functional>
#include <vector>

namespace texbake {

/// SIGINT and SIGTERM remove the temporaries being written, then end the
/// process as the signal would; finished files are never touched.
void installInterruptCleanup();

/// Writes every file of `paths`, or (on any failure) none: `write(i, temp)`
/// fills a temporary beside paths[i] (same extension, so the writer picks
/// the same format); when all are written they are renamed into place.
/// Missing folders are made, parents first, and removed again on failure;
/// SIGINT/SIGTERM remove the temporaries (installInterruptCleanup). The one
/// way texbake writes any file.
void writeFilesAtomic(const std::vector<std::filesystem::path>& paths,
                      const std::function<void(size_t, const std::filesystem::path&)>& write);

}  // namespace texbake
