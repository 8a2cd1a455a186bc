#pragma once
// A compiled texture graph: the nodes the outputs reach, in dependency order,
// each writing its channels for a whole batch of samples into its own slot.
// A node that is used by several parents owns one slot and runs once.

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "core/sample_batch.h"

namespace texbake {

class Program;
struct ProgramScratch;

/// Read-only view of a node's output for one batch: 1 or 3 channels.
struct ConstChannels {
    const float* c[3] = {nullptr, nullptr, nullptr};
    int count = 0;
};
/// Writable view of a node's output slot.
struct Channels {
    float* c[3] = {nullptr, nullptr, nullptr};
    int count = 0;
};

/// Handle to another node's output inside the same Program.
struct Input {
    int slot = -1;
    int channels = 0;
};

class TextureNode;

/// A noise node's octave counts over the samples it summed: what it was
/// asked for and what the footprint clamp left (fractional where it blends).
struct OctaveTally {
    const TextureNode* node = nullptr;
    int asked = 0;
    double min = 0, max = 0, sum = 0;
    uint64_t samples = 0;
    void merge(const OctaveTally& o) {
        min = samples ? std::min(min, o.min) : o.min;
        max = samples ? std::max(max, o.max) : o.max;
        sum += o.sum;
        samples += o.samples;
    }
};

/// Pools of per-thread temporaries, reused from batch to batch so the hot
/// loop never allocates. Lease objects return their item on destruction.
template <typename T>
class Pool {
  public:
    class Lease {
      public:
        Lease(Pool& p) : pool_(p), item_(p.take()) {}
        ~Lease() { pool_.used_--; }
        Lease(const Lease&) = delete;
        Lease& operator=(const Lease&) = delete;
        T& operator*() { return *item_; }
        T* operator->() { return item_; }

      private:
        Pool& pool_;
        T* item_;
    };

  private:
    T* take() {
        if (used_ == items_.size()) items_.push_back(std::make_unique<T>());
        return items_[used_++].get();
    }
    std::vector<std::unique_ptr<T>> items_;
    size_t used_ = 0;
};

/// What a node's eval() sees besides its batch: its inputs, temporaries, and
/// the means to evaluate a sub-program (supersampling) on a derived batch.
class EvalContext {
  public:
    explicit EvalContext(ProgramScratch& s) : scratch_(s) {}

    /// The input's channels as stored (1 or 3).
    ConstChannels in(Input i) const;
    /// The input as RGB: a float input is broadcast (all three point to it).
    ConstChannels rgb(Input i) const;
    /// The input's single channel (inputs typed float at compile time).
    const float* scalar(Input i) const { return in(i).c[0]; }

    /// Evaluates `sub` on `batch`; returns its root's output, valid until the
    /// next run() of the same sub-program on this thread.
    ConstChannels run(const Program& sub, const SampleBatch& batch);

    Pool<std::vector<float>>& floats();
    Pool<TexCoord2D>& coords2D();
    Pool<TexCoord3D>& coords3D();
    Pool<SampleBatch>& batches();

    /// This thread's T, made on first use and kept with the scratch from
    /// batch to batch (a node's own temporaries: EWA plans, octave counts).
    /// One T per type and scratch: a node uses it only inside its eval().
    template <typename T>
    T& workspace();

    /// Records the octave counts n[0..count) of `node`'s sum (asked: its
    /// octaves), only when the scratch is timed (render --stats, probe).
    void tallyOctaves(const TextureNode* node, int asked, const float* n, size_t count);

  private:
    ProgramScratch& scratch_;
};

/// One texture node, compiled. eval() fills `out` (channels() arrays of
/// batch.n floats) for every sample of the batch.
class TextureNode {
  public:
    virtual ~TextureNode() = default;
    virtual void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const = 0;
    int channels() const { return channels_; }
    void setChannels(int c) { channels_ = c; }
    /// The batch fields eval() reads (SampleField bits; pixel and hit are
    /// always there): every field unless a node says less. A node says less
    /// only where its whole eval was checked — one that builds derived
    /// batches (supersampling, gradients along the surface) keeps them all.
    /// Geometry fills only the union (Program::reads); the tests bake every
    /// example with the other fields poisoned (poisonUnreadFields).
    /// evalSurfaceGradient is not covered: only nodes that read every field
    /// (normalmap) call it.
    virtual unsigned reads() const { return kAllFields; }
    /// True for nodes whose output never varies (constants): evaluated once per
    /// scratch, not once per batch.
    virtual bool isConstant() const { return false; }

