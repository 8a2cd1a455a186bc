#include "io/read.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <mutex>

#include "texbake/error.h"

namespace texbake::io {

namespace {

/// While alive, what libraries write straight to file descriptor 2 is
/// discarded (libpng's default error handler prints what OIIO then returns
/// through geterror(), which goes into texbake's own message). Nested and
/// concurrent readers share one redirection; texbake itself prints nothing
/// while an image is being read.
class LibraryOutputQuiet {
  public:
    LibraryOutputQuiet() {
        std::lock_guard<std::mutex> lock(mutex());
        if (depth()++ > 0) return;
        std::fflush(stderr);
        saved() = ::dup(2);
        const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
        if (saved() >= 0 && null >= 0) ::dup2(null, 2);
        if (null >= 0) ::close(null);
    }
    ~LibraryOutputQuiet() {
        std::lock_guard<std::mutex> lock(mutex());
        if (--depth() > 0) return;
        std::fflush(stderr);
        if (saved() >= 0) {
            ::dup2(saved(), 2);
            ::close(saved());
        }
        saved() = -1;
    }
    LibraryOutputQuiet(const LibraryOutputQuiet&) = delete;
    LibraryOutputQuiet& operator=(const LibraryOutputQuiet&) = delete;

  private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static int& depth() {
        static int d = 0;
        return d;
    }
    static int& saved() {
        static int fd = -1;
        return fd;
    }
};

std::string reason(const std::string& oiioText) {
    std::string r = oneLine(oiioText);
    return r.empty() ? "the file is not a readable image" : r;
}

}  // namespace

std::string oneLine(const std::string& text) {
    size_t start = 0;
    while (start < text.size()) {
        size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        size_t a = text.find_first_not_of(" \t\r", start), b = text.find_last_not_of(" \t\r", end - 1);
        if (a != std::string::npos && a < end && b != std::string::npos && b >= a) return text.substr(a, b - a + 1);
        start = end + 1;
    }
    return "";
}

std::unique_ptr<OIIO::ImageInput> openForReading(const std::string& path, const std::string& where,
                                                 const std::string& what) {
    std::unique_ptr<OIIO::ImageInput> in;
    std::string error;
    {
        LibraryOutputQuiet quiet;
        // Values as stored: a fourth channel is data (a packed mask), not a
        // coverage to multiply the others by (OIIO premultiplies by default).
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        in = OIIO::ImageInput::open(path, &config);
        if (!in) error = OIIO::geterror();
    }
    if (!in) throw Error(where, what + ": " + reason(error));
    return in;
}

void readPixels(OIIO::ImageInput& in, int channels, OIIO::TypeDesc type, void* data, const std::string& where,
                const std::string& what) {
    bool ok;
    std::string error;
    {
        LibraryOutputQuiet quiet;
        // OIIO 2.4 can return true and still record an error (a TIFF whose
        // strips are cut short reads "successfully", the missing rows as
        // zeros): an error recorded is a failed read.
        ok = in.read_image(0, 0, 0, channels, type, data) && !in.has_error();
        if (!ok) error = in.geterror();
    }
    if (!ok) throw Error(where, what + ": " + reason(error));
}

}  // namespace texbake::io
