// libFuzzer harness (a): the Core scene builder and renderer on hostile scenes.
//
// The input decodes into a small scene (1-3 meshes of any element type, either a structured plate
// in front of the camera, which reaches the raster loop, or random nodes and connectivity), then
// mutations a solver or a converter produces (out-of-range / negative node indices, NaN, Inf and
// huge coordinates, collapsed elements, array sizes off by one), a random shader, camera (pose,
// skew, distortion with 0-14 OpenCV coefficients, sensors of 1x1 to 64x48) and options (S =
// 1..4, tiles, threads, truth), and renders one frame.
//
// Findings (abort): an exception other than InputError / Cancelled, a sanitizer report, a hang
// (libFuzzer's -timeout), and outputs that contradict the documented contract:
//   - a non-finite pixel, or an image of the wrong size;
//   - a pixel outside the convex hull of the background and the values its shaders can produce,
//     where that hull is known (constant analytic shading; nodal values on linear elements;
//     nearest / linear texture sampling): eq. 4 averages sub-samples, it cannot extrapolate;
//   - truth arrays that disagree with each other, a parent coordinate outside the parent domain,
//     or a surface point (eq. 19 at the reported parent coordinate) that does not project onto the
//     sub-sample it was reported for (the inverse map's residual is accepted below 1e-8 px);
//   - an image that changes with the thread count or tile size (documented as bit-identical).
#include "fuzz_input.hpp"

#include <dicraster/render.hpp>
#include <dicraster/texture.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <memory>
#include <vector>

