// probePixel / probeUV: one batch of one sample through the compiled program.

#include "texbake/probe.h"

#include "core/coverage.h"
#include "core/program.h"
#include "core/sample_batch.h"
#include "mappings/mapping.h"
#include "texbake/error.h"

namespace texbake {

namespace {

template <typename A>
Vec3 at(const A& a, size_t i) {
    return {double(a.x[i]), double(a.y[i]), double(a.z[i])};
}

ProbeSample evaluate(const CompiledGraph& cg, const SampleBatch& batch, float coverage = 1) {
    ProgramScratch scratch;
    scratch.timed = true;  // so the noise nodes tally their octaves
    cg.program->eval(batch, scratch);
    const ConstChannels c = cg.program->output(scratch, 0);
    ProbeSample s;
    for (size_t i = 0; i < cg.program->stepCount(); ++i)
        for (const OctaveTally& o : scratch.octaves)
            if (o.node == cg.program->step(i).node.get())
                s.octaves.push_back({cg.program->step(i).pointer, o.asked, o.sum / double(std::max<uint64_t>(1, o.samples))});
    s.hit = batch.hit[0];
    s.coverage = s.hit ? coverage : 0;
    s.channels = c.count;
    // As render's storeBatch blends them; a coverage node's value is the share (0 off the surface).
    const bool share = !cg.outputs.empty() && !cg.outputs[0].channelMap.empty() && cg.outputs[0].channelMap[0].coverage;
    for (int k = 0; k < c.count; ++k)
        s.value[k] = share ? (s.hit ? c.c[k][0] : 0.0f)
                           : s.hit ? blend(cg.background[k], c.c[k][0], coverage) : cg.background[k];
    s.p = at(batch.p, 0);
    s.n = at(batch.nrm, 0);
    s.dpdu = at(batch.dpdu, 0);
    s.dpdv = at(batch.dpdv, 0);
    s.dpdx = at(batch.dpdx, 0);
    s.dpdy = at(batch.dpdy, 0);
    s.u = batch.u[0];
    s.v = batch.v[0];
    s.dudx = batch.dudx[0];
    s.dudy = batch.dudy[0];
    s.dvdx = batch.dvdx[0];
    s.dvdy = batch.dvdy[0];
    for (const NamedMapping& m : cg.mappings) {
        ProbeSample::MappingValue mv;
        mv.pointer = m.pointer;
        mv.is3D = m.mapping->is3D();
        if (mv.is3D) {
            TexCoord3D tc;
            m.mapping->map3D(batch, tc);
            mv.p = at(tc.p, 0);
            mv.dpdx = at(tc.dpdx, 0);
            mv.dpdy = at(tc.dpdy, 0);
        } else {
            TexCoord2D tc;
            m.mapping->map2D(batch, tc);
            mv.s = tc.s[0], mv.t = tc.t[0];
            mv.dsdx = tc.dsdx[0], mv.dsdy = tc.dsdy[0], mv.dtdx = tc.dtdx[0], mv.dtdy = tc.dtdy[0];
        }
        s.mappings.push_back(mv);
    }
    return s;
}

}  // namespace

ProbeSample probePixel(const CompiledGraph& cg, int x, int y) {
    const Scene& scene = cg.scene;
    if (x < 0 || y < 0 || x >= scene.width || y >= scene.height)
        throw Error("probe", "pixel " + std::to_string(x) + "," + std::to_string(y) + " is outside the " +
                                 std::to_string(scene.width) + "x" + std::to_string(scene.height) + " image");
    const double rx = x + 0.5, ry = y + 0.5;
    const uint32_t pix = uint32_t(size_t(y) * scene.width + x);
    SampleBatch batch;
    float coverage = 1;
    scene.generate(&rx, &ry, &pix, 1, 1.0, batch, &coverage);
    return evaluate(cg, batch, coverage);
}

ProbeSample probeUV(const CompiledGraph& cg, double u, double v) {
    if (cg.scene.camera) throw Error("probe", "the graph has a camera: probe a pixel");
    SampleBatch batch;
    cg.scene.generateAtUV(u, v, batch);
    return evaluate(cg, batch);
}

}  // namespace texbake
