// The camera path alone: ray generation, the hit, the offset rays and the
// least squares (Scene::generate) for a 1024² perspective view of the
// plane, the sphere and the cylinder, per instruction set, in one run;
// then the same views as whole bakes of a `constant` node (render's path:
// sample positions, geometry, the program, the encode to float), which is
// the camera's cost as users meet it. "per-sample" is the formulation the
// loops replaced (tests/reference/camera_scalar.h: one sample at a time
// through Surface::intersect, Surface::at and leastSquaresUV), timed in the
// same run: the before of the change, side by side.
//
//   ./build/bench/texbake_bench_camera [--runs R]

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/isa.h"
#include "core/sample_batch.h"
#include "geometry/camera.h"
#include "reference/camera_scalar.h"
#include "harness.h"
#include "texbake/version.h"

namespace {

struct View {
    const char* name;
    texbake::Shape shape;
    texbake::Camera camera;
};

}  // namespace

int main(int argc, char** argv) {
    int runs = 5;
    texbake::bench::parseCommandLine(argc, argv, "[--runs R]", {texbake::bench::positiveOption("--runs", runs)});
    const int size = 1024;
    const View views[] = {
        {"plane", texbake::Shape::Plane, {{0, 0, 1}, {0, 8, 0.3}, {0, 0, 1}, 50}},
        {"sphere", texbake::Shape::Sphere, {{0, -3, 0.3}, {0, 0, 0}, {0, 0, 1}, 45}},
        {"cylinder", texbake::Shape::Cylinder, {{0, -3, 0.3}, {0, 0, 0}, {0, 0, 1}, 45}},
    };
    std::printf("camera path at %dx%d, one thread, median of %d runs (ns per sample)\n\n", size, size, runs);
    std::printf("%-10s %10s", "surface", "per-sample");
    for (const char* isa : texbake::isa::kBuildNames)  // the camera family's builds; "-" where it has none
        std::printf(" %9s", isa);
    std::printf("   %s\n", "whole bake of a constant (render's path)");
    for (const View& v : views) {
        texbake::Scene scene;
        scene.width = scene.height = size;
        scene.surface.shape = v.shape;
        scene.camera = v.camera;
        const texbake::CameraFrame frame(v.camera, size, size);
        std::vector<double> rx(256), ry(256);
        std::vector<uint32_t> pix(256);
        texbake::SampleBatch batch;
        batch.resize(256);
        std::printf("%-10s", v.name);
        auto sweep = [&](const std::function<void()>& batchFn) {
            return texbake::bench::timeIt(runs, [&] {
                for (int y = 0; y < size; ++y)
                    for (int x0 = 0; x0 < size; x0 += 256) {
                        for (int i = 0; i < 256; ++i)
                            rx[i] = x0 + i + 0.5, ry[i] = y + 0.5, pix[i] = uint32_t(y * size + x0 + i);
                        batchFn();
                    }
                texbake::bench::benchSink = batch.dudx[17];
            });
        };
        const double before = sweep(
            [&] { reference::generateScalar(scene, rx.data(), ry.data(), pix.data(), 256, 1.0, batch); });
        std::printf(" %10.2f", before * 1e9 / (double(size) * size));
        for (const char* isa : texbake::isa::kBuildNames) {
            const texbake::CameraKernels* k = texbake::cameraKernelsFor(isa);
            if (!k) {
                std::printf(" %9s", "-");
                continue;
            }
            const double s = sweep(
                [&] { k->run(frame, scene.surface, rx.data(), ry.data(), pix.data(), 256, 1.0, batch, nullptr); });
            std::printf(" %9.2f", s * 1e9 / (double(size) * size));
        }
        const std::string shape = v.shape == texbake::Shape::Plane ? "plane" : v.shape == texbake::Shape::Sphere ? "sphere" : "cylinder";
        char text[1024];
        std::snprintf(text, sizeof text,
                      R"({"version": 1, "resolution": [%d, %d], "surface": {"shape": "%s"},
                          "camera": {"type": "perspective", "eye": [%g, %g, %g], "look_at": [%g, %g, %g], "up": [0, 0, 1], "fov": %g},
                          "nodes": {"c": {"type": "constant", "value": 0.3}},
                          "outputs": [{"node": "c", "file": "c.exr", "dtype": "float"}]})",
                      size, size, shape.c_str(), v.camera.eye.x, v.camera.eye.y, v.camera.eye.z, v.camera.lookAt.x,
                      v.camera.lookAt.y, v.camera.lookAt.z, v.camera.fovDegrees);
        auto cg = texbake::compile(texbake::Graph::parse(text, "camera.json", "."));
        std::vector<double> t;
        for (int r = 0; r < runs; ++r) t.push_back(texbake::bench::bakeSeconds(*cg, 1));
        std::printf("   %6.2f (%s)\n", texbake::bench::median(t) * 1e9 / (double(size) * size), texbake::isaName());
    }
}
