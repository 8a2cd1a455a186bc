// Literal parameter values: checking them against the registry's specs and
// reading them for the node factories.

#include <algorithm>
#include <cmath>

#include "core/finite.h"
#include "graph/builder.h"
#include "graph/compiler.h"
#include "texbake/error.h"

namespace texbake {

using nlohmann::json;

std::string pointerEscape(const std::string& key) {
    std::string out;
    for (char c : key) {
        if (c == '~') out += "~0";
        else if (c == '/') out += "~1";
        else out += c;
    }
    return out;
}

void checkKeys(const json& obj, const std::string& pointer, const std::vector<std::string>& allowed,
               const std::string& what) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        bool ok = false;
        for (auto& a : allowed) ok = ok || a == it.key();
        if (!ok)
            throw Error(pointer + "/" + pointerEscape(it.key()),
                        "unknown key \"" + it.key() + "\" in " + what + didYouMean(it.key(), allowed));
    }
}

std::string describeJson(const json& v) {
    switch (v.type()) {
        case json::value_t::null: return "null";
        case json::value_t::boolean: return v.get<bool>() ? "true" : "false";
        case json::value_t::string: return "the string \"" + v.get<std::string>() + "\"";
        case json::value_t::array: return "an array of " + std::to_string(v.size());
        case json::value_t::object: return "an object";
        default: return "the number " + v.dump();
    }
}

static std::string shortNumber(double x) {
    if (std::floor(x) == x && std::abs(x) < 1e15) return std::to_string(int64_t(x));
    return json(x).dump();
}

static void checkNumber(const ParamSpec& spec, const json& v, const std::string& ptr) {
    if (!v.is_number())
        throw Error(ptr, "expected a number, got " + describeJson(v));
    double x = v.get<double>();
    if (!std::isfinite(x)) throw Error(ptr, "expected a finite number, got " + v.dump());
    if (x < spec.lo || x > spec.hi) {
        std::string range = "[" + shortNumber(spec.lo) + ", " + shortNumber(spec.hi) + "]";
        if (!std::isfinite(spec.hi)) range = ">= " + shortNumber(spec.lo);
        else if (!std::isfinite(spec.lo)) range = "<= " + shortNumber(spec.hi);
        throw Error(ptr, v.dump() + " is out of range (must be " + range + ")");
    }
}

static void checkNumberArray(const json& v, size_t n, const std::string& ptr, const char* what) {
    if (!v.is_array() || v.size() != n)
        throw Error(ptr, std::string("expected ") + what + ", got " + describeJson(v));
    for (size_t i = 0; i < n; ++i) {
        if (!v[i].is_number())
            throw Error(ptr + "/" + std::to_string(i), "expected a number, got " + describeJson(v[i]));
        if (!std::isfinite(v[i].get<double>()))
            throw Error(ptr + "/" + std::to_string(i), "expected a finite number, got " + v[i].dump());
    }
}

/// A ramp's stops: at least one [position, value], positions finite and in
/// order (equal positions allowed: a hard edge), values all numbers or all
/// [r, g, b].
static void checkStops(const json& v, const std::string& ptr) {
    if (!v.is_array() || v.empty())
        throw Error(ptr, "expected [[position, value], ...] with at least one stop, got " + describeJson(v));
    bool rgb = false;
    for (size_t i = 0; i < v.size(); ++i) {
        const std::string sp = ptr + "/" + std::to_string(i);
        const json& s = v[i];
        if (!s.is_array() || s.size() != 2) throw Error(sp, "expected [position, value], got " + describeJson(s));
        checkNumberArray(json::array({s[0]}), 1, sp + "/0", "a position");
        if (s[1].is_number()) checkNumberArray(json::array({s[1]}), 1, sp + "/1", "a value");
        else checkNumberArray(s[1], 3, sp + "/1", "a number or [r, g, b]");
        if (i == 0) rgb = s[1].is_array();
        else if (s[1].is_array() != rgb)
            throw Error(sp + "/1", std::string("every stop's value must be ") + (rgb ? "[r, g, b]" : "a number") +
                                       ", as the first stop's is");
        if (i > 0 && s[0].get<double>() < v[i - 1][0].get<double>())
            throw Error(sp + "/0", "stops must be in order: position " + s[0].dump() + " comes after " +
                                       v[i - 1][0].dump());
    }
}

