// texbake probe: one sample, exactly as render evaluates it, with its whole
// differential geometry, as JSON.

#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli/cli.h"
#include "texbake/error.h"
#include "texbake/probe.h"

namespace texbake::cli {

namespace {

struct ProbeArgs {
    std::string graph, node, uv, pixel, res;
    std::vector<std::string> sets;
};

nlohmann::ordered_json num(double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); }

nlohmann::ordered_json vec(const Vec3& a) { return {num(a.x), num(a.y), num(a.z)}; }

int run(const ProbeArgs& a) {
    Graph g = loadWithOverrides(a.graph, a.sets);
    CompileOptions co;
    co.onlyNode = a.node;
    auto cg = compile(g, co);
    if (!a.res.empty()) parseResolution(a.res, cg->scene.width, cg->scene.height);
    const Scene& scene = cg->scene;
    nlohmann::ordered_json out;
    out["node"] = a.node;
    ProbeSample s;
    if (!a.pixel.empty()) {
        int x, y;
        char extra;
        if (std::sscanf(a.pixel.c_str(), "%d,%d%c", &x, &y, &extra) != 2 || x < 0 || y < 0 || x >= scene.width ||
            y >= scene.height)
            throw Error("--pixel " + a.pixel, "expected X,Y inside the " + std::to_string(scene.width) + "x" +
                                                  std::to_string(scene.height) + " image");
        s = probePixel(*cg, x, y);
        out["pixel"] = {x, y};
    } else {
        double u, v;
        char extra;
        if (std::sscanf(a.uv.c_str(), "%lf,%lf%c", &u, &v, &extra) != 2 || !std::isfinite(u) || !std::isfinite(v))
            throw Error("--uv " + a.uv, "expected U,V (two numbers)");
        if (scene.camera) throw Error("--uv", "the graph has a camera; use --pixel X,Y");
        s = probeUV(*cg, u, v);
    }
    if (s.channels == 1) out["value"] = num(s.value[0]);
    else out["value"] = {num(s.value[0]), num(s.value[1]), num(s.value[2])};
    out["hit"] = s.hit;
    out["coverage"] = s.coverage;
    out["p"] = vec(s.p);
    out["n"] = vec(s.n);
    out["u"] = num(s.u);
    out["v"] = num(s.v);
    out["dpdu"] = vec(s.dpdu);
    out["dpdv"] = vec(s.dpdv);
    out["dpdx"] = vec(s.dpdx);
    out["dpdy"] = vec(s.dpdy);
    out["dudx"] = num(s.dudx);
    out["dudy"] = num(s.dudy);
    out["dvdx"] = num(s.dvdx);
    out["dvdy"] = num(s.dvdy);
    nlohmann::ordered_json maps = nlohmann::ordered_json::object();
    for (const ProbeSample::MappingValue& m : s.mappings) {
        if (m.is3D)
            maps[m.pointer] = {{"p", vec(m.p)}, {"dpdx", vec(m.dpdx)}, {"dpdy", vec(m.dpdy)}};
        else
            maps[m.pointer] = {{"s", num(m.s)},       {"t", num(m.t)},       {"dsdx", num(m.dsdx)},
                               {"dsdy", num(m.dsdy)}, {"dtdx", num(m.dtdx)}, {"dtdy", num(m.dtdy)}};
    }
    out["mappings"] = maps;
    std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace

void addProbe(CLI::App& app, int& status) {
    auto a = std::make_shared<ProbeArgs>();
    CLI::App* c = app.add_subcommand("probe", "evaluate one sample and print it with its differential geometry");
    c->add_option("graph", a->graph, "graph file (JSON)")->required();
    c->add_option("--node", a->node, "the node to evaluate")->required();
    auto uv = c->add_option("--uv", a->uv, "surface point U,V (baking only)");
    auto px = c->add_option("--pixel", a->pixel, "pixel X,Y, exactly as render evaluates it");
    uv->excludes(px);
    c->add_option("--res", a->res, "resolution WxH, overriding the graph's")->check(resolutionCheck());
    c->add_option("--set", a->sets, "override a parameter: NODE.PARAM=JSON (repeatable)");
    c->callback([a, &status] {
        if (a->uv.empty() && a->pixel.empty()) throw Error("probe", "give --uv U,V or --pixel X,Y");
        status = run(*a);
    });
}

}  // namespace texbake::cli