namespace {

using namespace dicraster;
using fuzz::finding;
using fuzz::FuzzInput;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Range {
    double lo = kInf, hi = -kInf;
    bool known = true;
    void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
};

Pose decodePose(FuzzInput& in) {
    Pose pose;
    switch (in.intIn(0, 3)) {
        case 0: break;  // at the origin looking along +z, where the plates are placed
        case 1: pose.t = Vec3(in.value(-1, 1), in.value(-1, 1), in.value(-1, 1)); break;
        case 2:  // may throw InputError (eye == target, up parallel to the view)
            pose = Camera::lookAt(Vec3(in.value(-3, 3), in.value(-3, 3), in.value(-4, 0)),
                                  Vec3(in.value(-1, 1), in.value(-1, 1), in.value(2, 6)),
                                  Vec3(in.value(-1, 1), in.value(-1, 1), in.value(-1, 1)));
            break;
        default: {
            Eigen::Quaterniond q(1.0, in.value(-0.3, 0.3), in.value(-0.3, 0.3), in.value(-0.3, 0.3));
            if (in.chance(95)) q.normalize();  // else not orthonormal: InputError
            pose.R = q.toRotationMatrix();
            pose.t = Vec3(in.value(-1, 1), in.value(-1, 1), in.value(-1, 1));
        }
    }
    return pose;
}

Distortion decodeDistortion(FuzzInput& in) {
    static constexpr int kLengths[] = {0, 0, 0, 4, 5, 5, 5, 8, 12, 14};
    const int n = in.chance(3) ? in.intIn(0, 15) : kLengths[in.intIn(0, 9)];
    static constexpr double kScale[] = {0.5, 0.3, 0.02, 0.02, 0.2};
    std::vector<double> c(n, 0.0);
    for (int i = 0; i < n; ++i)
        c[i] = i < 5 ? in.value(-kScale[i], kScale[i]) : (in.chance(3) ? in.value(-1, 1) : 0.0);
    return Distortion(std::move(c));  // InputError for unknown lengths (k4..tau_y are all modelled)
}

Camera decodeCamera(FuzzInput& in) {
    // Mostly up to 16 x 16: a fuzzer needs many executions per second, and a shared 2-core
    // machine gives it few.
    const bool small = in.chance(75);
    const int w = in.chance(2) ? in.intIn(-1, 0) : in.intIn(1, small ? 16 : 64);
    const int h = in.chance(2) ? in.intIn(-1, 0) : in.intIn(1, small ? 16 : 48);
    Intrinsics k;
    k.fx = in.value(2, 200);
    k.fy = in.chance(70) ? k.fx : in.value(2, 200);
    k.cx = (w - 1) / 2.0 + in.value(-0.25 * w, 0.25 * w);
    k.cy = (h - 1) / 2.0 + in.value(-0.25 * h, 0.25 * h);
    k.skew = in.chance(20) ? in.value(-2, 2) : 0.0;
    const Pose pose = decodePose(in);
    return Camera(w, h, k, pose, decodeDistortion(in));
}

// A structured nx x ny plate (the test scenes' lattice: corners, midsides, centres) under a random
// affine map, curvature and per-node jitter; nodes counter-clockwise in the plate's (s, t).
void structuredPlate(FuzzInput& in, Mesh& mesh) {
    const int nx = in.intIn(1, 3), ny = in.intIn(1, 3);
    const Vec3 o(in.value(-2, 1), in.value(-2, 1), in.value(2, 6));
    const Vec3 a(in.value(0.2, 3), in.value(-0.5, 0.5), in.value(-1, 1));
    const Vec3 b(in.value(-0.5, 0.5), in.value(0.2, 3), in.value(-1, 1));
    const double bend = in.chance(30) ? in.value(-1, 1) : 0.0;
    const double jitter = in.chance(30) ? in.value(0, 0.2) : 0.0;
    const int lx = 2 * nx + 1, ly = 2 * ny + 1;
    for (int j = 0; j < ly; ++j)
        for (int i = 0; i < lx; ++i) {
            const double s = double(i) / (lx - 1), t = double(j) / (ly - 1);
            Vec3 p = o + s * a + t * b + Vec3(0, 0, bend * (s - 0.5) * (s - 0.5));
            if (jitter > 0) p += jitter * Vec3(in.uniform(-1, 1), in.uniform(-1, 1), in.uniform(-1, 1));
            mesh.points.insert(mesh.points.end(), {p.x(), p.y(), p.z()});
        }
    auto id = [lx](int i, int j) { return static_cast<std::int64_t>(j) * lx + i; };
    auto& k = mesh.connectivity;
    for (int cj = 0; cj < ny; ++cj)
        for (int ci = 0; ci < nx; ++ci) {
            const int i = 2 * ci, j = 2 * cj;
            const auto p00 = id(i, j), p20 = id(i + 2, j), p22 = id(i + 2, j + 2), p02 = id(i, j + 2);
            const auto p10 = id(i + 1, j), p21 = id(i + 2, j + 1), p12 = id(i + 1, j + 2),
                       p01 = id(i, j + 1), p11 = id(i + 1, j + 1);
            switch (mesh.type) {
                case ElementType::Tri3: k.insert(k.end(), {p00, p20, p22, p00, p22, p02}); break;
                case ElementType::Tri6:
                    k.insert(k.end(), {p00, p20, p22, p10, p21, p11, p00, p22, p02, p11, p12, p01});
                    break;
                case ElementType::Quad4: k.insert(k.end(), {p00, p20, p22, p02}); break;
                case ElementType::Quad8: k.insert(k.end(), {p00, p20, p22, p02, p10, p21, p12, p01}); break;
                case ElementType::Quad9:
                    k.insert(k.end(), {p00, p20, p22, p02, p10, p21, p12, p01, p11});
                    break;
            }
        }
}

void randomMesh(FuzzInput& in, Mesh& mesh) {
    const int nodes = in.intIn(1, 30);
    for (int i = 0; i < nodes; ++i)
        mesh.points.insert(mesh.points.end(), {in.value(-3, 3), in.value(-3, 3), in.value(0.5, 8)});
    const int elements = in.intIn(1, 6), per = nodeCount(mesh.type);
    for (int e = 0; e < elements * per; ++e) mesh.connectivity.push_back(in.intIn(0, nodes - 1));
}

// What converters and diverged solver steps produce; each is either refused with InputError or
// must render without harm.
void mutate(FuzzInput& in, Mesh& mesh) {
    auto& pts = mesh.points;
    auto& con = mesh.connectivity;
    const int count = in.chance(35) ? in.intIn(1, 4) : 0;
    for (int m = 0; m < count; ++m) {
        const std::size_t nodes = pts.size() / 3;
        switch (in.intIn(0, 6)) {
            case 0:
                if (!con.empty()) {
                    static constexpr std::int64_t kIds[] = {-1, std::numeric_limits<std::int64_t>::min(),
                                                            std::numeric_limits<std::int64_t>::max(),
                                                            std::int64_t{1} << 32};
                    auto& c = con[in.intIn(0, int(con.size()) - 1)];
                    c = in.flag() ? kIds[in.intIn(0, 3)] : static_cast<std::int64_t>(nodes) + in.intIn(0, 2);
                }
                break;
            case 1:
                if (!pts.empty()) pts[in.intIn(0, int(pts.size()) - 1)] = in.chance(20) ? in.raw() : in.special();
                break;
            case 2:
                if (nodes >= 2) {  // two nodes at one place: a collapsed edge
                    const int a = in.intIn(0, int(nodes) - 1), b = in.intIn(0, int(nodes) - 1);
                    std::copy_n(&pts[3 * a], 3, &pts[3 * b]);
                }
                break;
            case 3:
                if (con.size() >= std::size_t(nodeCount(mesh.type))) {
                    // an element flattened onto a line: zero projected area
                    const int per = nodeCount(mesh.type);
                    const int e = in.intIn(0, int(con.size() / per) - 1);
                    const bool valid = std::all_of(&con[e * per], &con[e * per] + per, [&](std::int64_t c) {
                        return c >= 0 && std::size_t(c) < nodes;
                    });
                    if (!valid) break;
                    const double* p0 = &pts[3 * con[e * per]];
                    const Vec3 d(in.value(-1, 1), in.value(-1, 1), in.value(-1, 1));
                    for (int i = 1; i < per; ++i)
                        for (int c = 0; c < 3; ++c) pts[3 * con[e * per + i] + c] = p0[c] + i * d[c];
                }
                break;
            case 4:
                if (in.flag()) con.push_back(0);
                else if (!con.empty()) con.pop_back();
                break;
            case 5:
                if (in.flag()) pts.push_back(0.0);
                else if (!pts.empty()) pts.pop_back();
                break;
            default: {  // everything scaled to the extremes: overflow in squares and products
                const double s = in.special();
                for (double& p : pts) p *= s;
            }
        }
    }
}

struct ShaderChoice {
    int kind = 2;  // 0 nodal, 1 texture, 2 analytic
    int channels = 1;
    std::shared_ptr<const Texture> texture;
};

Shader decodeShader(FuzzInput& in, const ShaderChoice& choice, std::size_t nodes, Range& range) {
    const auto sized = [&](std::size_t n) { return in.chance(3) ? n + 1 : n; };
    switch (choice.kind) {
        case 0: {
            NodalShader s;
            s.channels = choice.channels;
            s.values.resize(sized(nodes * std::max(0, s.channels)));
            for (double& v : s.values) range.add(v = in.value(0, 1));
            return s;
        }
        case 1: {
            TextureShader s;
            s.texture = choice.texture;
            s.kernel = static_cast<TextureKernel>(in.intIn(0, 6));
            s.evaluation = static_cast<KernelEvaluation>(in.intIn(0, 2));
            if (in.chance(25))  // throws InputError for kernels that are not B-splines
                s.texture = std::make_shared<const Texture>(s.texture->prefiltered(s.kernel));
            s.uv.resize(sized(2 * nodes));
            for (double& v : s.uv) v = in.value(-0.25, 1.25);
            if (s.kernel == TextureKernel::Nearest || s.kernel == TextureKernel::Linear)
                for (double v : s.texture->texels()) range.add(v);
            else
                range.known = false;  // cubic / Lanczos kernels overshoot
            return s;
        }
        default: {
            AnalyticShader s;
            s.function = static_cast<AnalyticFunction>(in.intIn(0, 5));
            s.domain = static_cast<AnalyticDomain>(in.intIn(0, 1));
            for (double& p : s.parameters) p = in.value(-2, 2);
            if (s.function == AnalyticFunction::Checkerboard) s.parameters[2] = in.value(0.05, 1);
            if (s.domain == AnalyticDomain::Texture || in.chance(10)) {
                s.uv.resize(sized(2 * nodes));
                for (double& v : s.uv) v = in.value(-1, 2);
            }
            if (s.function == AnalyticFunction::Constant) range.add(s.parameters[0]);
            else range.known = false;
            return s;
        }
    }
}

ShaderChoice decodeShaderChoice(FuzzInput& in) {
    ShaderChoice c;
    c.kind = in.intIn(0, 2);
    if (c.kind == 0) c.channels = in.chance(3) ? 9 * in.intIn(0, 1) : in.intIn(1, 8);
    if (c.kind == 1) {
        const int w = in.intIn(1, 8), h = in.intIn(1, 8), ch = in.flag() ? 3 : 1;
        std::vector<double> texels(static_cast<std::size_t>(w) * h * ch);
        for (double& t : texels) t = in.value(0, 255);
        c.texture = std::make_shared<const Texture>(w, h, ch, std::move(texels));  // NaN: InputError
        c.channels = ch;
    }
    return c;
}

bool boundedCoordinates(const Scene& scene, double limit) {
    for (const Mesh& m : scene.meshes) {
        for (double p : m.points)
            if (!(std::abs(p) <= limit)) return false;
        for (const auto& d : m.displacements)
            for (double u : d)
                if (!(std::abs(u) <= limit)) return false;
    }
    return true;
}

void checkImage(const Scene& scene, const Camera& camera, const RenderOptions& o, int frame,
                const Image& image, const Range& range) {
    const int channels = scene.channels();
    const std::size_t pixels = static_cast<std::size_t>(camera.width()) * camera.height();
    if (image.width != camera.width() || image.height != camera.height() || image.channels != channels ||
        image.values.size() != pixels * channels)
        finding("image has the wrong size", double(image.values.size()), double(pixels * channels));
    const double lo = std::min(range.lo, o.background), hi = std::max(range.hi, o.background);
    const double slack = 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)});
    for (std::size_t i = 0; i < image.values.size(); ++i) {
        const double v = image.values[i];
        if (!std::isfinite(v)) finding("non-finite pixel value", double(i), v);
        if (range.known && (v < lo - slack || v > hi + slack))
            finding("pixel outside the range of its shaders and the background", double(i), v);
    }
    if (!o.truth) return;
    if (image.depth.size() != pixels || image.mesh_id.size() != pixels ||
        image.element_id.size() != pixels || image.parent.size() != 2 * pixels)
        finding("truth arrays have the wrong size", double(image.depth.size()), double(pixels));
    const bool geometric = o.residual_tolerance_px <= 1e-8 && boundedCoordinates(scene, 1e4);
    const int S = o.subsampling;
    for (std::size_t i = 0; i < pixels; ++i) {
        const std::int32_t m = image.mesh_id[i];
        const std::int64_t e = image.element_id[i];
        const double depth = image.depth[i];
        if (m == -1 || e == -1) {
            if (m != -1 || e != -1 || depth != kInf)
                finding("truth: background pixel with a mesh, element or depth", double(m), double(e));
            continue;
        }
        if (m < 0 || m >= std::int32_t(scene.meshes.size())) finding("truth: mesh id out of range", double(m));
        const Mesh& mesh = scene.meshes[m];
        if (e < 0 || e >= mesh.elementCount()) finding("truth: element id out of range", double(e));
        if (!(depth > 0.0) || !std::isfinite(depth)) finding("truth: depth not positive and finite", depth);
        const double xi = image.parent[2 * i], eta = image.parent[2 * i + 1];
        const bool inside = dispatchElement(mesh.type, [&]<ElementType T>() {
            return insideParentDomain<T>(xi, eta, o.domain_tolerance + 1e-9);
        });
        if (!inside) finding("truth: parent coordinate outside the parent domain", xi, eta);
        if (!geometric) continue;
        // eq. 19 at the reported parent coordinate, through the camera (eq. 12), must land on the
        // sub-sample nearest the pixel centre: index S/2 at u - 1/2 + (2k + 1) / (2S).
        const Vec3 x = surfacePoint(mesh, e, xi, eta, mesh.displacements.empty() ? -1 : frame);
        const auto px = camera.project(x);
        const double u = double(i % camera.width()) - 0.5 + (2 * (S / 2) + 1) / (2.0 * S);
        const double v = double(i / camera.width()) - 0.5 + (2 * (S / 2) + 1) / (2.0 * S);
        if (!px) finding("truth: surface point is behind the camera", x.z());
        const double error = (*px - Vec2(u, v)).norm();
        if (!(error < 1e-5)) finding("truth: surface point does not project onto its sub-sample (px)", error);
        const double z = camera.toCamera(x).z();
        if (!(std::abs(z - depth) <= 1e-9 * std::max(1.0, z)))
            finding("truth: depth differs from the surface point's camera z", depth, z);
    }
}

