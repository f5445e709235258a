// --benchmark accuracy: speed against error. Three scenes (a cylindrical shell panel, a
// plate with a hole, a cube-sphere), each meshed with every element type (curved quadratic
// elements: the midside and centre nodes lie on the true surface), rendered with a Catmull-Rom
// speckle texture by each pathway of pathways(): our exact pathway at several SS, a linear
// tessellation of the same mesh through our tri3 path at several levels (what graphics pipelines
// do), and riley-raster when a venv holds it. Errors are against our exact pathway at kReferenceSS
// on the same mesh (the FE geometry is what a DIC renderer must reproduce, so the analytic
// surface is not the reference): grey levels over pixels every sub-sample of which is covered in
// both images, and the silhouette from a second, untimed render of the coverage fraction
// (constant shader 1). One row per (scene, element, pathway) goes to <out>/accuracy.csv, and to
// --json; Testing/Bench/accuracy_report.py turns the CSV into the Markdown table and plots.
#include "bench_common.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

namespace dicraster::bench {
namespace fs = std::filesystem;
namespace {

// A 640 x 400 sensor with the paper's field of view (its 1600 x 1000 camera with pixels 2.5x
// larger): the whole report then fits in minutes on a shared 2-core machine.
constexpr int kW = 640, kH = 400;
constexpr double kFocal = kFocalPx * kW / kSensorWidth;
constexpr int kReferenceSS = 16;  // 32 would take 4x longer; SS = 8 vs 16 differ by ~1/4 of SS = 8's error

// A pathway: how an image is rendered. Tolerance rows (RenderOptions::max_geometric_error_px,
// when Core has it) are one more Exact entry each in pathways().
struct Pathway {
    enum class Kind { Exact, Tessellated, Riley } kind = Kind::Exact;
    int ss = 1;
    int k = 0;                  // Tessellated: triangles per element edge
    double tolerance_px = 0.0;  // Exact: RenderOptions::max_geometric_error_px (0 = exact)
    bool check = false;         // a check of the reference, not a point on the speed-error plane
    std::string name() const {
        switch (kind) {
            case Kind::Exact: return tolerance_px > 0 ? "exact tol " + fmt(tolerance_px) : "exact";
            case Kind::Tessellated: return (check ? "reference check SS=" : "tessellated SS=") + std::to_string(ss);
            case Kind::Riley: return "riley-raster";
        }
        return "";
    }
    static std::string fmt(double x) {
        char b[32];
        std::snprintf(b, sizeof b, "%g px", x);
        return b;
    }
};

// The tolerance option is set only once RenderOptions has it; until then such rows are skipped.
template <class O>
constexpr bool hasTolerance = requires(O o) { o.max_geometric_error_px; };
template <class O>
void setTolerance(O& opt, double px) {
    if constexpr (hasTolerance<O>) opt.max_geometric_error_px = px;
}

std::vector<Pathway> pathways() {
    using K = Pathway::Kind;
    std::vector<Pathway> p;
    for (int ss : {1, 2, 4, 8}) p.push_back({K::Exact, ss});
    if constexpr (hasTolerance<RenderOptions>)
        for (double tol : {1e-3, 1e-2})
            for (int ss : {1, 2, 4}) p.push_back({K::Exact, ss, 0, tol});
    // SS = 1 is a plain rasteriser; SS = 4 separates the tessellation's own error from aliasing.
    for (int ss : {1, 4})
        for (int k : {1, 2, 4, 8, 16}) p.push_back({K::Tessellated, ss, k});
    for (int ss : {1, 2, 4}) p.push_back({K::Riley, ss});
    // The reference through an independent kernel (tri3 edge functions, not Newton): a fine
    // tessellation at the reference's SS must agree with it up to its own O(1/k^2) error.
    p.push_back({K::Tessellated, kReferenceSS, 32, 0.0, true});
    return p;
}

struct SceneSpec {
    std::string name;
    std::function<Mesh(ElementType)> mesh;
    Vec3 view_from, up;  // camera direction from the mesh's centre, and its up vector
};

Mesh textured(Mesh m, std::vector<double> uv, std::shared_ptr<const Texture> tex) {
    TextureShader shader;
    shader.texture = tex;
    shader.kernel = TextureKernel::CatmullRom;
    shader.evaluation = KernelEvaluation::Direct;
    shader.uv = std::move(uv);
    m.shader = shader;
    return m;
}

// A 110 deg cylindrical panel (radius 1, height 1), its convex side towards the camera.
Mesh shell(ElementType type, const std::shared_ptr<Texture>& tex) {
    const double span = 110.0 * M_PI / 180.0;
    std::vector<double> uv;
    Mesh m = structuredPatch(type, 8, 4, [&](double s, double t) {
        const double a = (s - 0.5) * span;
        return Vec3(std::sin(a), 0.5 - t, -std::cos(a));
    }, &uv);
    for (std::size_t i = 0; i < uv.size(); i += 2) uv[i] = 0.1 + 0.8 * uv[i], uv[i + 1] = 0.2 + 0.45 * uv[i + 1];
    return textured(std::move(m), std::move(uv), tex);
}

// Benchmark 4's plate (bench_dic.cpp) with any element type, coarser and with a larger hole so
// that the hole's curvature is several pixels per element: 70 x 42 mm, hole radius 12 mm, four
// transfinite patches (outer edge to hole arc), planar uv.
Mesh plate(ElementType type, const std::shared_ptr<Texture>& tex) {
    const double w = 70.0, h = 42.0;
    Mesh m = holePlate(type, w, h, 12.0, 8, 5, 4);
    std::vector<double> uv;
    for (std::int64_t i = 0; i < m.nodeCount(); ++i)
        uv.insert(uv.end(), {(m.points[3 * i] + w / 2) / w, (m.points[3 * i + 1] + h / 2) / w});
    return textured(std::move(m), std::move(uv), tex);
}

// Benchmark 3's cube-sphere, 6 x 6 cells per face, radius 1, Catmull-Rom direct.
Mesh sphere(ElementType type, const std::shared_ptr<Texture>& tex) {
    return cubeSphere(type, 6, 1.0, tex, KernelEvaluation::Direct);
}

// A camera looking at the mesh's centre from `dir`, at the distance where its projection fills
// about 85 % of the sensor.
Camera framing(const Mesh& m, const Vec3& dir, const Vec3& up) {
    Vec3 c = Vec3::Zero();
    for (std::int64_t i = 0; i < m.nodeCount(); ++i) c += Vec3(m.points[3 * i], m.points[3 * i + 1], m.points[3 * i + 2]);
    c /= double(m.nodeCount());
    double dist = 10.0;
    Camera cam(kW, kH, Intrinsics{kFocal, kFocal, (kW - 1) / 2.0, (kH - 1) / 2.0, 0.0}, Pose{});
    for (int it = 0; it < 4; ++it) {
        cam = Camera(kW, kH, cam.intrinsics(), Camera::lookAt(c + dist * dir.normalized(), c, up));
        double ex = 0, ey = 0;
        for (std::int64_t i = 0; i < m.nodeCount(); ++i) {
            const Vec3 p = cam.toCamera(Vec3(m.points[3 * i], m.points[3 * i + 1], m.points[3 * i + 2]));
            ex = std::max(ex, std::fabs(kFocal * p.x() / p.z())), ey = std::max(ey, std::fabs(kFocal * p.y() / p.z()));
        }
        dist *= std::max(ex / (0.85 * kW / 2), ey / (0.85 * kH / 2));
    }
    return cam;
}

// Linear tessellation: each element split into k x k sub-cells (k^2 triangles for triangles,
// 2 k^2 for quadrilaterals), positions and uv at the sub-nodes from the element's own shape
// functions. Nodes on element edges are computed once per edge from the edge's own nodes (the
// element's shape functions restricted to that edge), so neighbouring elements share them bit
// for bit and the tessellation is watertight.
template <ElementType T>
Mesh tessellateT(const Mesh& m, int k) {
    using Tr = ElementTraits<T>;
    const auto& src = std::get<TextureShader>(m.shader);
    Mesh out;
    out.type = ElementType::Tri3;
    std::vector<double> uv;
    auto add = [&](const double* p, const double* q) {
        out.points.insert(out.points.end(), p, p + 3);
        uv.insert(uv.end(), q, q + 2);
        return out.nodeCount() - 1;
    };
    auto node = [&](std::int64_t g, int c) { return g * 3 + c; };
    std::map<std::tuple<std::int64_t, std::int64_t, int>, std::int64_t> shared;
    const std::int64_t per = Tr::kNodes;
    for (std::int64_t e = 0; e < m.elementCount(); ++e) {
        const std::int64_t* conn = &m.connectivity[e * per];
        // Sub-node (i, j): for triangles i + j <= k, parent (i/k, j/k); for quads i, j <= k,
        // parent (2i/k - 1, 2j/k - 1). Returns the output node index.
        auto sub = [&](int i, int j) -> std::int64_t {
            int edge = -1, q = 0;
            if constexpr (Tr::kTriangle) {
                if (j == 0) edge = 0, q = i;
                else if (i + j == k) edge = 1, q = j;
                else if (i == 0) edge = 2, q = k - j;
            } else {
                if (j == 0) edge = 0, q = i;
                else if (i == k) edge = 1, q = j;
                else if (j == k) edge = 2, q = k - i;
                else if (i == 0) edge = 3, q = k - j;
            }
            if (edge >= 0) {
                const auto en = edgeNodes<T>(edge);
                std::int64_t a = conn[en[0]], b = conn[en[1]];
                if (q == 0 || q == k) {
                    const std::int64_t g = q == 0 ? a : b;
                    const auto key = std::make_tuple(g, g, -1);
                    if (auto it = shared.find(key); it != shared.end()) return it->second;
                    return shared[key] = add(&m.points[node(g, 0)], &src.uv[2 * g]);
                }
                if (a > b) std::swap(a, b), q = k - q;
                const auto key = std::make_tuple(a, b, q);
                if (auto it = shared.find(key); it != shared.end()) return it->second;
                const double t = double(q) / k;
                double w[3] = {1 - t, t, 0};  // linear edge; quadratic through (a, midside, b)
                if constexpr (Tr::kQuadratic) w[0] = (1 - t) * (1 - 2 * t), w[1] = t * (2 * t - 1), w[2] = 4 * t * (1 - t);
                const std::int64_t mid = Tr::kQuadratic ? conn[en[2]] : a;
                double p[3], s[2];
                for (int c = 0; c < 3; ++c) p[c] = w[0] * m.points[node(a, c)] + w[1] * m.points[node(b, c)] + w[2] * m.points[node(mid, c)];
                for (int c = 0; c < 2; ++c) s[c] = w[0] * src.uv[2 * a + c] + w[1] * src.uv[2 * b + c] + w[2] * src.uv[2 * mid + c];
                return shared[key] = add(p, s);
            }
            double n[Tr::kNodes], p[3] = {0, 0, 0}, s[2] = {0, 0};
            if constexpr (Tr::kTriangle) Tr::shape(double(i) / k, double(j) / k, n);
            else Tr::shape(2.0 * i / k - 1.0, 2.0 * j / k - 1.0, n);
            for (int a = 0; a < Tr::kNodes; ++a) {
                for (int c = 0; c < 3; ++c) p[c] += n[a] * m.points[node(conn[a], c)];
                for (int c = 0; c < 2; ++c) s[c] += n[a] * src.uv[2 * conn[a] + c];
            }
            return add(p, s);
        };
        std::vector<std::int64_t> ids(static_cast<std::size_t>(k + 1) * (k + 1), -1);
        auto at = [&](int i, int j) -> std::int64_t& { return ids[static_cast<std::size_t>(j) * (k + 1) + i]; };
        for (int j = 0; j <= k; ++j)
            for (int i = 0; i <= (Tr::kTriangle ? k - j : k); ++i) at(i, j) = sub(i, j);
        auto& c = out.connectivity;
        for (int j = 0; j < k; ++j)
            for (int i = 0; i < (Tr::kTriangle ? k - j : k); ++i) {
                const auto a = at(i, j), b = at(i + 1, j), d = at(i, j + 1);
                c.insert(c.end(), {a, b, d});  // same orientation as the parent element
                if (Tr::kTriangle) {
                    if (i + j + 1 < k) c.insert(c.end(), {b, at(i + 1, j + 1), d});
                } else {
                    c.insert(c.end(), {b, at(i + 1, j + 1), d});
                }
            }
    }
    return textured(std::move(out), std::move(uv), src.texture);
}

Mesh tessellate(const Mesh& m, int k) {
    return dispatchElement(m.type, [&]<ElementType T>() { return tessellateT<T>(m, k); });
}

Mesh coverageMesh(Mesh m) {
    m.shader = AnalyticShader{};  // constant 1: each pixel's value is its covered fraction
    return m;
}

struct Errors {
    double rms = 0, max = 0;
    std::int64_t compared = 0;  // pixels fully covered in both
    double centroid_px = 0;     // |centroid of coverage - reference's|
    double area_px = 0;         // sum |coverage - reference coverage| (px^2)
    std::int64_t mask_px = 0;   // pixels whose coverage is off by more than half a pixel (an edge
                                // through a pixel centre, a reference coverage of exactly 1/2, is a tie)
};

Errors compare(const Image& im, const Image& cov, const Image& ref, const Image& ref_cov) {
    Errors e;
    double sum2 = 0, m[3] = {0, 0, 0}, r[3] = {0, 0, 0};
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * kW + x;
            const double c = cov.values[p], rc = ref_cov.values[p];
            m[0] += c, m[1] += c * x, m[2] += c * y;
            r[0] += rc, r[1] += rc * x, r[2] += rc * y;
            e.area_px += std::fabs(c - rc);
            e.mask_px += std::fabs(c - rc) > 0.5;
            if (c > 1 - 1e-9 && rc > 1 - 1e-9) {
                const double d = im.values[p] - ref.values[p];
                sum2 += d * d, e.max = std::max(e.max, std::fabs(d)), ++e.compared;
            }
        }
    e.rms = e.compared ? std::sqrt(sum2 / e.compared) : 0.0;
    if (m[0] > 0 && r[0] > 0) e.centroid_px = std::hypot(m[1] / m[0] - r[1] / r[0], m[2] / m[0] - r[2] / r[0]);
    return e;
}

Image readNpy(const fs::path& path) {  // the float64 2-D arrays riley_bench.py --save-images writes
    std::ifstream f(path, std::ios::binary);
    char magic[8];
    std::uint16_t len = 0;
    if (!f.read(magic, 8) || !f.read(reinterpret_cast<char*>(&len), 2)) throw std::runtime_error("cannot read " + path.string());
    std::string header(len, ' ');
    f.read(header.data(), len);
    if (header.find("'<f8'") == std::string::npos || header.find("False") == std::string::npos)
        throw std::runtime_error(path.string() + ": expected a C-ordered float64 array");
    Image im;
    im.width = kW, im.height = kH;
    im.values.resize(static_cast<std::size_t>(kW) * kH);
    if (!f.read(reinterpret_cast<char*>(im.values.data()), static_cast<std::streamsize>(im.values.size() * 8)))
        throw std::runtime_error(path.string() + ": not a " + std::to_string(kW) + " x " + std::to_string(kH) + " image");
    return im;
}

struct Timed {
    Image image;
    Stats seconds;
    double best = 0;  // the fastest run: what an unloaded machine gives, nearly
};

Timed timeRender(const Scene& scene, const Camera& cam, const RenderOptions& opt, int runs) {
    const Renderer renderer(cam, opt);
    std::vector<double> t;
    Timed out;
    // An untimed render first (TBB's workers left spinning by the multi-threaded renders before
    // it), then at least `runs` and at least 0.3 s of renders: a render of a few ms on this shared
    // machine is preempted often enough that three runs give a median of noise.
    const auto w0 = std::chrono::steady_clock::now();
    out.image = renderer.render(scene).image;
    const double once = std::max(seconds(w0), 1e-4);
    const int n = std::clamp(static_cast<int>(std::ceil(0.3 / once)), runs, std::max(runs, 60));
    for (int r = 0; r < n; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        renderer.render(scene);
        t.push_back(seconds(t0));
    }
    out.seconds = medianMad(t);
    out.best = *std::min_element(t.begin(), t.end());
    return out;
}

Image renderOnce(const Mesh& mesh, const Camera& cam, RenderOptions opt, int threads) {
    opt.threads = threads;
    return Renderer(cam, opt).render(Scene{{mesh}}).image;
}

}  // namespace

