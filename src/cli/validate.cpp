// texbake validate: checks a graph without evaluating it.

#include <iostream>

#include "cli/cli.h"
#include "texbake/limits.h"

namespace texbake::cli {

void addValidate(CLI::App& app, int& status) {
    auto graph = std::make_shared<std::string>();
    auto sets = std::make_shared<std::vector<std::string>>();
    auto lims = std::make_shared<std::vector<std::string>>();
    CLI::App* c = app.add_subcommand("validate", "check a graph without evaluating it");
    c->add_option("graph", *graph, "graph file (JSON)")->required();
    c->add_option("--set", *sets, "override a parameter: NODE.PARAM=JSON (repeatable)");
    c->add_option("--limit", *lims, "raise or lower a limit: NAME=N");
    c->callback([graph, sets, lims, &status] {
        for (auto& l : *lims) setLimit(l);
        Graph g = loadWithOverrides(*graph, *sets);
        auto cg = compile(g);
        std::cout << *graph << ": ok (" << cg->outputs.size() << " output" << (cg->outputs.size() == 1 ? "" : "s")
                  << ", " << cg->program.stepCount() << (cg->program.stepCount() == 1 ? " node" : " nodes")
                  << " in the main program, " << cg->scene.width << "x"
                  << cg->scene.height << ")\n";
        status = 0;
    });
}

}  // namespace texbake::cli