static void checkTransform(const json& v, const std::string& ptr) {
    if (!v.is_array())
        throw Error(ptr, "expected an array of transform steps, got " + describeJson(v));
    static const std::vector<std::string> steps = {"translate", "scale", "rotate", "matrix"};
    for (size_t i = 0; i < v.size(); ++i) {
        std::string sp = ptr + "/" + std::to_string(i);
        const json& s = v[i];
        if (!s.is_object() || s.size() != 1)
            throw Error(sp, "a transform step is an object with one key (translate, scale, rotate or matrix), got " +
                                describeJson(s));
        const std::string& key = s.begin().key();
        const json& a = s.begin().value();
        std::string ap = sp + "/" + pointerEscape(key);
        if (key == "translate") {
            checkNumberArray(a, 3, ap, "[x, y, z]");
        } else if (key == "scale") {
            if (a.is_number()) checkNumberArray(json::array({a}), 1, ap, "a number or [x, y, z]");
            else checkNumberArray(a, 3, ap, "a number or [x, y, z]");
        } else if (key == "rotate") {
            if (!a.is_object()) throw Error(ap, "expected {\"angle\": degrees, \"axis\": [x, y, z]}, got " + describeJson(a));
            for (auto it = a.begin(); it != a.end(); ++it)
                if (it.key() != "angle" && it.key() != "axis")
                    throw Error(ap + "/" + pointerEscape(it.key()),
                                "unknown key \"" + it.key() + "\" in rotate (expected angle and axis)" +
                                    didYouMean(it.key(), std::vector<std::string>{"angle", "axis"}));
            if (!a.contains("angle")) throw Error(ap, "rotate needs \"angle\" (degrees)");
            if (!a.contains("axis")) throw Error(ap, "rotate needs \"axis\" ([x, y, z])");
            ParamSpec any{"angle", ParamKind::Float, 0, ""};
            checkNumber(any, a["angle"], ap + "/angle");
            checkNumberArray(a["axis"], 3, ap + "/axis", "[x, y, z]");
            const json& ax = a["axis"];
            if (ax[0].get<double>() == 0 && ax[1].get<double>() == 0 && ax[2].get<double>() == 0)
                throw Error(ap + "/axis", "the rotation axis must not be zero");
        } else if (key == "matrix") {
            checkNumberArray(a, 16, ap, "16 numbers (row-major 4x4)");
            if (a[12].get<double>() != 0 || a[13].get<double>() != 0 || a[14].get<double>() != 0 ||
                a[15].get<double>() != 1)
                throw Error(ap, "only affine matrices are supported: the last row must be 0, 0, 0, 1");
        } else {
            throw Error(ap, "unknown transform step \"" + key + "\"" + didYouMean(key, steps) +
                                " (choices: translate, scale, rotate, matrix)");
        }
    }
}