void bitIdentical(const Image& a, const Image& b) {
    const auto same = [](const auto& x, const auto& y) {
        return x.size() == y.size() &&
               (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
    };
    if (!same(a.values, b.values) || !same(a.depth, b.depth) || !same(a.mesh_id, b.mesh_id) ||
        !same(a.element_id, b.element_id) || !same(a.parent, b.parent)) {
        if (std::getenv("DICRASTER_FUZZ_DUMP"))
            for (std::size_t k = 0; k < a.values.size() && k < b.values.size(); ++k)
                if (std::memcmp(&a.values[k], &b.values[k], sizeof(double)) != 0)
                    std::fprintf(stderr, "  value %zu: %.17g vs %.17g\n", k, a.values[k], b.values[k]);
        finding("image differs between thread counts / tile sizes");
    }
}

// Open findings, each with its input in regressions/open/scene_render/ (README.md). With
// DICRASTER_FUZZ_SKIP_OPEN set (`make fuzz` sets it) inputs that could only find them again are
// skipped, so that a run goes on to the next finding; the replay tests run without it. Delete a
// filter once Core is fixed and its input has moved to regressions/scene_render/.
[[maybe_unused]] bool skipOpen() {  // no open finding needs a filter at present
    static const bool skip = std::getenv("DICRASTER_FUZZ_SKIP_OPEN") != nullptr;
    return skip;
}

// DICRASTER_FUZZ_DUMP=1: print the decoded scene, to turn a finding into a precise report.
void dump(const Scene& scene, const Camera& c, const RenderOptions& o, int frame) {
    if (!std::getenv("DICRASTER_FUZZ_DUMP")) return;
    const auto& k = c.intrinsics();
    std::fprintf(stderr, "camera %dx%d fx %.17g fy %.17g cx %.17g cy %.17g skew %.17g\n", c.width(),
                 c.height(), k.fx, k.fy, k.cx, k.cy, k.skew);
    const Mat3& R = c.pose().R;
    const Vec3& t = c.pose().t;
    std::fprintf(stderr, "  R [%.17g %.17g %.17g; %.17g %.17g %.17g; %.17g %.17g %.17g] t [%.17g %.17g %.17g]\n",
                 R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2), t.x(),
                 t.y(), t.z());
    std::fprintf(stderr, "  distortion");
    for (double d : c.distortion().coefficients()) std::fprintf(stderr, " %.17g", d);
    std::fprintf(stderr, "\noptions S %d tile %d threads %d background %.17g cull %d hull %d truth %d simd %d "
                 "tol %.3g %.3g %.3g %.3g it %d frame %d\n", o.subsampling, o.tile_size, o.threads,
                 o.background, o.cull_back_faces, o.adaptive_hull, o.truth, o.simd, o.step_tolerance,
                 o.residual_tolerance_px, o.det_tolerance, o.domain_tolerance, o.max_newton_iterations, frame);
    for (const Mesh& m : scene.meshes) {
        std::fprintf(stderr, "mesh %s, %zu nodes, shader %zu:", std::string(elementName(m.type)).c_str(),
                     m.points.size() / 3, m.shader.index());
        if (const auto* n = std::get_if<NodalShader>(&m.shader)) {
            std::fprintf(stderr, " channels %d values", n->channels);
            for (double v : n->values) std::fprintf(stderr, " %.17g", v);
        } else if (const auto* a = std::get_if<AnalyticShader>(&m.shader)) {
            std::fprintf(stderr, " function %d domain %d p", int(a->function), int(a->domain));
            for (double p : a->parameters) std::fprintf(stderr, " %.17g", p);
        } else if (const auto* t = std::get_if<TextureShader>(&m.shader)) {
            std::fprintf(stderr, " kernel %d evaluation %d texture %dx%dx%d", int(t->kernel),
                         int(t->evaluation), t->texture->width(), t->texture->height(), t->texture->channels());
        }
        const std::vector<double>* uv = nullptr;
        if (const auto* t = std::get_if<TextureShader>(&m.shader)) uv = &t->uv;
        if (const auto* a = std::get_if<AnalyticShader>(&m.shader)) uv = &a->uv;
        if (uv) {
            std::fprintf(stderr, "\n  uv");
            for (double v : *uv) std::fprintf(stderr, " %.17g", v);
        }
        std::fprintf(stderr, "\n  points");
        for (double p : m.points) std::fprintf(stderr, " %.17g", p);
        std::fprintf(stderr, "\n  connectivity");
        for (auto i : m.connectivity) std::fprintf(stderr, " %lld", static_cast<long long>(i));
        std::fprintf(stderr, "\n  %zu displacement frames\n", m.displacements.size());
    }
}

