#include "core/program.h"

#include <chrono>
#include <cstring>

namespace texbake {

ConstChannels EvalContext::in(Input i) const {
    ConstChannels v;
    v.count = i.channels;
    const float* base = scratch_.slots[i.slot].data();
    for (int c = 0; c < i.channels; ++c) v.c[c] = base + c * scratch_.capacity;
    return v;
}

ConstChannels EvalContext::rgb(Input i) const {
    ConstChannels v = in(i);
    if (v.count == 1) v.c[1] = v.c[2] = v.c[0];
    v.count = 3;
    return v;
}

ConstChannels EvalContext::run(const Program& sub, const SampleBatch& batch) {
    ProgramScratch* s = nullptr;
    for (auto& [prog, scratch] : scratch_.subs)
        if (prog == &sub) s = scratch.get();
    if (!s) {
        scratch_.subs.emplace_back(&sub, std::make_unique<ProgramScratch>());
        s = scratch_.subs.back().second.get();
    }
    sub.eval(batch, *s);
    return sub.output(*s, 0);
}

Pool<std::vector<float>>& EvalContext::floats() { return scratch_.floats; }
Pool<TexCoord2D>& EvalContext::coords2D() { return scratch_.coords2D; }
Pool<TexCoord3D>& EvalContext::coords3D() { return scratch_.coords3D; }
Pool<SampleBatch>& EvalContext::batches() { return scratch_.batches; }

Input Program::addStep(std::unique_ptr<TextureNode> node, std::string pointer) {
    Input in{int(steps_.size()), node->channels()};
    reads_ |= node->reads();
    steps_.push_back({std::move(node), std::move(pointer)});
    return in;
}

void Program::ensureCapacity(ProgramScratch& s, size_t n) const {
    if (s.capacity >= n && s.slots.size() == steps_.size()) return;
    s.capacity = std::max(n, s.capacity);
    s.slots.resize(steps_.size());
    s.constFilled.assign(steps_.size(), 0);
    for (size_t i = 0; i < steps_.size(); ++i) s.slots[i].assign(steps_[i].node->channels() * s.capacity, 0.0f);
}

void Program::eval(const SampleBatch& batch, ProgramScratch& s) const {
    ensureCapacity(s, batch.n);
    EvalContext ctx(s);
    for (size_t i = 0; i < steps_.size(); ++i) {
        const TextureNode& node = *steps_[i].node;
        if (node.isConstant()) {
            // Constants never change: fill their slot once per capacity.
            if (s.constFilled[i] >= batch.n) continue;
            s.constFilled[i] = batch.n;
        }
        Channels out;
        out.count = node.channels();
        for (int c = 0; c < out.count; ++c) out.c[c] = s.slots[i].data() + c * s.capacity;
        if (!s.timed) {
            node.eval(ctx, batch, out);
            continue;
        }
        if (s.stepSeconds.size() != steps_.size()) s.stepSeconds.assign(steps_.size(), 0.0);
        const auto t0 = std::chrono::steady_clock::now();
        node.eval(ctx, batch, out);
        s.stepSeconds[i] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
}

ConstChannels Program::output(const ProgramScratch& s, size_t root) const {
    Input in = roots_[root];
    ConstChannels v;
    v.count = in.channels;
    for (int c = 0; c < in.channels; ++c) v.c[c] = s.slots[in.slot].data() + c * s.capacity;
    return v;
}

}  // namespace texbake

namespace texbake {

void EvalContext::tallyOctaves(const TextureNode* node, int asked, const float* n, size_t count) {
    if (!scratch_.timed || count == 0) return;
    OctaveTally t{node, asked, n[0], n[0], 0, count};
    // Where every count is the same (aamode none, a plane's constant
    // footprint), the sum is count·n[0], exactly what the loop's sum of
    // count copies gives (k·n[0] needs at most 24 + 30 bits); the loop's
    // chain of double additions cost a tenth of an fbm node's time.
    uint32_t first, diff = 0;
    std::memcpy(&first, n, sizeof first);
    for (size_t i = 0; i < count; ++i) {
        uint32_t b;
        std::memcpy(&b, &n[i], sizeof b);
        diff |= b ^ first;
    }
    if (diff == 0 && count < (size_t(1) << 30)) {
        t.sum = double(count) * double(n[0]);
    } else {
        for (size_t i = 0; i < count; ++i) {
            t.min = std::min(t.min, double(n[i]));
            t.max = std::max(t.max, double(n[i]));
            t.sum += n[i];
        }
    }
    for (OctaveTally& o : scratch_.octaves)
        if (o.node == node) {
            o.merge(t);
            return;
        }
    scratch_.octaves.push_back(t);
}

}  // namespace texbake