void checkLiteral(const ParamSpec& spec, const json& v, const std::string& ptr) {
    switch (spec.kind) {
        case ParamKind::Float: checkNumber(spec, v, ptr); break;
        case ParamKind::Int:
            if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
                throw Error(ptr, "expected an integer, got " + describeJson(v));
            checkNumber(spec, v, ptr);
            // Integers are 32-bit: found by the fuzzer (a seed of 8.9e32 was
            // converted to int, undefined behaviour).
            if (std::abs(v.get<double>()) > 2147483647.0)
                throw Error(ptr, v.dump() + " is out of range (integers must be within ±2147483647)");
            break;
        case ParamKind::Bool:
            if (!v.is_boolean()) throw Error(ptr, "expected true or false, got " + describeJson(v));
            break;
        case ParamKind::Enum: {
            std::string list;
            for (auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
            if (!v.is_string()) throw Error(ptr, "expected one of " + list + ", got " + describeJson(v));
            std::string s = v.get<std::string>();
            bool ok = false;
            for (auto& c : spec.choices) ok = ok || c == s;
            if (!ok)
                throw Error(ptr, "unknown value \"" + s + "\"" + didYouMean(s, spec.choices) +
                                     " (choices: " + list + ")");
            break;
        }
        case ParamKind::String:
            if (!v.is_string()) throw Error(ptr, "expected a string, got " + describeJson(v));
            break;
        case ParamKind::Vec3:
            if (spec.pairAllowed && v.is_array() && v.size() == 2) checkNumberArray(v, 2, ptr, "[x, y] or [x, y, z]");
            else checkNumberArray(v, 3, ptr, spec.pairAllowed ? "[x, y] or [x, y, z]" : "[x, y, z]");
            break;
        case ParamKind::Transform: checkTransform(v, ptr); break;
        case ParamKind::Range: checkNumberArray(v, 2, ptr, "[lo, hi]"); break;
        case ParamKind::Stops: checkStops(v, ptr); break;
        case ParamKind::Value:
            if (v.is_number()) checkNumber(spec, v, ptr);
            else checkNumberArray(v, 3, ptr, "a number or [r, g, b]");
            break;
        default: break;  // texture and mapping references are checked by the compiler
    }
}

const json* NodeBuilder::get(const std::string& key) const {
    auto it = node_.find(key);
    if (it != node_.end()) return &*it;
    return nullptr;
}

const ParamSpec& NodeBuilder::spec(const std::string& key) const {
    const ParamSpec* s = type_.param(key);
    if (!s) throw std::logic_error("node type " + type_.name + " has no parameter " + key);
    return *s;
}

bool NodeBuilder::has(const std::string& key) const { return get(key) != nullptr; }

std::string NodeBuilder::pointer(const std::string& key) const {
    return key.empty() ? pointer_ : pointer_ + "/" + pointerEscape(key);
}

void NodeBuilder::fail(const std::string& key, const std::string& message) const {
    throw Error(pointer(key), message);
}

void NodeBuilder::repeats() const { compiler_.sharedState().tileable = true; }

const Limits& NodeBuilder::limits() const { return compiler_.shared().options.limits; }

const json& NodeBuilder::valueOrDefault(const std::string& key) const {
    const json* v = get(key);
    return v ? *v : spec(key).def;
}

double NodeBuilder::number(const std::string& key) const { return valueOrDefault(key).get<double>(); }
int NodeBuilder::integer(const std::string& key) const {
    return static_cast<int>(valueOrDefault(key).get<double>());
}
bool NodeBuilder::boolean(const std::string& key) const { return valueOrDefault(key).get<bool>(); }
std::string NodeBuilder::choice(const std::string& key) const {
    return valueOrDefault(key).get<std::string>();
}
std::pair<double, double> NodeBuilder::range(const std::string& key) const {
    const json& v = valueOrDefault(key);
    return {v[0].get<double>(), v[1].get<double>()};
}
const json& NodeBuilder::literal(const std::string& key) const { return valueOrDefault(key); }
int NodeBuilder::choiceValue(const std::string& key) const {
    const ParamSpec& s = spec(key);
    const std::string c = choice(key);
    const size_t i = size_t(std::find(s.choices.begin(), s.choices.end(), c) - s.choices.begin());
    if (i >= s.choices.size()) throw std::logic_error(key + ": \"" + c + "\" is not a choice (checked before)");
    return s.choiceValues.empty() ? int(i) : s.choiceValues[i];
}
std::string NodeBuilder::string(const std::string& key) const {
    const json& v = valueOrDefault(key);
    return v.is_string() ? v.get<std::string>() : std::string();
}
Vec3 NodeBuilder::vec3(const std::string& key) const {
    const json& v = valueOrDefault(key);
    return {v[0].get<double>(), v[1].get<double>(), v.size() > 2 ? v[2].get<double>() : 0.0};  // [x, y]: z = 0
}
float NodeBuilder::floatNumber(const std::string& key) const { return saturateToFloat(number(key)); }

std::vector<float> NodeBuilder::value(const std::string& key) const {
    const json& v = valueOrDefault(key);
    auto f = [](const json& x) { return saturateToFloat(x.get<double>()); };  // beyond float's range: saturated
    if (v.is_number()) return {f(v)};
    return {f(v[0]), f(v[1]), f(v[2])};
}

Transform parseTransform(const json& steps) {
    Transform t;
    for (const json& s : steps) {
        const std::string& key = s.begin().key();
        const json& a = s.begin().value();
        Transform step;
        if (key == "translate") step = Transform::translate({a[0].get<double>(), a[1].get<double>(), a[2].get<double>()});
        else if (key == "scale" && a.is_number()) step = Transform::scale({a.get<double>(), a.get<double>(), a.get<double>()});
        else if (key == "scale") step = Transform::scale({a[0].get<double>(), a[1].get<double>(), a[2].get<double>()});
        else if (key == "rotate") {
            const json& ax = a["axis"];
            step = Transform::rotate(a["angle"].get<double>(), {ax[0].get<double>(), ax[1].get<double>(), ax[2].get<double>()});
        } else {
            for (int i = 0; i < 16; ++i) step.m[i] = a[i].get<double>();
        }
        t = step * t;  // later steps apply after earlier ones
    }
    return t;
}

Transform NodeBuilder::transform(const std::string& key) const {
    const json* v = get(key);
    return v ? parseTransform(*v) : Transform{};
}

}  // namespace texbake
