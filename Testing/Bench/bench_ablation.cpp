// Benchmark 3 of the paper (sec. 5.4): adaptive-hull and SIMD ablation on a sphere of ~2000
// elements of each Newton-solved type filling the 1600 x 1000 view, Catmull-Rom LUT-lerp texture,
// one thread. Configurations: padded bounding box (15 % of the nodal span, no early rejection) or
// adaptive hull, scalar or SIMD kernels. The error column is the largest difference from the
// adaptive-hull scalar image (grey levels): every configuration must render the same image.
#include "bench_common.hpp"

#include <cstdio>

namespace dicraster::bench {

int benchmarkAblation(const Options& o) {
    const int W = kSensorWidth, H = kSensorHeight;
    const double f = kFocalPx;
    const double radius = 1.0;
    // Distance at which the sphere's silhouette spans the sensor's height with a small margin.
    const double half_angle = std::atan((H / 2.0 - 10.0) / f);
    const double distance = radius / std::sin(half_angle);
    const Camera cam = paperCamera(Camera::lookAt(Vec3(0.3, -0.2, -distance), Vec3::Zero(), Vec3(0, -1, 0)));
    const auto tex = speckle(1024, 3);
    std::printf("\nBenchmark 3: hull/SIMD ablation, ~2000-element sphere filling %dx%d, Catmull-Rom LUT-lerp, SS=1, "
                "%d thread(s), %d runs [%s]\n", W, H, o.threads, o.runs, machineTag(true).c_str());
    std::printf("%-6s %6s %-13s %-7s %16s %16s %16s %14s %10s\n", "elem", "elems", "bounds", "kernel", "end-to-end [ms]",
                "geometry [ms]", "raster [ms]", "raster MPx/s", "max diff");
    for (ElementType type : kAllElements) {
        if (type == ElementType::Tri3 || !o.wants(type)) continue;  // tri3 has no Newton path
        const bool tri = type == ElementType::Tri6;
        const Scene scene{{cubeSphere(type, tri ? 13 : 18, radius, tex, KernelEvaluation::LookupLerp)}};
        Image reference;
        for (bool hull : {true, false})
            for (bool simd : {false, true}) {
                RenderOptions opt = benchOptions(o);
                opt.simd = simd;
                opt.adaptive_hull = hull;
                const Renderer renderer(cam, opt);
                std::vector<double> total, geometry, raster;
                RenderResult last;
                for (int r = 0; r < o.runs; ++r) {
                    const auto t0 = std::chrono::steady_clock::now();
                    renderer.recycle(std::move(last.image));  // its memory serves the next frame
                    last = renderer.render(scene);
                    total.push_back(seconds(t0));
                    geometry.push_back(last.report.geometry_seconds);
                    raster.push_back(last.report.raster_seconds);
                }
                if (reference.values.empty()) reference = last.image;
                double diff = 0.0;
                for (std::size_t p = 0; p < reference.values.size(); ++p)
                    diff = std::max(diff, std::fabs(reference.values[p] - last.image.values[p]));
                const Stats t = medianMad(total), g = medianMad(geometry), r = medianMad(raster);
                const std::string elem(elementName(type));
                const std::string config = std::string(hull ? "adaptive hull" : "padded BB") + ", " + (simd ? "SIMD" : "scalar");
                Row row{.benchmark = "3", .element = elem, .shader = "Catmull-Rom LUT-lerp", .config = config,
                        .timed = "raster", .median = r.median, .mad = r.mad, .mpx = W * H / r.median / 1e6,
                        .mpx_mad = W * H * r.mad / (r.median * r.median) / 1e6,
                        .error_name = "max |I - adaptive-hull scalar|", .error = diff};
                row.extra = {{"end_to_end_median_s", t.median}, {"end_to_end_mad_s", t.mad},
                             {"geometry_median_s", g.median}, {"geometry_mad_s", g.mad},
                             {"elements", static_cast<double>(scene.meshes[0].elementCount())}, {"threads", o.threads}};
                record(std::move(row));
                // riley's production path is adaptive hull + SIMD: compare against ours there.
                if (o.compare_riley && hull && simd)
                    exportForRiley(o, "B3_" + elem + "_crlutlerp", "3", scene.meshes[0], cam, last.image, t, r);
                std::printf("%-6s %6lld %-13s %-7s %8.2f +- %5.2f %8.2f +- %5.2f %8.2f +- %5.2f %7.2f +- %4.2f %10.2e\n",
                            std::string(elementName(type)).c_str(),
                            static_cast<long long>(scene.meshes[0].elementCount()), hull ? "adaptive hull" : "padded BB",
                            simd ? "SIMD" : "scalar", t.median * 1e3, t.mad * 1e3, g.median * 1e3, g.mad * 1e3,
                            r.median * 1e3, r.mad * 1e3, W * H / r.median / 1e6,
                            W * H * r.mad / (r.median * r.median) / 1e6, diff);
            }
    }
    return 0;
}

}  // namespace dicraster::bench
