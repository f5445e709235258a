// dicraster-bench: the reference paper's performance benchmarks (sec. 5), each reporting median +-
// MAD over repeated runs and the error of what was rendered. Not a test: it times.
//   --benchmark 1   raster loop, full-sensor single elements (sec. 5.2)
//   --benchmark 2   geometry preparation, ~1e5-element plates (sec. 5.3)
//   --benchmark 3   adaptive hull x SIMD ablation, ~2000-element spheres (sec. 5.4)
#include "bench_common.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>

namespace dicraster::bench {
int benchmarkRaster(const Options& o);
int benchmarkGeometry(const Options& o);
int benchmarkAblation(const Options& o);
}  // namespace dicraster::bench

int main(int argc, char** argv) {
    using namespace dicraster::bench;
    Options o;
    std::set<int> which;
    for (int i = 1; i < argc; ++i) {
        auto next = [&] { return i + 1 < argc ? argv[++i] : nullptr; };
        const char* a = argv[i];
        const char* v = nullptr;
        if (!std::strcmp(a, "--runs") && (v = next())) o.runs = std::max(1, std::atoi(v));
        else if (!std::strcmp(a, "--threads") && (v = next())) o.threads = std::max(0, std::atoi(v));
        else if (!std::strcmp(a, "--scalar")) o.simd = false;
        else if (!std::strcmp(a, "--element") && (v = next())) o.element = v;
        else if (!std::strcmp(a, "--benchmark") && (v = next())) which.insert(std::atoi(v));
        else {
            std::fprintf(stderr,
                         "usage: %s [--benchmark 1|2|3]... [--runs N] [--threads N] [--scalar] "
                         "[--element tri3|tri6|quad4|quad8|quad9]\n", argv[0]);
            return 2;
        }
    }
    if (which.empty()) which = {1, 2, 3};
    std::printf("dicraster-bench; SIMD targets of this machine (best first):");
    for (const auto& t : dicraster::simdTargets()) std::printf(" %s", t.c_str());
    std::printf("\n");
    int rc = 0;
    if (which.count(1)) rc |= benchmarkRaster(o);
    if (which.count(2)) rc |= benchmarkGeometry(o);
    if (which.count(3)) rc |= benchmarkAblation(o);
    return rc;
}
