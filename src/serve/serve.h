#pragma once
// texbake serve: the live preview server (docs/serve.md).

#include <functional>
#include <string>

#include "texbake/limits.h"

namespace texbake::serve {

struct Options {
    std::string graph;              ///< the graph file served, watched and saved
    std::string host = "127.0.0.1"; ///< loopback unless told otherwise
    int port = 8000;                ///< 0: a free port
    std::string res;                ///< WxH for the full bake; empty: the graph's
    std::string golden;             ///< a folder of golden images (FILE, .png for other formats); empty: none
    Limits limits;                  ///< --limit: every read, compile and bake of the session is held to them
};

/// Serves until SIGINT or SIGTERM; calls `listening` with the URL once the
/// port is bound. Throws Error for a graph file that cannot be read or a
/// port that cannot be bound.
int run(const Options& options, const std::function<void(const std::string& url)>& listening);

}  // namespace texbake::serve
