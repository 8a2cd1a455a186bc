#include "textures/shared_params.h"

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
    ParamSpec strata{"strata", ParamKind::Int, 4, "supersample: sub-samples per axis (strata² per pixel)"};
    strata.lo = 1;
    strata.hi = 64;
    return strata;
}

ParamSpec noiseVariantParam(const std::string& doc) {
    return enumParam<NoiseVariant>("variant", "perlin", doc,
                                   {{"perlin", NoiseVariant::Perlin}, {"pbrt", NoiseVariant::Pbrt}});
}

ParamSpec seedParam() {
    return {"seed", ParamKind::Int, 0, "noise permutation table (0: Perlin's; others: shuffles)"};
}

const NoiseLattice& latticeOf(const NodeBuilder& b) {
    return noiseLattice(b.integer("seed"), b.choiceAs<NoiseVariant>("variant"));
}

}  // namespace texbake
