// The graph's outputs: each "outputs" entry — a node, packed channels or
// EXR layers, the file and its format's options — as an OutputSpec,
// checked against what the file's format holds (io/formats.h); and the
// command line's replacements of an entry's file, dtype and encoding.

#include "graph/outputs.h"

#include <algorithm>
#include <cctype>

#include "graph/builder.h"
#include "graph/format.h"
#include "io/formats.h"
#include "texbake/error.h"

namespace texbake {

using nlohmann::json;

namespace {

std::string lowerCase(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

DType parseDTypeAt(const json& v, const std::string& pointer, const io::ImageFormat& f, const std::string& file) {
    if (!v.is_string()) throw Error(pointer, "expected a string, got " + describeJson(v));
    const std::string d = v.get<std::string>();
    DType out;
    if (!io::parseDType(d, out))
        throw Error(pointer, "unknown dtype \"" + d + "\"" + didYouMean(d, io::dtypeNames()) +
                                 " (choices: " + io::dtypeChoices() + ")");
    if (!io::holds(f, out))
        throw Error(pointer, io::lowerExtension(file) + " files cannot hold " + d + " (choices: " + io::dtypeList(f) + ")");
    return out;
}

/// A node name, or NODE.r / .g / .b for one channel of an RGB node (a node
/// whose own name has a dot is taken whole first: compile checks).
void parseSource(const json& v, const std::string& pointer, OutputChannel& ch) {
    if (!v.is_string() || v.get<std::string>().empty())
        throw Error(pointer, "expected a node name (or NODE.r, NODE.g, NODE.b), got " + describeJson(v));
    ch.node = ch.source = v.get<std::string>();
    ch.pointer = pointer;
}

bool validLayerName(const std::string& s) {
    if (s.empty()) return false;
    for (char c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
    return true;
}

/// The file's options: dtype, encoding, compression, MIP levels, wrap, each
/// as the format takes it.
void formatOptions(const json& o, const std::string& pointer, const io::ImageFormat& fmt, OutputSpec& out) {
    const io::ImageFormat* f = &fmt;
    const std::string ext = io::lowerExtension(out.file);
    out.dtype = f->dtypes.front();
    if (o.contains("dtype")) out.dtype = parseDTypeAt(o["dtype"], pointer + "/dtype", *f, out.file);
    // Packed channels are data (masks, roughness, occlusion): linear unless
    // the output says otherwise, as engines read them.
    out.srgb = io::isInteger(out.dtype) && out.kind == OutputSpec::Kind::Node;
    if (o.contains("encoding")) {
        out.encodingGiven = true;
        const std::string e = o["encoding"].is_string() ? lowerCase(o["encoding"].get<std::string>()) : "";
        if (e == "srgb") out.srgb = true;  // names in any case, as the encoding option
        else if (e == "linear") out.srgb = false;
        else throw Error(pointer + "/encoding", "expected \"sRGB\" or \"linear\", got " + describeJson(o["encoding"]));
    }
    if (o.contains("compression")) {
        const json& c = o["compression"];
        if (!f->compressionLevel)
            throw Error(pointer + "/compression", "compression is a PNG option (the zlib level); " + ext +
                                                      " files have none here");
        if (!c.is_number_integer() || c.get<int64_t>() < 0 || c.get<int64_t>() > 9)
            throw Error(pointer + "/compression", "expected a zlib level from 0 (none, fastest) to 9 (smallest), got " +
                                                      describeJson(c));
        out.write.compression = c.get<int>();
    }
    out.write.mipmap = f->alwaysMipmap;
    if (o.contains("mipmap")) {
        const json& m = o["mipmap"];
        if (!m.is_boolean()) throw Error(pointer + "/mipmap", "expected true or false, got " + describeJson(m));
        if (m.get<bool>() && !f->mipmaps)
            throw Error(pointer + "/mipmap", ext + " files cannot hold MIP levels (use .tx, .exr or .tif)");
        if (!m.get<bool>() && f->alwaysMipmap)
            throw Error(pointer + "/mipmap", ext + " files are always MIP-mapped (use .tif for a plain TIFF)");
        out.write.mipmap = m.get<bool>();
    }
    if (o.contains("wrap")) {
        const json& w = o["wrap"];
        const format::Words& wraps = format::kWraps;
        if (!out.write.mipmap)
            throw Error(pointer + "/wrap", "wrap is recorded in MIP-mapped textures only (a .tx file, or \"mipmap\": true)");
        if (!w.is_string() || std::find(wraps.begin(), wraps.end(), w.get<std::string>()) == wraps.end())
            throw Error(pointer + "/wrap", "expected \"periodic\", \"clamp\", \"black\" or \"mirror\", got " +
                                               describeJson(w) +
                                               (w.is_string() ? didYouMean(w.get<std::string>(), wraps) : ""));
        out.write.wrap = w.get<std::string>();
        out.wrapGiven = true;
    }
}

/// "channels": 1 to 4 sources, each a node, NODE.r/.g/.b or {"node", "name"},
/// as many as the format holds, named by position where it names none.
void channels(const json& cs, const std::string& cp, const io::ImageFormat& fmt, OutputSpec& out) {
    const io::ImageFormat* f = &fmt;
    const std::string ext = io::lowerExtension(out.file);
    const int most = f->rgbOnly ? 3 : f->maxChannels;
    if (!cs.is_array() || cs.empty() || cs.size() > 4)
        throw Error(cp, "expected an array of 1 to 4 channels, each a node name, NODE.r/.g/.b or "
                        "{\"node\": ..., \"name\": ...}, got " + describeJson(cs));
    if (int(cs.size()) > most || (!f->alpha && (cs.size() == 2 || cs.size() == 4)))
        throw Error(cp, ext + " files hold " + (f->rgbOnly ? "exactly three channels (RGB)" : "grey or RGB, no alpha") +
                             ", not " + std::to_string(cs.size()));
    if (f->rgbOnly && cs.size() != 3) throw Error(cp, ext + " files hold exactly three channels (RGB), not " +
                                                          std::to_string(cs.size()));
    const auto& names = positionalNames(cs.size());
    for (size_t i = 0; i < cs.size(); ++i) {
        const std::string ip = cp + "/" + std::to_string(i);
        OutputChannel ch;
        ch.name = names[i];
        if (cs[i].is_object()) {
            checkKeys(cs[i], ip, format::kChannelKeys, "a channel");
            if (!cs[i].contains("node")) throw Error(ip, "a channel needs \"node\"");
            parseSource(cs[i]["node"], ip + "/node", ch);
            if (cs[i].contains("name")) {
                const json& n = cs[i]["name"];
                if (!n.is_string() || n.get<std::string>().empty())
                    throw Error(ip + "/name", "expected a channel name, got " + describeJson(n));
                if (!f->layers && n.get<std::string>() != names[i])
                    throw Error(ip + "/name", ext + " files name their channels by position (" +
                                                  [&] {
                                                      std::string l;
                                                      for (auto& x : names) l += (l.empty() ? "" : ", ") + x;
                                                      return l;
                                                  }() +
                                                  "); other names need .exr");
                ch.name = n.get<std::string>();
            }
        } else {
            parseSource(cs[i], ip, ch);
        }
        ch.dtype = out.dtype;
        out.channelMap.push_back(ch);
    }
    for (size_t i = 0; i < out.channelMap.size(); ++i)
        for (size_t j = 0; j < i; ++j)
            if (out.channelMap[i].name == out.channelMap[j].name)
                throw Error(cp + "/" + std::to_string(i), "two channels are named \"" + out.channelMap[i].name + "\"");
}

/// "layers" (OpenEXR): NAME → a node or {"node", "dtype"}; the file's dtype
/// is its widest layer's.
void layers(const json& ls, const std::string& lp, const io::ImageFormat& fmt, OutputSpec& out) {
    const io::ImageFormat* f = &fmt;
    if (!f->layers) throw Error(lp, "layers are an OpenEXR feature; use a .exr file");
    if (!ls.is_object() || ls.empty())
        throw Error(lp, "expected an object of layers, {\"NAME\": node or {\"node\": ..., \"dtype\": ...}}, got " +
                            describeJson(ls));
    for (auto it = ls.begin(); it != ls.end(); ++it) {
        const std::string ip = lp + "/" + pointerEscape(it.key());
        if (!validLayerName(it.key()))
            throw Error(ip, "a layer name is letters, digits, _ and - (OpenEXR's layer.channel naming), got \"" +
                                it.key() + "\"");
        OutputChannel ch;
        ch.name = it.key();  // compile appends .Y or .R/.G/.B
        ch.dtype = out.dtype;
        if (it.value().is_object()) {
            checkKeys(it.value(), ip, format::kLayerKeys, "a layer");
            if (!it.value().contains("node")) throw Error(ip, "a layer needs \"node\"");
            parseSource(it.value()["node"], ip + "/node", ch);
            if (it.value().contains("dtype")) ch.dtype = parseDTypeAt(it.value()["dtype"], ip + "/dtype", *f, out.file);
        } else {
            parseSource(it.value(), ip, ch);
        }
        out.channelMap.push_back(ch);
    }
    // The file's dtype is its widest channel's.
    for (auto& ch : out.channelMap)
        if (io::dtypeBytes(ch.dtype) > io::dtypeBytes(out.dtype)) out.dtype = ch.dtype;
}

}  // namespace

const std::vector<std::string>& positionalNames(size_t count) {
    static const std::vector<std::vector<std::string>> names = {
        {}, {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    return names[count];
}

/// `-o FILE` in place of an output's file: its dtype, encoding and
/// compression stay where FILE's format holds them (a dtype it cannot hold
/// gives way to the format's default; a level only PNG takes is dropped).
json retarget(json o, const std::string& file) {
    o["file"] = file;
    const io::ImageFormat* to = io::formatForPath(file);
    if (!to) return o;  // parseOutput names the unknown format
    DType d;
    if (o.contains("dtype") && o["dtype"].is_string() && io::parseDType(o["dtype"].get<std::string>(), d) &&
        !io::holds(*to, d))
        o.erase("dtype");
    if (!to->compressionLevel) o.erase("compression");
    return o;
}

/// The run's dtype / encoding options on an output's JSON, before it is parsed:
/// the dtype checked against the output's format, the error naming both.
json withOverrides(json o, const CompileOptions& options) {
    if (!options.dtype.empty()) {
        DType d;
        if (!io::parseDType(options.dtype, d))
            throw Error(option("dtype", options.dtype), "unknown dtype" +
                                                        didYouMean(options.dtype, io::dtypeNames()) +
                                                        " (choices: " + io::dtypeChoices() + ")");
        const std::string file = o.value("file", json("")).is_string() ? o.value("file", std::string()) : "";
        const io::ImageFormat* f = io::formatForPath(file);
        if (f && !io::holds(*f, d))
            throw Error(option("dtype", options.dtype), file + ": " + io::lowerExtension(file) + " files cannot hold " +
                                                        options.dtype + " (choices: " + io::dtypeList(*f) + ")");
        o["dtype"] = options.dtype;
        if (o.contains("layers") && o["layers"].is_object())  // the dtype option is for every channel of the run
            for (auto& l : o["layers"])
                if (l.is_object()) l.erase("dtype");
    }
    if (!options.encoding.empty()) {
        const std::string e = lowerCase(options.encoding);  // any case
        if (e == "srgb") o["encoding"] = "sRGB";
        else if (e == "linear") o["encoding"] = "linear";
        else throw Error(option("encoding", options.encoding), "expected srgb or linear");
    }
    return o;
}

OutputSpec parseOutput(const json& o, const std::string& pointer, bool fileRequired) {
    if (!o.is_object()) throw Error(pointer, "expected {\"node\": ..., \"file\": ...}, got " + describeJson(o));
    checkKeys(o, pointer, format::kOutputKeys, "an output");
    OutputSpec out;
    out.pointer = pointer;
    const int kinds = int(o.contains("node")) + int(o.contains("channels")) + int(o.contains("layers"));
    if (kinds > 1)
        throw Error(pointer, "an output gives one of \"node\", \"channels\" or \"layers\", not several");
    if (o.contains("channels")) out.kind = OutputSpec::Kind::Channels;
    else if (o.contains("layers")) out.kind = OutputSpec::Kind::Layers;
    else if (!o.contains("node") || !o["node"].is_string())
        throw Error(pointer + "/node", "an output needs \"node\": a node name (or \"channels\" or \"layers\")");
    else out.node = o["node"].get<std::string>();
    if (o.contains("file")) {
        if (!o["file"].is_string() || o["file"].get<std::string>().empty())
            throw Error(pointer + "/file", "expected a file name");
        out.file = o["file"].get<std::string>();
    } else if (fileRequired) {
        throw Error(pointer, "an output needs \"file\"");
    }
    if (out.file.empty()) return out;
    const io::ImageFormat* f = io::formatForPath(out.file);
    if (!f)
        throw Error(pointer + "/file", "unknown image format for \"" + out.file + "\" (use " + io::extensionList() + ")");
    formatOptions(o, pointer, *f, out);
    if (out.kind == OutputSpec::Kind::Channels) channels(o["channels"], pointer + "/channels", *f, out);
    else if (out.kind == OutputSpec::Kind::Layers) layers(o["layers"], pointer + "/layers", *f, out);
    return out;
}

}  // namespace texbake
