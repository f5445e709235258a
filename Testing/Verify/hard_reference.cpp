// Independent references for the hard-case suite (hard_cases.hpp). Nothing here includes Core:
// derivatives, determinants, the distortion inverse and the forward-sampling reference are written
// from their definitions on top of references.hpp.
#include "hard_cases.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace verify::hard {

using ref::Elem;
using ref::P2;
using ref::P3;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kQuadXi[9] = {-1, 1, 1, -1, 0, 1, 0, -1, 0};
constexpr double kQuadEta[9] = {-1, -1, 1, 1, -1, 0, 1, 0, 0};

// 1D quadratic Lagrange polynomial through -1, 0, 1 that is 1 at `node`, and its derivative.
void lagrange1d(double node, double x, double& v, double& d) {
    if (node < -0.5) v = 0.5 * x * (x - 1.0), d = x - 0.5;
    else if (node > 0.5) v = 0.5 * x * (x + 1.0), d = x + 0.5;
    else v = 1.0 - x * x, d = -2.0 * x;
}
}  // namespace

void shapeDerivatives(Elem e, double xi, double eta, double* dxi, double* deta) {
    switch (e) {
        case Elem::Tri3:
            dxi[0] = -1, dxi[1] = 1, dxi[2] = 0;
            deta[0] = -1, deta[1] = 0, deta[2] = 1;
            return;
        case Elem::Tri6: {
            // N in area coordinates L = (1 - xi - eta, xi, eta); chain rule with dL/dxi, dL/deta.
            const double L[3] = {1.0 - xi - eta, xi, eta};
            const double dLx[3] = {-1, 1, 0}, dLe[3] = {-1, 0, 1};
            for (int i = 0; i < 3; ++i) {
                const double g = 4.0 * L[i] - 1.0;  // d(L (2L - 1))/dL
                dxi[i] = g * dLx[i];
                deta[i] = g * dLe[i];
            }
            const int pa[3] = {0, 1, 2}, pb[3] = {1, 2, 0};  // N_{3+k} = 4 L_a L_b
            for (int k = 0; k < 3; ++k) {
                const int a = pa[k], b = pb[k];
                dxi[3 + k] = 4.0 * (dLx[a] * L[b] + L[a] * dLx[b]);
                deta[3 + k] = 4.0 * (dLe[a] * L[b] + L[a] * dLe[b]);
            }
            return;
        }
        case Elem::Quad4:
            for (int i = 0; i < 4; ++i) {
                dxi[i] = 0.25 * kQuadXi[i] * (1.0 + eta * kQuadEta[i]);
                deta[i] = 0.25 * kQuadEta[i] * (1.0 + xi * kQuadXi[i]);
            }
            return;
        case Elem::Quad8:
            for (int i = 0; i < 8; ++i) {
                const double a = kQuadXi[i], b = kQuadEta[i];
                if (i < 4) {
                    dxi[i] = 0.25 * a * (1.0 + b * eta) * (2.0 * a * xi + b * eta);
                    deta[i] = 0.25 * b * (1.0 + a * xi) * (a * xi + 2.0 * b * eta);
                } else if (a == 0.0) {
                    dxi[i] = -xi * (1.0 + b * eta);
                    deta[i] = 0.5 * b * (1.0 - xi * xi);
                } else {
                    dxi[i] = 0.5 * a * (1.0 - eta * eta);
                    deta[i] = -eta * (1.0 + a * xi);
                }
            }
            return;
        case Elem::Quad9:
            for (int i = 0; i < 9; ++i) {
                double vx, dx, vy, dy;
                lagrange1d(kQuadXi[i], xi, vx, dx);
                lagrange1d(kQuadEta[i], eta, vy, dy);
                dxi[i] = dx * vy;
                deta[i] = vx * dy;
            }
            return;
    }
}

std::vector<P2> bulgedElement(Elem e, double f) {
    // singleElement(Regular) has the corners and chord-midpoint midside nodes; move the midsides.
    std::vector<P2> p = ref::singleElement(e, ref::Variant::Regular);
    const int c = ref::cornerCount(e);
    P2 g;
    for (int k = 0; k < c; ++k) g.x += p[k].x / c, g.y += p[k].y / c;
    for (int k = c; k < std::min(2 * c, static_cast<int>(p.size())); ++k) {  // linear elements: none
        const double dx = p[k].x - g.x, dy = p[k].y - g.y, d = std::hypot(dx, dy);
        p[k].x += f * dx / d;
        p[k].y += f * dy / d;
    }
    return p;
}

