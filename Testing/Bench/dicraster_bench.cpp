// dicraster-bench: Benchmark 1 of the paper (sec. 5.2): raster-loop throughput of full-sensor
// single elements (two triangles for tri3/tri6) on a 1600 x 1000 sensor, 5.3 um pixels, 50 mm
// lens, SS = 1, one thread, for the nodal, Catmull-Rom direct and Catmull-Rom LUT-lerp shaders
// with uv in 0.4-0.6. Reports median +- MAD of repeated runs and the error of what was rendered
// against the analytic image (nodal: the linear field at each pixel's ray-plane intersection).
#include <dicraster/render.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace dicraster;

namespace {

struct Stats {
    double median, mad;
};

Stats medianMad(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const double med = v[v.size() / 2];
    for (double& x : v) x = std::fabs(x - med);
    std::sort(v.begin(), v.end());
    return {med, v[v.size() / 2]};
}

// A speckle texture: random smooth dots on a grey background (0-255).
std::shared_ptr<Texture> speckle(int n, unsigned seed) {
    std::vector<double> t(static_cast<std::size_t>(n) * n, 40.0);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(0.0, n);
    const double r = 2.5;
    for (int k = 0; k < n * n / 40; ++k) {
        const double cx = pos(rng), cy = pos(rng);
        for (int j = std::max(0, int(cy - 2 * r)); j < std::min(n, int(cy + 2 * r) + 1); ++j)
            for (int i = std::max(0, int(cx - 2 * r)); i < std::min(n, int(cx + 2 * r) + 1); ++i) {
                const double d = std::hypot(i + 0.5 - cx, j + 0.5 - cy);
                const double w = 0.5 * (1.0 - std::tanh((d - r) / 0.7));
                auto& v = t[static_cast<std::size_t>(j) * n + i];
                v = std::max(v, 40.0 + 180.0 * w);
            }
    }
    return std::make_shared<Texture>(n, n, 1, std::move(t));
}

struct Case {
    ElementType type;
    int shader;  // 0 nodal, 1 Catmull-Rom direct, 2 Catmull-Rom LUT-lerp
};

const char* shaderName(int s) {
    return s == 0 ? "nodal interp." : s == 1 ? "Catmull-Rom direct" : "Catmull-Rom LUT-lerp";
}

// Full-sensor element(s) in the plane z = D facing the camera. Corners sit just beyond the sensor.
Mesh fullSensorMesh(ElementType type, const Camera& cam, double D, const std::shared_ptr<Texture>& tex, int shader) {
    const auto& K = cam.intrinsics();
    auto world = [&](double u, double v) {
        return Vec3((u - K.cx) / K.fx * D, (v - K.cy) / K.fy * D, D);
    };
    const double u0 = -1.0, u1 = cam.width(), v0 = -1.0, v1 = cam.height();
    // Corners ordered so that the element faces the camera (clockwise in the image).
    const Vec3 c[4] = {world(u0, v1), world(u1, v1), world(u1, v0), world(u0, v0)};
    auto mid = [](const Vec3& a, const Vec3& b) { return Vec3(0.5 * (a + b)); };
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
                pts.push_back(mid(c[0], c[2]));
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

int main(int argc, char** argv) {
    int runs = 11;
    bool simd = true;
    std::string only;  // --element NAME: one element type
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
        else if (std::strcmp(argv[i], "--scalar") == 0) simd = false;
        else if (std::strcmp(argv[i], "--element") == 0 && i + 1 < argc) only = argv[++i];
        else {
            std::fprintf(stderr, "usage: %s [--runs N] [--scalar] [--element tri3|tri6|quad4|quad8|quad9]\n", argv[0]);
            return 2;
        }
    }
    const int W = 1600, H = 1000;
    const double f = 50e-3 / 5.3e-6;
    const Camera cam(W, H, Intrinsics{f, f, (W - 1) / 2.0, (H - 1) / 2.0, 0.0}, Pose{});
    RenderOptions opt;
    opt.threads = 1;
    opt.simd = simd;
    const Renderer renderer(cam, opt);
    const auto tex = speckle(1024, 1);
    const double D = 1.0;

    std::printf("Benchmark 1: raster loop, %dx%d, SS=1, one thread, %s kernels, %d runs (median +- MAD)\n", W, H,
                simd ? "SIMD" : "scalar", runs);
    std::printf("SIMD targets of this machine (best first):");
    for (const auto& t : simdTargets()) std::printf(" %s", t.c_str());
    std::printf("\n");
    std::printf("%-6s %-22s %16s %16s %18s %12s\n", "elem", "shader", "end-to-end [ms]", "raster [ms]",
                "raster [MPx/s]", "max err");
    for (ElementType type : {ElementType::Tri3, ElementType::Tri6, ElementType::Quad4, ElementType::Quad8, ElementType::Quad9}) {
        if (!only.empty() && only != elementName(type)) continue;
        for (int shader = 0; shader < 3; ++shader) {
            const Scene scene{{fullSensorMesh(type, cam, D, tex, shader)}};
            std::vector<double> total, raster;
            RenderResult last;
            for (int r = 0; r < runs; ++r) {
                const auto t0 = std::chrono::steady_clock::now();
                last = renderer.render(scene);
                total.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                raster.push_back(last.report.raster_seconds);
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
            std::printf("%-6s %-22s %8.2f +- %5.2f %8.2f +- %5.2f %10.2f +- %5.2f %12.2e\n",
                        std::string(elementName(type)).c_str(), shaderName(shader), t.median * 1e3, t.mad * 1e3,
                        r.median * 1e3, r.mad * 1e3, mpx / r.median, mpx * r.mad / (r.median * r.median), err);
        }
    }
    return 0;
}
