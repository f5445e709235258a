// Benchmark 2 of the paper (sec. 5.3): geometry-preparation throughput on a plate of ~1e5 elements
// filling the 1600 x 1000 sensor (elements of about a pixel), one thread. Geometry time covers
// deformation, transformation, culling, hulls, gathering and tile binning. The error column is
// the fraction of pixels the plate leaves uncovered (0 expected: the plate overfills the sensor).
#include "bench_common.hpp"

#include <cstdio>

namespace dicraster::bench {

int benchmarkGeometry(const Options& o) {
    const int W = kSensorWidth, H = kSensorHeight;
    const double f = kFocalPx;
    const Camera cam = paperCamera();
    const Renderer renderer(cam, benchOptions(o));
    // Slightly larger than the sensor's footprint at z = 1 (x right, y down: clockwise in (x, y)
    // seen from the camera, so the normals face it).
    const double hx = (W / 2.0 + 2.0) / f, hy = (H / 2.0 + 2.0) / f;
    auto place = [&](double s, double t) { return Vec3(-hx + 2 * hx * s, hy - 2 * hy * t, 1.0); };
    std::printf("\nBenchmark 2: geometry preparation, ~1e5 elements filling %dx%d, SS=1, %d thread(s), %d runs [%s]\n", W,
                H, o.threads, o.runs, machineTag(o.simd).c_str());
    std::printf("%-6s %8s %8s %16s %16s %14s %14s %10s\n", "elem", "nodes", "elements", "end-to-end [ms]",
                "geometry [ms]", "MNodes/s", "MElem/s", "uncovered");
    for (ElementType type : kAllElements) {
        if (!o.wants(type)) continue;
        const bool tri = type == ElementType::Tri3 || type == ElementType::Tri6;
        const int n = 320;  // 320 x 320 cells: 102400 quads or 204800 triangles, as in the paper
        Mesh mesh = structuredPatch(type, n, n, place);
        NodalShader s;
        s.values.assign(mesh.nodeCount(), 1.0);
        mesh.shader = s;
        const Scene scene{{mesh}};
        std::vector<double> total, geometry;
        RenderResult last;
        for (int r = 0; r < o.runs; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            renderer.recycle(std::move(last.image));  // its memory serves the next frame
            last = renderer.render(scene);
            total.push_back(seconds(t0));
            geometry.push_back(last.report.geometry_seconds);
        }
        long uncovered = 0;
        for (double v : last.image.values) uncovered += std::fabs(v - 1.0) > 1e-9;
        const Stats t = medianMad(total), g = medianMad(geometry);
        const double nodes = static_cast<double>(mesh.nodeCount()), elems = static_cast<double>(mesh.elementCount());
        Row row{.benchmark = "2", .element = std::string(elementName(type)), .shader = "nodal (constant)",
                .config = o.simd ? "SIMD" : "scalar", .timed = "geometry", .median = g.median, .mad = g.mad,
                .mpx = W * H / t.median / 1e6, .mpx_mad = W * H * t.mad / (t.median * t.median) / 1e6,
                .error_name = "uncovered fraction", .error = static_cast<double>(uncovered) / (W * H)};
        row.extra = {{"end_to_end_median_s", t.median}, {"end_to_end_mad_s", t.mad}, {"nodes", nodes},
                     {"elements", elems}, {"mnodes_per_s", nodes / g.median / 1e6},
                     {"melem_per_s", elems / g.median / 1e6}, {"threads", o.threads}};
        record(std::move(row));
        std::printf("%-6s %8.0f %8.0f %8.2f +- %5.2f %8.2f +- %5.2f %7.2f +- %4.2f %7.2f +- %4.2f %10.2e\n",
                    std::string(elementName(type)).c_str(), nodes, elems, t.median * 1e3, t.mad * 1e3,
                    g.median * 1e3, g.mad * 1e3, nodes / g.median / 1e6, nodes * g.mad / (g.median * g.median) / 1e6,
                    elems / g.median / 1e6, elems * g.mad / (g.median * g.median) / 1e6,
                    static_cast<double>(uncovered) / (W * H));
        (void)tri;
    }
    return 0;
}

}  // namespace dicraster::bench
