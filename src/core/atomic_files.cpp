// Writing files atomically: temporary, then rename (the image itself is
// io::writeImage's).

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <functional>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <ctime>
#include <algorithm>
#include <cmath>

#include "core/atomic_files.h"
#include "texbake/error.h"

namespace texbake {

namespace {

/// A sibling of `path` that keeps its extension (the writer picks the
/// format by extension): dir/.name.texbake-PID-N.ext
std::filesystem::path temporaryFor(const std::filesystem::path& path, int n) {
    std::string name = "." + path.stem().string() + ".texbake-" + std::to_string(::getpid()) + "-" +
                       std::to_string(n) + path.extension().string();
    return path.parent_path() / name;
}

// Temporaries being written, for the SIGINT/SIGTERM handler: a fixed table
// of C strings, so the handler needs no lock and no allocation.
constexpr int kMaxTemps = 64;
char gTemps[kMaxTemps][4096];
std::atomic<int> gTempUsed[kMaxTemps];

int registerTemp(const std::string& path) {
    for (int i = 0; i < kMaxTemps; ++i) {
        int expected = 0;
        if (path.size() < sizeof gTemps[i] && gTempUsed[i].compare_exchange_strong(expected, 2)) {
            std::memcpy(gTemps[i], path.c_str(), path.size() + 1);
            gTempUsed[i] = 1;
            return i;
        }
    }
    return -1;
}

void unregisterTemp(int slot) {
    if (slot >= 0) gTempUsed[slot] = 0;
}

extern "C" void removeTempsAndDie(int sig) {
    for (int i = 0; i < kMaxTemps; ++i)
        if (gTempUsed[i] == 1) ::unlink(gTemps[i]);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

}  // namespace

void installInterruptCleanup() {
    std::signal(SIGINT, removeTempsAndDie);
    std::signal(SIGTERM, removeTempsAndDie);
}

void writeFilesAtomic(const std::vector<std::filesystem::path>& paths,
                      const std::function<void(size_t, const std::filesystem::path&)>& write) {
    std::vector<std::filesystem::path> temps;
    std::vector<int> slots;
    std::vector<std::filesystem::path> madeDirs;  // folders this call created, deepest last
    auto cleanup = [&] {
        std::error_code ec;
        for (auto& t : temps) std::filesystem::remove(t, ec);
        for (int s : slots) unregisterTemp(s);
        // A failed write leaves no trace, not even the folders made for it
        // (remove() only takes them while they are empty).
        for (auto d = madeDirs.rbegin(); d != madeDirs.rend(); ++d) std::filesystem::remove(*d, ec);
    };
    try {
        for (size_t i = 0; i < paths.size(); ++i) {
            std::error_code ec;
            auto dir = paths[i].parent_path();
            if (!dir.empty() && !std::filesystem::is_directory(dir, ec)) {
                // Missing folders are made, parents first, as `mkdir -p` does.
                std::vector<std::filesystem::path> chain;
                for (auto d = dir; !d.empty() && !std::filesystem::exists(d, ec); d = d.parent_path()) {
                    chain.push_back(d);
                    if (d == d.parent_path()) break;
                }
                for (auto c = chain.rbegin(); c != chain.rend(); ++c) {
                    if (!std::filesystem::create_directory(*c, ec) && !std::filesystem::is_directory(*c))
                        throw Error(paths[i].string(), "cannot create the folder " + c->string() +
                                                           (ec ? ": " + ec.message() : ""));
                    madeDirs.push_back(*c);
                }
                if (!std::filesystem::is_directory(dir, ec))
                    throw Error(paths[i].string(), dir.string() + " is not a folder");
            }
            if (std::filesystem::is_directory(paths[i], ec))
                throw Error(paths[i].string(), "is a directory");
            temps.push_back(temporaryFor(paths[i], int(i)));
            slots.push_back(registerTemp(temps.back().string()));
            write(i, temps.back());
        }
        for (size_t i = 0; i < paths.size(); ++i) {
            std::error_code ec;
            std::filesystem::rename(temps[i], paths[i], ec);
            if (ec) throw Error(paths[i].string(), "cannot rename the finished file into place: " + ec.message());
        }
        for (int s : slots) unregisterTemp(s);
    } catch (...) {
        cleanup();
        throw;
    }
}

void checkWritable(const std::vector<std::filesystem::path>& paths) {
    namespace fs = std::filesystem;
    std::vector<fs::path> probed;
    for (const fs::path& p : paths) {
        std::error_code ec;
        if (fs::is_directory(p, ec)) throw Error(p.string(), "is a directory");
        fs::path dir = p.parent_path();
        if (dir.empty()) dir = ".";
        // The nearest folder that exists: the file, or the folders to make, go there.
        fs::path at = dir;
        while (!fs::exists(at, ec)) {
            if (!at.has_parent_path() || at == at.parent_path()) {  // "out": made in the current folder
                at = at.is_absolute() ? at.root_path() : fs::path(".");
                break;
            }
            at = at.parent_path();
        }
        if (!fs::is_directory(at, ec))
            throw Error(p.string(), "cannot be written: " + at.string() + " is not a folder");
        if (std::find(probed.begin(), probed.end(), at) != probed.end()) continue;
        const fs::path probe = at / (".texbake-probe-" + std::to_string(::getpid()));
        const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
        if (fd < 0) {
            const int err = errno;
            throw Error(p.string(), "cannot be written: the folder " + at.string() + (at == dir ? "" : ", where its folders would be made,") +
                                        " does not take new files (" + std::strerror(err) + ")");
        }
        ::close(fd);
        ::unlink(probe.c_str());
        probed.push_back(at);
    }
}

}  // namespace texbake
