// texbake stitch: reassembles region renders (--region, --tile) into the full
// image, from the window each part records in its metadata.

#include <cstdio>
#include <cstring>

#include "cli/cli.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "core/text_formats.h"
#include "io/read.h"

namespace texbake::cli {

namespace {

/// The provenance a part carries (texbake:* but its own region), in the
/// order the file has it.
Metadata provenanceOf(const io::ImageHeader& header) {
    Metadata md;
    for (const auto& [name, value] : header.attributes)
        if (name.rfind("texbake:", 0) == 0 && name != "texbake:region") md.push_back({name, value});
    return md;
}

std::string valueOf(const Metadata& md, const std::string& key) {
    for (const auto& [k, v] : md)
        if (k == key) return v;
    return "";
}

int run(const std::string& output, const std::vector<std::string>& parts) {
    BakedImage full;
    WriteOptions write;  // the parts' colour space; the default compression, no MIP levels
    std::vector<bool> covered;
    std::string fullSize;
    Metadata provenance;  // the first part's; every other part must agree
    std::string first;
    for (const std::string& f : parts) {
        io::ImageReader in(f, f, "cannot read image");
        const io::ImageHeader& spec = in.header();
        const Metadata md = provenanceOf(spec);
        if (first.empty()) {
            first = f;
            provenance = md;
        } else {
            // Parts of one bake: the same graph content, overrides, node, size,
            // reference setting and texbake version (the graph's path may
            // differ between machines of a farm, so it is not compared).
            for (const char* key : {"texbake:graph_sha1", "texbake:overrides", "texbake:node", "texbake:channels", "texbake:full_size",
                                    "texbake:reference_spp", "texbake:version"}) {
                const std::string a = valueOf(provenance, key), b = valueOf(md, key);
                if (a != b)
                    throw Error(f, std::string("is not a part of the same bake as ") + first + ": its " + (key + 8) +
                                       " is " + (b.empty() ? "(none)" : b) + ", the first part's " +
                                       (a.empty() ? "(none)" : a));
            }
        }
        std::string region = spec.attribute("texbake:region");
        std::string size = spec.attribute("texbake:full_size");
        PixelRect window;
        PixelSize whole;
        std::string why;
        if (region.empty() || !parseRect(region, window, why) || !parseSize(size, whole, why))
            throw Error(f, "has no texbake:region metadata (was it baked with --region or --tile?)");
        const int x0 = window.x0, y0 = window.y0, x1 = window.x1, y1 = window.y1, W = whole.width, H = whole.height;
        if (x1 - x0 != spec.width || y1 - y0 != spec.height || x0 < 0 || y0 < 0 || x1 > W || y1 > H)
            throw Error(f, "its region " + region + " does not match its size or the full image " + size);
        if (full.bytes.empty()) {
            fullSize = size;
            full.width = W;
            full.height = H;
            full.channels = spec.channels;
            // Per-channel types (a layered EXR of half and float layers):
            // read as float, each channel rounded to its type already.
            full.dtype = spec.channelTypes.empty() ? spec.dtype : DType::Float;
            full.channelTypes = spec.channelTypes;
            full.channelNames = spec.channelNames;  // R, G, B, A; normal.R, …
            write.colorSpace = spec.attribute("oiio:ColorSpace");  // as the parts were baked
            full.bytes.assign(size_t(W) * H * full.channels * full.bytesPerValue(), 0);
            covered.assign(size_t(W) * H, false);
        } else if (size != fullSize || spec.channels != full.channels || spec.channelNames != full.channelNames ||
                   (spec.channelTypes.empty() ? spec.dtype : DType::Float) != full.dtype) {
            throw Error(f, "belongs to another image (" + size + ", " + std::to_string(spec.channels) +
                               " channels) than the first part (" + fullSize + ")");
        }
        std::vector<uint8_t> data(size_t(spec.width) * spec.height * full.channels * full.bytesPerValue());
        in.read(full.channels, full.dtype, data.data());
        const size_t row = size_t(spec.width) * full.channels * full.bytesPerValue();
        for (int y = y0; y < y1; ++y) {
            std::memcpy(&full.bytes[(size_t(y) * W + x0) * full.channels * full.bytesPerValue()],
                        &data[size_t(y - y0) * row], row);
            for (int x = x0; x < x1; ++x) {
                if (covered[size_t(y) * W + x]) throw Error(f, "overlaps another part at pixel " + std::to_string(x) + "," + std::to_string(y));
                covered[size_t(y) * W + x] = true;
            }
        }
    }
    size_t missing = 0;
    for (bool c : covered) missing += !c;
    if (missing) throw Error(output, std::to_string(missing) + " pixels of the " + fullSize + " image are in no part");
    Metadata md = {{"Software", "texbake stitch"}};
    md.insert(md.end(), provenance.begin(), provenance.end());
    writeImageAtomic(output, full, write, md);
    return 0;
}

}  // namespace

void addStitch(CLI::App& app, int& status) {
    auto output = std::make_shared<std::string>();
    auto parts = std::make_shared<std::vector<std::string>>();
    CLI::App* c = app.add_subcommand("stitch", "reassemble region renders (--region/--tile) into the full image");
    c->add_option("-o,--output", *output, "the full image")->required();
    c->add_option("parts", *parts, "region renders, in any order")->required();
    c->callback([output, parts, &status] { status = run(*output, *parts); });
}

}  // namespace texbake::cli