namespace {
double det2D(Elem e, const std::vector<P2>& x, double xi, double eta) {
    double dxi[9], deta[9];
    shapeDerivatives(e, xi, eta, dxi, deta);
    double a = 0, b = 0, c = 0, d = 0;
    for (int i = 0; i < ref::nodeCount(e); ++i) {
        a += dxi[i] * x[i].x, b += deta[i] * x[i].x;
        c += dxi[i] * x[i].y, d += deta[i] * x[i].y;
    }
    return a * d - b * c;
}

template <class F>
double minOverGrid(Elem e, int n, const F& f) {
    // Grid minimum, then a finer grid around it: the minimum of these shapes sits on the
    // boundary or at a corner, but nothing here assumes so.
    const bool tri = ref::isTriangle(e);
    double best = kInf, bx = 0, by = 0;
    const double h = tri ? 1.0 / n : 2.0 / n;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
            if (tri && i + j > n) continue;
            const double xi = tri ? i * h : -1.0 + i * h, eta = tri ? j * h : -1.0 + j * h;
            const double v = f(xi, eta);
            if (v < best) best = v, bx = xi, by = eta;
        }
    for (int i = -20; i <= 20; ++i)
        for (int j = -20; j <= 20; ++j) {
            const double xi = bx + i * h / 20, eta = by + j * h / 20;
            if (!ref::insideParent(e, xi, eta, 0.0)) continue;
            best = std::min(best, f(xi, eta));
        }
    return best;
}
}  // namespace

double minDetJ2D(Elem e, const std::vector<P2>& nodes, int n) {
    return minOverGrid(e, n, [&](double xi, double eta) { return det2D(e, nodes, xi, eta); });
}

double minDetJ3D(Elem e, const P3* x, int n) {
    auto tangents = [&](double xi, double eta, P3& a, P3& b) {
        double dxi[9], deta[9];
        shapeDerivatives(e, xi, eta, dxi, deta);
        a = b = P3{};
        for (int i = 0; i < ref::nodeCount(e); ++i) {
            a.x += dxi[i] * x[i].x, a.y += dxi[i] * x[i].y, a.z += dxi[i] * x[i].z;
            b.x += deta[i] * x[i].x, b.y += deta[i] * x[i].y, b.z += deta[i] * x[i].z;
        }
    };
    auto crossp = [](const P3& a, const P3& b) {
        return P3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    };
    P3 a, b;
    const bool tri = ref::isTriangle(e);
    tangents(tri ? 1.0 / 3 : 0.0, tri ? 1.0 / 3 : 0.0, a, b);
    P3 nc = crossp(a, b);
    const double len = std::sqrt(nc.x * nc.x + nc.y * nc.y + nc.z * nc.z);
    nc = {nc.x / len, nc.y / len, nc.z / len};
    return minOverGrid(e, n, [&](double xi, double eta) {
        P3 u, v;
        tangents(xi, eta, u, v);
        const P3 w = crossp(u, v);
        return w.x * nc.x + w.y * nc.y + w.z * nc.z;
    });
}

double bulgeLimit(Elem e, double sign) {
    const auto det = [&](double f) { return minDetJ2D(e, bulgedElement(e, sign * f), 200); };
    double lo = 0.0, hi = 0.0;
    for (double f = 0.005; f < 2.0; f += 0.005) {
        if (det(f) <= 0.0) {
            hi = f;
            break;
        }
        lo = f;
    }
    if (hi == 0.0) return kInf;
    for (int k = 0; k < 50; ++k) {
        const double mid = 0.5 * (lo + hi);
        (det(mid) > 0.0 ? lo : hi) = mid;
    }
    return lo;
}

