// --compare-riley: the identical Benchmark 1 and 3 scenes rendered by the reference renderer
// (PyPI riley-raster, sec. 5 of the paper) in the same run, timed the same way (median +- MAD of
// whole render calls, one thread), with the throughput ratio and the image difference per case.
//
// Exchange by files: each case directory under <out>/riley/ holds scene.json (camera, element,
// shader), points/connectivity/values/uv .npy, the 8-bit texture as .npy and our image ours.npy;
// riley/riley_bench.py renders it with riley.raster() right after our timing of that case (same
// load on a shared machine) and appends a line to results.tsv; the table is printed at the end.
//
// Convention alignment (worked out from riley's camera and texture code, checked on every case by
// the image difference; README.md):
//   pixels   riley's sub-sample k of pixel i sits at x = i + (2k+1)/(2S) (eq. 14) with the principal
//            point fixed at W/2; ours at i - 1/2 + (2k+1)/(2S) with cx. The two give the same ray
//            exactly when our cx = (W-1)/2, cy = (H-1)/2 (paperCamera()), so pixel (i, j) of both
//            images sees the same point; no resampling.
//   pose     riley's camera is OpenGL-style (looks down -z, y up) with a camera-to-world rotation
//            M = Rz(a) Ry(b) Rx(g) and position C: M = R^T diag(1, -1, -1), C = -R^T t.
//   texture  riley samples texel column u (w - 1) (texel centres at u = i / (w - 1)); ours at
//            s w - 1/2 (centres at (i + 1/2) / w): u = (s w - 1/2) / (w - 1), likewise v. The map
//            is affine, so applying it to the nodal uv gives the same interpolated coordinate.
#include "bench_common.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#ifndef DICRASTER_BENCH_RILEY_SCRIPT
#define DICRASTER_BENCH_RILEY_SCRIPT "riley/riley_bench.py"
#endif

namespace dicraster::bench {
namespace fs = std::filesystem;
namespace {

struct Exported {
    std::string name, benchmark, element, shader;
    int pixels = 0;
    Stats total, raster;
};
std::vector<Exported>& exported() {
    static std::vector<Exported> e;
    return e;
}
// Set when the script could not run (riley missing from the venv): later cases are not tried.
std::string& failure() {
    static std::string f;
    return f;
}
bool& alignmentChecked() {
    static bool done = false;
    return done;
}
fs::path rileyRoot(const Options& o) { return fs::path(o.out_dir) / "riley"; }
fs::path rileyPython(const Options& o) { return fs::path(o.riley_venv) / "bin" / "python"; }

// NumPy .npy version 1.0: magic, header length, a dict literal padded to 64 bytes, raw data.
void writeNpy(const fs::path& path, const char* descr, const std::vector<std::size_t>& shape, const void* data,
              std::size_t bytes) {
    std::string shp = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) shp += std::to_string(shape[i]) + (shape.size() == 1 ? "," : i + 1 < shape.size() ? ", " : "");
    shp += ")";
    std::string header = "{'descr': '" + std::string(descr) + "', 'fortran_order': False, 'shape': " + shp + ", }";
    const std::size_t total = 10 + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header += '\n';
    std::ofstream f(path, std::ios::binary);
    f.write("\x93NUMPY\x01\x00", 8);
    const std::uint16_t len = static_cast<std::uint16_t>(header.size());
    f.write(reinterpret_cast<const char*>(&len), 2);
    f.write(header.data(), static_cast<std::streamsize>(header.size()));
    f.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
}

void writeImage(const fs::path& path, const Image& im) {
    writeNpy(path, "<f8", {std::size_t(im.height), std::size_t(im.width)}, im.values.data(),
             im.values.size() * sizeof(double));
}

const char* rileyMeshType(ElementType t) {
    switch (t) {
        case ElementType::Tri3: return "tri3opt";  // riley's direct (undistorted) tri3 path
        case ElementType::Tri6: return "tri6";
        case ElementType::Quad4: return "quad4";
        case ElementType::Quad8: return "quad8";
        case ElementType::Quad9: return "quad9";
    }
    return "";
}

}  // namespace

bool rileyAvailable(const Options& o) { return fs::exists(rileyPython(o)); }

