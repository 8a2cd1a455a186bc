// Graph compilation: sharing, reachability, constant folding, typing, and the
// library-level error messages.

#include <doctest/doctest.h>

#include "helpers.h"
#include "texbake/error.h"
#include "core/program.h"

using namespace texbake;

TEST_CASE("a node used by several parents is compiled (and so evaluated) once") {
    auto cg = compile(testing::graphFromText(R"({"version": 1, "nodes": {
        "c": {"type": "checkerboard", "aamode": "none"},
        "a": {"type": "scale", "tex1": "c", "tex2": "c"},
        "b": {"type": "mix", "tex1": "c", "tex2": "a", "amount": "c"}},
        "outputs": [{"node": "b", "file": "b.exr"}, {"node": "a", "file": "a.exr"}]})"));
    size_t checkerboards = 0;
    for (size_t i = 0; i < cg->program->stepCount(); ++i)
        checkerboards += cg->program->step(i).pointer == "/nodes/c";
    CHECK(checkerboards == 1);
    // c with its two default literals (tex1 = 1, tex2 = 0), a and b: five steps.
    CHECK(cg->program->stepCount() == 5);
}

TEST_CASE("only nodes reachable from the outputs are built") {
    auto cg = compile(testing::graphFromText(R"({"version": 1, "nodes": {
        "used": {"type": "uv"},
        "unused": {"type": "checkerboard", "tex1": {"type": "dots"}}},
        "outputs": [{"node": "used", "file": "u.exr"}]})"));
    CHECK(cg->program->stepCount() == 1);
    CHECK(cg->program->step(0).pointer == "/nodes/used");
}

TEST_CASE("constant subgraphs fold to one constant") {
    auto cg = compile(testing::graphFromText(R"({"version": 1, "nodes": {
        "k": {"type": "mix", "tex1": [1, 0, 0], "tex2": {"type": "scale", "tex1": 0.5, "tex2": [0, 1, 1]}, "amount": 0.25}},
        "outputs": [{"node": "k", "file": "k.exr"}]})"));
    const Program& p = *cg->program;
    // The root is a constant holding (1−¼)·(1,0,0) + ¼·(0, ½, ½).
    CHECK(p.step(p.stepCount() - 1).node->isConstant());
    SampleBatch b;
    b.resize(1);
    ProgramScratch s;
    p.eval(b, s);
    ConstChannels out = p.output(s, 0);
    CHECK(out.c[0][0] == doctest::Approx(0.75));
    CHECK(out.c[1][0] == doctest::Approx(0.125));
    CHECK(out.c[2][0] == doctest::Approx(0.125));
}

TEST_CASE("float textures broadcast to RGB and typing follows the inputs") {
    auto cg = compile(testing::graphFromText(R"({"version": 1, "nodes": {
        "f": {"type": "checkerboard"},
        "rgb": {"type": "scale", "tex1": "f", "tex2": [1, 0.5, 0.25]}},
        "outputs": [{"node": "f", "file": "f.exr"}, {"node": "rgb", "file": "rgb.exr"}]})"));
    CHECK(cg->outputs[0].channels == 1);
    CHECK(cg->outputs[1].channels == 3);
}

TEST_CASE("limits are a compile's own: one compile's lowered limit leaves the next at the defaults") {
    // Two named nodes against a limit of 1, then of 2, then the defaults: each
    // compile is held to the options it is given, not to a process setting.
    const Graph g = Graph::parse(R"({"version": 1, "resolution": [4, 4],
        "nodes": {"a": {"type": "constant", "value": 0.5}, "b": {"type": "scale", "tex1": "a", "tex2": 2}},
        "outputs": [{"node": "b", "file": "b.png"}]})", "limits.json", "");
    CompileOptions tight;
    tight.limits.nodes = 1;
    CHECK_THROWS_WITH_AS(compile(g, tight), "limits.json: /nodes: the graph has 2 nodes, over the limit of 1 (limit nodes=N)", Error);
    CompileOptions two;
    two.limits.nodes = 2;
    CHECK(compile(g, two)->outputs.size() == 1);
    CHECK(compile(g)->outputs.size() == 1);
    // Nesting depth, likewise.
    CompileOptions shallow;
    shallow.limits.depth = 0;
    CHECK_THROWS_AS(compile(g, shallow), Error);
    CHECK(compile(g)->outputs.size() == 1);
}

TEST_CASE("errors name the JSON pointer and suggest the closest name") {
    auto bad = [](const std::string& text) { return compile(testing::graphFromText(text)); };
    CHECK_THROWS_WITH_AS(bad(R"({"version": 1, "nodes": {"m": {"type": "mix", "tex1": {"type": "constant", "valeu": 1}}}, "outputs": [{"node": "m", "file": "m.png"}]})"),
                         "test.json: /nodes/m/tex1/valeu: unknown parameter \"valeu\" for constant; did you mean \"value\"?", Error);
    CHECK_THROWS_WITH_AS(bad(R"({"version": 1, "nodes": {"m": {"type": "constant"}}, "outputs": [{"node": "m", "file": "m.png"}]})"),
                         "test.json: /nodes/m: constant needs \"value\" (the value: a number or [r, g, b])", Error);
    CHECK_THROWS_WITH_AS(bad(R"({"version": 1, "nodes": {"m": {"type": "uv", "mapping": 3}}, "outputs": [{"node": "m", "file": "m.png"}]})"),
                         "test.json: /nodes/m/mapping: expected a mapping: a node name or an inline {\"type\": \"mapping\", ...}, got the number 3", Error);
    CHECK_THROWS_WITH_AS(bad(R"({"version": 1, "nodes": {"m": {"type": "constant", "value": [1, 2]}}, "outputs": [{"node": "m", "file": "m.png"}]})"),
                         "test.json: /nodes/m/value: expected a number or [r, g, b], got an array of 2", Error);
}

TEST_CASE("--set overrides parameters, including inside inline nodes") {
    Graph g = testing::graphFromText(R"({"version": 1, "nodes": {"m": {"type": "mix", "tex1": {"type": "constant", "value": 1}}}, "outputs": [{"node": "m", "file": "m.png"}]})");
    g.set("m.tex1.value=[0.5,0.25,1]");
    g.set("m.amount=0");
    auto cg = compile(g);
    SampleBatch b;
    b.resize(1);
    ProgramScratch s;
    cg->program->eval(b, s);
    CHECK(cg->program->output(s, 0).c[1][0] == doctest::Approx(0.25));
    CHECK_THROWS_WITH_AS(g.set("q.amount=1"), "set q.amount=1: no node named \"q\"", Error);
    CHECK_THROWS_WITH_AS(g.set("mamount=1"), "set mamount=1: expected NODE.PARAM=JSON (a node name, a dot, a parameter)", Error);
}
