#pragma once
// A compiled float pattern node evaluated at given samples, shared by the
// checkerboard and dots tests.

#include <array>
#include <string>
#include <vector>

#include "core/program.h"
#include "helpers.h"
#include "texbake/graph.h"

namespace testing {

/// Evaluates a compiled float checkerboard (tex1 = 0, tex2 = 1: the value is
/// the weight of tex2) at samples with the given (u, v) and differentials.
inline std::vector<float> evalCheckerboard(const std::string& aamode, const std::vector<std::array<double, 6>>& samples,
                                    const std::string& type = "checkerboard", const std::string& extra = "") {
    const bool dots = type == "dots";
    auto cg = texbake::compile(graphFromText(
        R"({"version": 1, "nodes": {"c": {"type": ")" + type + (dots ? R"(", "outside": 0, "inside": 1)" : R"(", "tex1": 0, "tex2": 1)") +
        R"(, "aamode": ")" + aamode + "\"" + extra + R"(}}, "outputs": [{"node": "c", "file": "c.exr"}]})"));
    texbake::SampleBatch b;
    b.resize(samples.size());
    for (size_t i = 0; i < samples.size(); ++i) {
        auto& s = samples[i];
        b.u[i] = s[0];
        b.v[i] = s[1];
        b.dudx[i] = float(s[2]);
        b.dudy[i] = float(s[3]);
        b.dvdx[i] = float(s[4]);
        b.dvdy[i] = float(s[5]);
        b.p.x[i] = s[0];
        b.p.y[i] = s[1];
        b.p.z[i] = 0;
        b.pixel[i] = uint32_t(i);
        b.hit[i] = 1;
    }
    texbake::ProgramScratch scratch;
    cg->program->eval(b, scratch);
    texbake::ConstChannels out = cg->program->output(scratch, 0);
    return std::vector<float>(out.c[0], out.c[0] + samples.size());
}

}  // namespace testing