bool writeRileyCase(const std::string& case_dir, const std::string& case_name, const std::string& benchmark,
                    const Mesh& mesh, const Camera& camera, const Image& ours, int subsampling) {
    const auto& K = camera.intrinsics();
    if (std::fabs(K.cx - (camera.width() - 1) / 2.0) > 1e-12 || std::fabs(K.cy - (camera.height() - 1) / 2.0) > 1e-12 ||
        K.skew != 0.0 || camera.isDistorted()) {
        std::printf("  [riley] %s: not exported (riley's principal point is the sensor centre; no skew/distortion)\n",
                    case_name.c_str());
        return false;
    }
    const fs::path dir = case_dir;
    fs::create_directories(dir);
    const auto n = static_cast<std::size_t>(mesh.nodeCount());
    const auto per = static_cast<std::size_t>(nodeCount(mesh.type));
    writeNpy(dir / "points.npy", "<f8", {n, 3}, mesh.points.data(), mesh.points.size() * sizeof(double));
    writeNpy(dir / "connectivity.npy", "<i8", {mesh.connectivity.size() / per, per}, mesh.connectivity.data(),
             mesh.connectivity.size() * sizeof(std::int64_t));
    writeImage(dir / "ours.npy", ours);
    std::string shader = "nodal", evaluation = "direct";
    if (const auto* s = std::get_if<NodalShader>(&mesh.shader)) {
        writeNpy(dir / "values.npy", "<f8", {n}, s->values.data(), s->values.size() * sizeof(double));
    } else if (const auto* s = std::get_if<TextureShader>(&mesh.shader)) {
        shader = "texture";
        evaluation = s->evaluation == KernelEvaluation::Direct ? "direct"
                     : s->evaluation == KernelEvaluation::LookupLerp ? "lut_lerp" : "lut";
        writeNpy(dir / "uv.npy", "<f8", {n, 2}, s->uv.data(), s->uv.size() * sizeof(double));
        const Texture& tex = *s->texture;
        std::vector<std::uint8_t> texels(tex.texels().size());
        for (std::size_t i = 0; i < texels.size(); ++i)
            texels[i] = static_cast<std::uint8_t>(std::clamp(tex.texels()[i], 0.0, 255.0));
        writeNpy(dir / "texture.npy", "|u1", {std::size_t(tex.height()), std::size_t(tex.width())}, texels.data(),
                 texels.size());
    }
    const Mat3 R = camera.pose().R;
    const Vec3 t = camera.pose().t;
    std::ofstream js(dir / "scene.json");
    char buf[2048];
    std::snprintf(buf, sizeof buf,
                  "{\"case\": \"%s\", \"benchmark\": \"%s\", \"element\": \"%s\", \"riley_mesh_type\": \"%s\", "
                  "\"width\": %d, \"height\": %d, \"fx\": %.17g, \"fy\": %.17g, \"cx\": %.17g, \"cy\": %.17g, "
                  "\"R\": [%.17g, %.17g, %.17g, %.17g, %.17g, %.17g, %.17g, %.17g, %.17g], "
                  "\"t\": [%.17g, %.17g, %.17g], \"subsampling\": %d, \"background\": 0.0, "
                  "\"shader\": \"%s\", \"kernel\": \"catmull_rom\", \"evaluation\": \"%s\"}\n",
                  case_name.c_str(), benchmark.c_str(), std::string(elementName(mesh.type)).c_str(),
                  rileyMeshType(mesh.type), camera.width(), camera.height(), K.fx, K.fy, K.cx, K.cy, R(0, 0), R(0, 1),
                  R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2), t.x(), t.y(), t.z(), subsampling,
                  shader.c_str(), evaluation.c_str());
    js << buf;
    return true;
}

int runRileyScript(const Options& o, const std::vector<std::string>& case_dirs, const std::string& results, int runs,
                   const std::string& extra_args) {
    const std::string script = o.riley_script.empty() ? DICRASTER_BENCH_RILEY_SCRIPT : o.riley_script;
    std::string cmd = "'" + rileyPython(o).string() + "' '" + script + "' --runs " + std::to_string(runs) +
                      " --results '" + results + "' " + extra_args;
    for (const auto& d : case_dirs) cmd += " '" + d + "'";
    std::fflush(stdout);
    return std::system(cmd.c_str());
}

void exportForRiley(const Options& o, const std::string& case_name, const std::string& benchmark, const Mesh& mesh,
                    const Camera& camera, const Image& ours, const Stats& ours_total, const Stats& ours_raster) {
    if (!rileyAvailable(o) || !failure().empty()) return;  // runRileyComparison says why
    const fs::path root = rileyRoot(o), dir = root / case_name;
    if (exported().empty()) {
        fs::remove(root / "results.tsv");
        fs::remove(root / "alignment.txt");
    }
    if (!writeRileyCase(dir.string(), case_name, benchmark, mesh, camera, ours, 1)) return;
    const std::string shader = std::holds_alternative<NodalShader>(mesh.shader) ? "nodal" : "texture";
    const auto* tex = std::get_if<TextureShader>(&mesh.shader);
    // riley renders the case now, right after our timing of it: on a shared machine the load
    // changes over minutes, and a ratio is only fair between timings taken under the same load.
    std::string extra;
    if (tex && !alignmentChecked()) {
        alignmentChecked() = true;
        extra = "--alignment '" + (root / "alignment.txt").string() + "'";
    }
    const int runs = o.riley_runs > 0 ? o.riley_runs : o.runs;
    if (const int rc = runRileyScript(o, {dir.string()}, (root / "results.tsv").string(), runs, extra); rc != 0) {
        const std::string script = o.riley_script.empty() ? DICRASTER_BENCH_RILEY_SCRIPT : o.riley_script;
        failure() = script + " exited with status " + std::to_string(rc) + " (riley-raster missing from the venv?)";
        return;
    }
    const std::string evaluation = !tex ? "" : tex->evaluation == KernelEvaluation::Direct ? "direct" : "lut";
    exported().push_back({case_name, benchmark, std::string(elementName(mesh.type)),
                          shader == "nodal" ? "nodal interp." : evaluation == "direct" ? "Catmull-Rom direct" : "Catmull-Rom LUT-lerp",
                          camera.width() * camera.height(), ours_total, ours_raster});
}

