// Benchmark 1 of the paper (sec. 5.2): raster-loop throughput of full-sensor single elements (two
// triangles for tri3/tri6) on a 1600 x 1000 sensor, 5.3 um pixels, 50 mm lens, SS = 1, for the
// nodal, Catmull-Rom direct and Catmull-Rom LUT-lerp shaders with uv in 0.4-0.6. The error column
// is against the analytic image: nodal, the linear field at each pixel's ray-plane intersection;
// textures, coverage (1 = a pixel left uncovered).
#include "bench_common.hpp"

#include <cstdio>

namespace dicraster::bench {
namespace {

const char* shaderName(int s) {
    return s == 0 ? "nodal interp." : s == 1 ? "Catmull-Rom direct" : "Catmull-Rom LUT-lerp";
}
const char* shaderKey(int s) { return s == 0 ? "nodal" : s == 1 ? "crdirect" : "crlutlerp"; }

// Full-sensor element(s) in the plane z = D facing the camera. Corners sit just beyond the sensor.
// Midside nodes at `midside` of each edge (0.5: the midpoint). Off the midpoint the element is the
// same straight, flat shape but no longer its linear element, so the quadratic Newton path runs;
// quadratic shape functions still reproduce the linear nodal field and uv exactly.
Mesh fullSensorMesh(ElementType type, const Camera& cam, double D, const std::shared_ptr<Texture>& tex, int shader,
                    double midside = 0.5) {
    const auto& K = cam.intrinsics();
    auto world = [&](double u, double v) {
        return Vec3((u - K.cx) / K.fx * D, (v - K.cy) / K.fy * D, D);
    };
    const double u0 = -1.0, u1 = cam.width(), v0 = -1.0, v1 = cam.height();
    // Corners ordered so that the element faces the camera (clockwise in the image).
    const Vec3 c[4] = {world(u0, v1), world(u1, v1), world(u1, v0), world(u0, v0)};
    auto mid = [&](const Vec3& a, const Vec3& b) { return Vec3((1 - midside) * a + midside * b); };
    Mesh m;
    m.type = type;
    std::vector<Vec3> pts;
    switch (type) {
        case ElementType::Tri3:
            pts = {c[0], c[1], c[2], c[3]};
            m.connectivity = {0, 1, 2, 0, 2, 3};
            break;
        case ElementType::Tri6:
            pts = {c[0], c[1], c[2], c[3], mid(c[0], c[1]), mid(c[1], c[2]), mid(c[0], c[2]), mid(c[2], c[3]), mid(c[3], c[0])};
            m.connectivity = {0, 1, 2, 4, 5, 6, 0, 2, 3, 6, 7, 8};
            break;
        case ElementType::Quad4:
            pts = {c[0], c[1], c[2], c[3]};
            m.connectivity = {0, 1, 2, 3};
            break;
        case ElementType::Quad8:
        case ElementType::Quad9:
            pts = {c[0], c[1], c[2], c[3], mid(c[0], c[1]), mid(c[1], c[2]), mid(c[2], c[3]), mid(c[3], c[0])};
            m.connectivity = {0, 1, 2, 3, 4, 5, 6, 7};
            if (type == ElementType::Quad9) {
                pts.push_back(Vec3(0.5 * (c[0] + c[2])));
                m.connectivity.push_back(8);
            }
            break;
    }
    for (const auto& p : pts) m.points.insert(m.points.end(), {p.x(), p.y(), p.z()});
    const double x0 = c[0].x(), x1 = c[1].x(), y0 = c[2].y(), y1 = c[0].y();
    if (shader == 0) {
        NodalShader s;
        for (const auto& p : pts) s.values.push_back(100.0 + 3.0 * p.x() + 2.0 * p.y());
        m.shader = s;
    } else {
        TextureShader s;
        s.texture = tex;
        s.kernel = TextureKernel::CatmullRom;
        s.evaluation = shader == 1 ? KernelEvaluation::Direct : KernelEvaluation::LookupLerp;
        for (const auto& p : pts)
            s.uv.insert(s.uv.end(), {0.4 + 0.2 * (p.x() - x0) / (x1 - x0), 0.4 + 0.2 * (p.y() - y0) / (y1 - y0)});
        m.shader = s;
    }
    return m;
}

}  // namespace

int benchmarkRaster(const Options& o) {
    const int W = kSensorWidth, H = kSensorHeight;
    const Camera cam = paperCamera();
    const Renderer renderer(cam, benchOptions(o));
    RenderOptions always_options = benchOptions(o);
    always_options.depth_test = DepthTest::Always;
    // --depth-ablation: every run also renders with the depth test in every tile, in alternating
    // order, so that both see the same load; the images must agree bit for bit.
    const Renderer always(cam, always_options);
    const auto tex = speckle(1024, 1);
    const double D = 1.0;

    std::printf("\nBenchmark 1: raster loop, %dx%d, SS=1, %d thread(s), %d runs (median +- MAD) [%s]\n", W, H, o.threads,
                o.runs, machineTag(o.simd).c_str());
    std::printf("%-6s %-22s %16s %16s %18s %12s\n", "elem", "shader", "end-to-end [ms]", "raster [ms]",
                "raster [MPx/s]", "max err");
    for (ElementType type : kAllElements) {
        if (!o.wants(type)) continue;
        const bool quadratic = type == ElementType::Tri6 || type == ElementType::Quad8 || type == ElementType::Quad9;
        for (const double midside : {0.5, 0.45}) {
            if (midside != 0.5 && !quadratic) continue;
            for (int shader = 0; shader < 3; ++shader) {
                if (!o.wantsShader(shaderKey(shader))) continue;
                const Scene scene{{fullSensorMesh(type, cam, D, tex, shader, midside)}};
                std::vector<double> total, raster, raster_always;
                RenderResult last;
                bool ablation_differs = false;
                for (int r = 0; r < o.runs; ++r) {
                    RenderResult tested;
                    if (o.depth_ablation && r % 2 == 0) tested = always.render(scene);
                    const auto t0 = std::chrono::steady_clock::now();
                    renderer.recycle(std::move(last.image));  // its memory serves the next frame
                    last = renderer.render(scene);
                    total.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                    raster.push_back(last.report.raster_seconds);
                    if (o.depth_ablation && r % 2 == 1) tested = always.render(scene);
                    if (!o.depth_ablation) continue;
                    raster_always.push_back(tested.report.raster_seconds);
                    ablation_differs = ablation_differs || tested.image.values != last.image.values;
                }
                // Error against the analytic image: the nodal field is 100 + 3 x + 2 y of the point
                // the pixel centre's ray hits on z = D; textures are compared on coverage only.
                double err = 0.0;
                const auto& K = cam.intrinsics();
                for (int v = 0; v < H; ++v)
                    for (int u = 0; u < W; ++u) {
                        const double value = last.image.at(v, u);
                        if (shader == 0) {
                            const double x = (u - K.cx) / K.fx * D, y = (v - K.cy) / K.fy * D;
                            err = std::max(err, std::fabs(value - (100.0 + 3.0 * x + 2.0 * y)));
                        } else if (value == 0.0) {
                            err = std::max(err, 1.0);  // an uncovered pixel
                        }
                    }
                const Stats t = medianMad(total), r = medianMad(raster);
                const double mpx = W * H / 1e6;
                const std::string elem = std::string(elementName(type)) + (midside != 0.5 ? "~" : "");
                Row row{.benchmark = "1", .element = elem, .shader = shaderName(shader),
                        .config = std::string(o.simd ? "SIMD" : "scalar") + (midside != 0.5 ? ", midside nodes at 0.45" : ""),
                        .timed = "raster", .median = r.median, .mad = r.mad, .mpx = mpx / r.median,
                        .mpx_mad = mpx * r.mad / (r.median * r.median),
                        .error_name = shader == 0 ? "max |I - analytic|" : "uncovered pixel (1 = yes)", .error = err};
                row.extra = {{"end_to_end_median_s", t.median}, {"end_to_end_mad_s", t.mad},
                             {"end_to_end_mpx_per_s", mpx / t.median}, {"threads", o.threads}};
                Stats ratio;
                double fastest_ratio = 0.0;
                if (o.depth_ablation) {
                    std::vector<double> ratios(raster.size());
                    for (std::size_t k = 0; k < raster.size(); ++k) ratios[k] = raster[k] / raster_always[k];
                    ratio = medianMad(ratios);
                    row.extra.push_back({"depth_always_raster_median_s", medianMad(raster_always).median});
                    row.extra.push_back({"raster_over_depth_always_median", ratio.median});
                    row.extra.push_back({"raster_over_depth_always_mad", ratio.mad});
                    row.extra.push_back({"depth_always_differs", ablation_differs ? 1.0 : 0.0});
                    // The fastest runs are the ones nothing preempted: their ratio is the steadiest on a loaded machine.
                    fastest_ratio = *std::min_element(raster.begin(), raster.end()) /
                                    *std::min_element(raster_always.begin(), raster_always.end());
                    row.extra.push_back({"fastest_over_depth_always_fastest", fastest_ratio});
                }
                record(std::move(row));
                if (o.compare_riley)
                    exportForRiley(o, "B1_" + std::string(elementName(type)) + (midside != 0.5 ? "p45" : "") + "_" + shaderKey(shader), "1", scene.meshes[0], cam, last.image, t, r);
                std::printf("%-6s %-22s %8.2f +- %5.2f %8.2f +- %5.2f %10.2f +- %5.2f %12.2e\n",
                            elem.c_str(), shaderName(shader), t.median * 1e3, t.mad * 1e3,
                            r.median * 1e3, r.mad * 1e3, mpx / r.median, mpx * r.mad / (r.median * r.median), err);
                if (o.depth_ablation)
                    std::printf("       depth test in every tile: raster %8.2f ms; automatic / always %.3f +- %.3f, "
                                "fastest runs %.3f%s\n",
                                medianMad(raster_always).median * 1e3, ratio.median, ratio.mad,
                                fastest_ratio, ablation_differs ? "; IMAGES DIFFER" : "");
            }
        }
    }
    std::printf("~: midside nodes at 45 %% of each edge instead of the midpoint: the same straight, flat element, "
                "but not its linear element, so the quadratic Newton path runs (the paper's case is the midpoint one).\n");
    return 0;
}

}  // namespace dicraster::bench
