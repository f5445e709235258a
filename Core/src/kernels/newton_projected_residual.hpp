// Newton-path coverage (Algorithm 4) for quad4, tri6, quad8 and quad9: adaptive-hull early
// rejection (Algorithm 3), the projected-residual solve (eq. 26-27), acceptance, depth test.
#pragma once

#include "../geometry.hpp"
#include "tile_scratch.hpp"
#include "../simd/hull_compact.hpp"
#include "../simd/newton_batch.hpp"
#include "seed_lattice.hpp"
#include "fill_rule.hpp"

#include <dicraster/inverse_map.hpp>

#include <algorithm>
#include <array>

namespace dicraster::detail {

// Distance (pixels) by which a sensor point may lie outside a fan triangle and still be tried.
constexpr double kHullTolerancePx = 1e-9;

inline bool insideFan(const Hull& h, double x, double y) {
    if (h.convex) {  // the fan's union is the polygon, the intersection of its outer half-planes
        for (int j = 0; j < h.count; ++j)
            if (!(h.outer[j](x, y) >= -kHullTolerancePx)) return false;
        return true;
    }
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

// Half-open sub-sample index box of a tile.
struct SampleBox {
    int x0, y0, x1, y1;
    bool empty() const { return x0 >= x1 || y0 >= y1; }
};

// Seeds, in a sub-cell's own coordinates, of a cell whose projection may still fold: Newton from
// each, the nearest root wins.
template <ElementType T>
constexpr auto foldSeeds() {
    // The nodes' positions and the centre: two roots near a fold lie on either side of it, and
    // the nearest may sit on the cell's (the element's) boundary.
    if constexpr (ElementTraits<T>::kTriangle) {
        return std::array<std::array<double, 2>, 7>{
            {{1.0 / 3.0, 1.0 / 3.0}, {0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {0.5, 0.0}, {0.5, 0.5}, {0.0, 0.5}}};
    } else {
        return std::array<std::array<double, 2>, 9>{{{0.0, 0.0}, {-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0},
                                                     {0.0, -1.0}, {1.0, 0.0}, {0.0, 1.0}, {-1.0, 0.0}}};
    }
}

// The element's hull and affine seed as the SIMD hull pass takes them (simd/hull_compact.hpp).
template <ElementType T>
HullRow hullRow(const PreparedElement<T>& el, bool use_fan) {
    HullRow row;
    row.fans = use_fan ? el.hull.count : 0;
    for (int j = 0; j <= row.fans && use_fan; ++j) {
        const Line2& r = el.hull.radial[j == row.fans ? 0 : j];
        row.radial_a[j] = r.a, row.radial_b[j] = r.b, row.radial_c[j] = r.c;
        if (j == row.fans) break;
        const Line2& e = el.hull.outer[j];
        row.outer_a[j] = e.a, row.outer_b[j] = e.b, row.outer_c[j] = e.c;
    }
    row.convex = el.hull.convex;
    row.tolerance = kHullTolerancePx;
    for (int i = 0; i < 6; ++i) row.seed[i] = el.seed[i];
    row.triangle = ElementTraits<T>::kTriangle;
    return row;
}

// The SIMD hull pass over a regular grid's box: each row to compactHullRow whole, or, with a seed
// lattice, in segments of one lattice cell each, whose seed map the row then takes.
inline void simdHullPass(HullRow row, const SampleBox& o, const SeedLattice* lattice, TileScratch& s) {
    auto pass = [&](int i0, int i1, int j) {
        const std::size_t t = s.index(i0, j);
        compactHullRow(row, s.samples.qx.data() + t, s.samples.qy.data() + t, s.samples.xn.data() + t,
                       s.samples.yn.data() + t, static_cast<std::size_t>(i1 - i0), t, s.batch);
    };
    for (int j = o.y0; j < o.y1; ++j) {
        if (!lattice) {
            pass(o.x0, o.x1, j);
            continue;
        }
        const int cell_row = seedCell(s.samples.qy[s.index(o.x0, j)]) - lattice->firstRow();
        for (int a = 0; a < lattice->columns(); ++a) {
            const int i0 = lattice->segmentBegin(a), i1 = lattice->segmentBegin(a + 1);
            if (i0 >= i1) continue;
            std::copy_n(lattice->cellMap(a, cell_row), 6, row.seed);
            pass(i0, i1, j);
        }
    }
}

// x . (x_xi x x_eta) at a parent point: < 0 where the surface faces the camera.
template <ElementType G>
double facing(const ClipNodes<G>& c, double xi, double eta) {
    Vec3 a, b;
    const Vec3 p = surfacePointAndTangents(c, xi, eta, a, b);
    return p.dot(a.cross(b));
}

// Three stages (sec. 3.5), so that SIMD lanes stay full: the hull test compacts the points that
// pass into a batch, Newton solves the batch (SIMD across points, or the scalar reference), and
// the converged points go through the domain and depth tests. The rare point whose Newton does not
// converge from the affine seed is retried serially from the centroid and the fallback seeds.
// G is the element whose shape functions describe the geometry: T itself, or quad4 for a reduced
// quad8/quad9 (same parent domain, same parent coordinates, fewer nodes). With `map`, `el` is a
// sub-cell (Pathway::Cells) and its roots are mapped back into the element's parent domain;
// `folded`: several seeds per point and the nearest root.
template <ElementType T, ElementType G>
void coverNewtonWith(const PreparedElement<T>& el, const ClipNodes<G>& clip, const SampleBox& o, std::int32_t k,
                     const NewtonSettings& settings, const FillRule& rule, bool simd, TileScratch& s,
                     const CellMap* map = nullptr, bool folded = false, bool cull = false) {
    if (o.empty()) return;
    constexpr auto seeds = fallbackSeeds<T>();
    constexpr double cxi = ElementTraits<T>::kCentroid[0], ceta = ElementTraits<T>::kCentroid[1];
    bool use_fan = el.hull.use_fan;
    if (use_fan && el.hull.convex && s.samples.regular) {
        // Trivial accept: a convex hull holding the box's four corner samples holds the box.
        const std::size_t corners[4] = {s.index(o.x0, o.y0), s.index(o.x1 - 1, o.y0), s.index(o.x0, o.y1 - 1),
                                        s.index(o.x1 - 1, o.y1 - 1)};
        bool all = true;
        for (std::size_t c : corners) all = all && insideFan(el.hull, s.samples.qx[c], s.samples.qy[c]);
        use_fan = !all;
    }
    const bool box_test = map != nullptr && !use_fan;
    const Box2& b = el.box;
    NewtonBatch& batch = s.batch;
    batch.clear();
    s.samples.ensureNormalised();  // the batch carries each sample's ray
    // Seeds from the lattice's cells on a whole element of a regular grid (seed_lattice.hpp), else
    // the element's affine map.
    SeedLattice& lattice = s.lattice;
    const bool lattice_on = !map && !folded && lattice.build(el, clip, s.samples, o.x0, o.y0, o.x1, o.y1, settings);
    // Every sample valid: whole rows go to the SIMD hull pass (a sub-cell's box test stays scalar).
    const bool simd_hull = simd && s.samples.regular && !box_test;
    if (simd_hull) simdHullPass(hullRow(el, use_fan), o, lattice_on ? &lattice : nullptr, s);
    if (!simd_hull) {
        s.forEachSample(o.x0, o.y0, o.x1, o.y1, [&](std::size_t t, double qx, double qy) {
            if (use_fan && !insideFan(el.hull, qx, qy)) return;
            if (box_test && (qx < b.x0 - kHullTolerancePx || qx > b.x1 + kHullTolerancePx ||
                             qy < b.y0 - kHullTolerancePx || qy > b.y1 + kHullTolerancePx))
                return;
            // Start from the element's affine inverse (or its lattice cell's), clamped into the
            // parent domain: exact for an affine image, within a few hundredths otherwise (a
            // cell's: within about a tenth of a pixel), and independent of the order in which
            // samples are visited.
            double sx, sy;
            affineStart<T>(lattice_on ? lattice.map(qx, qy) : el.seed, qx, qy, sx, sy);
            batch.push(t, s.samples.xn[t], s.samples.yn[t], sx, sy);
        });
    }
    s.counters.samples_tested += static_cast<std::int64_t>(batch.count);
    if (simd)
        solveNewtonBatch<G>(clip, settings, batch);
    else
        solveNewtonBatchScalar<G>(clip, settings, batch);
    // A folded cell's points that the affine seed did not settle are solved again from every fold
    // seed: (point, seed) pairs in batches of at most kFoldBatch, so that these solves are SIMD too
    // and the buffer stays small.
    constexpr std::size_t kFoldSeeds = foldSeeds<T>().size(), kFoldBatch = 4096;
    NewtonBatch& again = s.fold_batch;
    again.clear();
    if (folded) again.reserve(kFoldBatch);
    auto write = [&](std::size_t t, double xi, double eta, double depth) {
        if (s.nearer(t, depth)) s.show(t, depth, k, xi, eta);
    };
    // The nearest admissible root over the first one and the seeds', in seed order.
    auto resolveAgain = [&] {
        if (simd)
            solveNewtonBatch<G>(clip, settings, again);
        else
            solveNewtonBatchScalar<G>(clip, settings, again);
        for (std::size_t a = 0; a < again.count;) {
            const std::size_t q = again.sample[a];
            double xi = batch.xi[q], eta = batch.eta[q], depth = batch.depth[q];
            bool found = batch.converged[q] > 0.0;
            for (; a < again.count && again.sample[a] == q; ++a) {
                if (!(again.converged[a] > 0.0) || (found && !(again.depth[a] < depth))) continue;
                if (cull && !(facing<G>(clip, again.xi[a], again.eta[a]) < 0.0)) continue;
                double rx = again.xi[a], ry = again.eta[a];
                if (map) map->apply(rx, ry, rx, ry);
                if (!onElement<T>(clip, again.xi[a], again.eta[a], rx, ry, map, rule)) continue;
                xi = rx, eta = ry, depth = again.depth[a], found = true;
            }
            if (found) write(batch.sample[q], xi, eta, depth);
        }
        again.clear();
    };
    // A point Newton from the affine seed failed on (not escaped): retried serially.
    auto retry = [&](std::size_t q, double& xi, double& eta, double& depth) {
        InverseMapResult r = solveProjectedResidual<G>(clip, batch.xn[q], batch.yn[q], cxi, ceta, settings);
        for (std::size_t f = 0; !r.converged && f < seeds.size(); ++f)
            r = solveProjectedResidual<G>(clip, batch.xn[q], batch.yn[q], seeds[f][0], seeds[f][1], settings);
        if (r.converged) xi = r.xi, eta = r.eta, depth = r.depth;
        else ++s.counters.newton_failures;
        return r.converged;
    };
    if (!folded && !map) {
        // The common case without branches on the outcome: which of the points the hull passed
        // are on the element follows the silhouettes, which a branch predictor does not.
        for (std::size_t q = 0; q < batch.count; ++q) {
            double xi = batch.xi[q], eta = batch.eta[q], depth = batch.depth[q];
            bool found = batch.converged[q] > 0.0;
            if (batch.converged[q] == 0.0) [[unlikely]]
                found = retry(q, xi, eta, depth);
            const std::size_t t = batch.sample[q];
            // Inside by more than the fill rule's band: comparisons only; within it, onElement.
            bool on = insideParentDomain<T>(xi, eta, -rule.domain_tolerance);
            if (!on && found && insideParentDomain<T>(xi, eta, rule.domain_tolerance)) [[unlikely]]
                on = onElement<T>(clip, xi, eta, xi, eta, nullptr, rule);
            s.showIf(found & on & s.nearer(t, depth), t, depth, k, xi, eta);
        }
        return;
    }
    for (std::size_t q = 0; q < batch.count; ++q) {
        const std::size_t t = batch.sample[q];
        double xi = batch.xi[q], eta = batch.eta[q], depth = batch.depth[q];
        bool found = batch.converged[q] > 0.0;
        // < 0: escaped, heading for a root off the element. A folded cell tries its own seeds below.
        if (batch.converged[q] == 0.0 && !folded) found = retry(q, xi, eta, depth);
        // With back faces culled, a folded cell (one fold curve between its front- and back-facing
        // sheets) shows its front-facing root: once found, no other seed can beat it.
        if (found && folded && cull && !(facing<G>(clip, xi, eta) < 0.0)) found = false;
        const bool settled = found && folded && cull;
        const double s_root = xi, t_root = eta;  // the sub-cell's coordinate, for the fill rule
        if (found && map) map->apply(xi, eta, xi, eta);
        if (found && !onElement<T>(clip, s_root, t_root, xi, eta, map, rule)) found = false;
        if (folded && !settled) {
            // The first root (if any) waits in this batch's slot q for the seeds' roots.
            batch.xi[q] = xi, batch.eta[q] = eta, batch.depth[q] = depth, batch.converged[q] = found ? 1.0 : 0.0;
            if (again.count + kFoldSeeds > kFoldBatch) resolveAgain();
            for (const auto& sd : foldSeeds<T>()) again.push(q, batch.xn[q], batch.yn[q], sd[0], sd[1]);
            continue;
        }
        if (found) write(t, xi, eta, depth);
    }
    if (again.count > 0) resolveAgain();
}

template <ElementType T>
void coverNewton(const PreparedElement<T>& el, const Overlap& ov, std::int32_t k, const NewtonSettings& settings,
                 const FillRule& rule, bool simd, TileScratch& s) {
    const SampleBox o{ov.x0, ov.y0, ov.x1, ov.y1};
    if constexpr (T == ElementType::Quad8 || T == ElementType::Quad9) {
        if (el.path == Pathway::Quad4) {
            coverNewtonWith<T, ElementType::Quad4>(el, cornerNodes<ElementType::Quad4>(el.clip), o, k, settings,
                                                   rule, simd, s);
            return;
        }
    }
    coverNewtonWith<T, T>(el, el.clip, o, k, settings, rule, simd, s);
}

}  // namespace dicraster::detail