void run(FuzzInput& in) {
    RenderOptions o;
    o.subsampling = in.chance(2) ? in.intIn(-1, 1) * 65 : in.intIn(1, 4);
    o.tile_size = in.chance(50) ? 0 : in.intIn(in.chance(2) ? -1 : 1, 16);
    o.threads = in.chance(20) ? 2 : 1;  // threads are TSan's (make tsan); 2 here reach the arena
    o.background = in.value(0, 1);
    o.cull_back_faces = in.flag();
    o.adaptive_hull = !in.chance(20);
    o.truth = in.flag();
    o.simd = !in.chance(30);
    if (in.chance(8)) {
        o.step_tolerance = in.value(0, 1e-6);
        o.residual_tolerance_px = in.value(0, 1e-3);
        o.det_tolerance = in.value(0, 1);
        o.domain_tolerance = in.value(0, 0.1);
        o.max_newton_iterations = in.intIn(0, 40);
    }
    const Camera camera = decodeCamera(in);

    Scene scene;
    Range range;
    const ShaderChoice shared = decodeShaderChoice(in);
    const int meshes = in.intIn(1, 3);
    for (int m = 0; m < meshes; ++m) {
        Mesh& mesh = scene.meshes.emplace_back();
        mesh.type = static_cast<ElementType>(in.intIn(0, 4));
        if (in.chance(75)) structuredPlate(in, mesh);
        else randomMesh(in, mesh);
        mutate(in, mesh);
        if (mesh.type != ElementType::Tri3 && mesh.type != ElementType::Quad4) range.known = false;
        const int frames = in.chance(30) ? in.intIn(1, 3) : 0;
        for (int f = 0; f < frames; ++f) {
            auto& d = mesh.displacements.emplace_back(in.chance(3) ? mesh.points.size() + 1 : mesh.points.size());
            for (double& u : d) u = in.value(-0.05, 0.05);
        }
        const ShaderChoice own = in.chance(10) ? decodeShaderChoice(in) : shared;
        Range shaderRange;
        mesh.shader = decodeShader(in, own, mesh.points.size() / 3, shaderRange);
        if (own.kind == 0 && mesh.type != ElementType::Tri3 && mesh.type != ElementType::Quad4)
            shaderRange.known = false;  // quadratic shape functions overshoot
        range.known = range.known && shaderRange.known;
        if (shaderRange.lo <= shaderRange.hi) range.add(shaderRange.lo), range.add(shaderRange.hi);
    }
    if (!range.known) range = Range{.known = false};
    const int frame = in.chance(5) ? in.intIn(-1, 4) : in.intIn(0, std::max(0, scene.frameCount() - 1));
    const int cancel_after = in.chance(10) ? in.intIn(0, 3) : -1;
    const bool differential = in.chance(10);

    dump(scene, camera, o, frame);
    const Renderer renderer(camera, o);
    int calls = 0;
    const ProgressCallback progress = [&](double fraction) {
        if (!(fraction >= 0.0 && fraction <= 1.0)) finding("progress fraction outside [0, 1]", fraction);
        return cancel_after < 0 || calls++ < cancel_after;
    };
    const RenderResult result = renderer.render(scene, frame, progress);
    checkImage(scene, camera, o, frame, result.image, range);
    if (differential) {
        RenderOptions other = o;
        other.threads = 3 - o.threads;
        other.tile_size = o.tile_size == 0 ? 1 + (frame & 7) : 0;
        bitIdentical(result.image, Renderer(camera, other).render(scene, frame).image);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    FuzzInput in(data, size);
    try {
        run(in);
    } catch (const InputError&) {
    } catch (const Cancelled&) {
    } catch (const std::exception& e) {
        finding(e.what());  // bad_alloc, length_error, out_of_range...: not a validated refusal
    }
    return 0;
}
