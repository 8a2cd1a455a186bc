#pragma once
// A small JSON Schema (draft-07) validator for the keywords `texbake schema`
// emits: type, const, enum, properties, additionalProperties, required,
// items, minItems, maxItems, minProperties, maxProperties, minimum, maximum,
// exclusiveMinimum, exclusiveMaximum, allOf, anyOf, oneOf, and local $ref.
// Written for the tests: it shares no code with texbake's own validation.

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

namespace testing {

class SchemaValidator {
  public:
    explicit SchemaValidator(nlohmann::json root) : root_(std::move(root)) {}

    /// Empty when `v` conforms; otherwise the first problem found and where.
    std::string validate(const nlohmann::json& v) const { return check(root_, v, ""); }

  private:
    std::string check(const nlohmann::json& s, const nlohmann::json& v, const std::string& at) const {
        using nlohmann::json;
        if (s.contains("$ref")) {
            std::string r = s["$ref"];
            return check(root_.at(json::json_pointer(r.substr(1))), v, at);
        }
        if (s.contains("type")) {
            std::string t = s["type"];
            bool ok = (t == "object" && v.is_object()) || (t == "array" && v.is_array()) ||
                      (t == "string" && v.is_string()) || (t == "boolean" && v.is_boolean()) ||
                      (t == "null" && v.is_null()) || (t == "number" && v.is_number()) ||
                      (t == "integer" && v.is_number() && std::floor(v.get<double>()) == v.get<double>());
            if (!ok) return at + ": not of type " + t;
        }
        if (s.contains("const") && s["const"] != v) return at + ": not " + s["const"].dump();
        if (s.contains("enum")) {
            bool found = false;
            for (auto& e : s["enum"]) found = found || e == v;
            if (!found) return at + ": not one of " + s["enum"].dump();
        }
        if (v.is_number()) {
            double x = v.get<double>();
            if (s.contains("minimum") && x < s["minimum"].get<double>()) return at + ": below minimum";
            if (s.contains("maximum") && x > s["maximum"].get<double>()) return at + ": above maximum";
            if (s.contains("exclusiveMinimum") && x <= s["exclusiveMinimum"].get<double>()) return at + ": not above";
            if (s.contains("exclusiveMaximum") && x >= s["exclusiveMaximum"].get<double>()) return at + ": not below";
        }
        if (v.is_array()) {
            if (s.contains("minItems") && v.size() < s["minItems"].get<size_t>()) return at + ": too few items";
            if (s.contains("maxItems") && v.size() > s["maxItems"].get<size_t>()) return at + ": too many items";
            if (s.contains("items"))
                for (size_t i = 0; i < v.size(); ++i)
                    if (auto e = check(s["items"], v[i], at + "/" + std::to_string(i)); !e.empty()) return e;
        }
        if (v.is_object()) {
            if (s.contains("minProperties") && v.size() < s["minProperties"].get<size_t>()) return at + ": too few keys";
            if (s.contains("maxProperties") && v.size() > s["maxProperties"].get<size_t>()) return at + ": too many keys";
            if (s.contains("required"))
                for (auto& k : s["required"])
                    if (!v.contains(k.get<std::string>())) return at + ": missing " + k.get<std::string>();
            for (auto it = v.begin(); it != v.end(); ++it) {
                std::string kp = at + "/" + it.key();
                if (s.contains("properties") && s["properties"].contains(it.key())) {
                    if (auto e = check(s["properties"][it.key()], it.value(), kp); !e.empty()) return e;
                } else if (s.contains("additionalProperties")) {
                    const json& ap = s["additionalProperties"];
                    if (ap.is_boolean() && !ap.get<bool>()) return kp + ": unexpected key";
                    if (ap.is_object())
                        if (auto e = check(ap, it.value(), kp); !e.empty()) return e;
                }
            }
        }
        if (s.contains("allOf"))
            for (auto& sub : s["allOf"])
                if (auto e = check(sub, v, at); !e.empty()) return e;
        if (s.contains("anyOf")) {
            std::string first;
            for (auto& sub : s["anyOf"]) {
                auto e = check(sub, v, at);
                if (e.empty()) return "";
                if (first.empty()) first = e;
            }
            return at + ": matches nothing in anyOf (" + first + ")";
        }
        if (s.contains("oneOf")) {
            int matches = 0;
            std::string deepest;
            for (auto& sub : s["oneOf"]) {
                auto e = check(sub, v, at);
                if (e.empty()) ++matches;
                else if (e.size() > deepest.size()) deepest = e;
            }
            if (matches != 1) return at + ": matches " + std::to_string(matches) + " of oneOf (" + deepest + ")";
        }
        return "";
    }
    nlohmann::json root_;
};

}  // namespace testing
