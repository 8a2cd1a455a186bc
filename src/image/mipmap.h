#pragma once
// An image pyramid in linear float and its filters: point, bilinear,
// trilinear, and EWA (pbrt's elliptically weighted average, with the
// ellipse's true axes). Image (0, 0) is the upper-left texel; texture
// (s, t) = (0, 0) the lower-left corner, (1, 1) the upper right.

#include <cstddef>
#include <vector>

namespace texbake {

enum class Wrap { Repeat, Black, Clamp };

struct EwaJob;
struct EwaResult;
struct EwaScratch;
struct BilinearCell;

struct ImageLevel {
    int width = 0, height = 0;
    std::vector<float> texels;  ///< row-major from the top row, channels interleaved
};

/// An EWA footprint's ellipse before levels: its semi-axes' lengths and the
/// major axis's unit direction (meaningless where a differential is not
/// finite or the footprint is a point; MipMap's plan checks those).
struct EwaAxes {
    double major, minor, ex, ey;
};

/// One level's EWA ellipse A x² + B x y + C y² < 1 (texels), 1/(2A), and its
/// half-height.
struct EwaEllipse {
    double A, B, C, inv2A, tHalf;
};

class MipMap {
  public:
    /// Builds the pyramid from level 0 (`channels` interleaved floats). Each
    /// level halves the size (rounding down, at least 1) and averages the
    /// previous level over each texel's exact footprint: a box filter with
    /// fractional weights for odd sizes, so every size works, nothing rings
    /// and no texel leaves the input's range.
    MipMap(int width, int height, int channels, std::vector<float> level0);

    int channels() const { return channels_; }
    int levels() const { return int(levels_.size()); }
    const ImageLevel& level(int i) const { return levels_[i]; }

    /// Texel (x, y) of a level, with the wrap mode applied; `out` gets channels() floats.
    void texel(int level, int x, int y, Wrap wrap, float* out) const;
    /// The texel containing (s, t) at level 0.
    void point(float s, float t, Wrap wrap, float* out) const;
    /// Bilinear interpolation of the four texels around (s, t) at a level.
    void bilinear(int level, float s, float t, Wrap wrap, float* out) const;
    /// bilinear() and its exact derivatives along s and t (of the bilinear
    /// surface through the four texels; `out`, `dds`, `ddt` get channels()
    /// floats each).
    void bilinearGradient(int level, float s, float t, Wrap wrap, float* out, float* dds, float* ddt) const;
    /// pbrt's trilinear: the level whose texels are as wide as the largest
    /// derivative component, blended with the next.
    void trilinear(float s, float t, float width, Wrap wrap, float* out) const;
    /// The texel containing (s, t) at a level.
    void pointAt(int level, float s, float t, Wrap wrap, float* out) const;
    /// pbrt's own level choice for its point, bilinear and trilinear filters
    /// (`kind` 0, 1, 2), from the largest derivative component `maxDeriv`:
    /// width = 2·maxDeriv, level = L − 1 + log2(width) with L the levels of
    /// pbrt's pyramid (its image resized up to a power of two: L − 1 =
    /// ⌈log2 of the larger side⌉); at or past the coarsest level its texel
    /// (the mean); else point and bilinear at ⌊level⌋ (at least 0), and
    /// trilinear blending ⌊level⌋ and the next by the fraction — pbrt-v4
    /// only from level 1 on (below, the finest level's bilinear), pbrt-v3
    /// (`v3`) from level 0 on. Zero or NaN widths: the finest level.
    void pbrtLevel(int kind, bool v3, float s, float t, float maxDeriv, Wrap wrap, float* out) const;
    /// EWA over the footprint spanned by (dsdx, dtdx) and (dsdy, dtdy).
    void ewa(float s, float t, float dsdx, float dtdx, float dsdy, float dtdy, float maxAnisotropy, Wrap wrap,
             float* out) const;

    /// EWA's per-level lookup with the footprint axes already in that level's
    /// texel units; exposed for tests. Returns the number of texels weighed.
    int ewaLevel(int level, float s, float t, const float axis0[2], const float axis1[2], Wrap wrap, float* out) const;

    /// ewa() for n lookups (out: n × channels() floats), with the texel sums
    /// of the whole batch run together on the vector kernel. Same bits as
    /// calling ewa() n times.
    /// `scratch` holds the batch's plans and jobs (one per thread: the
    /// evaluating thread's ProgramScratch workspace).
    void ewaBatch(const float* s, const float* t, const float* dsdx, const float* dtdx, const float* dsdy,
                  const float* dtdy, size_t n, float maxAnisotropy, Wrap wrap, float* out, EwaScratch& scratch) const;

  private:
    friend struct EwaScratch;
    /// The four texels bilinear() and bilinearGradient() blend, read once.
    void bilinearCell(int level, float s, float t, Wrap wrap, BilinearCell& cell) const;
    struct EwaPlan {
        int level = 0;
        float f = 0;  ///< weight of level + 1
        float axis0[2][2] = {}, axis1[2][2] = {};
    };
    /// The footprint's axes and levels; false when `out` got the answer directly.
    bool ewaPlan(float s, float t, float dsdx, float dtdx, float dsdy, float dtdy, float maxAniso, Wrap wrap,
                 EwaPlan& plan, float* out) const;
    /// ewaPlan given the axes ewaAxes() computed from the same differentials.
    bool ewaPlanFrom(const EwaAxes& axes, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy,
                     Wrap wrap, EwaPlan& plan, float* out) const;
    /// One level's ellipse as a job; false when it cannot be one (then read bilinearly).
    bool ewaJob(int level, float s, float t, const float axis0[2], const float axis1[2], Wrap wrap,
                EwaJob& job) const;
    /// Both levels' ellipses of n plans: out[k·n + i] for level k of plan i.
    static void ewaEllipseBatch(const EwaPlan* plans, size_t n, EwaEllipse* out);
    /// ewaJob given the ellipse ewaEllipse() computed from the same axes.
    bool ewaJobFrom(const EwaEllipse& e, int level, float s, float t, Wrap wrap, EwaJob& job) const;
    void ewaFinish(int level, float s, float t, Wrap wrap, const EwaJob& job, const struct EwaResult& r,
                   float* out) const;

    int channels_;
    int pbrtTop_ = 0;  ///< pbrt's levels − 1: ⌈log2 of the larger side⌉ (its pyramid starts at a power of two)
    std::vector<ImageLevel> levels_;
};

}  // namespace texbake
