// texbake validate: checks graphs without evaluating them.

#include <cstdio>
#include <iostream>

#include "cli/cli.h"
#include "core/program.h"
#include "texbake/error.h"
#include "core/limits.h"

namespace texbake::cli {

void addValidate(CLI::App& app, int& status) {
    auto graphs = std::make_shared<std::vector<std::string>>();
    auto sets = std::make_shared<std::vector<std::string>>();
    auto lims = std::make_shared<std::vector<std::string>>();
    auto quiet = std::make_shared<bool>(false);
    CLI::App* c = app.add_subcommand("validate", "check graphs without evaluating them: everything render checks before it bakes");
    c->add_option("graphs", *graphs, "graph files (JSON); several are checked in one process, - reads standard input")
        ->required();
    addSetOption(c, *sets);
    addLimitOption(c, *lims);
    c->add_flag("-q,--quiet", *quiet, "print only errors");
    c->callback([graphs, sets, lims, quiet, &status] {
        const Limits limits = limitsFrom(*lims);
        checkStdinOnce(*graphs);
        // One graph's error does not stop the others; exit 1 if any failed.
        size_t failed = 0;
        for (const std::string& file : *graphs) {
            try {
                Graph g = loadWithOverrides(file, *sets, limits);
                auto cg = checkRender(g, limits);  // everything render checks before baking
                if (!*quiet)
                    std::cout << g.name() << ": ok (" << counted(cg->outputs.size(), "output") << ", "
                              << counted(cg->program->stepCount(), "node") << " to evaluate, " << cg->scene.width
                              << "x" << cg->scene.height << ")" << std::endl;
            } catch (const Error& e) {
                std::fprintf(stderr, "texbake: error: %s\n", flagged(e).c_str());
                ++failed;
            }
        }
        if (graphs->size() > 1 && !*quiet)
            std::fprintf(stderr, "%s valid, %zu failed\n", counted(graphs->size() - failed, "graph").c_str(), failed);
        status = failed ? 1 : 0;
    });
}

}  // namespace texbake::cli
