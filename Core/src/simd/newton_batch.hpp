// The projected-residual Newton solve (eq. 26-27) over a batch of sensor points, SIMD across
// points (sec. 3.5): the "Newton batch" stage between hull compaction and the converged batch.
//
// solveProjectedResidual (dicraster/inverse_map.hpp) is the scalar reference: same seeds, same
// stopping and acceptance rules, so the two agree to rounding (FMA contraction) — tested to 1e-12.
#pragma once

#include <dicraster/element.hpp>
#include <dicraster/inverse_map.hpp>

#include <cstddef>
#include <vector>

namespace dicraster::detail {

// Structure of arrays, one entry per candidate sensor point. Capacity is kept a multiple of the
// widest SIMD vector (8 doubles), plus two more, so that kernels may read and write two whole
// vectors past `count`.
struct NewtonBatch {
    static constexpr std::size_t kPad = 16;
    std::size_t count = 0;
    std::vector<std::size_t> sample;  // tile-local sub-sample index
    std::vector<double> xn, yn;       // target normalised coordinate
    std::vector<double> xi, eta;      // in: seed, out: solution
    std::vector<double> depth;        // out: W at the solution
    std::vector<double> converged;    // out: 1 accepted by the residual/det criteria, 0 failed,
                                      // -1 escaped (the root is off the element: no retry)

    void clear() { count = 0; }
    void reserve(std::size_t n) {
        const std::size_t cap = (n + 7) / 8 * 8 + kPad;
        if (xn.size() >= cap) return;
        for (auto* v : {&xn, &yn, &xi, &eta, &depth, &converged}) v->resize(cap, 0.0);
        sample.resize(cap, 0);
    }
    void push(std::size_t s, double x, double y, double seed_xi, double seed_eta) {
        sample[count] = s, xn[count] = x, yn[count] = y, xi[count] = seed_xi, eta[count] = seed_eta;
        ++count;
    }
};

// Solves every entry of `batch` in place with the best SIMD target of this machine.
template <ElementType T>
void solveNewtonBatch(const ClipNodes<T>& nodes, const NewtonSettings& settings, NewtonBatch& batch);

// The same with the scalar reference, entry by entry (RenderOptions::simd = false).
template <ElementType T>
void solveNewtonBatchScalar(const ClipNodes<T>& nodes, const NewtonSettings& settings, NewtonBatch& batch) {
    for (std::size_t k = 0; k < batch.count; ++k) {
        const InverseMapResult r =
            solveProjectedResidual<T>(nodes, batch.xn[k], batch.yn[k], batch.xi[k], batch.eta[k], settings);
        batch.xi[k] = r.xi, batch.eta[k] = r.eta, batch.depth[k] = r.depth;
        batch.converged[k] = r.converged ? 1.0 : (r.escaped ? -1.0 : 0.0);
    }
}

}  // namespace dicraster::detail
