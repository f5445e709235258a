// dicraster-bench: the reference paper's performance benchmarks (sec. 5), each reporting median +-
// MAD over repeated runs and the error of what was rendered. Not a test: it times.
//   --benchmark 1         raster loop, full-sensor single elements (sec. 5.2)
//   --benchmark 2         geometry preparation, ~1e5-element plates (sec. 5.3)
//   --benchmark 3         adaptive hull x SIMD ablation, ~2000-element spheres (sec. 5.4)
//   --benchmark 4         DIC UQ thread scaling, stereo 2464 x 2056 at SS = 2, to memory and disk (sec. 5.5)
//   --benchmark roofline  FMA peak and bandwidth of this core, per-kernel flops/bytes against them
//   --benchmark accuracy  speed against error per element type and pathway (bench_accuracy.cpp);
//                         not in the default set
//   --benchmark static    a static ~1e5-element fixture prepared once per camera against every
//                         frame (bench_static.cpp); not in the default set
//   --compare-riley       Benchmarks 1 and 3 also rendered by riley-raster in the same run
//   --json FILE           every row, with the machine, as JSON
//   --target T            Highway's dispatch restricted to avx3, avx2 or sse4 (or the scalar
//                         reference kernels): an AVX-512 machine measures what an AVX2 one runs
#include "bench_common.hpp"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>

namespace dicraster::bench {
int benchmarkRaster(const Options& o);
int benchmarkGeometry(const Options& o);
int benchmarkAblation(const Options& o);
int benchmarkDic(const Options& o);
int benchmarkRoofline(const Options& o);
int benchmarkAccuracy(const Options& o);
int benchmarkStatic(const Options& o);
}  // namespace dicraster::bench

namespace {

const char* kUsage =
    "usage: %s [--benchmark 1|2|3|4|roofline|accuracy|static]... [--runs N] [--threads N] [--scalar]\n"
    "          [--target avx3|avx2|sse4|scalar] [--list-targets]\n"
    "          [--depth-ablation]\n"
    "          [--element tri3|tri6|quad4|quad8|quad9] [--shader nodal|crdirect|crlutlerp] [--json FILE] [--out DIR]\n"
    "          [--frames N] [--dic-runs N] [--threads-list 1,2,4] [--format bmp|png] [--keep-images]\n"
    "          [--compare-riley] [--riley-venv DIR] [--riley-script FILE] [--riley-runs N]\n"
    "Without --benchmark: 1, 2, 3, 4 and roofline. Benchmarks 1-3 use --threads (default 1), Benchmark 4\n"
    "--threads-list (default 1,2); --out (default dicraster-bench-out) holds Benchmark 4's images while it\n"
    "runs and the scenes exchanged with riley-raster; --riley-venv defaults to build/riley-venv.\n";

std::vector<int> parseList(const char* s) {
    std::vector<int> out;
    std::stringstream ss(s);
    std::string x;
    while (std::getline(ss, x, ','))
        if (std::atoi(x.c_str()) > 0) out.push_back(std::atoi(x.c_str()));
    return out;
}

}  // namespace

// The --target values this machine can run: the SIMD targets Highway has of avx3, avx2 and sse4
// (in its names AVX3, AVX2, SSE4), then the scalar reference kernels.
static std::vector<std::string> benchTargets() {
    std::vector<std::string> out;
    for (const auto& t : dicraster::simdTargets()) {
        std::string key;
        for (char c : t) key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (key == "avx3" || key == "avx2" || key == "sse4") out.push_back(key);
    }
    out.push_back("scalar");
    return out;
}