    /// Analytic derivatives of a float node along the surface (for
    /// normalmap): true if evalSurfaceGradient can give them. `program` is
    /// the one this node is a step of, to reach its inputs' nodes.
    virtual bool hasSurfaceGradient(const Program& /*program*/) const { return false; }
    /// The node's value (as eval gives it) and its exact ∂/∂u, ∂/∂v over the
    /// batch. Only called where hasSurfaceGradient said true.
    virtual void evalSurfaceGradient(EvalContext& /*ctx*/, const Program& /*program*/, const SampleBatch& /*batch*/,
                                     float* /*value*/, float* /*ddu*/, float* /*ddv*/) const {}

  private:
    int channels_ = 1;
};

/// Everything a thread needs to evaluate a Program: slot buffers, pools, and
/// the scratch of nested sub-programs. Not shared between threads.
struct ProgramScratch {
    std::vector<std::vector<float>> slots;  ///< slot-major: channels * capacity
    std::vector<size_t> constFilled;        ///< for constant slots, samples filled
    size_t capacity = 0;
    Pool<std::vector<float>> floats;
    Pool<TexCoord2D> coords2D;
    Pool<TexCoord3D> coords3D;
    Pool<SampleBatch> batches;
    std::vector<std::pair<const Program*, std::unique_ptr<ProgramScratch>>> subs;
    /// EvalContext::workspace's objects, by type (the address of a per-type tag).
    std::vector<std::pair<const void*, std::shared_ptr<void>>> workspaces;
    /// When set, Program::eval adds each step's wall time to stepSeconds (the
    /// profile `render --stats` prints; a sub-program's time counts in the
    /// step that runs it).
    bool timed = false;
    std::vector<double> stepSeconds;
    /// With `timed`: the octaves each noise node's octave sum evaluated,
    /// over its samples (EvalContext::tallyOctaves; render --stats, probe).
    std::vector<OctaveTally> octaves;
};

template <typename T>
T& EvalContext::workspace() {
    static const char tag = 0;
    for (auto& [key, object] : scratch_.workspaces)
        if (key == &tag) return *static_cast<T*>(object.get());
    scratch_.workspaces.emplace_back(&tag, std::make_shared<T>());
    return *static_cast<T*>(scratch_.workspaces.back().second.get());
}

class Program {
  public:
    struct Step {
        std::unique_ptr<TextureNode> node;
        std::string pointer;  ///< JSON Pointer of the node, for messages
    };

    /// Evaluates every step on `batch`. Afterwards output(i) holds root i.
    void eval(const SampleBatch& batch, ProgramScratch& scratch) const;
    ConstChannels output(const ProgramScratch& scratch, size_t root) const;

    size_t rootCount() const { return roots_.size(); }
    int rootChannels(size_t root) const { return roots_[root].channels; }
    size_t stepCount() const { return steps_.size(); }
    const Step& step(size_t i) const { return steps_[i]; }
    Input root(size_t i) const { return roots_[i]; }
    /// The batch fields its steps read (the union of TextureNode::reads).
    unsigned reads() const { return reads_; }
    /// The node writing `in`'s slot.
    const TextureNode& nodeOf(Input in) const { return *steps_[size_t(in.slot)].node; }

    // Construction (used by the compiler).
    Input addStep(std::unique_ptr<TextureNode> node, std::string pointer);
    void addRoot(Input i) { roots_.push_back(i); }

  private:
    void ensureCapacity(ProgramScratch& s, size_t n) const;
    std::vector<Step> steps_;  ///< slot i is written by step i
    std::vector<Input> roots_;
    unsigned reads_ = 0;
};

}  // namespace texbake
