// texbake sheet: many swatches laid out in one contact sheet, a caption
// under each, for reviewing a batch at a glance.

#include <cmath>
#include <cstdio>
#include <unistd.h>

#include "cli/cli.h"
#include "io/formats.h"
#include "core/atomic_files.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "io/contact_sheet.h"
#include "io/read.h"

namespace texbake::cli {

/// "dots.inside=[1,0,0] seed=3": overrides as short key=value pairs (a
/// string value bare), from the provenance's JSON array of NODE.PARAM=JSON.
std::string shortOverrides(const std::string& overridesJson) {
    nlohmann::json list;
    try {
        list = nlohmann::json::parse(overridesJson);
    } catch (const nlohmann::json::exception&) {
        return overridesJson;
    }
    if (!list.is_array()) return {};
    std::string out;
    for (const auto& item : list) {
        if (!item.is_string()) continue;
        const std::string a = item.get<std::string>();
        const size_t eq = a.find('=');
        std::string value = eq == std::string::npos ? "" : a.substr(eq + 1);
        try {
            const nlohmann::json v = nlohmann::json::parse(value);
            value = v.is_string() ? v.get<std::string>() : v.dump();
        } catch (const nlohmann::json::exception&) {  // a bare word
        }
        out += (out.empty() ? "" : " ") + a.substr(0, eq) + (eq == std::string::npos ? "" : "=" + value);
    }
    return out;
}

/// The caption cut to `chars` characters (code points, never inside one)
/// with "…" where it was cut.
std::string ellipsized(const std::string& s, size_t chars) {
    size_t count = 0, i = 0, cut = std::string::npos;
    for (; i < s.size(); ++i) {
        if ((static_cast<unsigned char>(s[i]) & 0xC0) == 0x80) continue;  // a continuation byte
        if (count == chars - 1) cut = i;  // where "…" would start
        if (++count > chars) return s.substr(0, cut) + "…";
    }
    return s;
}

namespace {

struct SheetArgs {
    std::string output, graph, variants, cell = "192x192", res = "192x192";
    std::vector<std::string> files;
    int columns = 0;
    bool noCaptions = false;
};

/// A caption for a file: the variant name, else its texbake overrides, else
/// its name. The first read of a file given on the command line, so the one
/// that checks its structure and says what is wrong with a file that is not
/// an image (the variants are texbake's own bakes).
std::string captionFor(const std::string& file) {
    const io::ImageReader in(file, file, "cannot read image");
    const std::string o = shortOverrides(in.header().attribute("texbake:overrides"));
    const std::string base = std::filesystem::path(file).stem().string();
    return o.empty() ? base : base + " " + o;
}

int run(const SheetArgs& a) {
    // The one formats table decides what sheet writes, as for render (a .webp was accepted here).
    if (!io::formatForPath(a.output))
        throw Error("-o " + a.output, "unknown image format \"" + io::lowerExtension(a.output) + "\" (use " +
                                          io::extensionList() + ")");
    std::vector<BakedVariant> items;
    int status = 0;
    std::filesystem::path temp;
    if (!a.graph.empty()) {
        if (a.variants.empty()) throw Error("sheet", "--graph needs --variants FILE");
        temp = std::filesystem::temp_directory_path() / ("texbake-sheet-" + std::to_string(::getpid()));
        std::filesystem::create_directories(temp);
        status = bakeVariants(a.graph, a.variants, temp.string(), a.res, items);
    }
    for (auto& f : a.files) items.push_back({f, captionFor(f)});
    if (items.empty()) throw Error("sheet", "nothing to lay out: give image files or --graph with --variants");
    int cw = 0, ch = 0;
    std::tie(cw, ch) = sizeOf(a.cell).pair();
    const int n = int(items.size());
    const int cols = a.columns > 0 ? a.columns : int(std::ceil(std::sqrt(double(n))));
    const int rows = (n + cols - 1) / cols;
    const int pad = 8, captionH = a.noCaptions ? 0 : 18;
    const int W = cols * (cw + pad) + pad, H = rows * (ch + captionH + pad) + pad;
    if (double(W) * H > 1e9) throw Error("sheet", "the sheet would be " + std::to_string(W) + "x" + std::to_string(H));
    std::vector<io::SheetCell> cells;
    for (int i = 0; i < n; ++i) {
        io::SheetCell cell{items[i].file, pad + (i % cols) * (cw + pad), pad + (i / cols) * (ch + captionH + pad), ""};
        if (!a.noCaptions) {
            cell.caption = ellipsized(items[i].caption, size_t(std::max(2, cw / 7)));  // ~7 px a character
        }
        cells.push_back(std::move(cell));
    }
    writeFilesAtomic({a.output}, [&](size_t, const std::filesystem::path& temp) {
        io::writeContactSheet(temp, a.output, W, H, cw, ch, cells);
    });
    if (!temp.empty()) std::filesystem::remove_all(temp);
    std::fprintf(stderr, "%d swatches in a %dx%d sheet: %s\n", n, cols, rows, a.output.c_str());
    return status;
}

}  // namespace

void addSheet(CLI::App& app, int& status) {
    auto a = std::make_shared<SheetArgs>();
    CLI::App* c = app.add_subcommand("sheet", "lay swatches out in one contact sheet with captions");
    c->add_option("-o,--output", a->output, "the sheet image")->required();
    c->add_option("files", a->files, "swatch images");
    auto graph = c->add_option("--graph", a->graph, "bake this graph's variants on the fly (with --variants)");
    auto variants = c->add_option("--variants", a->variants, "JSON Lines of overrides, as for render --variants");
    graph->needs(variants);  // --graph alone is a malformed command line (exit 2)
    variants->needs(graph);
    c->add_option("--res", a->res, "resolution of swatches baked on the fly (default 192x192)")->check(resolutionCheck());
    c->add_option("--cell", a->cell, "size of each cell, WxH (default 192x192)")->check(resolutionCheck());
    c->add_option("--columns", a->columns, "columns (default: as square as possible)");
    c->add_flag("--no-captions", a->noCaptions, "no captions");
    c->callback([a, &status] { status = run(*a); });
}

}  // namespace texbake::cli
