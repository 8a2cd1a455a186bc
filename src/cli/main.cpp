// texbake's command line: the subcommands wired to the library, errors
// turned into one line on stderr and an exit status. The executable is this
// function; the tests call it in-process too (the same messages and codes).

#include <algorithm>
#include <cstdio>
#include <iostream>

#include "cli/cli.h"
#include "bake/write.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "core/limits.h"
#include "texbake/version.h"

namespace texbake::cli {

int main(int argc, char** argv) {
    limits() = Limits{};  // each run starts from the defaults (--limit changes them)
    CLI::App app{"texbake: bake JSON texture graphs to images"};
    app.require_subcommand(1);
    app.footer(
        "Exit status (every command but diff; texbake diff --help has diff's, as idiff's):\n"
        "  0  success\n"
        "  1  the work failed: an error in the input (graph, files, values), before anything is written\n"
        "  2  a malformed command line (unknown option or command, missing or malformed value)\n"
        "Every error is one line on stderr: texbake: error: <where>: <what>");
    app.set_version_flag("--version", [] {
        return std::string("texbake ") + texbake::version() + " (" + texbake::isaName() +
               "; TEXBAKE_ISA=sse2|avx2|avx512 forces one)";
    });
    texbake::installInterruptCleanup();
    int status = 0;
    texbake::cli::addRender(app, status);
    texbake::cli::addProbe(app, status);
    texbake::cli::addValidate(app, status);
    texbake::cli::addNodes(app, status);
    texbake::cli::addDiff(app, status);
    texbake::cli::addInfo(app, status);
    texbake::cli::addStitch(app, status);
    texbake::cli::addSchema(app, status);
    texbake::cli::addSheet(app, status);
    texbake::cli::addBench(app, status);
    texbake::cli::addImportPbrt(app, status);
    // A misspelt command: name it and the nearest one (CLI11 would only say
    // that a subcommand is required).
    if (argc > 1 && argv[1][0] != '-') {
        std::vector<std::string> names;
        for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
        if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
            const std::string near = texbake::closestMatch(argv[1], names);
            std::fprintf(stderr, "texbake: error: unknown command \"%s\"%s\n", argv[1],
                         near.empty() ? " (see texbake --help)" : texbake::didYouMean(near).c_str());
            return 2;
        }
    }
    std::vector<std::string> args(argv, argv + argc);
    if (args.size() > 1 && args[1] == "diff") {
        const std::string refused = idiffSpellings(args);
        if (!refused.empty()) {
            std::fprintf(stderr, "texbake: error: %s\n", refused.c_str());
            return 2;
        }
    }
    std::vector<char*> argp;
    for (std::string& s : args) argp.push_back(s.data());
    try {
        app.parse(int(argp.size()), argp.data());
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        std::fprintf(stderr, "texbake: error: %s (see texbake --help)\n", e.what());
        return 2;
    } catch (const texbake::Error& e) {
        std::fprintf(stderr, "texbake: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "texbake: error: %s\n", e.what());
        return 1;
    }
    return status;
}

}  // namespace texbake::cli
