// pbrt's image texture: an image pyramid looked up through a 2D mapping with
// one of four filters.

#include <algorithm>
#include <vector>

#include "core/finite.h"
#include "texbake/error.h"
#include "core/spacing.h"
#include "graph/builder.h"
#include "textures/pattern.h"
#include "image/ewa.h"
#include "image/image_cache.h"
#include "mappings/mapping.h"

namespace texbake {

namespace {

enum class Filter { Point, Bilinear, Trilinear, EWA };
/// Which MIP level point, bilinear and trilinear read.
enum class Level { Texbake, PbrtV4, PbrtV3 };

class ImageNode final : public TextureNode {
  public:
    ImageNode(std::shared_ptr<const Mapping> m, std::shared_ptr<CachedImage> img, std::string where, Filter f,
              Level level, float maxAniso, Wrap wrap, float scale, bool invert)
        : mapping_(std::move(m)), image_(std::move(img)), where_(std::move(where)), filter_(f),
          level_(f == Filter::EWA ? Level::Texbake : level), maxAniso_(maxAniso), wrap_(wrap), scale_(scale),
          invert_(invert) {
        setChannels(image_->info().channels);
    }
    unsigned reads() const override { return mapping_->reads(); }

    void eval(EvalContext& ctx, const SampleBatch& b, Channels out) const override {
        const MipMap& mip = image_->mipmap(where_);
        Pool<TexCoord2D>::Lease tc(ctx.coords2D());
        mapping_->map2D(b, *tc);
        // EWA's and trilinear's footprints at least the coordinates' spacing
        // (core/spacing.h): far out they reach the coarsest level, the mean.
        if (filter_ == Filter::EWA || filter_ == Filter::Trilinear || level_ != Level::Texbake)
            footprintsAtLeastSpacing(*tc, b.n);
        const int nc = out.count;
        float v[4];
        Pool<std::vector<float>>::Lease ewaLease(ctx.floats());
        std::vector<float>& ewaOut = *ewaLease;
        if (filter_ == Filter::EWA) {
            // The whole batch at once, so the texel sums run on the vector kernel.
            ewaOut.resize(b.n * size_t(nc));
            mip.ewaBatch(tc->s.data(), tc->t.data(), tc->dsdx.data(), tc->dtdx.data(), tc->dsdy.data(),
                         tc->dtdy.data(), b.n, maxAniso_, wrap_, ewaOut.data(), ctx.workspace<EwaScratch>());
        }
        for (size_t i = 0; i < b.n; ++i) {
            float s = tc->s[i], t = tc->t[i];
            if (level_ != Level::Texbake) {
                const float d = std::max(std::max(std::abs(tc->dsdx[i]), std::abs(tc->dtdx[i])),
                                         std::max(std::abs(tc->dsdy[i]), std::abs(tc->dtdy[i])));
                mip.pbrtLevel(filter_ == Filter::Point ? 0 : filter_ == Filter::Bilinear ? 1 : 2,
                              level_ == Level::PbrtV3, s, t, d, wrap_, v);
            } else switch (filter_) {
                case Filter::Point: mip.point(s, t, wrap_, v); break;
                case Filter::Bilinear: mip.bilinear(0, s, t, wrap_, v); break;
                case Filter::Trilinear: {
                    float w = std::max(std::max(std::abs(tc->dsdx[i]), std::abs(tc->dtdx[i])),
                                       std::max(std::abs(tc->dsdy[i]), std::abs(tc->dtdy[i])));
                    mip.trilinear(s, t, w, wrap_, v);
                    break;
                }
                case Filter::EWA:
                    for (int c = 0; c < nc; ++c) v[c] = ewaOut[i * nc + c];
                    break;
            }
            for (int c = 0; c < nc; ++c) {
                // pbrt-v4: scale, then invert, then clamp at zero.
                float x = saturateToFloat(double(scale_) * v[c]);  // the float product, saturated (exact in double)
                if (invert_) x = 1 - x;
                out.c[c][i] = std::max(0.0f, x);
            }
        }
    }

