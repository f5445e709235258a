// Shared pieces of dicraster-bench: statistics, timing, scenes of the paper's benchmarks (sec. 5).
#pragma once

#include <dicraster/render.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace dicraster::bench {

struct Stats {
    double median = 0, mad = 0;
};

inline Stats medianMad(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const double med = v[v.size() / 2];
    for (double& x : v) x = std::fabs(x - med);
    std::sort(v.begin(), v.end());
    return {med, v[v.size() / 2]};
}

inline double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Options {
    int runs = 11;
    bool simd = true;
    bool depth_ablation = false;  // Benchmark 1 also times DepthTest::Always, interleaved
    int threads = 1;
    std::string element;  // empty: all element types
    bool wants(ElementType t) const { return element.empty() || element == elementName(t); }
    std::string shader;   // Benchmark 1: empty, or one of nodal, crdirect, crlutlerp
    bool wantsShader(const char* key) const { return shader.empty() || shader == key; }
    // Benchmark 4
    int frames = 64;
    int dic_runs = 3;                    // repeats per (mode, threads): each is a whole sequence
    std::vector<int> threads_list{1, 2};
    std::string format = "bmp";          // bmp or png (cv::imwrite)
    std::string out_dir = "dicraster-bench-out";
    bool keep_images = false;
    // --compare-riley: scenes go to out_dir/riley, the script runs in the venv's python
    bool compare_riley = false;
    std::string riley_venv = "build/riley-venv";
    std::string riley_script;            // default: the source tree's riley/riley_bench.py
    int riley_runs = 0;                  // 0: same as runs
    std::string target;                  // --target: Highway's dispatch restricted to it (empty: the best)
};

// One measured row, for --json (bench_report.cpp). median/mad in seconds of the timed quantity
// named by `timed` (end-to-end, raster, geometry); mpx is the throughput the table prints.
struct Row {
    std::string benchmark, element, shader, config, timed = "end-to-end";
    double median = 0, mad = 0, mpx = 0, mpx_mad = 0;
    std::string error_name;
    double error = 0;
    std::vector<std::pair<std::string, double>> extra;  // further columns (raster_ms, MNodes/s, ...)
};
void record(Row row);
const std::vector<Row>& recorded();
std::string cpuModel();
int coreCount();
// "<CPU model>, <kernels>": the processor and the kernels a table's rows ran on (the SIMD target
// Highway dispatches to, or the scalar reference), printed in every table's header.
std::string machineTag(bool simd);
bool writeJson(const std::string& path, const std::string& command);

// --compare-riley (bench_riley.cpp): each benchmark exports the scene it timed, with our image
// and our end-to-end median, as files the Python side reads; runRileyComparison() runs it last.
void exportForRiley(const Options& o, const std::string& case_name, const std::string& benchmark, const Mesh& mesh,
                    const Camera& camera, const Image& ours, const Stats& ours_total, const Stats& ours_raster);
int runRileyComparison(const Options& o);
// The pieces exportForRiley is made of, for benchmarks that use riley's images themselves
// (bench_accuracy.cpp): a venv with riley exists; one case directory (scene.json at `subsampling`,
// the mesh, its shader, our image as ours.npy), false after a note for a camera riley cannot model;
// riley_bench.py over case directories, appending to `results` (its exit status).
bool rileyAvailable(const Options& o);
bool writeRileyCase(const std::string& case_dir, const std::string& case_name, const std::string& benchmark,
                    const Mesh& mesh, const Camera& camera, const Image& ours, int subsampling);
int runRileyScript(const Options& o, const std::vector<std::string>& case_dirs, const std::string& results, int runs,
                   const std::string& extra_args = "");

// The paper's common set-up for Benchmarks 1-3 (sec. 5.1): 1600 x 1000 sensor, 5.3 um pixels,
// 50 mm lens, principal point at the centre.
constexpr int kSensorWidth = 1600, kSensorHeight = 1000;
constexpr double kFocalPx = 50e-3 / 5.3e-6;
inline Camera paperCamera(const Pose& pose = {}) {
    return Camera(kSensorWidth, kSensorHeight,
                  Intrinsics{kFocalPx, kFocalPx, (kSensorWidth - 1) / 2.0, (kSensorHeight - 1) / 2.0, 0.0}, pose);
}

inline RenderOptions benchOptions(const Options& o) {
    RenderOptions opt;
    opt.threads = o.threads;
    opt.simd = o.simd;
    return opt;
}

constexpr ElementType kAllElements[] = {ElementType::Tri3, ElementType::Tri6, ElementType::Quad4,
                                        ElementType::Quad8, ElementType::Quad9};

// A speckle texture: random smooth dots (0-255 grey levels), fixed seed. Texels are rounded to
// integers so that the identical texture can be handed to riley-raster as 8-bit storage.
inline std::shared_ptr<Texture> speckle(int n, unsigned seed) {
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
    for (double& v : t) v = std::round(v);
    return std::make_shared<Texture>(n, n, 1, std::move(t));
}

