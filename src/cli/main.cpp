// texbake's command line: the subcommands wired to the library, errors
// turned into one line on stderr and an exit status. The executable is this
// function; the tests call it in-process too (the same messages and codes).

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iostream>

#include "cli/cli.h"
#include "core/atomic_files.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "core/limits.h"
#include "core/isa.h"
#include "texbake/version.h"

namespace texbake::cli {

namespace {

/// The option name of ARG if it looks like an option `sub` does not take
/// ("--out", "--thread=2" → "--thread"); empty otherwise (values, numbers, "-").
std::string unknownOption(const CLI::App& sub, const std::string& arg) {
    if (arg.size() < 2 || arg[0] != '-' || arg == "--") return {};
    if (std::isdigit(static_cast<unsigned char>(arg[1])) || arg[1] == '.') return {};  // -1, -.5: a value
    const std::string name = arg.substr(0, arg.find('='));
    for (const CLI::Option* o : sub.get_options()) {
        for (const std::string& l : o->get_lnames())
            if (name == "--" + l) return {};
        for (const std::string& s : o->get_snames())
            if (name == "-" + s) return {};
    }
    if (name == "-h" || name == "--help") return {};
    return name;
}

/// "; did you mean -o?" for an option `sub` does not take: words other
/// tools use first (--out, --resolution), else the nearest name.
std::string nearestOption(const CLI::App& sub, const std::string& name) {
    std::vector<std::string> all;
    for (const CLI::Option* o : sub.get_options()) {
        for (const std::string& l : o->get_lnames()) all.push_back("--" + l);
        for (const std::string& s : o->get_snames()) all.push_back("-" + s);
    }
    static const std::pair<const char*, const char*> synonyms[] = {
        {"--out", "-o"}, {"--output-file", "-o"}, {"--resolution", "--res"}, {"--size", "--res"},
        {"--thread", "--threads"}, {"--jobs", "--threads"}, {"-j", "--threads"}, {"--samples", "--spp"},
        {"--quiet", "-q"}, {"--verbose", "--stats"}};
    for (auto [word, option] : synonyms)
        if (name == word && std::find(all.begin(), all.end(), option) != all.end()) return didYouMean(option);
    const std::string near = closestMatch(name, all);
    return near.empty() ? "" : didYouMean(near);
}

constexpr int kGoOn = -1;  ///< a step below that did not end the run

/// The app: every subcommand, the exit-status footer, --version.
void addCommands(CLI::App& app, int& status) {
    app.require_subcommand(1);
    app.footer(
        "Exit status (every command but diff; texbake diff --help has diff's, as idiff's):\n"
        "  0  success\n"
        "  1  the work failed: an error in the input (graph, files, values), before anything is written\n"
        "  2  a malformed command line (unknown option or command, missing or malformed value)\n"
        "Every error is one line on stderr: texbake: error: <where>: <what>");
    app.set_version_flag("--version", [] {
        std::string report = texbake::isa::report();
        report.pop_back();  // CLI11 ends the text with a newline itself
        return std::string("texbake ") + texbake::version() + " (" + texbake::isaName() + ")\n" + report;
    });
    addRender(app, status);
    addProbe(app, status);
    addValidate(app, status);
    addNodes(app, status);
    addDiff(app, status);
    addInfo(app, status);
    addStitch(app, status);
    addSchema(app, status);
    addSheet(app, status);
    addBench(app, status);
    addImportPbrt(app, status);
    addServe(app, status);
}

/// `texbake help [COMMAND]`, as git and cargo take it.
int helpCommand(const CLI::App& app, const std::vector<std::string>& names, const std::vector<std::string>& args) {
    if (args.size() == 2) {
        std::cout << app.help();
        return 0;
    }
    if (std::find(names.begin(), names.end(), args[2]) != names.end()) {
        std::cout << app.get_subcommand(args[2])->help();
        return 0;
    }
    const std::string near = closestMatch(args[2], names);
    std::fprintf(stderr, "texbake: error: help %s: unknown command%s\n", args[2].c_str(),
                 near.empty() ? " (see texbake --help)" : didYouMean(near).c_str());
    return 2;
}

/// A misspelt command: name it and the nearest one (CLI11 would only say
/// that a subcommand is required); words other tools use name ours.
int unknownCommand(const std::vector<std::string>& names, const std::string& word) {
    static const std::pair<const char*, const char*> synonyms[] = {
        {"bake", "render"}, {"compare", "diff"}, {"idiff", "diff"}, {"check", "validate"},
        {"list", "nodes"}, {"import", "import-pbrt"}, {"contact-sheet", "sheet"}};
    std::string near = closestMatch(word, names);
    for (auto [other, command] : synonyms)
        if (word == other) near = command;
    std::fprintf(stderr, "texbake: error: unknown command \"%s\"%s\n", word.c_str(),
                 near.empty() ? " (see texbake --help)" : didYouMean(near).c_str());
    return 2;
}

/// A command line CLI11 refused: point to the command's own help; an option
/// it does not know gets the nearest one it does, as commands, nodes and
/// parameters do.
int parseFailure(const CLI::App& app, const std::vector<std::string>& names, const std::vector<std::string>& args,
                 const CLI::ParseError& e) {
    const CLI::App* sub = args.size() > 1 && std::find(names.begin(), names.end(), args[1]) != names.end()
                              ? app.get_subcommand(args[1])
                              : nullptr;
    const std::string help = sub ? "texbake " + sub->get_name() + " --help" : "texbake --help";
    if (sub)
        for (size_t i = 2; i < args.size(); ++i) {
            const std::string unknown = unknownOption(*sub, args[i]);
            if (unknown.empty()) continue;
            std::fprintf(stderr, "texbake: error: %s: unknown option %s%s (see %s)\n", sub->get_name().c_str(),
                         unknown.c_str(), nearestOption(*sub, unknown).c_str(), help.c_str());
            return 2;
        }
    std::fprintf(stderr, "texbake: error: %s (see %s)\n", e.what(), help.c_str());
    return 2;
}

/// What comes before CLI11 parses: help, the TEXBAKE_ISA check, version,
/// an unknown command, idiff's spellings (rewritten in ARGS); kGoOn if none ends the run.
int beforeParsing(const CLI::App& app, const std::vector<std::string>& names, std::vector<std::string>& args) {
    if (args.size() > 1 && args[1] == "help") return helpCommand(app, names, args);
    // TEXBAKE_ISA is checked before any work (a bake's threads must not be
    // the first to ask which loops to run).
    try {
        isa::chosen();
    } catch (const Error& e) {
        std::fprintf(stderr, "texbake: error: %s\n", e.what());
        return 1;
    }
    if (args.size() == 2 && args[1] == "version") {
        std::cout << "texbake " << version() << " (" << isaName() << ")\n" << isa::report();
        return 0;
    }
    if (args.size() > 1 && args[1][0] != '-' && std::find(names.begin(), names.end(), args[1]) == names.end())
        return unknownCommand(names, args[1]);
    if (args.size() > 1 && args[1] == "diff") {
        const std::string refused = idiffSpellings(args);
        if (!refused.empty()) {
            std::fprintf(stderr, "texbake: error: %s\n", refused.c_str());
            return 2;
        }
    }
    return kGoOn;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"texbake: bake JSON texture graphs to images"};
    int status = 0;
    addCommands(app, status);
    installInterruptCleanup();
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    std::vector<std::string> args(argv, argv + argc);
    if (const int ended = beforeParsing(app, names, args); ended != kGoOn) return ended;
    std::vector<char*> argp;
    for (std::string& s : args) argp.push_back(s.data());
    try {
        app.parse(int(argp.size()), argp.data());
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        return parseFailure(app, names, std::vector<std::string>(argv, argv + argc), e);
    } catch (const Error& e) {
        std::fprintf(stderr, "texbake: error: %s\n", flagged(e).c_str());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "texbake: error: %s\n", e.what());
        return 1;
    }
    return status;
}

}  // namespace texbake::cli
