#include "image/ewa.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>


namespace texbake {

const float* ewaWeightTable() {
    static const std::vector<float> table = [] {
        std::vector<float> t(kEwaTableSize);
        const double alpha = 2;
        for (int i = 0; i < kEwaTableSize; ++i) {
            double r2 = double(i) / (kEwaTableSize - 1);
            t[i] = float(std::exp(-alpha * r2) - std::exp(-alpha));
        }
        return t;
    }();
    return table.data();
}

// Row by row: the row's span from the ellipse's quadratic, then its texels
// left to right with r² stepped by forward differences (exact enough in
// double: a row holds at most a few hundred texels). The AVX-512 kernel
// repeats these operations lane by lane; change both together.
void ewaRunScalar(const EwaJob& j, EwaResult& r) {
    const float* table = ewaWeightTable();
    const int w = j.w, h = j.h, nc = j.nc;
    const double ddr = 2 * j.A;
    for (int it = j.t0; it <= j.t1; ++it) {
        if (j.wrap == Wrap::Black && (it < 0 || it >= h)) continue;
        double tt = double(it) - j.y;
        double bq = j.B * tt, c = j.C * tt * tt;
        double disc = bq * bq - 4 * j.A * (c - 1);
        if (!(disc >= 0)) continue;
        double root = std::sqrt(disc);
        int s0 = ceilSmall(j.x + (-bq - root) * j.inv2A), s1 = floorSmall(j.x + (-bq + root) * j.inv2A);
        if (j.wrap == Wrap::Black) {
            s0 = std::max(s0, 0);
            s1 = std::min(s1, w - 1);
        }
        if (s0 > s1) continue;
        const int row = j.wrap == Wrap::Repeat ? wrapRepeat(it, h) : std::clamp(it, 0, h - 1);
        const float* texels = j.texels + size_t(row) * w * nc;
        double ss = double(s0) - j.x;
        double q = (j.A * ss + bq) * ss + c, dq = j.A * (2 * ss + 1) + bq;
        int xi = j.wrap == Wrap::Repeat ? wrapRepeat(s0, w) : 0;
        for (int is = s0; is <= s1; ++is, q += dq, dq += ddr) {
            int xc = j.wrap == Wrap::Repeat ? xi : std::clamp(is, 0, w - 1);
            if (++xi == w) xi = 0;
            float r2 = float(q);
            if (!(r2 < 1)) continue;
            float wt = table[std::min(int(std::max(r2, 0.0f) * float(kEwaTableSize)), kEwaTableSize - 1)];
            const float* v = texels + size_t(xc) * nc;
            for (int k = 0; k < nc; ++k) r.sum[k] += wt * (v[k] - j.ref[k]);
            r.wsum += wt;
            ++r.visited;
        }
    }
}

void ewaRun(const EwaJob* jobs, size_t n, EwaResult* results) { ewaKernels().run(jobs, n, results); }

namespace base {
namespace {
void run(const EwaJob* jobs, size_t n, EwaResult* results) {
    for (size_t i = 0; i < n; ++i) ewaRunScalar(jobs[i], results[i]);
}
}  // namespace
extern const EwaKernels kEwaKernels = {isa::buildName(isa::Build::Base), run};
}  // namespace base

}  // namespace texbake
