// texbake probe: one sample, exactly as render evaluates it, with its whole
// differential geometry, as JSON.

#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli/cli.h"
#include "texbake/error.h"
#include "texbake/mapping.h"

namespace texbake::cli {

namespace {

struct ProbeArgs {
    std::string graph, node, uv, pixel, res;
    std::vector<std::string> sets;
};

nlohmann::ordered_json num(double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); }

template <typename A>
nlohmann::ordered_json vec(const A& a, size_t i) {
    return {num(a.x[i]), num(a.y[i]), num(a.z[i])};
}

int run(const ProbeArgs& a) {
    Graph g = loadWithOverrides(a.graph, a.sets);
    CompileOptions co;
    co.onlyNode = a.node;
    auto cg = compile(g, co);
    if (!a.res.empty()) parseResolution(a.res, cg->scene.width, cg->scene.height);
    const Scene& scene = cg->scene;
    SampleBatch batch;
    nlohmann::ordered_json out;
    out["node"] = a.node;
    if (!a.pixel.empty()) {
        int x, y;
        char extra;
        if (std::sscanf(a.pixel.c_str(), "%d,%d%c", &x, &y, &extra) != 2 || x < 0 || y < 0 || x >= scene.width ||
            y >= scene.height)
            throw Error("--pixel " + a.pixel, "expected X,Y inside the " + std::to_string(scene.width) + "x" +
                                                  std::to_string(scene.height) + " image");
        double rx = x + 0.5, ry = y + 0.5;
        uint32_t pix = uint32_t(size_t(y) * scene.width + x);
        scene.generate(&rx, &ry, &pix, 1, 1.0, batch);
        out["pixel"] = {x, y};
    } else {
        double u, v;
        char extra;
        if (std::sscanf(a.uv.c_str(), "%lf,%lf%c", &u, &v, &extra) != 2 || !std::isfinite(u) || !std::isfinite(v))
            throw Error("--uv " + a.uv, "expected U,V (two numbers)");
        if (scene.camera) throw Error("--uv", "the graph has a camera; use --pixel X,Y");
        scene.generateAtUV(u, v, batch);
    }
    ProgramScratch scratch;
    cg->program.eval(batch, scratch);
    ConstChannels c = cg->program.output(scratch, 0);
    bool hit = batch.hit[0];
    if (c.count == 1) out["value"] = num(hit ? c.c[0][0] : cg->background[0]);
    else
        out["value"] = {num(hit ? c.c[0][0] : cg->background[0]), num(hit ? c.c[1][0] : cg->background[1]),
                        num(hit ? c.c[2][0] : cg->background[2])};
    out["hit"] = hit;
    out["p"] = vec(batch.p, 0);
    out["n"] = vec(batch.nrm, 0);
    out["u"] = num(batch.u[0]);
    out["v"] = num(batch.v[0]);
    out["dpdu"] = vec(batch.dpdu, 0);
    out["dpdv"] = vec(batch.dpdv, 0);
    out["dpdx"] = vec(batch.dpdx, 0);
    out["dpdy"] = vec(batch.dpdy, 0);
    out["dudx"] = num(batch.dudx[0]);
    out["dudy"] = num(batch.dudy[0]);
    out["dvdx"] = num(batch.dvdx[0]);
    out["dvdy"] = num(batch.dvdy[0]);
    nlohmann::ordered_json maps = nlohmann::ordered_json::object();
    for (auto& m : cg->mappings) {
        if (m.mapping->is3D()) {
            TexCoord3D tc;
            m.mapping->map3D(batch, tc);
            maps[m.pointer] = {{"p", vec(tc.p, 0)}, {"dpdx", vec(tc.dpdx, 0)}, {"dpdy", vec(tc.dpdy, 0)}};
            continue;
        }
        TexCoord2D tc;
        m.mapping->map2D(batch, tc);
        maps[m.pointer] = {{"s", num(tc.s[0])},       {"t", num(tc.t[0])},       {"dsdx", num(tc.dsdx[0])},
                           {"dsdy", num(tc.dsdy[0])}, {"dtdx", num(tc.dtdx[0])}, {"dtdy", num(tc.dtdy[0])}};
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
