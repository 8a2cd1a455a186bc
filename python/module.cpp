// texbake's Python module, _texbake: the library's bake, render, probe,
// nodes and diff for the package in python/texbake/__init__.py, which is the
// interface users see (docs/python.md). Every call releases the GIL while it
// works and runs the work on a thread of its own, so that the calling thread
// can look for Ctrl-C (PyErr_CheckSignals) every 50 ms and stop the bake at
// its next tile.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

#include "cli/cli.h"
#include "core/limits.h"
#include "texbake/error.h"
#include "texbake/graph.h"
#include "texbake/pbrt.h"
#include "texbake/version.h"

namespace py = pybind11;

namespace {

/// The Python class texbake.Error (set by the package when it is imported).
py::object& errorClass() {
    static py::object* cls = new py::object();  // never destroyed: Python may outlive static destructors
    return *cls;
}

/// Thrown from a tile callback to stop a bake that Ctrl-C interrupted.
struct Interrupted : std::exception {
    const char* what() const noexcept override { return "interrupted"; }
};

/// Where the graph came from: a file, or text (a dict dumped by the package).
struct GraphSource {
    std::string text;   ///< empty: read `path`
    std::string path;
    std::string name;   ///< for messages, when text
    std::string dir;    ///< resolves relative file names, when text
    std::vector<std::string> sets;
    std::map<std::string, std::shared_ptr<const texbake::ArrayImage>> arrays;
};

/// The package's limits (texbake.limits(), set_limit): the module's own
/// value, copied into each call while the GIL is held.
texbake::Limits& packageLimits() {
    static texbake::Limits l;
    return l;
}

texbake::Graph loadGraph(const GraphSource& s) {
    texbake::Graph g = s.text.empty() ? texbake::cli::loadWithOverrides(s.path, {}, packageLimits())
                                      : texbake::Graph::parse(s.text, s.name, s.dir);
    for (const auto& [name, a] : s.arrays) g.attachArray(name, a);
    for (const std::string& set : s.sets) g.set(set);
    return g;
}

/// Runs `work` on a thread of its own with the GIL released; checks for
/// signals every 50 ms and, on one, stops the work at its next tile and
/// raises what the signal's handler raised (KeyboardInterrupt).
template <typename F>
auto runInterruptible(std::atomic<bool>& cancel, F work) -> decltype(work()) {
    using R = decltype(work());
    R result{};
    std::exception_ptr error;
    bool interrupted = false;
    {
        py::gil_scoped_release nogil;
        std::mutex m;
        std::condition_variable cv;
        bool done = false;
        std::thread th([&] {
            try {
                result = work();
            } catch (...) {
                error = std::current_exception();
            }
            std::lock_guard<std::mutex> lock(m);
            done = true;
            cv.notify_one();
        });
        for (;;) {
            std::unique_lock<std::mutex> lock(m);
            if (cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) break;
            lock.unlock();
            if (!interrupted) {
                py::gil_scoped_acquire gil;
                if (PyErr_CheckSignals() != 0) {  // the handler raised: keep its exception for after the join
                    interrupted = true;
                    cancel = true;
                }
            }
        }
        th.join();
    }
    if (interrupted) throw py::error_already_set();
    if (error) std::rethrow_exception(error);
    return result;
}

/// A numpy array as an in-memory image: 2D (grey) or 3D (H, W, C); uint8
/// and uint16 normalised as an image file's integers are, floats as they are.
std::shared_ptr<const texbake::ArrayImage> arrayImage(const std::string& name, const py::array& a) {
    if (a.ndim() != 2 && a.ndim() != 3)
        throw py::value_error("array \"" + name + "\": expected a 2D (H, W) or 3D (H, W, C) array, got " +
                              std::to_string(a.ndim()) + " dimensions");
    auto img = std::make_shared<texbake::ArrayImage>();
    img->height = int(a.shape(0));
    img->width = int(a.shape(1));
    img->channels = a.ndim() == 3 ? int(a.shape(2)) : 1;
    if (a.shape(0) <= 0 || a.shape(1) <= 0 || img->channels <= 0 || a.shape(0) > (1 << 30) || a.shape(1) > (1 << 30))
        throw py::value_error("array \"" + name + "\": an image needs at least one row, column and channel");
    const size_t n = size_t(img->width) * img->height * img->channels;
    const py::dtype dt = a.dtype();
    img->texels.resize(n);
    auto copy = [&](auto tag, float scale) {
        using T = decltype(tag);
        auto c = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
        const T* p = c.data();
        for (size_t i = 0; i < n; ++i) img->texels[i] = scale == 1 ? float(p[i]) : float(p[i]) * scale;
    };
    if (dt.is(py::dtype::of<uint8_t>())) {
        copy(uint8_t{}, 1.0f / 255.0f);  // as an 8-bit file reads (io/png.cpp)
        img->eightBit = true;
    } else if (dt.is(py::dtype::of<uint16_t>())) {
        copy(uint16_t{}, 1.0f / 65535.0f);
    } else if (dt.kind() == 'f') {
        copy(float{}, 1.0f);  // float16 and float64 converted by numpy
    } else {
        throw py::type_error("array \"" + name + "\": expected uint8, uint16 or float values, got " +
                             std::string(py::str(dt)));
    }
    return img;
}

GraphSource source(const std::string& text, const std::string& path, const std::string& name, const std::string& dir,
                   const std::vector<std::string>& sets, const py::dict& arrays) {
    GraphSource s{text, path, name, dir, sets, {}};
    for (auto item : arrays) {
        const std::string key = py::str(item.first);
        s.arrays[key] = arrayImage(key, py::reinterpret_borrow<py::array>(item.second));
    }
    return s;
}

/// render's options from the package's dict; the bake stops at the next
/// tile once `cancel` is set.
texbake::cli::RenderRequest request(const py::dict& o, std::atomic<bool>& cancel) {
    texbake::cli::RenderRequest r;
    r.limits = packageLimits();
    r.onTile = [&cancel](size_t, size_t) {
        if (cancel) throw Interrupted();
    };
    auto str = [&](const char* k, std::string& out) {
        if (o.contains(k) && !o[k].is_none()) out = py::str(o[k]);
    };
    str("outdir", r.outdir);
    str("node", r.node);
    str("output", r.output);
    str("res", r.res);
    str("region", r.region);
    if (o.contains("threads")) r.threads = o["threads"].cast<int>();
    if (o.contains("spp")) r.spp = o["spp"].cast<int>();
    if (o.contains("reference")) r.reference = o["reference"].cast<bool>();
    return r;
}

}  // namespace