int runRileyComparison(const Options& o) {
    std::printf("\nComparison with riley-raster (the reference renderer), same scenes, same run, 1 thread [ours: %s]\n",
                machineTag(o.simd).c_str());
    if (!fs::exists(rileyPython(o))) {
        std::printf("  note: no virtual environment with riley-raster at %s: skipped. Create it with\n"
                    "    /usr/bin/python3 -m venv %s && %s/bin/pip install riley-raster\n"
                    "  or pass --riley-venv DIR.\n",
                    o.riley_venv.c_str(), o.riley_venv.c_str(), o.riley_venv.c_str());
        return 0;
    }
    if (!failure().empty()) {
        std::printf("  note: %s: comparison skipped\n", failure().c_str());
        return 0;
    }
    if (exported().empty()) {
        std::printf("  note: no scenes were compared (run Benchmark 1 and/or 3 with --compare-riley)\n");
        return 0;
    }
    const fs::path root = rileyRoot(o), results = root / "results.tsv";
    std::printf("riley-raster timed right after each of our cases (whole raster() calls, parallel=1, %d runs)\n",
                o.riley_runs > 0 ? o.riley_runs : o.runs);
    if (std::ifstream a(root / "alignment.txt"); a) {
        std::string text;
        std::getline(a, text);
        std::printf("  %s\n", text.c_str());
    }
    // case  median_s  mad_s  max_abs_diff  rms_diff  coverage_mismatch  interior_max_abs_diff  version
    std::map<std::string, std::vector<std::string>> got;
    std::ifstream in(results);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::vector<std::string> f;
        std::string x;
        while (std::getline(ls, x, '\t')) f.push_back(x);
        if (f.size() >= 8) got[f[0]] = f;
    }
    std::printf("%-22s %-20s %15s %15s %10s %10s %7s %8s %10s %10s %10s %8s\n", "case", "shader", "ours e2e [ms]",
                "riley [ms]", "ours MPx/s", "riley MPx/s", "e2e x", "raster x", "inner |d|", "max |d|", "RMS d",
                "cov.diff");
    double worst = 1e300;
    for (const auto& e : exported()) {
        const auto it = got.find(e.name);
        if (it == got.end()) {
            std::printf("%-22s (no riley result)\n", e.name.c_str());
            continue;
        }
        const auto& f = it->second;
        const double rmed = std::atof(f[1].c_str()), rmad = std::atof(f[2].c_str());
        const double maxd = std::atof(f[3].c_str()), rms = std::atof(f[4].c_str()), cov = std::atof(f[5].c_str());
        const double inner = std::atof(f[6].c_str());
        const double mpx = e.pixels / 1e6;
        // Ratio of throughputs, ours / riley: end-to-end against riley's whole raster() call, and
        // our raster loop alone against the same (an upper bound on what riley's loop would give).
        const double ratio = rmed / e.total.median, ratio_raster = rmed / e.raster.median;
        worst = std::min(worst, ratio);
        std::printf("%-22s %-20s %7.2f +- %5.2f %7.2f +- %5.2f %10.2f %10.2f %7.2f %8.2f %10.2e %10.2e %10.2e %8.0f\n",
                    e.name.c_str(), e.shader.c_str(), e.total.median * 1e3, e.total.mad * 1e3, rmed * 1e3, rmad * 1e3,
                    mpx / e.total.median, mpx / rmed, ratio, ratio_raster, inner, maxd, rms, cov);
        Row row{.benchmark = "riley", .element = e.element, .shader = e.shader, .config = "B" + e.benchmark + " riley-raster " + f[7],
                .timed = "whole raster() call", .median = rmed, .mad = rmad, .mpx = mpx / rmed,
                .mpx_mad = mpx * rmad / (rmed * rmed), .error_name = "max |ours - riley| >= 2 px inside both coverages",
                .error = inner};
        row.extra = {{"ours_end_to_end_median_s", e.total.median}, {"ours_raster_median_s", e.raster.median},
                     {"ratio_end_to_end", ratio}, {"ratio_raster", ratio_raster}, {"max_abs_diff", maxd}, {"rms_diff", rms},
                     {"coverage_mismatch_pixels", cov}};
        record(std::move(row));
    }
    std::printf("e2e x = our end-to-end throughput / riley's whole raster() call; raster x = our raster loop alone / "
                "the same. Smallest e2e ratio: %.2f\n", worst);
    std::printf("inner |d|: max |ours - riley| at least 2 px inside both coverages; max |d|, RMS d: over all pixels "
                "both cover (grey levels: texture 0-255, nodal field ~100), after aligning conventions; cov.diff: "
                "pixels one renderer covers and the other does not (silhouettes).\n");
    return 0;
}

}  // namespace dicraster::bench
