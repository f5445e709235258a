// The fill rule (sec. 3.4's coverage tests, made exclusive on element boundaries): a sample exactly
// on an element's boundary belongs to the element on one side of it only. The top-left rule of
// raster graphics, in ideal raster space (x right, y down): an element owns the samples on its
// left edges (inside to the right) and top edges (horizontal, inside below). The neighbour across
// a shared edge sees the opposite inward normal, so exactly one of the two owns the samples on it,
// and a tiling whose edges pass through sample centres (a pixel-aligned plate) covers exactly its
// area: its outer boundary no longer gains a row or a column of samples. A curved edge is decided
// by its tangent at the sample (the root's Jacobian), a straight one by its normal.
//
// Near an edge the rule works in a band of kFillBandPx pixels (far wider than the tests' rounding:
// about 1e-13 px at 5000 px coordinates; Newton's roots reproject within 1e-11 px): the owner takes
// samples up to the band outside the edge, the other element only samples more than half the band
// inside it. A sample near a shared edge is therefore taken by one element, or (in the band's outer
// half) by both, when the depth test picks as before; never by none. The band is capped in parent
// units by RenderOptions::domain_tolerance, so a root or barycentric never lies further outside its
// domain than the option allows; beside elements under half a pixel across that cap can leave a gap
// narrower than kFillBandPx / 2 between them and a neighbour more than twice their size.
#pragma once

#include <dicraster/element.hpp>
#include <dicraster/inverse_map.hpp>

#include "../pathways.hpp"

#include <algorithm>
#include <cmath>

namespace dicraster::detail {

constexpr double kFillBandPx = 1e-10;

// Whether an element owns the samples on its edge where the edge's inward normal in ideal raster
// space is (nx, ny). A normal within 1e-12 rad of vertical counts as vertical, so that two elements
// that compute a horizontal edge's normal with different rounding still agree.
inline bool ownsEdge(double nx, double ny) {
    return std::fabs(nx) > 1e-12 * std::fabs(ny) ? nx > 0.0 : ny > 0.0;
}

// The lower bound of an inside function l, zero on the edge and growing inward, at a point where
// its raster-space gradient (its inward normal) is (gx, gy): inside when l >= the bound. `cap` is
// the band's most in l's own units (the domain tolerance times l per parent unit).
inline double fillBound(double gx, double gy, double cap) {
    const double band = std::min(kFillBandPx * std::sqrt(gx * gx + gy * gy), cap);
    return ownsEdge(gx, gy) ? -band : 0.5 * band;
}

// The camera's pixel axes for the rule's raster-space normals and distances (eq. 11's K without
// the principal point): pixel = (fx x + skew y, fy y) in normalised coordinates (x, y).
struct FillRule {
    double fx = 1.0, fy = 1.0, skew = 0.0;
    double domain_tolerance = 1e-10;  // parent units: the band's cap
};

// Whether a Newton root (s, t) of geometry `c` lies on the element under the fill rule: inside the
// parent domain by more than the cap (the common case, decided by comparisons alone), or within
// the cap of its boundary and kept there by every edge it is near. With `map`, (s, t) is a
// sub-cell's coordinate and `c` the sub-cell's nodes, (xi, eta) the element's coordinate.
template <ElementType T, ElementType G>
bool onElement(const ClipNodes<G>& c, double s, double t, double xi, double eta, const CellMap* map,
               const FillRule& rule) {
    const double cap = rule.domain_tolerance;
    if (insideParentDomain<T>(xi, eta, -cap)) return true;
    if (!insideParentDomain<T>(xi, eta, cap)) return false;
    // Within the cap of an edge: the raster-space gradients of xi and eta from the Jacobian of
    // the projection x_n = (X / W, Y / W) at the root, through K's axes (and the cell's map).
    double Jn[2][2];
    if (!projectedJacobian(c, s, t, Jn)) return insideParentDomain<T>(xi, eta, 0.0);
    const double xs = Jn[0][0], xt = Jn[0][1], ys = Jn[1][0], yt = Jn[1][1];
    const double j00 = rule.fx * xs + rule.skew * ys, j01 = rule.fx * xt + rule.skew * yt;
    const double j10 = rule.fy * ys, j11 = rule.fy * yt;
    const double inv = 1.0 / (j00 * j11 - j01 * j10);
    // Rows of the inverse Jacobian: grad_q s and grad_q t.
    double gs[2] = {j11 * inv, -j01 * inv}, gt[2] = {-j10 * inv, j00 * inv};
    double gxi[2] = {gs[0], gs[1]}, geta[2] = {gt[0], gt[1]};
    if (map) {
        const double* m = map->m;
        for (int a = 0; a < 2; ++a) gxi[a] = m[1] * gs[a] + m[2] * gt[a], geta[a] = m[4] * gs[a] + m[5] * gt[a];
    }
    if (!std::isfinite(gxi[0] + gxi[1] + geta[0] + geta[1])) return insideParentDomain<T>(xi, eta, 0.0);
    // Each edge's distance function (parent units, growing inward) and its inward gradient.
    auto keeps = [cap](double l, double gx, double gy) { return l > cap || l >= fillBound(gx, gy, cap); };
    if constexpr (ElementTraits<T>::kTriangle) {
        return keeps(xi, gxi[0], gxi[1]) && keeps(eta, geta[0], geta[1]) &&
               keeps(1.0 - xi - eta, -gxi[0] - geta[0], -gxi[1] - geta[1]);
    } else {
        return keeps(1.0 + xi, gxi[0], gxi[1]) && keeps(1.0 - xi, -gxi[0], -gxi[1]) &&
               keeps(1.0 + eta, geta[0], geta[1]) && keeps(1.0 - eta, -geta[0], -geta[1]);
    }
}

}  // namespace dicraster::detail
