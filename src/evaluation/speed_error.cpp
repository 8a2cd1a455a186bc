#include "evaluation/speed_error.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "texbake/bake.h"
#include "texbake/error.h"
#include "texbake/registry.h"

namespace texbake {

namespace {

using nlohmann::json;

/// Every node object in the document with its --set path ("a", "a.tex1", ...).
void walkNodes(const json& node, const std::string& path, const std::function<void(const json&, const std::string&)>& f) {
    if (!node.is_object() || !node.contains("type")) return;
    f(node, path);
    for (auto it = node.begin(); it != node.end(); ++it)
        if (it.value().is_object()) walkNodes(it.value(), path + "." + it.key(), f);
}

std::vector<float> bakeLinear(const Graph& g, bool reference, int spp, int threads, int w, int h, double* seconds,
                              int* channels) {
    CompileOptions co;
    co.reference = reference;
    auto cg = compile(g, co);
    if (w > 0) {
        cg->scene.width = w;
        cg->scene.height = h;
    }
    for (auto& o : cg->outputs) {
        o.dtype = DType::Float;
        o.srgb = false;
    }
    BakeOptions bo;
    bo.reference = reference;
    bo.spp = spp;
    bo.threads = threads;
    BakeStats st;
    auto img = bake(*cg, bo, &st)[0];
    if (seconds) *seconds = st.evalSeconds;
    if (channels) *channels = img.channels;
    std::vector<float> v(img.bytes.size() / 4);
    for (size_t i = 0; i < v.size(); ++i) v[i] = img.valueAsFloat(i);
    return v;
}

double rmse(const std::vector<float>& a, const std::vector<float>& b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    return std::sqrt(s / double(a.size()));
}

}  // namespace

std::vector<BenchMethod> benchMethods(const Graph& g) {
    std::vector<std::string> patterns, dots, noises, adaptive, images, wrappers;
    const Registry& r = builtinRegistry();
    if (g.doc().contains("nodes") && g.doc()["nodes"].is_object())
        for (auto it = g.doc()["nodes"].begin(); it != g.doc()["nodes"].end(); ++it)
            walkNodes(it.value(), it.key(), [&](const json& n, const std::string& path) {
                if (!n["type"].is_string()) return;
                std::string type = n["type"];
                const NodeType* t = r.texture(type);
                if (!t) return;
                // By what the registry says the type can do, not by its name:
                // a `filter` choice (images), or the `aamode` choices.
                auto offers = [](const ParamSpec* p, const char* choice) {
                    return p && std::find(p->choices.begin(), p->choices.end(), choice) != p->choices.end();
                };
                const ParamSpec* a = t->param("aamode");
                if (offers(t->param("inside"), "point")) wrappers.push_back(path);  // antialias
                else if (t->param("filter")) images.push_back(path);
                else if (offers(a, "clamp")) {
                    noises.push_back(path);
                    if (offers(a, "adaptive")) adaptive.push_back(path);
                }
                else if (offers(a, "closedform")) patterns.push_back(path);
                else if (offers(a, "supersample")) dots.push_back(path);  // no closed form: dots
            });
    std::vector<BenchMethod> m;
    auto all = [](const std::vector<std::string>& nodes, const std::vector<std::string>& params) {
        std::vector<std::string> sets;
        for (auto& n : nodes)
            for (auto& p : params) sets.push_back(n + "." + p);
        return sets;
    };
    if (!patterns.empty()) {
        m.push_back({"aamode none", all(patterns, {"aamode=\"none\""})});
        m.push_back({"closedform", all(patterns, {"aamode=\"closedform\""})});
        for (int s : {2, 4, 8})
            m.push_back({"supersample " + std::to_string(s) + "x" + std::to_string(s),
                         all(patterns, {"aamode=\"supersample\"", "strata=" + std::to_string(s)})});
    }
    if (!dots.empty()) {
        m.push_back({"dots none", all(dots, {"aamode=\"none\""})});
        for (int s : {2, 4, 8})
            m.push_back({"dots supersample " + std::to_string(s) + "x" + std::to_string(s),
                         all(dots, {"aamode=\"supersample\"", "strata=" + std::to_string(s)})});
    }
    if (!noises.empty()) {
        m.push_back({"octave clamp", all(noises, {"aamode=\"clamp\""})});
        m.push_back({"octave filter", all(noises, {"aamode=\"filter\""})});
        m.push_back({"no clamp", all(noises, {"aamode=\"none\""})});
        if (!adaptive.empty()) m.push_back({"adaptive", all(adaptive, {"aamode=\"adaptive\""})});
    }
    if (!images.empty()) {
        for (const char* f : {"point", "bilinear", "trilinear"})
            m.push_back({f, all(images, {std::string("filter=\"") + f + "\""})});
        for (int a : {2, 8, 32})
            m.push_back({"ewa, maxanisotropy " + std::to_string(a),
                         all(images, {"filter=\"ewa\"", "maxanisotropy=" + std::to_string(a)})});
    }
    if (!wrappers.empty()) {
        // A scene's antialias node is off (strata 1) in its file, for the
        // rows above; these turn it on over the subgraph as the file has it.
        m.push_back({"antialias filter 4x4", all(wrappers, {"strata=4", "inside=\"filter\""})});
        m.push_back({"antialias point 4x4", all(wrappers, {"strata=4", "inside=\"point\""})});
        m.push_back({"antialias point 4x4 look",  // the first look at 2 x 2, threshold 0.05
                     all(wrappers, {"strata=4", "inside=\"point\"", "threshold=0.05"})});
    }
    if (m.empty()) m.push_back({"as given", {}});
    return m;
}

BenchScene benchScene(const Graph& graph, const BenchOptions& o) {
    BenchScene scene;
    scene.name = std::filesystem::path(graph.name()).stem().string();
    auto cg = compile(graph);
    scene.width = o.width > 0 ? o.width : cg->scene.width;
    scene.height = o.width > 0 ? o.height : cg->scene.height;
    for (const BenchMethod& m : benchMethods(graph)) {
        Graph g = graph;
        for (auto& s : m.sets) g.set(s);
        BenchRow row;
        row.method = m.label;
        std::vector<double> times;
        // One untimed run first: images load and build their pyramids on first use.
        bakeLinear(g, false, 1, o.threads, scene.width, scene.height, nullptr, nullptr);
        for (int r = 0; r < std::max(1, o.runs); ++r) {
            double t = 0;
            row.image = bakeLinear(g, false, 1, o.threads, scene.width, scene.height, &t, &scene.channels);
            times.push_back(t);
        }
        std::sort(times.begin(), times.end());
        double t = times[times.size() / 2];
        double samples = double(scene.width) * scene.height;
        row.nsPerSample = t * 1e9 * std::max(1, o.threads) / samples;
        row.samplesPerSecond = samples / t;
        scene.rows.push_back(std::move(row));
    }
    // The reference: 4N samples per pixel, with N raised until the references
    // at N and 4N differ by well under the smallest error reported.
    int n = 16;
    std::vector<float> low = bakeLinear(graph, true, n, 0, scene.width, scene.height, nullptr, nullptr);
    for (;;) {
        std::vector<float> high = bakeLinear(graph, true, 4 * n, 0, scene.width, scene.height, nullptr, nullptr);
        scene.refSpp = 4 * n;
        scene.refSelfRmse = rmse(low, high);
        scene.reference = std::move(high);
        double smallest = HUGE_VAL;
        for (auto& r : scene.rows) smallest = std::min(smallest, rmse(r.image, scene.reference));
        if (scene.refSelfRmse <= 0.25 * smallest || 16 * n > o.maxRefSpp) break;
        low = scene.reference;
        n *= 4;
    }
    for (auto& r : scene.rows) {
        r.rmse = rmse(r.image, scene.reference);
        r.psnr = r.rmse > 0 ? 20 * std::log10(1 / r.rmse) : HUGE_VAL;
        r.maxError = 0;
        for (size_t i = 0; i < r.image.size(); ++i)
            r.maxError = std::max(r.maxError, std::abs(double(r.image[i]) - scene.reference[i]));
        if (!o.keepImages) std::vector<float>().swap(r.image);
    }
    return scene;
}

}  // namespace texbake
