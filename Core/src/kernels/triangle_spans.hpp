// Row intervals of a triangle's inside test on a regular sample grid: the raster loop's way of
// skipping the samples a triangle (a tri3 element, an adaptive-hull fan triangle) cannot take.
#pragma once

#include "../sensor.hpp"

#include <algorithm>
#include <cmath>

namespace dicraster::detail {

// A triangle's inside test as three half-planes, l_e(q) = a_e qx + b_e qy + c_e >= -tolerance
// (eq. 23's barycentrics, or an adaptive-hull fan triangle, eq. 30), solved for the columns of
// each row of a tile's regular sample grid: along a row each l_e is affine in qx, so the samples
// that can pass form one interval, and its ends move linearly down the rows. Set up once per
// triangle and tile. The intervals are widened by the test's rounding and by a sample on each
// side, so that no sample the kernel would take is left out (the kernel still tests each one, so
// what it draws does not change); a line whose bound is not finite bounds nothing.
class TriangleSpans {
  public:
    TriangleSpans() = default;  // bounds nothing
    // Rows [y0, y1) of `samples` (regular): column i of row j sits at (qx[0] + i / S, qy of
    // row 0 + j / S).
    TriangleSpans(const double a[3], const double b[3], const double c[3], double tolerance,
                  const TileSamples& samples, int y0, int y1) {
        constexpr double kRounding = 1e-12;  // relative, far above the few ulps the tests are evaluated with
        const double h = 1.0 / samples.S, qx0 = samples.qx[0], qy0 = samples.qy[0];
        const double qx_far = std::fabs(qx0) + h * samples.nx;
        for (int e = 0; e < 3; ++e) {
            side_[e] = 0;
            // l_e along row j, at the row's start: r(j) = b_e qy(j) + c_e.
            const double r_top = b[e] * (qy0 + y0 * h) + c[e], r_bottom = b[e] * (qy0 + (y1 - 1) * h) + c[e];
            const double slack =
                tolerance +
                kRounding * (std::fabs(a[e]) * qx_far + std::max(std::fabs(r_top), std::fabs(r_bottom)) + 1.0);
            if (a[e] == 0.0) {  // the line is a row: it passes or fails the rows whole
                if (std::isfinite(r_top) && std::isfinite(r_bottom) && r_top < -slack && r_bottom < -slack) empty_ = true;
                continue;
            }
            // Column of the bound at row j: ((-slack - c_e - b_e qy(j)) / a_e - qx0) / h.
            first_[e] = ((-slack - c[e] - b[e] * qy0) / a[e] - qx0) / h;
            step_[e] = -b[e] / a[e];
            if (std::isfinite(first_[e]) && std::isfinite(step_[e])) side_[e] = a[e] > 0.0 ? 1 : -1;
        }
    }

    // Narrows [i0, i1) to the columns of row j that can pass (empty: i1 <= i0).
    void narrow(int j, int& i0, int& i1) const {
        if (empty_) {
            i1 = i0;
            return;
        }
        double lo = i0, hi = i1 - 1;
        for (int e = 0; e < 3; ++e) {
            const double at = first_[e] + step_[e] * j;
            if (side_[e] > 0) lo = std::max(lo, std::floor(at) - 1.0);
            if (side_[e] < 0) hi = std::min(hi, std::ceil(at) + 1.0);
        }
        if (lo > hi) {
            i1 = i0;
            return;
        }
        i0 = static_cast<int>(lo), i1 = static_cast<int>(hi) + 1;
    }

  private:
    double first_[3] = {}, step_[3] = {};
    int side_[3] = {};     // +1: line e bounds the columns below (a_e > 0), -1: above, 0: not at all
    bool empty_ = false;  // a line along the rows that every row fails
};

}  // namespace dicraster::detail
