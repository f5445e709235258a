// ElementInverse (inverse_map.hpp): the raster loop's inverse map for one element, sensor point by
// sensor point, with the same pathway decision (whole element or sub-cells) as prepareScene.
#include <dicraster/inverse_map.hpp>

#include "element_preparation.hpp"

namespace dicraster {

template <ElementType T>
ElementInverse<T>::ElementInverse(const ClipNodes<T>& nodes, const NewtonSettings& settings, double domain_tolerance)
    : nodes_(nodes), settings_(settings), domain_tolerance_(domain_tolerance) {
    using namespace detail;
    // A unit camera: the seeds are affine maps of x_n, and the pathway decision does not depend on
    // the intrinsics (nothing is clipped to a sensor here).
    const Projector unit{1.0, 1.0, 0.0, 0.0, 0.0};
    RenderOptions options;
    options.cull_back_faces = false;  // every sheet: the nearest root is wanted, whichever way it faces
    PreparedElement<T> el;
    el.clip = nodes;
    const bern::Poly3 x = geometryPoly<T>(nodes);
    bool cells = !(x.w.min() > 0.0);
    if (!cells && !(ElementTraits<T>::kTriangle && linearGeometry(el))) {
        constexpr int n = ElementTraits<T>::kNodes;
        double N[n];
        ElementTraits<T>::shape(ElementTraits<T>::kCentroid[0], ElementTraits<T>::kCentroid[1], N);
        Vec3 xc = Vec3::Zero();
        for (int i = 0; i < n; ++i) xc += N[i] * Vec3(nodes.X[i], nodes.Y[i], nodes.W[i]);
        cells = foldSign(x, normalPoly(x), xc) == 0;
    }
    for (double& c : seed_) c = 0.0;
    seed_[2] = ElementTraits<T>::kCentroid[0], seed_[5] = ElementTraits<T>::kCentroid[1];
    if (!cells) {
        if (finishElement(el, unit, options)) std::copy(el.seed, el.seed + 6, seed_);
        return;
    }
    PreparedCells<T> built;
    Box2 box{kHuge, kHuge, -kHuge, -kHuge};
    CellStats st;
    buildCells<T>(el, CellMap{}, 0, unit, Frustum(), options, built, box, st);
    for (const auto& c : built) {
        Cell cell;
        cell.clip = c.el.clip;
        std::copy(c.el.seed, c.el.seed + 6, cell.seed);
        std::copy(c.map.m, c.map.m + 6, cell.map);
        cell.folded = c.folded;
        cells_.push_back(cell);
    }
}

template <ElementType T>
InverseMapResult ElementInverse<T>::solve(double xn, double yn) const {
    using namespace detail;
    auto start = [&](const double* sd, double& xi, double& eta) {
        affineStart<T>(sd, xn, yn, xi, eta);
    };
    auto full = [&](const ClipNodes<T>& clip, const double* sd, bool folded) {
        double sx, sy;
        start(sd, sx, sy);
        InverseMapResult r = solveProjectedResidual<T>(clip, xn, yn, sx, sy, settings_);
        if (!r.converged && !r.escaped) {
            r = solveProjectedResidual<T>(clip, xn, yn, ElementTraits<T>::kCentroid[0], ElementTraits<T>::kCentroid[1], settings_);
            for (const auto& f : fallbackSeeds<T>()) {
                if (r.converged) break;
                r = solveProjectedResidual<T>(clip, xn, yn, f[0], f[1], settings_);
            }
        }
        if (folded)
            for (const auto& f : foldSeeds<T>()) {
                const InverseMapResult q = solveProjectedResidual<T>(clip, xn, yn, f[0], f[1], settings_);
                if (q.converged && (!r.converged || q.depth < r.depth)) r = q;
            }
        return r;
    };
    if (cells_.empty()) {
        InverseMapResult r = full(nodes_, seed_, false);
        r.converged = r.converged && insideParentDomain<T>(r.xi, r.eta, domain_tolerance_);
        return r;
    }
    InverseMapResult best;
    for (const Cell& c : cells_) {
        InverseMapResult r = full(c.clip, c.seed, c.folded);
        if (!r.converged) {
            best.escaped = best.escaped || r.escaped;
            continue;
        }
        CellMap m;
        std::copy(c.map, c.map + 6, m.m);
        m.apply(r.xi, r.eta, r.xi, r.eta);
        if (!insideParentDomain<T>(r.xi, r.eta, domain_tolerance_)) continue;
        if (!best.converged || r.depth < best.depth) best = r;
    }
    return best;
}

template class ElementInverse<ElementType::Tri6>;
template class ElementInverse<ElementType::Quad4>;
template class ElementInverse<ElementType::Quad8>;
template class ElementInverse<ElementType::Quad9>;

}  // namespace dicraster