int main(int argc, char** argv) {
    using namespace dicraster::bench;
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // tables appear as they are measured, also in a log
    Options o;
    std::set<std::string> which;
    std::string json;
    bool list_targets = false;
    std::string command = argv[0];
    for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
    for (int i = 1; i < argc; ++i) {
        auto next = [&] { return i + 1 < argc ? argv[++i] : nullptr; };
        const char* a = argv[i];
        const char* v = nullptr;
        if (!std::strcmp(a, "--runs") && (v = next())) o.runs = std::max(1, std::atoi(v));
        else if (!std::strcmp(a, "--threads") && (v = next())) o.threads = std::max(0, std::atoi(v));
        else if (!std::strcmp(a, "--scalar")) o.simd = false;
        else if (!std::strcmp(a, "--target") && (v = next())) o.target = v;
        else if (!std::strcmp(a, "--list-targets")) list_targets = true;
        else if (!std::strcmp(a, "--depth-ablation")) o.depth_ablation = true;
        else if (!std::strcmp(a, "--element") && (v = next())) o.element = v;
        else if (!std::strcmp(a, "--shader") && (v = next()) &&
                 (!std::strcmp(v, "nodal") || !std::strcmp(v, "crdirect") || !std::strcmp(v, "crlutlerp")))
            o.shader = v;
        else if (!std::strcmp(a, "--benchmark") && (v = next())) which.insert(v);
        else if (!std::strcmp(a, "--json") && (v = next())) json = v;
        else if (!std::strcmp(a, "--out") && (v = next())) o.out_dir = v;
        else if (!std::strcmp(a, "--frames") && (v = next())) o.frames = std::max(1, std::atoi(v));
        else if (!std::strcmp(a, "--dic-runs") && (v = next())) o.dic_runs = std::max(1, std::atoi(v));
        else if (!std::strcmp(a, "--threads-list") && (v = next()) && !parseList(v).empty()) o.threads_list = parseList(v);
        else if (!std::strcmp(a, "--format") && (v = next()) && (!std::strcmp(v, "bmp") || !std::strcmp(v, "png"))) o.format = v;
        else if (!std::strcmp(a, "--keep-images")) o.keep_images = true;
        else if (!std::strcmp(a, "--compare-riley")) o.compare_riley = true;
        else if (!std::strcmp(a, "--riley-venv") && (v = next())) o.riley_venv = v;
        else if (!std::strcmp(a, "--riley-script") && (v = next())) o.riley_script = v;
        else if (!std::strcmp(a, "--riley-runs") && (v = next())) o.riley_runs = std::max(1, std::atoi(v));
        else {
            std::fprintf(stderr, kUsage, argv[0]);
            return 2;
        }
    }
    for (const auto& w : which)
        if (w != "1" && w != "2" && w != "3" && w != "4" && w != "roofline" && w != "accuracy" && w != "static") {
            std::fprintf(stderr, kUsage, argv[0]);
            return 2;
        }
    if (which.empty()) which = {"1", "2", "3", "4", "roofline"};
    if (o.target == "scalar") {
        o.simd = false;
    } else if (!o.target.empty()) {
        try {
            dicraster::restrictSimdTarget(o.target);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "dicraster-bench: --target: %s\n", e.what());
            return 2;
        }
    }
    try {
        (void)dicraster::activeSimdTarget();  // without --target, a bad DICRASTER_SIMD_TARGET shows here
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dicraster-bench: DICRASTER_SIMD_TARGET: %s\n", e.what());
        return 2;
    }
    if (list_targets) {  // what --target takes on this machine, widest first (make bench loops over them)
        for (const auto& t : benchTargets()) std::printf("%s\n", t.c_str());
        return 0;
    }
    std::printf("dicraster-bench on %s (%d logical cores); SIMD targets (best first):", cpuModel().c_str(), coreCount());
    for (const auto& t : dicraster::simdTargets()) std::printf(" %s", t.c_str());
    std::printf("; kernels: %s%s\n", o.simd ? ("SIMD " + dicraster::activeSimdTarget()).c_str() : "scalar reference",
                o.target.empty() ? "" : (" (--target " + o.target + ")").c_str());
    int rc = 0;
    try {
        if (which.count("1")) rc |= benchmarkRaster(o);
        if (which.count("2")) rc |= benchmarkGeometry(o);
        if (which.count("3")) rc |= benchmarkAblation(o);
        if (which.count("4")) rc |= benchmarkDic(o);
        if (which.count("roofline")) rc |= benchmarkRoofline(o);
        if (which.count("accuracy")) rc |= benchmarkAccuracy(o);  // uses riley's images itself
        if (which.count("static")) rc |= benchmarkStatic(o);
        if (o.compare_riley && which != std::set<std::string>{"accuracy"} && which != std::set<std::string>{"static"})
            rc |= runRileyComparison(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dicraster-bench: %s\n", e.what());
        rc = 1;
    }
    if (!json.empty()) {
        if (writeJson(json, command)) std::printf("\nwrote %s (%zu rows)\n", json.c_str(), recorded().size());
        else {
            std::fprintf(stderr, "dicraster-bench: cannot write %s\n", json.c_str());
            rc = 1;
        }
    }
    return rc;
}
