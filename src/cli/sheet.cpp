// texbake sheet: many swatches laid out in one contact sheet, a caption
// under each, for reviewing a batch at a glance.

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <cstdio>
#include <unistd.h>

#include "cli/cli.h"
#include "bake/write.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "io/read.h"

namespace texbake::cli {

namespace {

struct SheetArgs {
    std::string output, graph, variants, cell = "192x192", res = "192x192";
    std::vector<std::string> files;
    int columns = 0;
    bool noCaptions = false;
};

/// A caption for a file: the variant name, else its texbake overrides, else
/// its name. The first read of a file given on the command line, so the one
/// that checks its structure (the variants are texbake's own bakes).
std::string captionFor(const std::string& file) {
    io::checkStructure(file, file, "cannot read image");
    OIIO::ImageBuf in(file);
    std::string o = in.spec().get_string_attribute("texbake:overrides");
    std::string base = std::filesystem::path(file).stem().string();
    return o.empty() || o == "[]" ? base : base + " " + o;
}

int run(const SheetArgs& a) {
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
    parseResolution(a.cell, cw, ch);
    const int n = int(items.size());
    const int cols = a.columns > 0 ? a.columns : int(std::ceil(std::sqrt(double(n))));
    const int rows = (n + cols - 1) / cols;
    const int pad = 8, captionH = a.noCaptions ? 0 : 18;
    const int W = cols * (cw + pad) + pad, H = rows * (ch + captionH + pad) + pad;
    if (double(W) * H > 1e9) throw Error("sheet", "the sheet would be " + std::to_string(W) + "x" + std::to_string(H));
    OIIO::ImageBuf sheet(OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::UINT8));
    const float grey[3] = {0.12f, 0.12f, 0.13f}, white[3] = {0.92f, 0.92f, 0.92f};
    OIIO::ImageBufAlgo::fill(sheet, grey);
    for (int i = 0; i < n; ++i) {
        OIIO::ImageBuf img(items[i].file.string());
        if (!img.read(0, 0, true, OIIO::TypeDesc::FLOAT))
            throw Error(items[i].file.string(), "cannot read image: " + io::oneLine(img.geterror()));
        // Grey images show as grey; four or more channels keep RGB.
        OIIO::ImageBuf rgb = img.nchannels() >= 3 ? OIIO::ImageBufAlgo::channels(img, 3, {})
                                                  : OIIO::ImageBufAlgo::channels(img, 3, {0, 0, 0});
        OIIO::ImageBuf fit = OIIO::ImageBufAlgo::fit(rgb, "", 0, true, OIIO::ROI(0, cw, 0, ch, 0, 1, 0, 3));
        int x = pad + (i % cols) * (cw + pad), y = pad + (i / cols) * (ch + captionH + pad);
        OIIO::ImageBufAlgo::paste(sheet, x, y, 0, 0, fit);
        if (!a.noCaptions) {
            std::string text = items[i].caption;
            if (text.size() > size_t(cw / 7)) text = text.substr(0, size_t(cw / 7) - 1) + "…";
            OIIO::ImageBufAlgo::render_text(sheet, x, y + ch + 14, text, 12, "DejaVuSans", white);
        }
    }
    writeFilesAtomic({a.output}, [&](size_t, const std::filesystem::path& temp) {
        if (!sheet.write(temp.string())) throw Error(a.output, "cannot write: " + io::oneLine(sheet.geterror()));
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
    c->add_option("--graph", a->graph, "bake this graph's variants on the fly (with --variants)");
    c->add_option("--variants", a->variants, "JSON Lines of overrides, as for render --variants");
    c->add_option("--res", a->res, "resolution of swatches baked on the fly (default 192x192)")->check(resolutionCheck());
    c->add_option("--cell", a->cell, "size of each cell, WxH (default 192x192)")->check(resolutionCheck());
    c->add_option("--columns", a->columns, "columns (default: as square as possible)");
    c->add_flag("--no-captions", a->noCaptions, "no captions");
    c->callback([a, &status] { status = run(*a); });
}

}  // namespace texbake::cli
