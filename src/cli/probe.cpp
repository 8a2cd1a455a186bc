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

/// X,Y as whole pixel numbers, or why not ("200.5 is not a whole pixel").
void parsePixel(const std::string& text, int& x, int& y) {
    const size_t comma = text.find(',');
    auto whole = [&](const std::string& part, int& out) {
        char* end = nullptr;
        const double d = std::strtod(part.c_str(), &end);
        if (part.empty() || !end || *end != '\0' || !std::isfinite(d))
            throw Error("--pixel " + text, "expected X,Y, two whole pixel numbers (from 0, y down)");
        if (d != std::floor(d))
            throw Error("--pixel " + text, part + " is not a whole pixel number: pixels are X,Y integers (from 0; "
                                           "the pixel's centre is sampled), e.g. " +
                                               std::to_string((long long)std::floor(d)));
        if (std::abs(d) > 1e9) throw Error("--pixel " + text, part + " is outside any image");
        out = int(d);
    };
    if (comma == std::string::npos) throw Error("--pixel " + text, "expected X,Y, two whole pixel numbers (from 0, y down)");
    whole(text.substr(0, comma), x);
    whole(text.substr(comma + 1), y);
}

}  // namespace

nlohmann::ordered_json probeJson(const Graph& g, const std::string& node, const std::string& pixel,
                                 const std::string& uvText, const std::string& res, const Limits& limits) {
    if (pixel.empty() && uvText.empty()) throw Error("probe", "give --uv U,V or --pixel X,Y");
    CompileOptions co;
    co.onlyNode = node;
    co.limits = limits;
    if (co.onlyNode.empty()) {
        // One output of one node: that node, as the user means it.
        CompileOptions every;
        every.limits = limits;
        auto all = compile(g, every);
        if (all->outputs.size() == 1 && all->outputs[0].kind == OutputSpec::Kind::Node)
            co.onlyNode = all->outputs[0].node;
        else
            throw Error("probe", "the graph has " + counted(all->outputs.size(), "output") +
                                     (all->outputs.size() == 1 ? " of several channels" : "") +
                                     "; name the node to evaluate with --node NAME");
    }
    auto cg = compile(g, co);
    if (!res.empty()) std::tie(cg->scene.width, cg->scene.height) = sizeOf(res).pair();
    const Scene& scene = cg->scene;
    nlohmann::ordered_json out;
    out["node"] = co.onlyNode;
    ProbeSample s;
    if (!pixel.empty()) {
        int x, y;
        parsePixel(pixel, x, y);
        if (x < 0 || y < 0 || x >= scene.width || y >= scene.height)
            throw Error("--pixel " + pixel, "is outside the " + std::to_string(scene.width) + "x" +
                                                  std::to_string(scene.height) + " image (X from 0 to " +
                                                  std::to_string(scene.width - 1) + ", Y from 0 to " +
                                                  std::to_string(scene.height - 1) + ")");
        s = probePixel(*cg, x, y);
        out["pixel"] = {x, y};
    } else {
        double u, v;
        char extra;
        if (std::sscanf(uvText.c_str(), "%lf,%lf%c", &u, &v, &extra) != 2 || !std::isfinite(u) || !std::isfinite(v))
            throw Error("--uv " + uvText, "expected U,V (two numbers)");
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
    nlohmann::ordered_json oct = nlohmann::ordered_json::object();
    for (const ProbeSample::OctaveValue& o : s.octaves) oct[o.pointer] = {{"asked", o.asked}, {"evaluated", num(o.evaluated)}};
    out["octaves"] = oct;  // per noise node: asked, and evaluated after the footprint clamp
    return out;
}

namespace {

int run(const ProbeArgs& a) {
    const Graph g = loadWithOverrides(a.graph, a.sets, Limits{});
    std::cout << probeJson(g, a.node, a.pixel, a.uv, a.res).dump(2) << "\n";
    return 0;
}

}  // namespace

void addProbe(CLI::App& app, int& status) {
    auto a = std::make_shared<ProbeArgs>();
    CLI::App* c = app.add_subcommand("probe", "evaluate one sample and print it with its differential geometry");
    c->add_option("graph", a->graph, "graph file (JSON)")->required();
    c->add_option("--node", a->node, "the node to evaluate (default: the node of a graph's one output)");
    auto uv = c->add_option("--uv", a->uv, "surface point U,V (baking only)");
    auto px = c->add_option("--pixel", a->pixel, "pixel X,Y, exactly as render evaluates it");
    uv->excludes(px);
    c->add_option("--res", a->res, "resolution WxH, overriding the graph's")->check(resolutionCheck());
    addSetOption(c, a->sets);
    c->callback([a, &status] {
        if (a->uv.empty() && a->pixel.empty()) throw Error("probe", "give --uv U,V or --pixel X,Y");
        status = run(*a);
    });
}

}  // namespace texbake::cli