double foldRadius(double k1, double k2, double k3) {
    // The scan costs 1e7 evaluations; the suite asks for the same lens once per sensor point.
    static thread_local double last[4] = {NAN, NAN, NAN, NAN};
    if (last[0] == k1 && last[1] == k2 && last[2] == k3) return last[3];
    last[0] = k1, last[1] = k2, last[2] = k3;
    return last[3] = [&] {
    const auto slope = [&](double u) { return 1.0 + 3.0 * k1 * u + 5.0 * k2 * u * u + 7.0 * k3 * u * u * u; };
    const double du = 1e-5;
    for (double u = du; u < 100.0; u += du) {
        if (slope(u) <= 0.0) {
            double lo = u - du, hi = u;
            for (int k = 0; k < 100; ++k) {
                const double mid = 0.5 * (lo + hi);
                (slope(mid) > 0.0 ? lo : hi) = mid;
            }
            return std::sqrt(lo);
        }
    }
    return kInf;
    }();
}

namespace {
// Brown-Conrady (eq. 9-10) and its Jacobian d(x_d)/d(x_n), row-major.
void distortJ(const ref::Pinhole& c, double x, double y, double& xd, double& yd, double J[4]) {
    const double r2 = x * x + y * y;
    const double rad = 1.0 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
    const double drad = c.k1 + r2 * (2.0 * c.k2 + 3.0 * r2 * c.k3);  // d rad / d r2
    xd = x * rad + 2.0 * c.p1 * x * y + c.p2 * (r2 + 2.0 * x * x);
    yd = y * rad + c.p1 * (r2 + 2.0 * y * y) + 2.0 * c.p2 * x * y;
    J[0] = rad + 2.0 * x * x * drad + 2.0 * c.p1 * y + 6.0 * c.p2 * x;
    J[1] = 2.0 * x * y * drad + 2.0 * c.p1 * x + 2.0 * c.p2 * y;
    J[2] = 2.0 * x * y * drad + 2.0 * c.p1 * x + 2.0 * c.p2 * y;
    J[3] = rad + 2.0 * y * y * drad + 6.0 * c.p1 * y + 2.0 * c.p2 * x;
}
bool distorted(const ref::Pinhole& c) { return c.k1 != 0 || c.k2 != 0 || c.k3 != 0 || c.p1 != 0 || c.p2 != 0; }

// Sensor position of parent point (xi, eta), its Jacobian d(u, v)/d(xi, eta), depth and ideal
// normalised coordinate.
struct Eval {
    double u, v, J[4], z, xn, yn;
};
bool evalSensor(Elem e, const P3* x, const ref::Pinhole& c, double xi, double eta, Eval& o) {
    double N[9], dxi[9], deta[9];
    ref::shape(e, xi, eta, N);
    shapeDerivatives(e, xi, eta, dxi, deta);
    P3 p, a, b;
    for (int i = 0; i < ref::nodeCount(e); ++i) {
        p.x += N[i] * x[i].x, p.y += N[i] * x[i].y, p.z += N[i] * x[i].z;
        a.x += dxi[i] * x[i].x, a.y += dxi[i] * x[i].y, a.z += dxi[i] * x[i].z;
        b.x += deta[i] * x[i].x, b.y += deta[i] * x[i].y, b.z += deta[i] * x[i].z;
    }
    const P3 pc = ref::toCamera(c, p);
    if (!(pc.z > 0.0)) return false;
    const auto& R = c.R;
    auto rot = [&](const P3& d) {
        return P3{R[0] * d.x + R[1] * d.y + R[2] * d.z, R[3] * d.x + R[4] * d.y + R[5] * d.z,
                  R[6] * d.x + R[7] * d.y + R[8] * d.z};
    };
    const P3 ac = rot(a), bc = rot(b);
    const double xn = pc.x / pc.z, yn = pc.y / pc.z;
    const double xna = (ac.x - xn * ac.z) / pc.z, yna = (ac.y - yn * ac.z) / pc.z;
    const double xnb = (bc.x - xn * bc.z) / pc.z, ynb = (bc.y - yn * bc.z) / pc.z;
    double xd = xn, yd = yn, D[4] = {1, 0, 0, 1};
    if (distorted(c)) distortJ(c, xn, yn, xd, yd, D);
    const double xda = D[0] * xna + D[1] * yna, yda = D[2] * xna + D[3] * yna;
    const double xdb = D[0] * xnb + D[1] * ynb, ydb = D[2] * xnb + D[3] * ynb;
    o.u = c.fx * xd + c.skew * yd + c.cx;
    o.v = c.fy * yd + c.cy;
    o.J[0] = c.fx * xda + c.skew * yda, o.J[1] = c.fx * xdb + c.skew * ydb;
    o.J[2] = c.fy * yda, o.J[3] = c.fy * ydb;
    o.z = pc.z, o.xn = xn, o.yn = yn;
    return true;
}

bool onUnfoldedBranch(const ref::Pinhole& c, double r_fold, double xn, double yn) {
    if (!distorted(c)) return true;
    double xd, yd, D[4];
    distortJ(c, xn, yn, xd, yd, D);
    return xn * xn + yn * yn < r_fold * r_fold && D[0] * D[3] - D[1] * D[2] > 0.0;
}
}  // namespace

