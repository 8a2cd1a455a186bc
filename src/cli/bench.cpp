// texbake bench: speed against error for each scene and antialiasing choice,
// as a table, JSON, CSV and a log-log SVG plot.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "evaluation/speed_error.h"
#include "cli/cli.h"
#include "core/platform.h"
#include "core/atomic_files.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "texbake/version.h"

namespace texbake::cli {

namespace {

struct BenchArgs {
    std::vector<std::string> graphs;
    std::string json, csv, plot, images, res;
    BenchOptions opt;
};

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

void writeText(const std::string& path, const std::string& text) {
    writeFilesAtomic({path}, [&](size_t, const std::filesystem::path& temp) {
        std::ofstream out(temp, std::ios::binary);
        out << text;
        if (!out.flush()) throw Error(path, "cannot write");
    });
}

/// Log-log panels, one per scene: RMSE against ns/sample, every method a
/// labelled point, the Pareto front (nothing both faster and more accurate)
/// joined, and the reference's own error as a dashed line.
std::string svgPlot(const std::vector<BenchScene>& scenes) {
    const int pw = 420, ph = 300, cols = std::min<int>(3, int(scenes.size()));
    const int rows = int((scenes.size() + cols - 1) / cols);
    std::ostringstream s;
    s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << cols * pw << "' height='" << rows * ph + 30
      << "' font-family='DejaVu Sans, sans-serif' font-size='10'>\n<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='10' y='18' font-size='13'>texbake bench: RMSE against the reference vs time per sample (log-log); "
         "the line joins the Pareto front, dashes mark the reference's own error</text>\n";
    for (size_t k = 0; k < scenes.size(); ++k) {
        const BenchScene& sc = scenes[k];
        const int ox = int(k % cols) * pw, oy = int(k / cols) * ph + 30;
        const double x0 = ox + 55, x1 = ox + pw - 15, y0 = oy + ph - 40, y1 = oy + 25;
        double tmin = HUGE_VAL, tmax = 0, emin = std::max(sc.refSelfRmse, 1e-6), emax = 0;
        for (auto& r : sc.rows) {
            tmin = std::min(tmin, r.nsPerSample);
            tmax = std::max(tmax, r.nsPerSample);
            emin = std::min(emin, std::max(r.rmse, 1e-6));
            emax = std::max(emax, r.rmse);
        }
        double lt0 = std::floor(std::log10(tmin)), lt1 = std::ceil(std::log10(tmax * 1.01));
        double le0 = std::floor(std::log10(emin)), le1 = std::ceil(std::log10(emax * 1.01));
        if (lt1 <= lt0) lt1 = lt0 + 1;
        if (le1 <= le0) le1 = le0 + 1;
        auto X = [&](double t) { return x0 + (std::log10(t) - lt0) / (lt1 - lt0) * (x1 - x0); };
        auto Y = [&](double e) { return y0 - (std::log10(std::max(e, 1e-6)) - le0) / (le1 - le0) * (y0 - y1); };
        s << "<text x='" << ox + 55 << "' y='" << oy + 15 << "' font-size='12' font-weight='bold'>" << sc.name
          << "</text>\n<rect x='" << x0 << "' y='" << y1 << "' width='" << x1 - x0 << "' height='" << y0 - y1
          << "' fill='none' stroke='#888'/>\n";
        for (double d = lt0; d <= lt1; ++d) {
            s << "<line x1='" << X(std::pow(10, d)) << "' y1='" << y1 << "' x2='" << X(std::pow(10, d)) << "' y2='" << y0
              << "' stroke='#eee'/><text x='" << X(std::pow(10, d)) - 10 << "' y='" << y0 + 13 << "'>"
              << fmt("%g", std::pow(10, d)) << "</text>\n";
        }
        for (double d = le0; d <= le1; ++d)
            s << "<line x1='" << x0 << "' y1='" << Y(std::pow(10, d)) << "' x2='" << x1 << "' y2='" << Y(std::pow(10, d))
              << "' stroke='#eee'/><text x='" << ox + 8 << "' y='" << Y(std::pow(10, d)) + 3 << "'>"
              << fmt("%g", std::pow(10, d)) << "</text>\n";
        s << "<text x='" << (x0 + x1) / 2 - 30 << "' y='" << y0 + 27 << "'>ns / sample</text>\n";
        s << "<text x='" << ox + 8 << "' y='" << y1 - 6 << "'>RMSE</text>\n";
        s << "<line x1='" << x0 << "' y1='" << Y(sc.refSelfRmse) << "' x2='" << x1 << "' y2='" << Y(sc.refSelfRmse)
          << "' stroke='#c33' stroke-dasharray='4 3'/><text x='" << x1 - 150 << "' y='" << Y(sc.refSelfRmse) - 3
          << "' fill='#c33'>reference " << sc.refSpp << " spp vs " << sc.refSpp / 4 << "</text>\n";
        std::vector<const BenchRow*> sorted;
        for (auto& r : sc.rows) sorted.push_back(&r);
        std::sort(sorted.begin(), sorted.end(), [](auto a, auto b) { return a->nsPerSample < b->nsPerSample; });
        std::string front;
        double best = HUGE_VAL;
        for (auto* r : sorted)
            if (r->rmse < best) {
                best = r->rmse;
                front += fmt("%.1f,", X(r->nsPerSample)) + fmt("%.1f ", Y(r->rmse));
            }
        s << "<polyline points='" << front << "' fill='none' stroke='#36c' stroke-width='1.5'/>\n";
        // Labels: to the left of points in the right third; neighbours that
        // would collide alternate above and below.
        std::vector<std::pair<double, double>> placed;
        for (auto& r : sc.rows) {
            double px = X(r.nsPerSample), py = Y(r.rmse), ly = py - 5;
            for (auto& [qx, qy] : placed)
                if (std::abs(qx - px) < 90 && std::abs(qy - ly) < 11) ly += 13;
            placed.push_back({px, ly});
            bool left = px > x0 + 0.62 * (x1 - x0);
            s << "<circle cx='" << px << "' cy='" << py << "' r='3.5' fill='#36c'/><text x='" << (left ? px - 5 : px + 5)
              << "' y='" << ly << "'" << (left ? " text-anchor='end'" : "") << ">" << r.method << "</text>\n";
        }
    }
    s << "</svg>\n";
    return s.str();
}

void writeImages(const std::string& dir, const BenchScene& sc) {
    std::filesystem::create_directories(dir);
    auto save = [&](const std::string& name, const std::vector<float>& v) {
        BakedImage img;
        img.width = sc.width;
        img.height = sc.height;
        img.channels = sc.channels;
        img.dtype = DType::UInt8;
        img.bytes.resize(v.size());
        for (size_t i = 0; i < v.size(); ++i)
            img.bytes[i] = uint8_t(std::clamp(srgbEncode(v[i]), 0.0f, 1.0f) * 255 + 0.5f);
        WriteOptions srgb;
        srgb.colorSpace = "sRGB";
        writeImageAtomic(std::filesystem::path(dir) / (name + ".png"), img, srgb, {{"Software", "texbake bench"}});
    };
    save(sc.name + "_reference", sc.reference);
    for (auto& r : sc.rows) {
        std::string label = r.method;
        for (char& c : label)
            if (!std::isalnum(uint8_t(c))) c = '_';
        save(sc.name + "_" + label, r.image);
        std::vector<float> err(r.image.size());
        for (size_t i = 0; i < err.size(); ++i) err[i] = std::min(1.0f, 4 * std::abs(r.image[i] - sc.reference[i]));
        save(sc.name + "_" + label + "_error_x4", err);
    }
}

int run(BenchArgs& a) {
    if (a.graphs.empty()) {
        // TEXBAKE_BENCH_DIR, else the suite installed beside the executable
        // (PREFIX/bin/texbake → PREFIX/share/texbake/bench), else the source tree's.
        const char* env = std::getenv("TEXBAKE_BENCH_DIR");
        std::filesystem::path dir = env && *env ? env : TEXBAKE_BENCH_DIR;
        std::error_code ec;
        if (!(env && *env)) {
            const std::filesystem::path program = platform::programFolder();
            auto installed = program.parent_path() / "share/texbake/bench";
            if (!program.empty() && std::filesystem::is_directory(installed, ec)) dir = installed;
        }
        for (auto& e : std::filesystem::directory_iterator(dir, ec))
            if (e.path().extension() == ".json") a.graphs.push_back(e.path().string());
        if (a.graphs.empty()) throw Error(dir.string(), "no bench scenes here (set TEXBAKE_BENCH_DIR)");
        std::sort(a.graphs.begin(), a.graphs.end());
    }
    if (!a.res.empty()) std::tie(a.opt.width, a.opt.height) = sizeOf(a.res).pair();
    a.opt.keepImages = !a.images.empty();
    std::vector<BenchScene> scenes;
    std::printf("texbake %s bench, %s, %s, %s; errors in linear values against render --reference\n\n", version(),
                isaName(), counted(size_t(a.opt.threads), "thread").c_str(),
                a.opt.runs == 1 ? "one run" : ("median of " + std::to_string(a.opt.runs) + " runs").c_str());
    // The scene column as wide as the longest scene name (long names shifted the columns).
    int nameWidth = 22;
    for (auto& path : a.graphs)
        nameWidth = std::max(nameWidth, int(std::filesystem::path(path).stem().string().size()) + 1);
    std::printf("%-*s %-26s %10s %10s %9s %7s %8s\n", nameWidth, "scene", "method", "ns/sample", "Msample/s", "RMSE", "PSNR",
                "max err");
    for (auto& path : a.graphs) {
        Graph g = Graph::load(path);
        BenchScene sc = benchScene(g, a.opt);
        for (auto& r : sc.rows)
            std::printf("%-*s %-26s %10.1f %10.2f %9.5f %7.2f %8.4f\n", nameWidth, sc.name.c_str(), r.method.c_str(),
                        r.nsPerSample, r.samplesPerSecond / 1e6, r.rmse, r.psnr, r.maxError);
        std::printf("%-*s %-26s %10s %10s %9.5f %7s %8s\n\n", nameWidth, sc.name.c_str(),
                    ("reference " + std::to_string(sc.refSpp / 4) + " vs " + std::to_string(sc.refSpp) + " spp").c_str(),
                    "", "", sc.refSelfRmse, "", "");
        std::fflush(stdout);
        if (!a.images.empty()) writeImages(a.images, sc);
        for (auto& r : sc.rows) std::vector<float>().swap(r.image);
        scenes.push_back(std::move(sc));
    }
    if (!a.json.empty()) {
        nlohmann::ordered_json j = {{"version", version()}, {"isa", isaName()}, {"threads", a.opt.threads},
                                    {"runs", a.opt.runs}};
        nlohmann::ordered_json arr = nlohmann::ordered_json::array();
        for (auto& sc : scenes) {
            nlohmann::ordered_json rows = nlohmann::ordered_json::array();
            for (auto& r : sc.rows)
                rows.push_back({{"method", r.method}, {"ns_per_sample", r.nsPerSample},
                                {"samples_per_second", r.samplesPerSecond}, {"rmse", r.rmse},
                                {"psnr", std::isfinite(r.psnr) ? nlohmann::ordered_json(r.psnr) : nlohmann::ordered_json(nullptr)},
                                {"max_error", r.maxError}});
            arr.push_back({{"scene", sc.name}, {"width", sc.width}, {"height", sc.height},
                           {"reference_spp", sc.refSpp}, {"reference_self_rmse", sc.refSelfRmse}, {"methods", rows}});
        }
        j["scenes"] = arr;
        writeText(a.json, j.dump(2) + "\n");
    }
    if (!a.csv.empty()) {
        std::ostringstream c;
        c << "scene,method,ns_per_sample,samples_per_second,rmse,psnr,max_error,reference_spp,reference_self_rmse\n";
        for (auto& sc : scenes)
            for (auto& r : sc.rows)
                c << sc.name << ",\"" << r.method << "\"," << r.nsPerSample << "," << r.samplesPerSecond << "," << r.rmse
                  << "," << r.psnr << "," << r.maxError << "," << sc.refSpp << "," << sc.refSelfRmse << "\n";
        writeText(a.csv, c.str());
    }
    if (!a.plot.empty()) writeText(a.plot, svgPlot(scenes));
    return 0;
}

}  // namespace

void addBench(CLI::App& app, int& status) {
    auto a = std::make_shared<BenchArgs>();
    CLI::App* c = app.add_subcommand("bench", "speed against error: every antialiasing choice of each scene, timed "
                                             "and compared with a self-checked reference");
    c->add_option("graphs", a->graphs, "scenes (default: the built-in suite in data/bench/)");
    c->add_option("--threads", a->opt.threads, "threads for the timed runs (default 1)")->check(CLI::Range(1, 1024));
    c->add_option("--runs", a->opt.runs, "timed runs per method; the median is reported (default 3)")->check(CLI::Range(1, 100));
    c->add_option("--res", a->res, "resolution WxH for every scene")->check(resolutionCheck());
    c->add_option("--max-ref-spp", a->opt.maxRefSpp, "cap on the reference's samples per pixel (default 16384)");
    c->add_option("--json", a->json, "write the results as JSON");
    c->add_option("--csv", a->csv, "write the results as CSV");
    c->add_option("--plot", a->plot, "write an SVG plot of error against time per scene");
    c->add_option("--images", a->images, "write each method's image, its error (x4) and the reference here");
    c->callback([a, &status] { status = run(*a); });
}

}  // namespace texbake::cli
