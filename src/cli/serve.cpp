// texbake serve GRAPH: the live preview (src/serve/serve.cpp, docs/serve.md).

#include <cstdio>

#include "cli/cli.h"
#include "core/module_loader.h"
#include "core/limits.h"
#include "serve/serve.h"
#include "texbake/error.h"

namespace texbake::cli {

void addServe(CLI::App& app, int& status) {
    auto a = std::make_shared<serve::Options>();
    auto limits = std::make_shared<std::vector<std::string>>();
    CLI::App* c = app.add_subcommand("serve", "a live preview in the browser: the outputs, the parameters as controls");
    c->add_option("graph", a->graph, "the graph file (watched for edits; save writes it)")->required();
    c->add_option("--port", a->port, "the port (default 8000; 0 picks a free one)")->check(CLI::Range(0, 65535));
    c->add_option("--host", a->host, "the address to listen on (default 127.0.0.1, this machine only)");
    c->add_option("--res", a->res, "resolution WxH of the previews, overriding the graph's")->check(resolutionCheck());
    c->add_option("--golden", a->golden, "a folder of golden images (the outputs' files, .png for other formats) "
                                         "to show beside the previews with idiff's verdict");
    addLimitOption(c, *limits);
    c->callback([a, limits, &status] {
        a->limits = limitsFrom(*limits);
        if (!a->golden.empty() && !std::filesystem::is_directory(a->golden))
            throw Error("--golden " + a->golden, "is not a folder");
        using Entry = int (*)(const serve::Options*, void (*)(const char*));
        auto run = reinterpret_cast<Entry>(moduleEntry("texbake-serve.so", "texbake_serve", "texbake serve"));
        status = run(a.get(), [](const char* url) {
            std::printf("%s\n", url);
            std::fflush(stdout);
        });
    });
}

}  // namespace texbake::cli