    /// A grey image read bilinearly: where the lookup is magnified (the
    /// pixel's footprint at most a texel), the bilinear surface's exact
    /// slope; where it is minified, pbrt's bump-mapping difference of the
    /// looked-up height over half the footprint, (h(u + δu) − h(u))/δu with
    /// δu = ½(|∂u/∂x| + |∂u/∂y|) (0.0005 where that is 0), likewise v —
    /// the exact slope at a sample that never straddles a texel edge would
    /// miss every edge the footprint covers (a minified checker: slope 0).
    bool hasSurfaceGradient(const Program&) const override {
        return filter_ == Filter::Bilinear && level_ == Level::Texbake && channels() == 1 &&
               mapping_->differentialsLinear();
    }
    void evalSurfaceGradient(EvalContext& ctx, const Program&, const SampleBatch& b, float* value, float* ddu,
                             float* ddv) const override {
        const MipMap& mip = image_->mipmap(where_);
        Pool<TexCoord2D>::Lease tc(ctx.coords2D()), along(ctx.coords2D());
        mapping_->map2D(b, *tc);
        Pool<SampleBatch>::Lease unit(ctx.batches());
        alongSurface(b, *unit);
        mapping_->map2D(*unit, *along);  // dsdx = ∂s/∂u, dsdy = ∂s/∂v, likewise t
        const ImageLevel& finest = mip.level(0);
        const double texels = std::max(finest.width, finest.height);
        auto finish = [&](float v) {  // as eval: scale, invert, clamp at zero
            float x = saturateToFloat(double(scale_) * v);
            if (invert_) x = 1 - x;
            return std::max(0.0f, x);
        };
        for (size_t i = 0; i < b.n; ++i) {
            const double reach = std::max(std::max(std::abs(tc->dsdx[i]), std::abs(tc->dtdx[i])),
                                          std::max(std::abs(tc->dsdy[i]), std::abs(tc->dtdy[i]))) * texels;
            if (reach > 1) {  // minified: pbrt's difference over half the footprint
                float du, dv;
                bumpSteps(b, i, du, dv);
                float h0, hu, hv;
                mip.bilinear(0, tc->s[i], tc->t[i], wrap_, &h0);
                mip.bilinear(0, tc->s[i] + along->dsdx[i] * du, tc->t[i] + along->dtdx[i] * du, wrap_, &hu);
                mip.bilinear(0, tc->s[i] + along->dsdy[i] * dv, tc->t[i] + along->dtdy[i] * dv, wrap_, &hv);
                const float f0 = finish(h0);
                value[i] = f0;
                ddu[i] = saturateToFloat((double(finish(hu)) - f0) / du);
                ddv[i] = saturateToFloat((double(finish(hv)) - f0) / dv);
                continue;
            }
            float v, ds, dt;
            mip.bilinearGradient(0, tc->s[i], tc->t[i], wrap_, &v, &ds, &dt);
            float x = saturateToFloat(double(scale_) * v), k = scale_;
            if (invert_) x = 1 - x, k = -k;
            value[i] = std::max(0.0f, x);  // as eval: scale, invert, clamp at zero
            if (!(x > 0)) k = 0;
            const float du = k * (ds * along->dsdx[i] + dt * along->dtdx[i]);
            const float dv = k * (ds * along->dsdy[i] + dt * along->dtdy[i]);
            // Where a huge scale leaves float's range, the same in double, saturated.
            ddu[i] = finiteF(du) ? du : saturateToFloat(double(k) * (double(ds) * along->dsdx[i] + double(dt) * along->dtdx[i]));
            ddv[i] = finiteF(dv) ? dv : saturateToFloat(double(k) * (double(ds) * along->dsdy[i] + double(dt) * along->dtdy[i]));
        }
    }

