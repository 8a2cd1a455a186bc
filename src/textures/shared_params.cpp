#include "textures/shared_params.h"

#include <cmath>

namespace texbake {

ParamSpec patternAAModeParam() {
    return enumParam<AAMode>("aamode", "closedform", "antialiasing",
                             {{"none", AAMode::None}, {"closedform", AAMode::ClosedForm},
                              {"supersample", AAMode::Supersample}});
}

ParamSpec supersampleOnlyAAModeParam(const std::string& doc) {
    return enumParam<AAMode>("aamode", "none", doc, {{"none", AAMode::None}, {"supersample", AAMode::Supersample}});
}

ParamSpec strataParam() {
    return ParamSpec{"strata", ParamKind::Int, 4, "supersample: sub-samples per axis (strata² per pixel)"}.within(1, 64);
}

ParamSpec noiseVariantParam(const std::string& doc) {
    return enumParam<NoiseVariant>("variant", "perlin", doc,
                                   {{"perlin", NoiseVariant::Perlin}, {"pbrt", NoiseVariant::Pbrt}});
}

ParamSpec seedParam() {
    return {"seed", ParamKind::Int, 0, "noise permutation table (0: Perlin's; others: shuffles)"};
}

ParamSpec periodParam(const std::string& doc) {
    // A 2D pattern's period is two numbers.
    return ParamSpec{"period", ParamKind::Vec3, {0, 0, 0}, doc + "; [x, y] means [x, y, 0]"}.takesPair();
}

NoisePeriod periodOf(const NodeBuilder& b) {
    NoisePeriod period;
    const Vec3 per = b.vec3("period");
    int64_t* dst[3] = {&period.x, &period.y, &period.z};
    for (int k = 0; k < 3; ++k) {
        const double v = per[k];
        if (v < 0 || v != std::floor(v) || v > 1e12)
            b.fail("period", "each period is a whole number of lattice cells >= 0 (0: no period), got " +
                                 nlohmann::json(v).dump());
        *dst[k] = int64_t(v);
    }
    if (period.any()) b.repeats();
    return period;
}

const NoiseLattice& latticeOf(const NodeBuilder& b) {
    return noiseLattice(b.integer("seed"), b.choiceAs<NoiseVariant>("variant"));
}

}  // namespace texbake
