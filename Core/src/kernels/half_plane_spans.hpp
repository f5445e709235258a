// Row intervals of a convex inside test on a regular sample grid: the raster loop's way of
// skipping the samples an element cannot take (a tri3's barycentrics). Tried for the Newton
// path's convex hulls too, where it bought nothing: their rows are a few vectors long.
#pragma once

#include "../sensor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dicraster::detail {

// An inside test l_e(q) = a_e qx + b_e qy + c_e >= lower_e for every e (eq. 23's barycentrics
// against their fill-rule bounds, say), solved for the columns of each row of a
// tile's regular sample grid: along a row each l_e is affine in qx, so the samples that can pass
// form one interval, and its ends move linearly down the rows. Set up once per element and tile.
// The intervals are widened by the test's rounding and by a sample on each side, so that no
// sample the kernel would take is left out (the kernel still tests each one, so what it draws
// does not change); a line whose bound is not finite bounds nothing.
class HalfPlaneSpans {
  public:
    static constexpr int kMax = 8;

    // Lines [0, count), count <= kMax; rows [y0, y1) of `samples` (regular): column i of row j
    // sits at (qx[0] + i / S, qy of row 0 + j / S).
    HalfPlaneSpans(const double* a, const double* b, const double* c, int count, const double* lower,
                   const TileSamples& samples, int y0, int y1) {
        constexpr double kRounding = 1e-12;  // relative, far above the few ulps the tests are evaluated with
        const double h = 1.0 / samples.S, qx0 = samples.qx[0], qy0 = samples.qy[0];
        const double qx_far = std::fabs(qx0) + h * samples.nx;
        for (int e = 0; e < std::min(count, kMax); ++e) {
            // l_e along row j, at the row's start: r(j) = b_e qy(j) + c_e.
            const double r_top = b[e] * (qy0 + y0 * h) + c[e], r_bottom = b[e] * (qy0 + (y1 - 1) * h) + c[e];
            const double slack =  // the test passes where l_e >= -slack, at most
                -lower[e] +
                kRounding * (std::fabs(a[e]) * qx_far + std::max(std::fabs(r_top), std::fabs(r_bottom)) + 1.0);
            if (a[e] == 0.0) {  // the line is a row: it passes or fails the rows whole
                if (std::isfinite(r_top) && std::isfinite(r_bottom) && r_top < -slack && r_bottom < -slack) empty_ = true;
                continue;
            }
            // Column of the bound at row j: ((-slack - c_e - b_e qy(j)) / a_e - qx0) / h.
            const double first = ((-slack - c[e] - b[e] * qy0) / a[e] - qx0) / h, step = -b[e] / a[e];
            if (!std::isfinite(first) || !std::isfinite(step)) continue;
            if (a[e] > 0.0) lower_[lowers_++] = {first, step};
            else upper_[uppers_++] = {first, step};
        }
    }

    // Narrows [i0, i1) to the columns of row j that can pass (empty: i1 <= i0).
    void narrow(int j, int& i0, int& i1) const {
        double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
        for (int e = 0; e < lowers_; ++e) lo = std::max(lo, lower_[e].first + lower_[e].step * j);
        for (int e = 0; e < uppers_; ++e) hi = std::min(hi, upper_[e].first + upper_[e].step * j);
        const double first = std::max(static_cast<double>(i0), std::floor(lo) - 1.0);
        const double last = std::min(static_cast<double>(i1 - 1), std::ceil(hi) + 1.0);
        if (empty_ || !(first <= last)) {
            i1 = i0;
            return;
        }
        i0 = static_cast<int>(first), i1 = static_cast<int>(last) + 1;
    }

  private:
    struct Bound {
        double first, step;  // column of the bound at row j: first + step j
    };
    Bound lower_[kMax] = {}, upper_[kMax] = {};  // lines with a_e > 0 bound the columns below, < 0 above
    int lowers_ = 0, uppers_ = 0;
    bool empty_ = false;  // a line along the rows that every row fails
};

}  // namespace dicraster::detail
