// Image lookups on the receding plane: texbake's trilinear and EWA filters
// against OpenImageIO's TextureSystem (trilinear and anisotropic, on a
// make_texture copy of the same image), with the same (s, t) and
// derivatives from texbake's camera, in one run, one thread. Reports time
// per lookup (median of several runs) and RMSE against the reference
// (`render --reference --spp 256`, bilinear at the finest level).
//
//   ./build/bench/texbake_bench_image [--res WxH] [--runs R]

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "image/ewa.h"
#include "image/image_cache.h"
#include "harness.h"
#include "texbake/bake.h"
#include "texbake/graph.h"
#include "mappings/mapping.h"

namespace fs = std::filesystem;

namespace {

double rmse(const std::vector<float>& a, const std::vector<float>& b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    return std::sqrt(s / a.size());
}

}  // namespace

int main(int argc, char** argv) {
    using texbake::bench::median;
    using texbake::bench::timeIt;
    int W = 512, H = 384, runs = 5;
    auto resolution = [&](const char* s) {  // WxH, both positive
        const char* x = std::strchr(s, 'x');
        if (!x) return false;
        const std::string w(s, x);
        int a = 0, b = 0;
        if (!texbake::bench::parsePositive(w.c_str(), a) || !texbake::bench::parsePositive(x + 1, b)) return false;
        W = a;
        H = b;
        return true;
    };
    texbake::bench::parseCommandLine(argc, argv, "[--res WxH] [--runs R]",
                                     {{"--res", "a resolution WxH", resolution},
                                      texbake::bench::positiveOption("--runs", runs)});
    fs::path dir = fs::temp_directory_path() / "texbake_bench_image";
    fs::create_directories(dir);
    // The image: a 1024² linear checker (8×8 checks), baked by texbake, as EXR so
    // both systems read the same linear values; and OIIO's tiled MIP-mapped copy.
    std::string make = R"({"version": 1, "resolution": [1024, 1024], "nodes": {"c": {"type": "checkerboard",
        "aamode": "none", "tex1": [0.85, 0.8, 0.7], "tex2": [0.1, 0.12, 0.25],
        "mapping": {"type": "mapping", "kind": "uv", "uscale": 8, "vscale": 8}}},
        "outputs": [{"node": "c", "file": "checker.exr", "dtype": "float"}]})";
    {
        auto cg = texbake::compile(texbake::Graph::parse(make, "make", dir));
        texbake::writeImageAtomic(dir / "checker.exr", texbake::bake(*cg, {})[0], cg->outputs[0].write, {});
        OIIO::ImageSpec config;
        config.attribute("maketx:filtername", "box");
        if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, (dir / "checker.exr").string(),
                                              (dir / "checker.tx").string(), config)) {
            std::fprintf(stderr, "make_texture failed: %s\n", OIIO::geterror().c_str());
            return 1;
        }
    }
    // The lookups: every pixel of the receding-plane camera.
    std::string scene = R"({"version": 1, "resolution": [)" + std::to_string(W) + "," + std::to_string(H) + R"(],
        "camera": {"type": "perspective", "eye": [0, 0, 1], "look_at": [0, 8, 0.3], "up": [0, 0, 1], "fov": 50},
        "nodes": {"i": {"type": "image", "filename": "checker.exr", "filter": "ewa",
                        "mapping": {"type": "mapping", "kind": "uv", "uscale": 0.25, "vscale": 0.25}}},
        "outputs": [{"node": "i", "file": "i.exr", "dtype": "float"}]})";
    texbake::Graph graph = texbake::Graph::parse(scene, "scene", dir);
    auto cg = texbake::compile(graph);
    std::vector<double> rx, ry;
    std::vector<uint32_t> pix;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            rx.push_back(x + 0.5);
            ry.push_back(y + 0.5);
            pix.push_back(uint32_t(y * W + x));
        }
    texbake::SampleBatch batch;
    cg->scene.generate(rx.data(), ry.data(), pix.data(), rx.size(), 1.0, batch);
    texbake::TexCoord2D tc;
    cg->mappings[0].mapping->map2D(batch, tc);
    std::vector<size_t> hits;  // pixels that see the plane
    for (size_t i = 0; i < batch.n; ++i)
        if (batch.hit[i]) hits.push_back(i);
    const size_t n = hits.size();

    // The reference, through texbake's own reference renderer.
    texbake::CompileOptions ro;
    ro.reference = true;
    auto rg = texbake::compile(graph, ro);
    texbake::BakeOptions rb;
    rb.reference = true;
    rb.spp = 256;
    auto refImg = texbake::bake(*rg, rb)[0];
    std::vector<float> ref;
    for (size_t i : hits)
        for (int c = 0; c < 3; ++c) ref.push_back(refImg.valueAsFloat(i * 3 + c));

    auto img = texbake::openImage(dir / "checker.exr", texbake::Limits{}.imageTexels, "", "bench", "bench");
    const texbake::MipMap& mip = img->mipmap("bench");
    std::vector<float> out(n * 3);
    struct Row {
        std::string name;
        double seconds, error;
    };
    std::vector<Row> rows;
    // The lookups' coordinates packed, for the batch call the image node makes
    // (batches of 256, as the render path's).
    std::vector<float> S, T, DSDX, DTDX, DSDY, DTDY;
    for (size_t i : hits) {
        S.push_back(tc.s[i]);
        T.push_back(tc.t[i]);
        DSDX.push_back(tc.dsdx[i]);
        DTDX.push_back(tc.dtdx[i]);
        DSDY.push_back(tc.dsdy[i]);
        DTDY.push_back(tc.dtdy[i]);
    }
    texbake::EwaScratch scratch;
    auto runTexbake = [&](const char* name, bool ewa, float aniso) {
        double t = timeIt(runs, [&] {
            if (ewa) {
                for (size_t k = 0; k < n; k += 256)
                    mip.ewaBatch(&S[k], &T[k], &DSDX[k], &DTDX[k], &DSDY[k], &DTDY[k], std::min<size_t>(256, n - k),
                                 aniso, texbake::Wrap::Repeat, &out[k * 3], scratch);
                return;
            }
            for (size_t k = 0; k < n; ++k) {
                size_t i = hits[k];
                mip.trilinear(tc.s[i], tc.t[i],
                              std::max(std::max(std::abs(tc.dsdx[i]), std::abs(tc.dtdx[i])),
                                       std::max(std::abs(tc.dsdy[i]), std::abs(tc.dtdy[i]))),
                              texbake::Wrap::Repeat, &out[k * 3]);
            }
        });
        rows.push_back({name, t, rmse(out, ref)});
    };
    runTexbake("texbake trilinear", false, 8);
    runTexbake("texbake EWA, maxanisotropy 8", true, 8);
    runTexbake("texbake EWA, maxanisotropy 16", true, 16);

    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(false);
    ts->attribute("max_memory_MB", 1024.0f);
    OIIO::ustring file((dir / "checker.tx").string());
    auto runOiio = [&](const char* name, OIIO::TextureOpt::MipMode mode, int aniso) {
        OIIO::TextureOpt opt;
        opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
        opt.mipmode = mode;
        opt.interpmode = OIIO::TextureOpt::InterpBilinear;
        opt.anisotropic = aniso;
        OIIO::TextureSystem::Perthread* thread = ts->get_perthread_info();
        OIIO::TextureSystem::TextureHandle* handle = ts->get_texture_handle(file, thread);
        double t = timeIt(runs, [&] {
            for (size_t k = 0; k < n; ++k) {
                size_t i = hits[k];
                // OpenImageIO's t runs down the image; texbake's (pbrt's) up.
                ts->texture(handle, thread, opt, tc.s[i], 1 - tc.t[i], tc.dsdx[i], -tc.dtdx[i], tc.dsdy[i],
                            -tc.dtdy[i], 3, &out[k * 3]);
            }
        });
        rows.push_back({name, t, rmse(out, ref)});
    };
    runOiio("OpenImageIO TextureSystem trilinear", OIIO::TextureOpt::MipModeTrilinear, 1);
    runOiio("OpenImageIO TextureSystem anisotropic 8", OIIO::TextureOpt::MipModeAniso, 8);
    runOiio("OpenImageIO TextureSystem anisotropic 16", OIIO::TextureOpt::MipModeAniso, 16);
    OIIO::TextureSystem::destroy(ts);

    std::printf("1024² checker image on the receding plane, %dx%d pixels (%zu lookups), 1 thread, median of %d runs;\n"
                "RMSE against render --reference --spp 256 (linear)\n\n", W, H, n, runs);
    std::printf("%-42s %12s %10s\n", "filter", "ns/lookup", "RMSE");
    for (auto& r : rows) std::printf("%-42s %12.1f %10.5f\n", r.name.c_str(), r.seconds * 1e9 / n, r.error);
    double oiioAniso = rows[4].seconds, ours = rows[1].seconds;
    std::printf("\ntexbake EWA (8) is %.2fx as fast as OpenImageIO anisotropic (8), RMSE %.5f vs %.5f\n",
                oiioAniso / ours, rows[1].error, rows[4].error);
    return 0;
}