PYBIND11_MODULE(_texbake, m) {
    m.doc() = "texbake's library for Python (use the package texbake, not this module)";
    m.def("_set_error_class", [](py::object cls) { errorClass() = std::move(cls); });
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const texbake::Error& e) {
            if (!errorClass()) throw;  // not expected: the package sets it on import
            py::object exc = errorClass()(e.what(), e.where(), e.message());
            PyErr_SetObject(errorClass().ptr(), exc.ptr());
        }
    });

    m.def("version", [] { return std::string(texbake::version()); });
    m.def("isa", [] { return std::string(texbake::isaName()); });

    m.def("bake", [](const std::string& text, const std::string& path, const std::string& name, const std::string& dir,
                     const std::vector<std::string>& sets, const py::dict& arrays, const py::dict& options) {
        const GraphSource s = source(text, path, name, dir, sets, arrays);
        std::atomic<bool> cancel{false};
        const texbake::cli::RenderRequest r = request(options, cancel);
        auto outputs = runInterruptible(cancel, [&] { return texbake::cli::bakeFloat(loadGraph(s), r); });
        py::list result;
        for (auto& o : outputs) {
            texbake::BakedImage& img = o.image;
            // The pixels stay where the bake put them: the array's base owns them.
            auto* bytes = new std::vector<uint8_t>(std::move(img.bytes));
            py::capsule owner(bytes, [](void* p) { delete static_cast<std::vector<uint8_t>*>(p); });
            const py::ssize_t h = img.height, w = img.width, c = img.channels;
            py::array_t<float> array({h, w, c}, {w * c * 4, c * 4, py::ssize_t(4)},
                                     reinterpret_cast<const float*>(bytes->data()), owner);
            result.append(py::make_tuple(o.file, array, img.channelNames));
        }
        return result;
    });

    m.def("render", [](const std::string& text, const std::string& path, const std::string& name,
                       const std::string& dir, const std::vector<std::string>& sets, const py::dict& arrays,
                       const py::dict& options) {
        const GraphSource s = source(text, path, name, dir, sets, arrays);
        std::atomic<bool> cancel{false};
        const texbake::cli::RenderRequest r = request(options, cancel);
        auto paths = runInterruptible(cancel, [&] { return texbake::cli::renderFiles(loadGraph(s), r); });
        std::vector<std::string> out;
        for (auto& p : paths) out.push_back(p.string());
        return out;
    });

    m.def("probe", [](const std::string& text, const std::string& path, const std::string& name,
                      const std::string& dir, const std::vector<std::string>& sets, const py::dict& arrays,
                      const std::string& node, const std::string& pixel, const std::string& uv, const std::string& res) {
        const GraphSource s = source(text, path, name, dir, sets, arrays);
        const texbake::Limits limits = packageLimits();
        std::atomic<bool> cancel{false};
        return runInterruptible(cancel, [&] {
            return texbake::cli::probeJson(loadGraph(s), node, pixel, uv, res, limits).dump();
        });
    });

    m.def("import_pbrt", [](const std::string& scene, const std::vector<std::string>& materials, bool all, int width,
                            int height, int version) {
        texbake::PbrtImportOptions o;
        o.materials = materials;
        o.all = all;
        o.width = width;
        o.height = height;
        o.version = version;
        o.graphDir = ".";  // image names relative to the current folder, where bake() reads a dict's from
        o.maxFileBytes = packageLimits().graphBytes;
        std::atomic<bool> cancel{false};
        return runInterruptible(cancel, [&] { return texbake::importPbrt(scene, o).graph.dump(); });
    });

    m.def("nodes", [] { return texbake::cli::nodesJson().dump(); });

    m.def("diff", [](const std::string& a, const std::string& b, double fail, double failPercent, double hardFail,
                     double warn, double warnPercent, double hardWarn, long long allowFailures) {
        texbake::CompareThresholds t;
        t.fail = fail;
        t.failPercent = failPercent;
        t.hardFail = hardFail;
        t.warn = warn;
        t.warnPercent = warnPercent;
        t.hardWarn = hardWarn;
        t.allowFailures = allowFailures;
        std::atomic<bool> cancel{false};
        return runInterruptible(cancel, [&] { return texbake::cli::diffJson(a, b, t).dump(); });
    });

    m.def("set_limit", [](const std::string& assignment) { texbake::setLimit(packageLimits(), assignment); });
    m.def("limits", [] {
        const texbake::Limits& l = packageLimits();
        py::dict d;
        d["image-texels"] = l.imageTexels;
        d["samples-per-pixel"] = l.samplesPerPixel;
        d["nodes"] = l.nodes;
        d["depth"] = l.depth;
        d["graph-bytes"] = l.graphBytes;
        return d;
    });
}
