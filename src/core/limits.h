#pragma once
// The bounds that keep a hostile graph from crashing, hanging or exhausting
// the machine. Each has a default and can be raised (or lowered) from the
// command line with --limit NAME=N; docs/limits.md lists them. The limits
// are a value, not process state: a compile takes them in CompileOptions,
// a graph or scene reader its byte limit; each front end keeps its own
// (a command's --limit options, Python's set_limit, serve's command line).

#include <iosfwd>
#include <string>

#include "texbake/limits.h"

namespace texbake {


/// Applies "NAME=N" (image-texels, samples-per-pixel, nodes, depth, graph-bytes)
/// to `limits`; throws Error (naming the limit option) on anything else.
void setLimit(Limits& limits, const std::string& assignment);

/// All of `in` (a graph or scene file, a pipe, standard input), read in
/// blocks and stopped past `maxBytes` (Limits::graphBytes) with Error(name,
/// "is larger than N bytes (limit graph-bytes=N); not a <what>?"): the one reader of
/// graph-sized text, so a pipe (/dev/stdin, a FIFO) that has no size to
/// ask is bounded the same way as a file.
std::string readLimited(std::istream& in, const std::string& name, const std::string& what, long long maxBytes);

}  // namespace texbake
