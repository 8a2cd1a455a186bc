// texbake info: an image's size, type and the provenance texbake wrote.

#include <OpenImageIO/imageio.h>

#include <iostream>

#include "cli/cli.h"
#include "texbake/error.h"
#include "io/read.h"

namespace texbake::cli {

void addInfo(CLI::App& app, int& status) {
    auto files = std::make_shared<std::vector<std::string>>();
    auto json = std::make_shared<bool>(false);
    CLI::App* c = app.add_subcommand("info", "print an image's size, type and texbake provenance (version, graph "
                                            "hash, overrides, region)");
    c->add_option("files", *files, "image files")->required();
    c->add_flag("--json", *json, "print as JSON");
    c->callback([files, json, &status] {
        nlohmann::ordered_json all = nlohmann::ordered_json::array();
        for (const std::string& f : *files) {
            auto in = io::openForReading(f, f, "cannot read image");
            const OIIO::ImageSpec& spec = in->spec();
            nlohmann::ordered_json j = {{"file", f}, {"width", spec.width}, {"height", spec.height},
                                        {"channels", spec.nchannels}, {"dtype", spec.format.c_str()}};
            // Names and, where they differ, each channel's type (a layered EXR).
            std::vector<std::string> names, types;
            std::string described;
            for (int c = 0; c < spec.nchannels; ++c) {
                names.push_back(spec.channel_name(c));
                types.push_back(spec.channelformat(c).c_str());
                described += (c ? ", " : "") + names.back() + (spec.channelformats.empty() ? "" : " " + types.back());
            }
            j["channel_names"] = names;
            j["channel_types"] = types;
            // MIP levels: OpenEXR's of subimage 0, or TIFF's subimages as maketx writes them.
            int levels = 1;
            if (spec.tile_width > 0) {
                while (in->seek_subimage(0, levels)) ++levels;
                if (levels == 1)
                    while (in->seek_subimage(levels, 0)) ++levels;
                in->seek_subimage(0, 0);
            }
            j["tile"] = {spec.tile_width, spec.tile_height};
            j["mip_levels"] = levels;
            std::string layout = spec.tile_width > 0 ? ", tiles " + std::to_string(spec.tile_width) + "x" +
                                                           std::to_string(spec.tile_height) +
                                                           (levels > 1 ? ", " + std::to_string(levels) + " MIP levels" : "")
                                                     : "";
            nlohmann::ordered_json prov = nlohmann::ordered_json::object();
            for (const auto& p : spec.extra_attribs) {
                std::string name = p.name().string();
                if (name.rfind("texbake:", 0) != 0) continue;
                // overrides are stored as JSON text: give them as JSON, not a string of it.
                if (name == "texbake:overrides") {
                    auto parsed = nlohmann::ordered_json::parse(p.get_string(), nullptr, false);
                    prov["overrides"] = parsed.is_discarded() ? nlohmann::ordered_json(p.get_string()) : parsed;
                } else {
                    prov[name.substr(8)] = p.get_string();
                }
            }
            j["texbake"] = prov;
            all.push_back(j);
            if (!*json) {
                std::cout << f << ": " << spec.width << "x" << spec.height << ", " << spec.nchannels << " channel"
                          << (spec.nchannels == 1 ? "" : "s") << " (" << described << "), " << spec.format.c_str()
                          << layout << "\n";
                if (prov.empty()) std::cout << "  (no texbake provenance)\n";
                for (auto it = prov.begin(); it != prov.end(); ++it)
                    std::cout << "  " << it.key() << ": "
                              << (it.value().is_string() ? it.value().get<std::string>() : it.value().dump()) << "\n";
            }
        }
        if (*json) std::cout << all.dump(2) << "\n";  // always an array, one object per file
        status = 0;
    });
}

}  // namespace texbake::cli
