// texbake info: an image's size, type and the provenance texbake wrote.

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
            io::ImageReader in(f, f, "cannot read image");
            const io::ImageHeader& h = in.header();
            nlohmann::ordered_json j = {{"file", f}, {"width", h.width}, {"height", h.height},
                                        {"channels", h.channels}, {"dtype", h.typeName}};
            // Names and, where they differ, each channel's type (a layered EXR).
            std::string described;
            for (int c = 0; c < h.channels; ++c)
                described += (c ? ", " : "") + h.channelNames[size_t(c)] +
                             (h.channelTypes.empty() ? "" : " " + h.channelTypeNames[size_t(c)]);
            j["channel_names"] = h.channelNames;
            j["channel_types"] = h.channelTypeNames;
            const int levels = in.mipLevels();
            j["tile"] = {h.tileWidth, h.tileHeight};
            j["mip_levels"] = levels;
            std::string layout = h.tileWidth > 0 ? ", tiles " + std::to_string(h.tileWidth) + "x" +
                                                       std::to_string(h.tileHeight) +
                                                       (levels > 1 ? ", " + std::to_string(levels) + " MIP levels" : "")
                                                 : "";
            nlohmann::ordered_json prov = nlohmann::ordered_json::object();
            for (const auto& [name, value] : h.attributes) {
                if (name.rfind("texbake:", 0) != 0) continue;
                // overrides are stored as JSON text: give them as JSON, not a string of it.
                if (name == "texbake:overrides") {
                    auto parsed = nlohmann::ordered_json::parse(value, nullptr, false);
                    prov["overrides"] = parsed.is_discarded() ? nlohmann::ordered_json(value) : parsed;
                } else {
                    prov[name.substr(8)] = value;
                }
            }
            j["texbake"] = prov;
            all.push_back(j);
            if (!*json) {
                std::cout << f << ": " << h.width << "x" << h.height << ", " << h.channels << " channel"
                          << (h.channels == 1 ? "" : "s") << " (" << described << "), " << h.typeName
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
