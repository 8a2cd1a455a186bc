#pragma once
// Parameters several node types declare, written once: their names,
// defaults, ranges and the enums their choices bind to.

#include <string>

#include "graph/builder.h"
#include "noise/noise.h"

namespace texbake {

/// How a pattern texture antialiases (the `aamode` of checkerboard, stripes,
/// rings, wood; dots bind none and supersample to the same values).
enum class AAMode { None, ClosedForm, Supersample };

/// How noise-driven nodes antialias: octaves clamped by the filter width, or all.
enum class OctaveAA { Clamp, Filter, None, Adaptive };

/// `aamode` none | closedform | supersample, default closedform.
ParamSpec patternAAModeParam();
/// `aamode` none | supersample, default none: patterns with no closed form.
ParamSpec supersampleOnlyAAModeParam(const std::string& doc);
/// `strata`: supersample's sub-samples per axis.
ParamSpec strataParam();
/// `variant` perlin | pbrt → NoiseVariant; `doc` says what the noise does.
ParamSpec noiseVariantParam(const std::string& doc);
/// `seed`: the noise permutation table.
ParamSpec seedParam();
/// `period`: lattice cells per axis after which the pattern repeats (0: none).
ParamSpec periodParam(const std::string& doc);
/// A node's `period`, checked: whole numbers of cells, >= 0.
NoisePeriod periodOf(const NodeBuilder& b);
/// The lattice a node's `seed` and `variant` select.
const NoiseLattice& latticeOf(const NodeBuilder& b);

}  // namespace texbake
