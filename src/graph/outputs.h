#pragma once
// The graph's outputs (graph/outputs.cpp): an "outputs" entry as an
// OutputSpec, and the command line's replacements of its file (-o), dtype
// and encoding (render --dtype, --encoding), applied to the entry's JSON
// before it is parsed.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "texbake/graph.h"

namespace texbake {

/// The file's channel names by position for formats that store none of
/// their own (PNG, TIFF, JPEG): grey, grey + alpha, RGB, RGBA (count 1–4).
const std::vector<std::string>& positionalNames(size_t count);

/// `-o FILE` in place of an output's file: its dtype, encoding and
/// compression stay where FILE's format holds them (a dtype it cannot hold
/// gives way to the format's default; a level only PNG takes is dropped).
nlohmann::json retarget(nlohmann::json o, const std::string& file);

/// options.dtype / options.encoding on an output's JSON, before it is
/// parsed: the dtype checked against the output's format, the error naming
/// both.
nlohmann::json withOverrides(nlohmann::json o, const CompileOptions& options);

/// The output at `pointer`; `fileRequired`: an entry of the graph's own
/// "outputs" (--node's ad-hoc output may leave the file to the caller).
OutputSpec parseOutput(const nlohmann::json& o, const std::string& pointer, bool fileRequired);

}  // namespace texbake