  private:
    std::shared_ptr<const Mapping> mapping_;
    std::shared_ptr<CachedImage> image_;
    std::string where_;  ///< graph file and JSON Pointer of "filename", for read errors during the bake
    Filter filter_;
    Level level_;
    float maxAniso_;
    Wrap wrap_;
    float scale_;
    bool invert_;
};

}  // namespace

void registerImageTextures(Registry& r) {
    using K = ParamKind;
    const ParamSpec filename =
        ParamSpec{"filename", K::String, nullptr, "image file, relative to the graph's folder"}.orInstead("array");
    ParamSpec aniso = ParamSpec{"maxanisotropy", K::Float, 8, "EWA: longest ratio of the ellipse's axes"}.within(1, 64);
    r.add({"image", false,
           "an image through a MIP map: point, bilinear (finest level), trilinear or EWA filtering",
           "float for 1- and 2-channel images, rgb for 3 and more (alpha is dropped); float with a channel choice",
           {{"mapping", K::Mapping, nullptr, "2D mapping (default uv); (0, 0) is the image's lower left"},
            filename,
            {"array", K::String, nullptr,
             "instead of filename: the name of an image held in memory (the Python module's numpy arrays, docs/python.md)"},
            enumParam<Filter>("filter", "ewa", "reconstruction and prefilter",
                              {{"point", Filter::Point}, {"bilinear", Filter::Bilinear},
                               {"trilinear", Filter::Trilinear}, {"ewa", Filter::EWA}}),
            aniso,
            enumParam<Level>("level", "texbake",
                             "which MIP level point, bilinear and trilinear read: texbake (point and bilinear the "
                             "finest, trilinear where a texel is as wide as the footprint), pbrt-v4 (level L − 1 + "
                             "log2(2·max derivative), trilinear blending from level 1 on), pbrt-v3 (the same, "
                             "trilinear blending from level 0 on); EWA always chooses its own",
                             {{"texbake", Level::Texbake}, {"pbrt-v4", Level::PbrtV4}, {"pbrt-v3", Level::PbrtV3}}),
            enumParam<Wrap>("wrap", "repeat", "outside [0, 1]²",
                            {{"repeat", Wrap::Repeat}, {"black", Wrap::Black}, {"clamp", Wrap::Clamp}}),
            {"scale", K::Float, 1, "multiplies the texel values"},
            {"invert", K::Bool, false, "1 − value (after scale), as pbrt"},
            {"encoding", K::String, nullptr,
             "sRGB, linear or \"gamma <g>\", in any case; without it, a file tagged linear is linear, other 8-bit files sRGB, the rest linear"},
            enumParam<ChannelChoice>(
                "channel", "auto",
                "auto: grey or RGB as the file has; else a float texture: r, g, b (a grey file's grey), a (alpha, as "
                "stored), mean (of decoded R, G, B: pbrt-v4), luminance (0.212671 R + 0.715160 G + 0.072169 B of the "
                "file's values, then decoded: pbrt-v3), mean-or-alpha (an RGBA file's alpha unless it is 1 everywhere, else the "
                "mean: pbrt-v4's bilinear float lookup)",
                {{"auto", ChannelChoice::Auto}, {"r", ChannelChoice::R}, {"g", ChannelChoice::G},
                 {"b", ChannelChoice::B}, {"a", ChannelChoice::A}, {"mean", ChannelChoice::Mean},
                 {"luminance", ChannelChoice::Luminance}, {"mean-or-alpha", ChannelChoice::MeanOrAlpha}})},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               auto m = b.mapping2D();
               const std::string encoding = b.has("encoding") ? b.string("encoding") : "";
               const ChannelChoice choice = b.choiceAs<ChannelChoice>("channel");
               std::shared_ptr<CachedImage> img;
               std::string where = b.location("filename");
               if (b.has("array")) {
                   const std::string name = b.string("array");
                   auto array = b.graph().array(name);
                   if (!array) {
                       const auto names = b.graph().arrayNames();
                       b.fail("array", "no image \"" + name + "\" is held in memory" +
                                           (names.empty() ? std::string(" (arrays come from the Python module: texbake.bake with a numpy array)")
                                                          : didYouMean(name, names)));
                   }
                   img = openArrayImage(array, b.limits().imageTexels, name, encoding, b.pointer("array"), b.pointer("encoding"), choice,
                                        b.pointer("channel"));
                   where = b.location("array");
               } else {
                   std::string file = b.string("filename");
                   if (file.empty()) b.fail("filename", "the file name is empty");
                   std::filesystem::path path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file)
                                                                                          : b.graphDir() / file;
                   b.addInputFile(path.string());
                   img = openImage(path, b.limits().imageTexels, encoding, b.pointer("filename"), b.pointer("encoding"), choice, b.pointer("channel"));
               }
               Filter filter = b.choiceAs<Filter>("filter");
               // The reference reads the finest level with bilinear reconstruction.
               if (b.reference()) filter = Filter::Bilinear;
               const Wrap wrap = b.choiceAs<Wrap>("wrap");
               // The reference's finest level is the ground truth, whatever the level rule.
               const Level level = b.reference() ? Level::Texbake : b.choiceAs<Level>("level");
               return std::make_unique<ImageNode>(m, img, where, filter, level, b.floatNumber("maxanisotropy"), wrap,
                                                  b.floatNumber("scale"), b.boolean("invert"));
           }});
}

}  // namespace texbake