bool sensorPoint(const ref::Pinhole& c, const P3& world, P2& px, double& depth) {
    const P3 p = ref::toCamera(c, world);
    if (!(p.z > 0.0)) return false;
    px = ref::project(c, world);
    depth = p.z;
    return std::isfinite(px.x) && std::isfinite(px.y);
}

bool undistortRef(const ref::Pinhole& c, double u, double v, double& xn, double& yn) {
    const double ydt = (v - c.cy) / c.fy, xdt = (u - c.cx - c.skew * ydt) / c.fx;
    if (!distorted(c)) {
        xn = xdt, yn = ydt;
        return true;
    }
    const double rf = foldRadius(c.k1, c.k2, c.k3);
    const double rt = std::hypot(xdt, ydt);
    // Starts: the distorted point itself and points along its ray inside the fold radius.
    const double scales[3] = {1.0, 0.5, 0.9};
    for (double s : scales) {
        double x = xdt * s, y = ydt * s;
        if (std::isfinite(rf) && rt * s >= rf) {
            const double k = 0.9 * rf / (rt * s);
            x *= k, y *= k;
        }
        int slow = 0;  // consecutive steps that reduced |g| by less than 10 %: a minimum, not a root
        for (int it = 0; it < 60 && slow < 6; ++it) {
            double xd, yd, J[4];
            distortJ(c, x, y, xd, yd, J);
            const double gx = xd - xdt, gy = yd - ydt, g = std::hypot(gx, gy);
            if (g < 1e-15) {
                if (onUnfoldedBranch(c, rf, x, y)) {
                    xn = x, yn = y;
                    return true;
                }
                break;
            }
            const double det = J[0] * J[3] - J[1] * J[2];
            if (!(std::fabs(det) > 0.0)) break;
            double sx = (J[3] * gx - J[1] * gy) / det, sy = (J[0] * gy - J[2] * gx) / det;
            double t = 1.0;  // backtrack on |g| so that the iterate cannot jump across the fold
            bool better = false;
            for (int h = 0; h < 40 && !better; ++h) {
                double xd2, yd2, J2[4];
                distortJ(c, x - t * sx, y - t * sy, xd2, yd2, J2);
                better = std::hypot(xd2 - xdt, yd2 - ydt) < g;
                if (!better) t *= 0.5;
            }
            if (!better) break;  // stuck at a minimum of |g| that is not a root
            x -= t * sx, y -= t * sy;
            double xd2, yd2, J2[4];
            distortJ(c, x, y, xd2, yd2, J2);
            slow = std::hypot(xd2 - xdt, yd2 - ydt) > 0.9 * g && g > 1e-12 ? slow + 1 : 0;
        }
    }
    return false;
}

double sampleCoord(std::int64_t i, int S) {
    return static_cast<double>(i / S) - 0.5 + (2.0 * static_cast<double>(i % S) + 1.0) / (2.0 * S);
}

namespace {
std::int64_t firstSampleAtOrAbove(double x, int S) {
    // sampleCoord(i) = (i + 1/2) / S - 1/2
    return static_cast<std::int64_t>(std::ceil((x + 0.5) * S - 0.5 - 1e-12));
}

struct Splat {
    const std::vector<ref::RefMesh>& meshes;
    const ref::Pinhole& cam;
    int W, H, S;
    double max_cell_px, r_fold;
    SampleRef& out;
    double xmax = 0.0, ymax = 0.0;  // |x_n|, |y_n| bounds of what the sensor can see
    int mesh = 0, element = 0;
    Elem e = Elem::Tri3;
    const P3* x = nullptr;

