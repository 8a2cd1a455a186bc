// texbake nodes: the node types and their parameters, read from the same
// registry that parses graphs.

#include <algorithm>
#include <cmath>
#include <iostream>

#include "cli/cli.h"
#include "texbake/error.h"
#include "texbake/registry.h"

namespace texbake::cli {

namespace {

std::string defaultText(const ParamSpec& p) {
    if (p.required) return p.alternative.empty() ? "(required)" : "(required, or " + p.alternative + ")";
    if (p.def.is_null()) return p.kind == ParamKind::Mapping ? "(uv / solid)" : "(none)";
    if (p.def.is_string()) return p.def.get<std::string>();
    return p.def.dump();
}

/// [lo, hi], an unbounded end as null.
nlohmann::json rangeJson(const NodeRange& r) {
    auto end = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    return {end(r.lo), end(r.hi)};
}

/// "[0, 1]", "≥ 0": NodeType::range in words.
std::string rangeText(const NodeRange& r) {
    auto num = [](double v) {  // whole numbers without ".0"
        return v == std::floor(v) && std::abs(v) < 1e15 ? std::to_string(int64_t(v)) : nlohmann::json(v).dump();
    };
    if (std::isfinite(r.lo) && std::isfinite(r.hi)) return "[" + num(r.lo) + ", " + num(r.hi) + "]";
    return std::isfinite(r.lo) ? "≥ " + num(r.lo) : "≤ " + num(r.hi);
}

const char* kRangeLead = "values, with its parameters at their defaults (any mapping, choice, surface and magnitude): ";

nlohmann::json typeJson(const NodeType& t) {
    nlohmann::json j = {{"name", t.name}, {"doc", t.doc}, {"output", t.output}};
    if (t.isMapping) j["type"] = "mapping";
    nlohmann::json ps = nlohmann::json::array();
    for (auto& p : t.params) {
        nlohmann::json q = {{"name", p.name}, {"kind", paramKindName(p.kind)}, {"default", p.def}, {"doc", p.doc}};
        if (!p.choices.empty()) q["choices"] = p.choices;
        if (std::isfinite(p.lo)) q["min"] = p.lo;
        if (std::isfinite(p.hi)) q["max"] = p.hi;
        if (p.required) q["required"] = true;
        if (!p.alternative.empty()) q["alternative"] = p.alternative;
        ps.push_back(q);
    }
    j["params"] = ps;
    if (t.range.bounded()) j["range"] = rangeJson(t.range);
    return j;
}

void printType(const NodeType& t) {
    if (t.isMapping) std::cout << "mapping kind=" << t.name << "  (" << t.output << ")\n  " << t.doc << "\n";
    else std::cout << t.name << "  -> " << t.output << "\n  " << t.doc << "\n";
    if (t.range.bounded()) std::cout << "  " << kRangeLead << rangeText(t.range) << "\n";
    for (auto& p : t.params) {
        std::string kind = paramKindName(p.kind);
        if (!p.choices.empty()) {
            kind = "";
            for (auto& c : p.choices) kind += (kind.empty() ? "" : "|") + c;
        }
        std::printf("    %-10s %-22s %-14s %s\n", p.name.c_str(), kind.c_str(), defaultText(p).c_str(), p.doc.c_str());
    }
}

/// A Markdown table cell: pipes escaped, no line breaks.
std::string cell(std::string s) {
    std::string out;
    for (char c : s) {
        if (c == '|') out += "\\|";
        else if (c == '\n') out += ' ';
        else out += c;
    }
    return out;
}

/// The reference tables of docs/format.md, from the registry (a test checks
/// that the page holds exactly this text).
void printMarkdown(const std::vector<const NodeType*>& list) {
    for (auto* t : list) {
        if (t->isMapping) std::cout << "#### mapping `" << t->name << "` → " << t->output << "\n\n";
        else std::cout << "#### `" << t->name << "` → " << t->output << "\n\n";
        std::cout << cell(t->doc) << "\n\n";
        if (t->range.bounded()) std::cout << "Its " << kRangeLead << rangeText(t->range) << ".\n\n";
        if (t->params.empty()) {
            std::cout << "No parameters.\n\n";
            continue;
        }
        std::cout << "| parameter | takes | default | meaning |\n|---|---|---|---|\n";
        for (auto& p : t->params) {
            std::string kind = paramKindName(p.kind);
            if (!p.choices.empty()) {
                kind = "";
                for (auto& c : p.choices) kind += (kind.empty() ? "" : " | ") + ("`" + c + "`");
            }
            if (std::isfinite(p.lo) || std::isfinite(p.hi)) {
                auto num = [&](double v) {  // an integer parameter's bounds as integers ([0, 64], not [0.0, 64.0])
                    return p.kind == ParamKind::Int ? std::to_string((long long)v) : nlohmann::json(v).dump();
                };
                kind += std::isfinite(p.lo) && std::isfinite(p.hi) ? " in [" + num(p.lo) + ", " + num(p.hi) + "]"
                        : std::isfinite(p.lo)                      ? " ≥ " + num(p.lo)
                                                                   : " ≤ " + num(p.hi);
            }
            std::string def = defaultText(p);
            if (def.front() != '(') def = "`" + def + "`";
            std::cout << "| `" << p.name << "` | " << cell(kind) << " | " << cell(def) << " | " << cell(p.doc)
                      << " |\n";
        }
        std::cout << "\n";
    }
}

}  // namespace

nlohmann::json nodesJson() {
    const Registry& r = builtinRegistry();
    nlohmann::json all = nlohmann::json::array();
    for (auto& t : r.mappings()) all.push_back(typeJson(t));
    for (auto& t : r.textures()) all.push_back(typeJson(t));
    return all;
}

void addNodes(CLI::App& app, int& status) {
    auto type = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto markdown = std::make_shared<bool>(false);
    CLI::App* c = app.add_subcommand("nodes", "list node types with every parameter, its type and default");
    c->add_option("type", *type, "show only this type (or a mapping kind)");
    c->add_flag("--json", *json, "print as JSON");
    c->add_flag("--markdown", *markdown, "print as the Markdown tables of docs/format.md");
    c->callback([type, json, markdown, &status] {
        const Registry& r = builtinRegistry();
        std::vector<const NodeType*> list;
        if (type->empty()) {
            for (auto& t : r.mappings()) list.push_back(&t);
            for (auto& t : r.textures()) list.push_back(&t);
        } else {
            if (const NodeType* t = r.texture(*type)) list.push_back(t);
            else if (const NodeType* m = r.mapping(*type)) list.push_back(m);
            else if (*type == "mapping")
                for (auto& t : r.mappings()) list.push_back(&t);
            else {
                auto names = r.textureNames();
                for (auto& n : r.mappingNames())  // uv is a texture and a mapping kind: listed once
                    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
                // A misspelling names the nearest type; a type that starts with
                // the word ("check" → checkerboard) is as good a guess; else
                // every type, since the user is looking for one.
                std::string near = closestMatch(*type, names);
                for (const std::string& n : names)
                    if (near.empty() && n.rfind(*type, 0) == 0) near = n;
                if (!near.empty()) throw Error("nodes " + *type, "unknown node type" + didYouMean(near));
                std::string all;
                for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
                throw Error("nodes " + *type, "unknown node type (types: " + all + ")");
            }
        }
        if (*markdown) {
            printMarkdown(list);
        } else if (*json) {
            nlohmann::json all = nlohmann::json::array();
            for (auto* t : list) all.push_back(typeJson(*t));
            std::cout << all.dump(2) << "\n";  // for all types: nodesJson()
        } else {
            for (auto* t : list) {
                printType(*t);
                std::cout << "\n";
            }
        }
        status = 0;
    });
}

}  // namespace texbake::cli
