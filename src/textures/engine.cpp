// remap and ramp: what a bake for a game engine or renderer does to a value
// before it is stored — levels and inversion into [0, 1], and a colour ramp.
// Both are pointwise (applied to each sample's value; antialiasing is the
// input's).

#include <algorithm>
#include <cmath>

#include "graph/builder.h"

namespace texbake {

namespace {

class RemapNode final : public TextureNode {
  public:
    RemapNode(Input in, double inLo, double inHi, double outLo, double outHi, bool clamp)
        : in_(in), clamp_(clamp) {
        setChannels(in.channels);
        // out = outLo + (x − inLo)·k, k = (outHi − outLo)/(inHi − inLo), in double, once.
        k_ = float((outHi - outLo) / (inHi - inLo));
        offset_ = float(outLo - inLo * ((outHi - outLo) / (inHi - inLo)));
        lo_ = float(std::min(outLo, outHi));
        hi_ = float(std::max(outLo, outHi));
        inLo_ = float(inLo);
        inHi_ = float(inHi);
        outLo_ = float(outLo);
        outHi_ = float(outHi);
    }
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        ConstChannels x = ctx.in(in_);
        for (int c = 0; c < out.count; ++c) {
            const float* px = x.c[c];
            float* o = out.c[c];
            for (size_t i = 0; i < batch.n; ++i) {
                // The ends map exactly onto the ends (no rounding of k·x + b).
                float v = px[i] == inLo_ ? outLo_ : px[i] == inHi_ ? outHi_ : k_ * px[i] + offset_;
                if (clamp_) v = std::isnan(v) ? lo_ : std::min(std::max(v, lo_), hi_);
                o[i] = v;
            }
        }
    }
    bool hasSurfaceGradient(const Program& p) const override {
        return in_.channels == 1 && p.nodeOf(in_).hasSurfaceGradient(p);
    }
    void evalSurfaceGradient(EvalContext& ctx, const Program& p, const SampleBatch& batch, float* value, float* ddu,
                             float* ddv) const override {
        p.nodeOf(in_).evalSurfaceGradient(ctx, p, batch, value, ddu, ddv);
        for (size_t i = 0; i < batch.n; ++i) {
            const float x = value[i];
            float v = x == inLo_ ? outLo_ : x == inHi_ ? outHi_ : k_ * x + offset_;
            float d = k_;  // the slope; 0 where the clamp holds the value
            if (clamp_ && !(v >= lo_ && v <= hi_)) {
                v = std::isnan(v) ? lo_ : std::min(std::max(v, lo_), hi_);
                d = 0;
            }
            value[i] = v;
            ddu[i] *= d;
            ddv[i] *= d;
        }
    }

  private:
    Input in_;
    bool clamp_;
    float k_, offset_, lo_, hi_, inLo_, inHi_, outLo_, outHi_;
};

enum class RampInterpolation { Linear, Smooth, Constant };

class RampNode final : public TextureNode {
  public:
    RampNode(Input pos, std::vector<float> positions, std::vector<float> values, int channels, RampInterpolation mode)
        : pos_(pos), positions_(std::move(positions)), values_(std::move(values)), mode_(mode) {
        setChannels(channels);
    }
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        const float* x = ctx.scalar(pos_);
        const size_t n = positions_.size();
        const int nc = out.count;
        for (size_t i = 0; i < batch.n; ++i) {
            const float p = x[i];
            // The last stop at or before p (NaN: before the first).
            size_t k = 0;
            while (k + 1 < n && p >= positions_[k + 1]) ++k;
            if (!(p >= positions_[0]) || k + 1 == n || mode_ == RampInterpolation::Constant) {
                const size_t s = !(p >= positions_[0]) ? 0 : k;
                for (int c = 0; c < nc; ++c) out.c[c][i] = values_[s * nc + c];
                continue;
            }
            float f = (p - positions_[k]) / (positions_[k + 1] - positions_[k]);
            if (mode_ == RampInterpolation::Smooth) f = f * f * (3 - 2 * f);
            for (int c = 0; c < nc; ++c) {
                const float a = values_[k * nc + c], b = values_[(k + 1) * nc + c];
                out.c[c][i] = a + f * (b - a);
            }
        }
    }

  private:
    Input pos_;
    std::vector<float> positions_, values_;  ///< values: stop-major, channels() each
    RampInterpolation mode_;
};

}  // namespace

void registerEngineTextures(Registry& r) {
    using K = ParamKind;
    NodeType remap{"remap", false,
                   "maps in = [lo, hi] linearly onto out = [lo, hi] per channel, clamped to out by default: levels "
                   "(in [0.2, 0.8]), inversion (out [1, 0]), a height into [0, 1] for a 16-bit file",
                   "as tex (float or rgb)",
                   {{"tex", K::Texture, nullptr, "the value to remap"},
                    {"in", K::Range, {0, 1}, "the input range: in[0] maps to out[0], in[1] to out[1]"},
                    {"out", K::Range, {0, 1}, "the output range (may be reversed: [1, 0] inverts)"},
                    {"clamp", K::Bool, true, "clamp the result to the output range"}},
                   [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
                       auto [inLo, inHi] = b.range("in");
                       auto [outLo, outHi] = b.range("out");
                       if (inLo == inHi) b.fail("in", "the input range is empty (lo = hi = " + b.literal("in")[0].dump() + ")");
                       Input x = b.texture("tex");
                       return std::make_unique<RemapNode>(x, inLo, inHi, outLo, outHi, b.boolean("clamp"));
                   }};
    remap.params[0].required = true;
    remap.pure = true;
    r.add(remap);
    NodeType ramp{"ramp", false,
                  "a colour ramp: the stop values blended over the position tex; before the first stop its "
                  "value, after the last the last's; equal positions make a hard edge",
                  "rgb if the stops' values are [r, g, b], else float",
                  {{"tex", K::FloatTexture, nullptr, "the position on the ramp"},
                   {"stops", K::Stops, {{0, 0}, {1, 1}}, "[[position, value], ...], positions in order"},
                   enumParam<RampInterpolation>("interpolation", "linear",
                                                "linear; smooth (smoothstep between stops); constant (each stop's "
                                                "value up to the next)",
                                                {{"linear", RampInterpolation::Linear},
                                                 {"smooth", RampInterpolation::Smooth},
                                                 {"constant", RampInterpolation::Constant}})},
                  [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
                      const nlohmann::json& stops = b.literal("stops");
                      std::vector<float> positions, values;
                      const int channels = stops[0][1].is_array() ? 3 : 1;
                      for (const auto& s : stops) {
                          positions.push_back(s[0].get<float>());
                          if (channels == 1) values.push_back(s[1].get<float>());
                          else
                              for (int c = 0; c < 3; ++c) values.push_back(s[1][c].get<float>());
                      }
                      Input x = b.floatTexture("tex");
                      return std::make_unique<RampNode>(x, std::move(positions), std::move(values), channels,
                                                        b.choiceAs<RampInterpolation>("interpolation"));
                  }};
    ramp.params[0].required = true;
    ramp.pure = true;
    r.add(ramp);
}

}  // namespace texbake