    // True when no point of the cell can be seen: all nine camera-space points lie beyond one plane
    // of the viewing frustum (s X <= xmax Z, s Y <= ymax Z) by more than the cell's curvature, which
    // bounds how far the patch strays from them. This also drops what is behind the camera.
    bool outsideFrustum(double x0, double y0, double hx, double hy) const {
        P3 p[3][3];
        for (int i = 0; i <= 2; ++i)
            for (int j = 0; j <= 2; ++j) p[i][j] = ref::toCamera(cam, ref::mapPoint(e, x, x0 + 0.5 * i * hx, y0 + 0.5 * j * hy));
        double nl = 0.0;
        const auto dev = [&](const P3& m, const P3& a, const P3& b) {
            const double dx = m.x - 0.5 * (a.x + b.x), dy = m.y - 0.5 * (a.y + b.y), dz = m.z - 0.5 * (a.z + b.z);
            nl = std::max(nl, std::sqrt(dx * dx + dy * dy + dz * dz));
        };
        dev(p[1][0], p[0][0], p[2][0]), dev(p[1][2], p[0][2], p[2][2]), dev(p[0][1], p[0][0], p[0][2]);
        dev(p[2][1], p[2][0], p[2][2]), dev(p[1][1], p[0][1], p[2][1]), dev(p[1][1], p[1][0], p[1][2]);
        // Largest distance of the patch from the nine points: curvature plus half a cell chord.
        double chord = 0.0;
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
                const P3 &a = p[i][j], &b = p[i + 1][j + 1];
                chord = std::max(chord, std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z)));
            }
        const double margin = nl + 0.5 * chord;
        for (int k = 0; k < 4; ++k) {
            const double sgn = k % 2 ? -1.0 : 1.0, lim = k < 2 ? xmax : ymax;
            double fmin = kInf;
            for (const auto& row : p)
                for (const auto& q : row) fmin = std::min(fmin, sgn * (k < 2 ? q.x : q.y) - lim * q.z);
            if (fmin > std::sqrt(1.0 + lim * lim) * margin) return true;
        }
        return false;
    }

    void record(std::int64_t s, double z, double xi, double eta) {
        const double best = out.depth[s];
        if (out.mesh[s] >= 0 && out.mesh[s] != mesh && std::fabs(z - best) <= 1e-13 * best) out.ambiguous[s] = 1;
        if (z < best) {
            out.depth[s] = z, out.mesh[s] = static_cast<std::int16_t>(mesh), out.element[s] = element;
            out.xi[s] = xi, out.eta[s] = eta;
        }
    }

    // Newton on q(xi) = (u, v) from the cell centre, analytic Jacobian, step capped at 0.25.
    // With distortion the target is first mapped to the ideal (pinhole) raster by the own inverse
    // (once per sample): near the fold the distorted map is nearly singular and Newton through it
    // would crawl, while the ray it defines is well conditioned.
    ref::Pinhole ideal;
    std::vector<double> tu, tv;
    std::vector<std::uint8_t> tstate;  // 0 unknown, 1 valid, 2 no preimage on the unfolded branch

    void solve(std::int64_t s, double u, double v, double xi, double eta) {
        ++out.solves;
        const ref::Pinhole* c = &cam;
        if (!tstate.empty()) {
            if (tstate[s] == 0) {
                double xn, yn;
                tstate[s] = undistortRef(cam, u, v, xn, yn) ? 1 : 2;
                tu[s] = cam.fx * xn + cam.skew * yn + cam.cx, tv[s] = cam.fy * yn + cam.cy;
            }
            if (tstate[s] == 2) return;
            u = tu[s], v = tv[s], c = &ideal;
        }
        Eval ev{};
        double res = kInf;
        for (int it = 0; it < 40; ++it) {
            if (!evalSensor(e, x, *c, xi, eta, ev)) return;
            const double gx = ev.u - u, gy = ev.v - v;
            res = std::hypot(gx, gy);
            if (res < 1e-11) break;
            const double det = ev.J[0] * ev.J[3] - ev.J[1] * ev.J[2];
            if (!(std::fabs(det) > 0.0)) break;
            double dx = (ev.J[3] * gx - ev.J[1] * gy) / det, dy = (ev.J[0] * gy - ev.J[2] * gx) / det;
            const double len = std::max(std::fabs(dx), std::fabs(dy));
            if (len > 0.25) dx *= 0.25 / len, dy *= 0.25 / len;
            xi -= dx, eta -= dy;
            if (!ref::insideParent(e, xi, eta, 0.5)) return;  // the root is off the element
        }
        if (res < 1e-9) {
            if (ref::insideParent(e, xi, eta, -1e-9)) {
                record(s, ev.z, xi, eta);
            } else if (ref::insideParent(e, xi, eta, 1e-9)) {
                out.ambiguous[s] = 1;  // on the boundary within rounding: either answer is right
            }
        } else if (res < 1e-6 && ref::insideParent(e, xi, eta, 1e-9)) {
            out.ambiguous[s] = 1;  // Newton crawls here: a fold of the map (det J = 0)
        }
    }

    // Cells are split in two along the parent direction whose image is longer, so that thin
    // images (slivers, grazing views) do not cost a square grid of cells.
    void cell(double x0, double y0, double hx, double hy, int depth) {
        if (ref::isTriangle(e) && x0 + y0 > 1.0) return;
        if (outsideFrustum(x0, y0, hx, hy)) return;
        Eval ev[3][3];
        double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf, zmin = kInf;
        bool behind = false, ok[3][3];
        for (int i = 0; i <= 2; ++i)
            for (int j = 0; j <= 2; ++j) {
                ok[i][j] = evalSensor(e, x, cam, x0 + 0.5 * i * hx, y0 + 0.5 * j * hy, ev[i][j]);
                if (!ok[i][j]) {
                    behind = true;
                    continue;
                }
                u0 = std::min(u0, ev[i][j].u), u1 = std::max(u1, ev[i][j].u);
                v0 = std::min(v0, ev[i][j].v), v1 = std::max(v1, ev[i][j].v);
                zmin = std::min(zmin, ev[i][j].z);
            }
        if (!behind && std::isfinite(r_fold)) {
            // Wholly beyond the fold radius: no root there is on the unfolded branch.
            double rmin = kInf, nx0 = kInf, nx1 = -kInf, ny0 = kInf, ny1 = -kInf;
            for (const auto& row : ev)
                for (const auto& q : row) {
                    rmin = std::min(rmin, std::hypot(q.xn, q.yn));
                    nx0 = std::min(nx0, q.xn), nx1 = std::max(nx1, q.xn), ny0 = std::min(ny0, q.yn), ny1 = std::max(ny1, q.yn);
                }
            if (rmin - r_fold > 2.0 * std::max(nx1 - nx0, ny1 - ny0)) return;
        }
        const double ext = std::max(u1 - u0, v1 - v0);
        // Nonlinearity: how far the edge midpoints and the centre lie from the average of the
        // points they sit between. The cell's image is within ~nl/4 of the octagon through its
        // corners and edge midpoints.
        double nl = 0.0;
        const auto dev = [&](const Eval& m, const Eval& a, const Eval& b) {
            nl = std::max(nl, std::hypot(m.u - 0.5 * (a.u + b.u), m.v - 0.5 * (a.v + b.v)));
        };
        if (!behind) {
            dev(ev[1][0], ev[0][0], ev[2][0]), dev(ev[1][2], ev[0][2], ev[2][2]);
            dev(ev[0][1], ev[0][0], ev[0][2]), dev(ev[2][1], ev[2][0], ev[2][2]);
            dev(ev[1][1], ev[0][1], ev[2][1]), dev(ev[1][1], ev[1][0], ev[1][2]);
        }
        // A fold inside the cell (det of the element's sensor map changing sign, or a point on the
        // far side of the lens fold) makes the octagon meaningless, however small nl is.
        bool folds = false;
        if (!behind) {
            int pos = 0, neg = 0;
            for (const auto& row : ev)
                for (const auto& q : row) {
                    const double d = q.J[0] * q.J[3] - q.J[1] * q.J[2];
                    pos += d > 0.0, neg += d <= 0.0;
                    folds = folds || !onUnfoldedBranch(cam, r_fold, q.xn, q.yn);
                }
            folds = folds || (pos && neg);
        }
        const bool linear = !folds && nl <= 0.05 * ext + 1e-12;
        // Along a fold of the map the image never becomes near-affine: there a cell of half a
        // sub-sample is a leaf, and every sample of its box is solved for.
        const bool small = !behind && ((ext * S <= max_cell_px && linear) || ext * S <= 0.5);
        // A cell straddling the camera plane is refined only so far: its part on the sensor is at a
        // depth bounded away from 0, so at 2^-16 of the parent domain it is off the sensor.
        if (!small && depth < (behind ? 32 : 48)) {
            // Off-sensor cells are dropped only when they lie wholly in front of the camera.
            if (!behind && (u1 < -1.0 - ext || u0 > W + ext || v1 < -1.0 - ext || v0 > H + ext)) return;
            double lx = 0.0, ly = 0.0;
            if (!behind)
                for (int k = 0; k <= 2; ++k) {
                    lx = std::max(lx, std::hypot(ev[2][k].u - ev[0][k].u, ev[2][k].v - ev[0][k].v));
                    ly = std::max(ly, std::hypot(ev[k][2].u - ev[k][0].u, ev[k][2].v - ev[k][0].v));
                }
            if (behind ? hx >= hy : lx >= ly) {
                cell(x0, y0, 0.5 * hx, hy, depth + 1), cell(x0 + 0.5 * hx, y0, 0.5 * hx, hy, depth + 1);
            } else {
                cell(x0, y0, hx, 0.5 * hy, depth + 1), cell(x0, y0 + 0.5 * hy, hx, 0.5 * hy, depth + 1);
            }
            return;
        }
        if (behind) return;
        // Candidates: samples inside the octagon or within `band` of it; at the depth limit (a
        // fold: the image is not near-affine at any size) every sample of the box.
        const int ring[8][2] = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}};
        P2 poly[8];
        for (int k = 0; k < 8; ++k) poly[k] = {ev[ring[k][0]][ring[k][1]].u, ev[ring[k][0]][ring[k][1]].v};
        const double band = 0.5 * nl + 1e-7;
        const auto candidate = [&](double u, double v) {
            if (!linear) return true;
            int wn = 0;
            double d2 = kInf;
            for (int k = 0; k < 8; ++k) {
                const P2 &a = poly[k], &b = poly[(k + 1) % 8];
                if (a.y <= v) {
                    if (b.y > v && (b.x - a.x) * (v - a.y) - (u - a.x) * (b.y - a.y) > 0) ++wn;
                } else if (b.y <= v && (b.x - a.x) * (v - a.y) - (u - a.x) * (b.y - a.y) < 0) {
                    --wn;
                }
                const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
                const double t = l2 > 0 ? std::clamp(((u - a.x) * dx + (v - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
                const double ex = u - a.x - t * dx, ey = v - a.y - t * dy;
                d2 = std::min(d2, ex * ex + ey * ey);
            }
            return wn != 0 || d2 <= band * band;
        };
        const double m = linear ? band : 0.5 * ext + 1e-9;
        const std::int64_t i0 = std::max<std::int64_t>(0, firstSampleAtOrAbove(u0 - m, S));
        const std::int64_t i1 = std::min<std::int64_t>(static_cast<std::int64_t>(W) * S - 1, firstSampleAtOrAbove(u1 + m, S));
        const std::int64_t j0 = std::max<std::int64_t>(0, firstSampleAtOrAbove(v0 - m, S));
        const std::int64_t j1 = std::min<std::int64_t>(static_cast<std::int64_t>(H) * S - 1, firstSampleAtOrAbove(v1 + m, S));
        const double zcut = zmin - 1e-6 * zmin - 1e-3;  // depth range of the cell, generously
        double cxi = x0 + 0.5 * hx, ceta = y0 + 0.5 * hy;
        if (ref::isTriangle(e) && cxi + ceta > 1.0) {
            const double sum = cxi + ceta;
            cxi /= sum, ceta /= sum;
        }
        for (std::int64_t j = j0; j <= j1; ++j)
            for (std::int64_t i = i0; i <= i1; ++i) {
                const std::int64_t s = j * static_cast<std::int64_t>(W) * S + i;
                if (out.depth[s] < zcut) continue;  // a nearer root is already known
                const double u = sampleCoord(i, S), v = sampleCoord(j, S);
                if (candidate(u, v)) solve(s, u, v, cxi, ceta);
            }
    }
};
}  // namespace

