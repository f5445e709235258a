// Newton-path coverage (Algorithm 4) for quad4, tri6, quad8 and quad9: adaptive-hull early
// rejection (Algorithm 3), the projected-residual solve (eq. 26-27), acceptance, depth test.
#pragma once

#include "../geometry.hpp"
#include "tile_scratch.hpp"

#include <dicraster/inverse_map.hpp>

#include <array>

namespace dicraster::detail {

// Distance (pixels) by which a sensor point may lie outside a fan triangle and still be tried.
constexpr double kHullTolerancePx = 1e-9;

inline bool insideFan(const Hull& h, double x, double y) {
    for (int j = 0; j < h.count; ++j) {
        const int k = j + 1 == h.count ? 0 : j + 1;
        if (h.radial[j](x, y) >= -kHullTolerancePx && h.radial[k](x, y) <= kHullTolerancePx &&
            h.outer[j](x, y) >= -kHullTolerancePx)
            return true;
    }
    return false;
}

// Seeds tried, in order, when Newton from the centroid does not converge: points spread over the
// parent domain, so that a sensor point near a strongly curved corner still finds its root.
template <ElementType T>
constexpr auto fallbackSeeds() {
    if constexpr (ElementTraits<T>::kTriangle) {
        return std::array<std::array<double, 2>, 6>{
            {{0.1, 0.1}, {0.8, 0.1}, {0.1, 0.8}, {0.45, 0.1}, {0.45, 0.45}, {0.1, 0.45}}};
    } else {
        return std::array<std::array<double, 2>, 8>{{{-0.8, -0.8}, {0.8, -0.8}, {0.8, 0.8}, {-0.8, 0.8},
                                                     {0.0, -0.8}, {0.8, 0.0}, {0.0, 0.8}, {-0.8, 0.0}}};
    }
}

template <ElementType T>
void coverNewton(const PreparedElement<T>& el, const Overlap& o, std::int32_t k,
                 const NewtonSettings& settings, double domain_tolerance, TileScratch& s) {
    constexpr auto seeds = fallbackSeeds<T>();
    constexpr double cxi = ElementTraits<T>::kCentroid[0], ceta = ElementTraits<T>::kCentroid[1];
    const bool use_fan = el.hull.use_fan;
    // Seed from the last accepted neighbour: it is a few hundredths of the element away, so
    // Newton converges in one or two steps instead of the centroid's three or four.
    bool have_neighbour = false;
    double nxi = cxi, neta = ceta;
    for (int j = o.y0; j < o.y1; ++j) {
        for (int i = o.x0; i < o.x1; ++i) {
            const std::size_t t = s.index(i, j);
            if (!s.samples.valid[t]) continue;
            if (use_fan && !insideFan(el.hull, s.samples.qx[t], s.samples.qy[t])) continue;
            ++s.counters.samples_tested;
            const double xn = s.samples.xn[t], yn = s.samples.yn[t];
            InverseMapResult r = solveProjectedResidual<T>(el.clip, xn, yn, nxi, neta, settings);
            if (!r.converged && have_neighbour)
                r = solveProjectedResidual<T>(el.clip, xn, yn, cxi, ceta, settings);
            for (std::size_t q = 0; !r.converged && q < seeds.size(); ++q)
                r = solveProjectedResidual<T>(el.clip, xn, yn, seeds[q][0], seeds[q][1], settings);
            if (!r.converged) {
                ++s.counters.newton_failures;
                continue;
            }
            if (!insideParentDomain<T>(r.xi, r.eta, domain_tolerance)) continue;
            have_neighbour = true;
            nxi = r.xi;
            neta = r.eta;
            if (!(r.depth < s.depth[t])) continue;
            s.depth[t] = r.depth;
            s.winner[t] = k;
            s.xi[t] = r.xi;
            s.eta[t] = r.eta;
        }
    }
}

}  // namespace dicraster::detail
