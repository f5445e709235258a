// --benchmark static ("no per-frame geometry when the mesh is static"): a finely meshed
// static fixture (320 x 320 quad8 cells, 102 400 elements, behind) and an animated quad8 specimen
// (40 x 24 cells, in front, stretching over the frames) on the paper's 1600 x 1000 sensor, SS = 1.
// The sequence goes through renderFrames, which prepares the fixture once per camera and shares it
// with every frame, and through one Renderer::render per frame, which prepares every mesh every
// frame (what renderFrames did before); the two alternate within each run so that both see the
// same load. Geometry time is RenderReport::geometry_seconds summed over the frames; the fixture's
// one preparation is the rest of renderFrames' wall time (one thread: the stages run in turn).
// A third row renders as the VTK filter does (Renderer::render per frame with a GeometryCache, the
// scene rebuilt every frame); its geometry time includes the cache's exact comparison of the
// fixture, and its first two frames prepare the fixture (the cache keeps a mesh seen twice).
// Error: images of the second and third row that differ in any bit from the first's.
#include "bench_common.hpp"

#include <cstdio>
#include <cstring>

namespace dicraster::bench {
namespace {

struct Sequence {
    double wall = 0, geometry = 0, raster = 0;
    std::vector<Image> images;
    void add(RenderResult&& r) {
        geometry += r.report.geometry_seconds, raster += r.report.raster_seconds;
        images.push_back(std::move(r.image));
    }
};

}  // namespace

int benchmarkStatic(const Options& o) {
    const Camera cam = paperCamera();
    const int frames = std::min(o.frames, 8);
    const double hx = (kSensorWidth / 2.0 + 2.0) / kFocalPx * 1.2, hy = (kSensorHeight / 2.0 + 2.0) / kFocalPx * 1.2;
    std::vector<double> uv;
    // Clockwise in (x, y) seen from the camera (x right, y down), so the normals face it.
    Mesh fixture = structuredPatch(ElementType::Quad8, 320, 320,
                                   [&](double s, double t) { return Vec3(-hx + 2 * hx * s, hy - 2 * hy * t, 1.2); }, &uv);
    TextureShader tex;
    tex.texture = speckle(1024, 3);
    tex.kernel = TextureKernel::CatmullRom;
    tex.uv = uv;
    fixture.shader = tex;
    uv.clear();
    Mesh specimen = structuredPatch(ElementType::Quad8, 40, 24, [&](double s, double t) {
        return Vec3(0.5 * hx * (2 * s - 1), 0.4 * hy * (1 - 2 * t), 1.0);
    }, &uv);
    TextureShader stex = tex;
    stex.uv = uv;
    specimen.shader = stex;
    specimen.displacements.resize(frames);
    for (int f = 0; f < frames; ++f) {
        auto& d = specimen.displacements[f];
        d.assign(specimen.points.size(), 0.0);
        const double strain = 0.005 * f / std::max(1, frames - 1);
        for (std::size_t i = 0; i < d.size(); i += 3) d[i + 1] = strain * specimen.points[i + 1];
    }
    const Scene scene{{fixture, specimen}};
    const RenderOptions opt = benchOptions(o);
    std::printf("\nBenchmark static: a static %lld-element quad8 fixture and a %lld-element animated specimen, "
                "%dx%d, SS=1, %d frame(s), %d thread(s), %d runs [%s]\n",
                static_cast<long long>(fixture.elementCount()), static_cast<long long>(specimen.elementCount()),
                kSensorWidth, kSensorHeight, frames, o.threads, o.runs, machineTag(o.simd).c_str());

    auto shared = [&] {
        Sequence s;
        const auto t0 = std::chrono::steady_clock::now();
        renderFrames(scene, {cam}, opt, [&](int, int, RenderResult&& r) { s.add(std::move(r)); });
        s.wall = seconds(t0);
        return s;
    };
    auto fresh = [&] {
        Sequence s;
        const Renderer renderer(cam, opt);
        const auto t0 = std::chrono::steady_clock::now();
        for (int f = 0; f < frames; ++f) s.add(renderer.render(scene, f));
        s.wall = seconds(t0);
        return s;
    };
    // As the VTK filter renders: one frame per call, the scene built anew each time (a copy of
    // the fixture standing in for the conversion from VTK), through a GeometryCache.
    auto cached = [&] {
        Sequence s;
        const Renderer renderer(cam, opt);
        GeometryCache cache;
        const auto t0 = std::chrono::steady_clock::now();
        for (int f = 0; f < frames; ++f) {
            Mesh deformed = specimen;
            deformed.displacements = {specimen.displacements[f]};
            const Scene step{{fixture, std::move(deformed)}};
            s.add(renderer.render(step, 0, {}, cache));
        }
        s.wall = seconds(t0);
        return s;
    };
    std::vector<double> wall[3], geometry[3], once;
    long differing = 0;
    for (int r = 0; r < o.runs; ++r) {
        const Sequence a = fresh(), b = shared(), c = cached();
        for (int f = 0; f < frames; ++f)
            for (const Sequence* x : {&b, &c})
                differing += std::memcmp(a.images[f].values.data(), x->images[f].values.data(),
                                         a.images[f].values.size() * sizeof(double)) != 0;
        wall[0].push_back(a.wall), wall[1].push_back(b.wall), wall[2].push_back(c.wall);
        for (int k = 0; k < 3; ++k) geometry[k].push_back((k == 0 ? a : k == 1 ? b : c).geometry / frames);
        once.push_back(b.wall - b.geometry - b.raster);
    }
    std::printf("%-44s %18s %22s %22s %10s\n", "geometry", "sequence [s]", "geometry/frame [ms]", "static once [ms]",
                "differing");
    const char* names[3] = {"every mesh every frame (render)", "static once per camera (renderFrames)",
                            "render + GeometryCache, scene rebuilt"};
    for (int k = 0; k < 3; ++k) {
        const Stats w = medianMad(wall[k]), g = medianMad(geometry[k]);
        const Stats s = k == 1 ? medianMad(once) : Stats{};
        Row row{.benchmark = "static", .element = "quad8", .shader = "Catmull-Rom direct", .config = names[k],
                .timed = "geometry per frame", .median = g.median, .mad = g.mad,
                .error_name = "images differing from every-frame preparation", .error = static_cast<double>(differing)};
        row.extra = {{"sequence_median_s", w.median}, {"sequence_mad_s", w.mad}, {"frames", frames},
                     {"threads", o.threads}, {"static_once_median_s", s.median}};
        record(std::move(row));
        std::printf("%-44s %9.3f +- %5.3f %13.1f +- %5.1f %13.1f +- %5.1f %10ld\n", names[k], w.median, w.mad,
                    g.median * 1e3, g.mad * 1e3, s.median * 1e3, s.mad * 1e3, k == 0 ? 0L : differing);
    }
    return differing == 0 ? 0 : 1;
}

}  // namespace dicraster::bench
