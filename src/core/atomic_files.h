#pragma once
// How texbake writes files, every file of a set or none, and what an
// interrupt leaves (nothing but finished files): for the command line's
// writers (graphs, bench reports, diff images) and texbake/bake.h's
// writeImageAtomic / writeImagesAtomic (io/write.cpp), which are built on it.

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

/// Throws Error (naming the file) unless every path can be written: not a
/// folder itself, and its folder either exists and takes a new file or can
/// be made (its nearest existing ancestor is a folder that takes one).
/// Checked by making and removing an empty probe file there, since
/// permissions alone do not say (root, read-only file systems). For
/// commands to call before the work, so that an unwritable destination
/// fails in a second, not after the bake.
void checkWritable(const std::vector<std::filesystem::path>& paths);

}  // namespace texbake
