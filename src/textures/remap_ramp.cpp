// remap and ramp: what a bake for a game engine or renderer does to a value
// before it is stored — levels and inversion into [0, 1], and a colour ramp.
// Both are pointwise (applied to each sample's value; antialiasing is the
// input's).

#include <algorithm>
#include <cmath>

#include "core/finite.h"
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
        lo_ = saturateToFloat(std::min(outLo, outHi));
        hi_ = saturateToFloat(std::max(outLo, outHi));
        inLo_ = float(inLo);
        inHi_ = float(inHi);
        outLo_ = saturateToFloat(outLo);
        outHi_ = saturateToFloat(outHi);
        // Where k·x + b leaves float's range (or k or b does: an input range
        // 10⁻⁴⁵ wide), the same line in double, its slope held below 10³⁰⁰
        // so that no product overflows, saturated.
        inLoD_ = inLo;
        outLoD_ = outLo;
        kD_ = std::clamp((outHi - outLo) / (inHi - inLo), -1e300, 1e300);
    }
    /// k·x + b, or where that is not finite the line in double, saturated.
    float line(float x) const {
        const float v = k_ * x + offset_;
        return finiteF(v) ? v : saturateToFloat(outLoD_ + (double(x) - inLoD_) * kD_);
    }
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        ConstChannels x = ctx.in(in_);
        for (int c = 0; c < out.count; ++c) {
            const float* px = x.c[c];
            float* o = out.c[c];
            for (size_t i = 0; i < batch.n; ++i) {
                // The ends map exactly onto the ends (no rounding of k·x + b).
                float v = px[i] == inLo_ ? outLo_ : px[i] == inHi_ ? outHi_ : line(px[i]);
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
            float v = x == inLo_ ? outLo_ : x == inHi_ ? outHi_ : line(x);
            float d = saturateToFloat(kD_);  // the slope; 0 where the clamp holds the value
            if (clamp_ && !(v >= lo_ && v <= hi_)) {
                v = std::isnan(v) ? lo_ : std::min(std::max(v, lo_), hi_);
                d = 0;
            }
            value[i] = v;
            ddu[i] = orSaturated(ddu[i] * d, double(ddu[i]) * d);
            ddv[i] = orSaturated(ddv[i] * d, double(ddv[i]) * d);
        }
    }

  private:
    Input in_;
    bool clamp_;
    float k_, offset_, lo_, hi_, inLo_, inHi_, outLo_, outHi_;
    double inLoD_, outLoD_, kD_;
    static float orSaturated(float v, double exact) { return finiteF(v) ? v : saturateToFloat(exact); }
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
            // Stops ±3·10³⁸ apart overflow the float differences (∞/∞): the
            // same share in double (in [0, 1], as p lies between the stops).
            if (!(f >= 0 && f <= 1))
                f = float(std::clamp((double(p) - positions_[k]) / (double(positions_[k + 1]) - positions_[k]), 0.0, 1.0));
            if (mode_ == RampInterpolation::Smooth) f = f * f * (3 - 2 * f);
            for (int c = 0; c < nc; ++c) {
                const float a = values_[k * nc + c], b = values_[(k + 1) * nc + c];
                const float v = a + f * (b - a);
                out.c[c][i] = finiteF(v) ? v : saturateToFloat(a + double(f) * (double(b) - a));
            }
        }
    }

  private:
    Input pos_;
    std::vector<float> positions_, values_;  ///< values: stop-major, channels() each
    RampInterpolation mode_;
};

}  // namespace

void registerRemapRamp(Registry& r) {
    using K = ParamKind;
    NodeType remap{"remap", false,
                   "maps in = [lo, hi] linearly onto out = [lo, hi] per channel, clamped to out by default: levels "
                   "(in [0.2, 0.8]), inversion (out [1, 0]), a height into [0, 1] for a 16-bit file",
                   "as tex (float or rgb)",
                   {ParamSpec{"tex", K::Texture, nullptr, "the value to remap"}.needed(),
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
    remap.isPure();
    r.add(remap);
    NodeType ramp{"ramp", false,
                  "a colour ramp: the stop values blended over the position tex; before the first stop its "
                  "value, after the last the last's; equal positions make a hard edge",
                  "rgb if the stops' values are [r, g, b], else float",
                  {ParamSpec{"tex", K::FloatTexture, nullptr, "the position on the ramp"}.needed(),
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
                          positions.push_back(saturateToFloat(s[0].get<double>()));
                          if (channels == 1) values.push_back(saturateToFloat(s[1].get<double>()));
                          else
                              for (int c = 0; c < 3; ++c) values.push_back(saturateToFloat(s[1][c].get<double>()));
                      }
                      Input x = b.floatTexture("tex");
                      return std::make_unique<RampNode>(x, std::move(positions), std::move(values), channels,
                                                        b.choiceAs<RampInterpolation>("interpolation"));
                  }};
    ramp.isPure();
    r.add(ramp);
}

}  // namespace texbake