SampleRef sampleReference(const std::vector<ref::RefMesh>& meshes, const ref::Pinhole& cam, int W, int H, int S,
                          double max_cell_px, bool classify_all) {
    const auto t0 = std::chrono::steady_clock::now();
    SampleRef out;
    out.W = W, out.H = H, out.S = S;
    const std::size_t n = static_cast<std::size_t>(W) * S * H * S;
    out.depth.assign(n, kInf);
    out.mesh.assign(n, -1);
    out.element.assign(n, -1);
    out.xi.assign(n, 0.0);
    out.eta.assign(n, 0.0);
    out.ambiguous.assign(n, 0);
    Splat sp{meshes, cam, W, H, S, max_cell_px, foldRadius(cam.k1, cam.k2, cam.k3), out, 0.0, 0.0, 0, 0,
             Elem::Tri3, nullptr, cam, {}, {}, {}};
    if (distorted(cam)) {
        sp.ideal = cam;
        sp.ideal.k1 = sp.ideal.k2 = sp.ideal.k3 = sp.ideal.p1 = sp.ideal.p2 = 0.0;
        sp.tu.assign(n, 0.0), sp.tv.assign(n, 0.0), sp.tstate.assign(n, 0);
        if (classify_all) {
            out.invalid.assign(n, 0);
            const std::int64_t cols = static_cast<std::int64_t>(W) * S;
            for (std::size_t s = 0; s < n; ++s) {
                double xn, yn;
                const double u = sampleCoord(static_cast<std::int64_t>(s) % cols, S);
                const double v = sampleCoord(static_cast<std::int64_t>(s) / cols, S);
                sp.tstate[s] = undistortRef(cam, u, v, xn, yn) ? 1 : 2;
                sp.tu[s] = cam.fx * xn + cam.skew * yn + cam.cx, sp.tv[s] = cam.fy * yn + cam.cy;
                out.invalid[s] = sp.tstate[s] == 2;
                out.invalid_count += out.invalid[s];
            }
        }
    }
    // Frustum of the sensor in ideal normalised coordinates: the border's preimages (own inverse),
    // or the fold radius where part of the border has none.
    bool any_invalid = false;
    for (int k = 0; k <= 4 * (W + H); ++k) {
        const double t = static_cast<double>(k) / (4 * (W + H));
        const double per = 2.0 * (W + H) * t;
        double u, v;
        if (per < W) u = per, v = 0;
        else if (per < W + H) u = W, v = per - W;
        else if (per < 2 * W + H) u = 2 * W + H - per, v = H;
        else u = 0, v = 2.0 * (W + H) - per;
        double xn, yn;
        if (!undistortRef(cam, u - 0.5, v - 0.5, xn, yn)) {
            any_invalid = true;
            continue;
        }
        sp.xmax = std::max(sp.xmax, std::fabs(xn)), sp.ymax = std::max(sp.ymax, std::fabs(yn));
    }
    if (any_invalid && std::isfinite(sp.r_fold)) sp.xmax = std::max(sp.xmax, sp.r_fold), sp.ymax = std::max(sp.ymax, sp.r_fold);
    sp.xmax = 1.05 * sp.xmax + 0.01, sp.ymax = 1.05 * sp.ymax + 0.01;
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        const auto& mesh = meshes[m];
        const int nn = ref::nodeCount(mesh.type);
        std::vector<P3> x(nn);
        for (int el = 0; el < mesh.elements(); ++el) {
            for (int i = 0; i < nn; ++i) x[i] = mesh.nodes[mesh.conn[el * nn + i]];
            sp.mesh = static_cast<int>(m), sp.element = el, sp.e = mesh.type, sp.x = x.data();
            if (ref::isTriangle(mesh.type)) sp.cell(0.0, 0.0, 1.0, 1.0, 0);
            else sp.cell(-1.0, -1.0, 2.0, 2.0, 0);
        }
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace verify::hard