int benchmarkAccuracy(const Options& o) {
    const auto tex = speckle(512, 4);
    const std::vector<SceneSpec> scenes{
        {"shell", [&](ElementType t) { return shell(t, tex); }, Vec3(0.35, -0.45, -1.0), Vec3(0, -1, 0)},
        {"plate", [&](ElementType t) { return plate(t, tex); }, Vec3(std::sin(0.35), 0.15, std::cos(0.35)), Vec3(0, 1, 0)},
        {"sphere", [&](ElementType t) { return sphere(t, tex); }, Vec3(0.3, -0.2, -1.0), Vec3(0, -1, 0)},
    };
    const int runs = std::max(1, o.runs);
    const bool riley = o.compare_riley && rileyAvailable(o);
    const fs::path out_dir = o.out_dir, riley_dir = out_dir / "accuracy-riley";
    fs::create_directories(out_dir);
    std::ofstream csv(out_dir / "accuracy.csv");
    csv << "scene,element,elements,pathway,kind,ss,k,tolerance_px,triangles,median_s,mad_s,mpx_per_s,mpx_per_s_mad,"
           "rms_grey,max_grey,pixels_compared,centroid_px,coverage_area_px,mask_px,prep_s,reference_ss,mpx_per_s_best\n";
    std::printf("\nAccuracy: speed against error, %dx%d (the paper's field of view), Catmull-Rom direct speckle, "
                "%d thread(s), %d runs; errors against our exact pathway at SS=%d on the same mesh%s\n",
                kW, kH, o.threads, runs, kReferenceSS,
                riley ? "" : (o.compare_riley ? " (riley: no venv at " + o.riley_venv + ")" : " (riley: --compare-riley)").c_str());
    if (!hasTolerance<RenderOptions>)
        std::printf("(RenderOptions has no max_geometric_error_px yet: no tolerance rows)\n");
    std::printf("%-6s %-6s %5s %-18s %3s %3s %8s %14s %10s %10s %10s %8s %7s\n", "scene", "elem", "elems", "pathway", "SS", "k",
                "tris", "MPx/s", "RMS grey", "max grey", "centroid", "area px", "mask px");
    for (const SceneSpec& spec : scenes)
        for (ElementType type : kAllElements) {
            if (!o.wants(type)) continue;
            const Mesh mesh = spec.mesh(type);
            const Camera cam = framing(mesh, spec.view_from, spec.up);
            RenderOptions base = benchOptions(o);
            RenderOptions ref_opt = base;
            ref_opt.subsampling = kReferenceSS;
            // Untimed: every core.
            const Image ref = renderOnce(mesh, cam, ref_opt, 0), ref_cov = renderOnce(coverageMesh(mesh), cam, ref_opt, 0);
            const std::string elem(elementName(type));
            for (const Pathway& p : pathways()) {
                if (p.kind == Pathway::Kind::Riley && !riley) continue;
                RenderOptions opt = base;
                opt.subsampling = p.ss;
                setTolerance(opt, p.tolerance_px);
                Timed timed;
                Image cov;
                double prep = 0;
                std::int64_t triangles = 0;
                if (p.kind == Pathway::Kind::Riley) {
                    // riley renders right after our rows of this mesh (same load); ours.npy is our
                    // exact image at the same SS, so results.tsv also checks the alignment.
                    const std::string base_name = spec.name + "_" + elem + "_ss" + std::to_string(p.ss);
                    const fs::path img_dir = riley_dir / base_name, cov_dir = riley_dir / (base_name + "_cov");
                    const Image ours = renderOnce(mesh, cam, opt, 0);
                    const Image ours_cov = renderOnce(coverageMesh(mesh), cam, opt, 0);
                    Mesh ones = mesh;
                    ones.shader = NodalShader{1, std::vector<double>(static_cast<std::size_t>(mesh.nodeCount()), 1.0)};
                    const std::string results = (riley_dir / "results.tsv").string();
                    if (!writeRileyCase(img_dir.string(), base_name, "accuracy", mesh, cam, ours, p.ss) ||
                        !writeRileyCase(cov_dir.string(), base_name + "_cov", "accuracy", ones, cam, ours_cov, p.ss))
                        continue;
                    fs::remove(results);
                    if (runRileyScript(o, {img_dir.string()}, results, runs, "--save-images") != 0 ||
                        runRileyScript(o, {cov_dir.string()}, results, 1, "--save-images") != 0) {
                        std::printf("  riley_bench.py failed: riley rows skipped\n");
                        continue;
                    }
                    std::ifstream in(results);
                    std::string line, name;
                    std::getline(in, line);
                    std::istringstream ls(line);
                    std::getline(ls, name, '\t');
                    ls >> timed.seconds.median >> timed.seconds.mad;
                    timed.best = timed.seconds.median;  // riley_bench.py reports median and MAD only
                    timed.image = readNpy(img_dir / "riley.npy");
                    cov = readNpy(cov_dir / "riley.npy");
                } else {
                    Mesh m = mesh;
                    if (p.kind == Pathway::Kind::Tessellated) {
                        const auto t0 = std::chrono::steady_clock::now();
                        m = tessellate(mesh, p.k);
                        prep = seconds(t0);
                        triangles = m.elementCount();
                    }
                    timed = timeRender(Scene{{m}}, cam, opt, p.check ? 1 : runs);
                    cov = renderOnce(coverageMesh(m), cam, opt, 0);
                }
                const Errors e = compare(timed.image, cov, ref, ref_cov);
                const double mpx = kW * kH / timed.seconds.median / 1e6;
                const double mpx_mad = kW * kH * timed.seconds.mad / (timed.seconds.median * timed.seconds.median) / 1e6;
                const char* kind = p.check ? "check" : p.kind == Pathway::Kind::Exact ? "exact"
                                   : p.kind == Pathway::Kind::Riley ? "riley" : "tessellated";
                char line[512];
                std::snprintf(line, sizeof line, "%s,%s,%lld,%s,%s,%d,%d,%g,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%lld,%.6g,%.6g,%lld,%.6g,%d,%.6g\n",
                              spec.name.c_str(), elem.c_str(), static_cast<long long>(mesh.elementCount()),
                              p.name().c_str(), kind, p.ss, p.k, p.tolerance_px, static_cast<long long>(triangles),
                              timed.seconds.median, timed.seconds.mad, mpx, mpx_mad, e.rms, e.max,
                              static_cast<long long>(e.compared), e.centroid_px, e.area_px, static_cast<long long>(e.mask_px),
                              prep, kReferenceSS, kW * kH / timed.best / 1e6);
                csv << line;
                csv.flush();
                std::printf("%-6s %-6s %5lld %-18s %3d %3s %8s %6.2f +- %4.2f %10.3g %10.3g %10.3g %8.3g %7lld\n",
                            spec.name.c_str(), elem.c_str(), static_cast<long long>(mesh.elementCount()), p.name().c_str(),
                            p.ss, p.k ? std::to_string(p.k).c_str() : "-",
                            triangles ? std::to_string(triangles).c_str() : "-", mpx, mpx_mad, e.rms, e.max,
                            e.centroid_px, e.area_px, static_cast<long long>(e.mask_px));
                Row row{.benchmark = "accuracy", .element = elem, .shader = "Catmull-Rom direct",
                        .config = spec.name + ", " + p.name() + ", SS=" + std::to_string(p.ss) +
                                  (p.k ? ", k=" + std::to_string(p.k) : ""),
                        .timed = p.kind == Pathway::Kind::Riley ? "whole raster() call" : "end-to-end",
                        .median = timed.seconds.median, .mad = timed.seconds.mad, .mpx = mpx, .mpx_mad = mpx_mad,
                        .error_name = "RMS grey vs exact SS=" + std::to_string(kReferenceSS), .error = e.rms};
                row.extra = {{"max_grey", e.max}, {"centroid_px", e.centroid_px}, {"coverage_area_px", e.area_px},
                             {"mask_px", static_cast<double>(e.mask_px)}, {"subsampling", p.ss}, {"k", p.k},
                             {"tolerance_px", p.tolerance_px}, {"triangles", static_cast<double>(triangles)},
                             {"tessellation_s", prep}, {"threads", o.threads}};
                record(std::move(row));
            }
        }
    std::printf("MPx/s: output pixels (%dx%d) / median end-to-end render (riley: whole raster() call; tessellated: "
                "render of the prepared triangles, the tessellation itself is prep_s in the CSV). Grey errors over "
                "pixels fully covered in both images; centroid: distance between the coverage centroids; area px: "
                "sum |coverage - reference|; mask px: pixels whose coverage is off by more than 1/2. CSV: %s\n",
                kW, kH, (out_dir / "accuracy.csv").string().c_str());
    return 0;
}

}  // namespace dicraster::bench