// A structured patch of nx x ny cells over the unit square, mapped by `place`, with exactly the
// nodes each element type uses (corners only for tri3/quad4; no centre nodes for quad8).
// Nodes run counter-clockwise in (s, t); `uv` receives (s, t) per node.
inline Mesh structuredPatch(ElementType type, int nx, int ny, const std::function<Vec3(double, double)>& place,
                            std::vector<double>* uv = nullptr) {
    const bool quadratic = type == ElementType::Tri6 || type == ElementType::Quad8 || type == ElementType::Quad9;
    const int step = quadratic ? 2 : 1;
    const int lx = step * nx + 1, ly = step * ny + 1;
    std::vector<std::int64_t> id(static_cast<std::size_t>(lx) * ly, -1);
    auto needed = [&](int i, int j) {
        if (type != ElementType::Quad8) return true;
        return !(i % 2 == 1 && j % 2 == 1);  // quad8 has no centre node
    };
    Mesh mesh;
    mesh.type = type;
    for (int j = 0; j < ly; ++j)
        for (int i = 0; i < lx; ++i) {
            if (!needed(i, j)) continue;
            const double s = double(i) / (lx - 1), t = double(j) / (ly - 1);
            const Vec3 p = place(s, t);
            id[static_cast<std::size_t>(j) * lx + i] = mesh.nodeCount();
            mesh.points.insert(mesh.points.end(), {p.x(), p.y(), p.z()});
            if (uv) uv->insert(uv->end(), {s, t});
        }
    auto at = [&](int i, int j) { return id[static_cast<std::size_t>(j) * lx + i]; };
    auto& k = mesh.connectivity;
    for (int cj = 0; cj < ny; ++cj)
        for (int ci = 0; ci < nx; ++ci) {
            const int i = step * ci, j = step * cj, e = step;
            const auto a = at(i, j), b = at(i + e, j), c = at(i + e, j + e), d = at(i, j + e);
            switch (type) {
                case ElementType::Tri3: k.insert(k.end(), {a, b, c, a, c, d}); break;
                case ElementType::Quad4: k.insert(k.end(), {a, b, c, d}); break;
                case ElementType::Tri6: {
                    const auto ab = at(i + 1, j), bc = at(i + 2, j + 1), ac = at(i + 1, j + 1);
                    const auto cd = at(i + 1, j + 2), da = at(i, j + 1);
                    k.insert(k.end(), {a, b, c, ab, bc, ac, a, c, d, ac, cd, da});
                    break;
                }
                case ElementType::Quad8:
                case ElementType::Quad9: {
                    k.insert(k.end(), {a, b, c, d, at(i + 1, j), at(i + 2, j + 1), at(i + 1, j + 2), at(i, j + 1)});
                    if (type == ElementType::Quad9) k.push_back(at(i + 1, j + 1));
                    break;
                }
            }
        }
    return mesh;
}

// Concatenates a patch into a mesh (nodes not merged: patch seams share positions bit for bit).
inline void appendPatch(Mesh& into, const Mesh& patch) {
    const auto offset = into.nodeCount();
    into.points.insert(into.points.end(), patch.points.begin(), patch.points.end());
    for (auto c : patch.connectivity) into.connectivity.push_back(c + offset);
}

// A w x h plate in z = 0 with a central hole of radius r, as the paper's plate: four transfinite
// patches, each blending one outer edge (t = 0) with the facing arc of the hole (t = 1), so the
// elements are curved; along_w / along_h elements along the long / short edges, `radial` from
// edge to hole. Nodes counter-clockwise about +z. Geometry only: the caller adds the shader.
inline Mesh holePlate(ElementType type, double w, double h, double r, int along_w, int along_h, int radial) {
    const Vec3 corner[5] = {{-w / 2, -h / 2, 0}, {w / 2, -h / 2, 0}, {w / 2, h / 2, 0}, {-w / 2, h / 2, 0},
                            {-w / 2, -h / 2, 0}};
    double angle[5];
    for (int k = 0; k < 4; ++k) angle[k] = std::atan2(corner[k].y(), corner[k].x());
    angle[4] = angle[0] + 2 * M_PI;
    const int along[4] = {along_w, along_h, along_w, along_h};
    Mesh m;
    m.type = type;
    for (int k = 0; k < 4; ++k)
        appendPatch(m, structuredPatch(type, along[k], radial, [&](double s, double t) {
            const double a = (1 - s) * angle[k] + s * angle[k + 1];
            const Vec3 hole(r * std::cos(a), r * std::sin(a), 0.0);
            return Vec3((1 - t) * ((1 - s) * corner[k] + s * corner[k + 1]) + t * hole);
        }));
    return m;
}

// A cube-sphere: each cube face an n x n patch projected onto the sphere of `radius` (midside and
// centre nodes too, so quadratic elements are curved), outward normals, per-face texture
// coordinates in [0.3, 0.7], Catmull-Rom texture shading with `evaluation` (Benchmark 3 and the
// accuracy report's sphere).
inline Mesh cubeSphere(ElementType type, int n, double radius, const std::shared_ptr<Texture>& tex,
                       KernelEvaluation evaluation) {
    Mesh sphere;
    sphere.type = type;
    TextureShader shader;
    shader.texture = tex;
    shader.kernel = TextureKernel::CatmullRom;
    shader.evaluation = evaluation;
    const Vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const Vec3& nrm : normals) {
        const Vec3 u = (std::fabs(nrm.x()) > 0.5 ? Vec3(0, 1, 0) : Vec3(1, 0, 0)).cross(nrm).normalized();
        const Vec3 v = nrm.cross(u);  // u x v = n: counter-clockwise in (u, v) faces outwards
        std::vector<double> uv;
        Mesh face = structuredPatch(type, n, n, [&](double s, double t) {
            return Vec3(radius * (nrm + (2 * s - 1) * u + (2 * t - 1) * v).normalized());
        }, &uv);
        appendPatch(sphere, face);
        for (std::size_t i = 0; i < uv.size(); ++i) shader.uv.push_back(0.3 + 0.4 * uv[i]);
    }
    sphere.shader = shader;
    return sphere;
}

}  // namespace dicraster::bench
