// Independent references for dicraster-verify. See references.hpp. Deliberately includes nothing
// from DICRaster Core.
#include "references.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace verify::ref {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Parent coordinates of the quadrilateral nodes 0..8 (VTK order).
constexpr double kQuadXi[9] = {-1, 1, 1, -1, 0, 1, 0, -1, 0};
constexpr double kQuadEta[9] = {-1, -1, 1, 1, -1, 0, 1, 0, 0};

// 1D quadratic Lagrange polynomial through -1, 0, 1, the one that is 1 at `node`.
double lagrange1d(double node, double x) {
    if (node < -0.5) return 0.5 * x * (x - 1.0);
    if (node > 0.5) return 0.5 * x * (x + 1.0);
    return (1.0 - x) * (1.0 + x);
}

// Corner a, corner b, midside m (or -1) of edge k, winding order.
std::array<int, 3> edgeNodes(Elem e, int k) {
    const int c = cornerCount(e);
    return {k, (k + 1) % c, isQuadratic(e) ? c + k : -1};
}

// Quadratic edge p(s), s in [-1, 1]: a at -1, m at 0, b at 1, and its derivative.
P2 edgeCurve(const P2& a, const P2& m, const P2& b, double s) {
    const double wa = 0.5 * s * (s - 1.0), wb = 0.5 * s * (s + 1.0), wm = 1.0 - s * s;
    return {wa * a.x + wb * b.x + wm * m.x, wa * a.y + wb * b.y + wm * m.y};
}
P2 edgeCurveDerivative(const P2& a, const P2& m, const P2& b, double s) {
    const double da = s - 0.5, db = s + 0.5, dm = -2.0 * s;
    return {da * a.x + db * b.x + dm * m.x, da * a.y + db * b.y + dm * m.y};
}

// Sub-sample coordinate i (of S per pixel) along an axis: pixel i / S, offset (2k+1)/(2S) - 1/2.
inline double sampleCoord(std::int64_t i, int S) {
    const std::int64_t p = i / S;
    const std::int64_t k = i % S;
    return static_cast<double>(p) - 0.5 + (2.0 * static_cast<double>(k) + 1.0) / (2.0 * S);
}
// Smallest sample index whose coordinate is >= x (clamped to [0, n]).
std::int64_t firstAtOrAbove(double x, int S, std::int64_t n) {
    double guess = std::floor((x + 0.5) * S - 0.5) - 1.0;
    if (!(guess > -1.0)) guess = 0.0;
    if (guess > static_cast<double>(n)) return n;
    std::int64_t i = static_cast<std::int64_t>(guess);
    while (i > 0 && sampleCoord(i - 1, S) >= x) --i;
    while (i < n && sampleCoord(i, S) < x) ++i;
    return i;
}
// Smallest sample index whose coordinate is > x.
std::int64_t firstAbove(double x, int S, std::int64_t n) {
    std::int64_t i = firstAtOrAbove(x, S, n);
    while (i < n && sampleCoord(i, S) <= x) ++i;
    return i;
}

double pointSegmentDistance(const P2& p, const Segment& s) {
    const double dx = s.b.x - s.a.x, dy = s.b.y - s.a.y;
    const double len2 = dx * dx + dy * dy;
    double t = 0.0;
    if (len2 > 0.0) t = std::clamp(((p.x - s.a.x) * dx + (p.y - s.a.y) * dy) / len2, 0.0, 1.0);
    return std::hypot(p.x - (s.a.x + t * dx), p.y - (s.a.y + t * dy));
}

// Samples a parametric boundary curve c(t), t in [0, 1], into segments with a chord-error target.
template <class Curve>
void sampleCurve(const Curve& c, int min_points, double chord_tol, Outline& o) {
    // Second derivative estimate (pixels per t^2) from 64 coarse intervals.
    constexpr int kCoarse = 64;
    std::array<P2, kCoarse + 1> q;
    for (int j = 0; j <= kCoarse; ++j) q[j] = c(static_cast<double>(j) / kCoarse);
    double d2 = 0.0;
    for (int j = 1; j < kCoarse; ++j) {
        const double h = 1.0 / kCoarse;
        d2 = std::max(d2, std::hypot(q[j + 1].x - 2 * q[j].x + q[j - 1].x,
                                     q[j + 1].y - 2 * q[j].y + q[j - 1].y) / (h * h));
    }
    d2 *= 1.25;  // margin for the coarse estimate
    std::int64_t n = min_points;
    if (d2 > 0.0) n = std::max<std::int64_t>(n, static_cast<std::int64_t>(std::ceil(std::sqrt(d2 / (8.0 * chord_tol)))));
    n = std::min<std::int64_t>(n, 8'000'000);
    o.chord_error = std::max(o.chord_error, d2 / (8.0 * static_cast<double>(n) * static_cast<double>(n)));
    P2 prev = c(0.0);
    for (std::int64_t i = 1; i <= n; ++i) {
        const P2 cur = (i == n) ? c(1.0) : c(static_cast<double>(i) / static_cast<double>(n));
        o.segments.push_back({prev, cur});
        prev = cur;
    }
    o.points += n;
}
}  // namespace

const char* name(Elem e) {
    switch (e) {
        case Elem::Tri3: return "tri3";
        case Elem::Tri6: return "tri6";
        case Elem::Quad4: return "quad4";
        case Elem::Quad8: return "quad8";
        case Elem::Quad9: return "quad9";
    }
    return "?";
}
int nodeCount(Elem e) {
    switch (e) {
        case Elem::Tri3: return 3;
        case Elem::Tri6: return 6;
        case Elem::Quad4: return 4;
        case Elem::Quad8: return 8;
        case Elem::Quad9: return 9;
    }
    return 0;
}
int cornerCount(Elem e) { return isTriangle(e) ? 3 : 4; }
bool isTriangle(Elem e) { return e == Elem::Tri3 || e == Elem::Tri6; }
bool isQuadratic(Elem e) { return e == Elem::Tri6 || e == Elem::Quad8 || e == Elem::Quad9; }

void shape(Elem e, double xi, double eta, double* n) {
    switch (e) {
        case Elem::Tri3: {
            n[0] = 1.0 - xi - eta;
            n[1] = xi;
            n[2] = eta;
            return;
        }
        case Elem::Tri6: {
            // Area coordinates L0 = 1 - xi - eta, L1 = xi, L2 = eta.
            const double L[3] = {1.0 - xi - eta, xi, eta};
            for (int i = 0; i < 3; ++i) n[i] = L[i] * (2.0 * L[i] - 1.0);
            n[3] = 4.0 * L[0] * L[1];
            n[4] = 4.0 * L[1] * L[2];
            n[5] = 4.0 * L[2] * L[0];
            return;
        }
        case Elem::Quad4: {
            for (int i = 0; i < 4; ++i) n[i] = 0.25 * (1.0 + xi * kQuadXi[i]) * (1.0 + eta * kQuadEta[i]);
            return;
        }
        case Elem::Quad8: {
            for (int i = 0; i < 8; ++i) {
                const double a = kQuadXi[i], b = kQuadEta[i];
                if (i < 4) {
                    n[i] = 0.25 * (1.0 + xi * a) * (1.0 + eta * b) * (xi * a + eta * b - 1.0);
                } else if (a == 0.0) {
                    n[i] = 0.5 * (1.0 - xi * xi) * (1.0 + eta * b);
                } else {
                    n[i] = 0.5 * (1.0 + xi * a) * (1.0 - eta * eta);
                }
            }
            return;
        }
        case Elem::Quad9: {
            for (int i = 0; i < 9; ++i) n[i] = lagrange1d(kQuadXi[i], xi) * lagrange1d(kQuadEta[i], eta);
            return;
        }
    }
}

P3 mapPoint(Elem e, const P3* nodes, double xi, double eta) {
    double n[9];
    shape(e, xi, eta, n);
    P3 p;
    for (int i = 0; i < nodeCount(e); ++i) {
        p.x += n[i] * nodes[i].x;
        p.y += n[i] * nodes[i].y;
        p.z += n[i] * nodes[i].z;
    }
    return p;
}
P2 mapPoint(Elem e, const P2* nodes, double xi, double eta) {
    double n[9];
    shape(e, xi, eta, n);
    P2 p;
    for (int i = 0; i < nodeCount(e); ++i) {
        p.x += n[i] * nodes[i].x;
        p.y += n[i] * nodes[i].y;
    }
    return p;
}

bool insideParent(Elem e, double xi, double eta, double tol) {
    if (isTriangle(e)) return xi >= -tol && eta >= -tol && xi + eta <= 1.0 + tol;
    return std::fabs(xi) <= 1.0 + tol && std::fabs(eta) <= 1.0 + tol;
}

void edgeParent(Elem e, int k, double t, double& xi, double& eta) {
    if (isTriangle(e)) {
        static constexpr double cx[3] = {0, 1, 0}, cy[3] = {0, 0, 1};
        const int a = k, b = (k + 1) % 3;
        xi = cx[a] + t * (cx[b] - cx[a]);
        eta = cy[a] + t * (cy[b] - cy[a]);
        if (k == 1) eta = t, xi = 1.0 - t;  // exactly on xi + eta = 1
    } else {
        const int a = k, b = (k + 1) % 4;
        xi = kQuadXi[a] + t * (kQuadXi[b] - kQuadXi[a]);
        eta = kQuadEta[a] + t * (kQuadEta[b] - kQuadEta[a]);
    }
}

// --- Pinhole ---------------------------------------------------------------------------------------
P3 toCamera(const Pinhole& c, const P3& w) {
    const auto& R = c.R;
    return {R[0] * w.x + R[1] * w.y + R[2] * w.z + c.t[0], R[3] * w.x + R[4] * w.y + R[5] * w.z + c.t[1],
            R[6] * w.x + R[7] * w.y + R[8] * w.z + c.t[2]};
}
P3 toWorld(const Pinhole& c, const P3& p) {
    const auto& R = c.R;
    const double x = p.x - c.t[0], y = p.y - c.t[1], z = p.z - c.t[2];
    return {R[0] * x + R[3] * y + R[6] * z, R[1] * x + R[4] * y + R[7] * z, R[2] * x + R[5] * y + R[8] * z};
}
P2 project(const Pinhole& c, const P3& world) {
    const P3 p = toCamera(c, world);
    const double xn = p.x / p.z, yn = p.y / p.z;
    // Brown-Conrady (eq. 9-10).
    const double r2 = xn * xn + yn * yn;
    const double radial = 1.0 + c.k1 * r2 + c.k2 * r2 * r2 + c.k3 * r2 * r2 * r2;
    const double xd = xn * radial + 2.0 * c.p1 * xn * yn + c.p2 * (r2 + 2.0 * xn * xn);
    const double yd = yn * radial + c.p1 * (r2 + 2.0 * yn * yn) + 2.0 * c.p2 * xn * yn;
    return {c.fx * xd + c.skew * yd + c.cx, c.fy * yd + c.cy};
}
P2 normalisedFromPixel(const Pinhole& c, const P2& px) {
    const double yn = (px.y - c.cy) / c.fy;
    return {(px.x - c.cx - c.skew * yn) / c.fx, yn};
}
P3 backProject(const Pinhole& c, const P2& pixel, double z) {
    const P2 n = normalisedFromPixel(c, pixel);
    return toWorld(c, {n.x * z, n.y * z, z});
}

std::array<double, 9> rotX(double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {1, 0, 0, 0, c, -s, 0, s, c};
}
std::array<double, 9> rotY(double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {c, 0, s, 0, 1, 0, -s, 0, c};
}
std::array<double, 9> rotZ(double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {c, -s, 0, s, c, 0, 0, 0, 1};
}
std::array<double, 9> matMul(const std::array<double, 9>& a, const std::array<double, 9>& b) {
    std::array<double, 9> r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) r[3 * i + j] += a[3 * i + k] * b[3 * k + j];
    return r;
}

// --- Single elements --------------------------------------------------------------------------------
const char* variantName(Variant v) {
    switch (v) {
        case Variant::Regular: return "regular";
        case Variant::Shear: return "shear";
        case Variant::BulgeOut: return "bulge outward";
        case Variant::BulgeIn: return "bulge inward";
    }
    return "?";
}

double bulgeFraction(Elem e, Variant v) {
    if (v == Variant::BulgeOut) return isTriangle(e) ? 0.25 : 0.2;
    if (v == Variant::BulgeIn) return isTriangle(e) ? 0.1 : 0.15;
    return 0.0;
}

std::vector<P2> singleElement(Elem e, Variant v) {
    std::vector<P2> p;
    P2 g;
    double height = 1.0, ymin = 0.0;
    if (isTriangle(e)) {
        const double h = std::sqrt(3.0) / 2.0;
        p = {{0.0, 0.0}, {1.0, 0.0}, {0.5, h}};
        g = {0.5, h / 3.0};
        height = h;
        ymin = 0.0;
    } else {
        p = {{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}};
        g = {0.0, 0.0};
        height = 1.0;
        ymin = -0.5;
    }
    const int c = cornerCount(e);
    if (isQuadratic(e)) {
        for (int k = 0; k < c; ++k) {
            const P2 a = p[k], b = p[(k + 1) % c];
            p.push_back({0.5 * (a.x + b.x), 0.5 * (a.y + b.y)});
        }
        if (e == Elem::Quad9) p.push_back(g);
    }
    if (v == Variant::Shear) {
        for (auto& q : p) q.x += (q.y - ymin) / height;
    } else if (v == Variant::BulgeOut || v == Variant::BulgeIn) {
        if (!isQuadratic(e)) throw std::logic_error("bulge of a linear element");
        const double f = bulgeFraction(e, v) * (v == Variant::BulgeOut ? 1.0 : -1.0);
        for (int k = c; k < 2 * c; ++k) {
            const double dx = p[k].x - g.x, dy = p[k].y - g.y, d = std::hypot(dx, dy);
            p[k].x += f * dx / d;
            p[k].y += f * dy / d;
        }
    }
    return p;
}

// --- Green's theorem ----------------------------------------------------------------------------------
AreaCentroid greenAreaCentroid(Elem e, const std::vector<P2>& nodes) {
    const double g2 = 1.0 / std::sqrt(3.0);
    const double g3 = std::sqrt(3.0 / 5.0);
    const double s2[2] = {-g2, g2}, w2[2] = {1.0, 1.0};
    const double s3[3] = {-g3, 0.0, g3}, w3[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    double area2 = 0.0, mx2 = 0.0, my2 = 0.0;
    for (int k = 0; k < cornerCount(e); ++k) {
        const auto en = edgeNodes(e, k);
        const P2 a = nodes[en[0]], b = nodes[en[1]];
        const P2 m = en[2] >= 0 ? nodes[en[2]] : P2{0.5 * (a.x + b.x), 0.5 * (a.y + b.y)};
        for (int q = 0; q < 2; ++q) {
            const P2 p = edgeCurve(a, m, b, s2[q]), d = edgeCurveDerivative(a, m, b, s2[q]);
            area2 += w2[q] * (p.x * d.y - p.y * d.x);
        }
        for (int q = 0; q < 3; ++q) {
            const P2 p = edgeCurve(a, m, b, s3[q]), d = edgeCurveDerivative(a, m, b, s3[q]);
            mx2 += w3[q] * p.x * p.x * d.y;
            my2 -= w3[q] * p.y * p.y * d.x;
        }
    }
    AreaCentroid r;
    r.area = 0.5 * area2;
    r.cx = 0.5 * mx2 / r.area;
    r.cy = 0.5 * my2 / r.area;
    return r;
}

// --- Outlines -----------------------------------------------------------------------------------------
Outline meshOutline(const RefMesh& mesh, const Pinhole& cam, int min_points, double chord_tol) {
    const Elem e = mesh.type;
    const int nn = nodeCount(e), nc = cornerCount(e);
    std::map<std::pair<int, int>, int> count;
    for (int el = 0; el < mesh.elements(); ++el) {
        for (int k = 0; k < nc; ++k) {
            const int a = mesh.conn[el * nn + k], b = mesh.conn[el * nn + (k + 1) % nc];
            ++count[{std::min(a, b), std::max(a, b)}];
        }
    }
    Outline o;
    for (int el = 0; el < mesh.elements(); ++el) {
        std::vector<P3> x(nn);
        for (int i = 0; i < nn; ++i) x[i] = mesh.nodes[mesh.conn[el * nn + i]];
        for (int k = 0; k < nc; ++k) {
            const int a = mesh.conn[el * nn + k], b = mesh.conn[el * nn + (k + 1) % nc];
            if (count[{std::min(a, b), std::max(a, b)}] != 1) continue;
            auto curve = [&](double t) {
                double xi, eta;
                edgeParent(e, k, t, xi, eta);
                return project(cam, mapPoint(e, x.data(), xi, eta));
            };
            sampleCurve(curve, min_points, chord_tol, o);
        }
    }
    return o;
}

Outline elementOutline2D(Elem e, const std::vector<P2>& px, int min_points, double chord_tol) {
    Outline o;
    for (int k = 0; k < cornerCount(e); ++k) {
        auto curve = [&](double t) {
            double xi, eta;
            edgeParent(e, k, t, xi, eta);
            return mapPoint(e, px.data(), xi, eta);
        };
        sampleCurve(curve, min_points, chord_tol, o);
    }
    return o;
}

double shoelaceArea(const Outline& o) {
    double a = 0.0;
    for (const auto& s : o.segments) a += s.a.x * s.b.y - s.b.x * s.a.y;
    return 0.5 * a;
}

namespace {
// Calls span(row_of_samples, first_sample, end_sample) for every run of sub-samples along a sample
// row whose winding number with respect to `o` is non-zero.
template <class Span>
void windingSpans(const Outline& o, int width, int height, int S, const Span& span) {
    const std::int64_t rows = static_cast<std::int64_t>(height) * S;
    const std::int64_t cols = static_cast<std::int64_t>(width) * S;
    struct Crossing {
        double x;
        int dir;
    };
    std::vector<std::vector<Crossing>> per_row(static_cast<std::size_t>(rows));
    for (const auto& s : o.segments) {
        if (s.a.y == s.b.y) continue;  // horizontal: never crosses under the half-open rule
        const int dir = s.b.y > s.a.y ? 1 : -1;
        const double ylo = std::min(s.a.y, s.b.y), yhi = std::max(s.a.y, s.b.y);
        const double slope = (s.b.x - s.a.x) / (s.b.y - s.a.y);
        for (std::int64_t j = firstAtOrAbove(ylo, S, rows); j < rows; ++j) {
            const double y = sampleCoord(j, S);
            if (!(y < yhi)) break;
            per_row[j].push_back({s.a.x + (y - s.a.y) * slope, dir});
        }
    }
    for (std::int64_t j = 0; j < rows; ++j) {
        auto& c = per_row[j];
        if (c.empty()) continue;
        std::sort(c.begin(), c.end(), [](const Crossing& a, const Crossing& b) { return a.x < b.x; });
        // wn(x) = sum of dir over crossings with x_c > x (Sunday's rule for a ray towards +x).
        int wn = 0;
        for (const auto& q : c) wn += q.dir;
        std::int64_t i = 0;
        for (std::size_t k = 0; k <= c.size(); ++k) {
            // Samples with x in (c[k-1].x, c[k].x] have winding number wn.
            const std::int64_t end = (k < c.size()) ? firstAbove(c[k].x, S, cols) : cols;
            if (wn != 0 && end > i) span(j, i, end);
            i = std::max(i, end);
            if (k < c.size()) wn -= c[k].dir;
        }
    }
}
}  // namespace

std::vector<double> windingCoverage(const Outline& o, int width, int height, int S) {
    std::vector<std::uint32_t> count(static_cast<std::size_t>(width) * height, 0);
    windingSpans(o, width, height, S, [&](std::int64_t j, std::int64_t i0, std::int64_t i1) {
        const std::int64_t row = j / S;
        for (std::int64_t q = i0; q < i1; ++q) ++count[static_cast<std::size_t>(row * width + q / S)];
    });
    std::vector<double> cov(count.size());
    const double inv = 1.0 / (static_cast<double>(S) * S);
    for (std::size_t p = 0; p < count.size(); ++p) cov[p] = count[p] * inv;
    return cov;
}

std::vector<std::uint8_t> windingSamples(const Outline& o, int width, int height, int S) {
    const std::int64_t cols = static_cast<std::int64_t>(width) * S;
    std::vector<std::uint8_t> m(static_cast<std::size_t>(cols) * height * S, 0);
    windingSpans(o, width, height, S, [&](std::int64_t j, std::int64_t i0, std::int64_t i1) {
        std::fill(m.begin() + j * cols + i0, m.begin() + j * cols + i1, std::uint8_t{1});
    });
    return m;
}

std::vector<std::int64_t> nearBoundaryPixels(const Outline& o, int width, int height, int S, double tol) {
    const std::int64_t rows = static_cast<std::int64_t>(height) * S;
    const std::int64_t cols = static_cast<std::int64_t>(width) * S;
    std::vector<std::int64_t> out;
    for (const auto& s : o.segments) {
        const double x0 = std::min(s.a.x, s.b.x) - tol, x1 = std::max(s.a.x, s.b.x) + tol;
        const double y0 = std::min(s.a.y, s.b.y) - tol, y1 = std::max(s.a.y, s.b.y) + tol;
        for (std::int64_t j = firstAtOrAbove(y0, S, rows); j < rows && sampleCoord(j, S) <= y1; ++j) {
            for (std::int64_t i = firstAtOrAbove(x0, S, cols); i < cols && sampleCoord(i, S) <= x1; ++i) {
                if (pointSegmentDistance({sampleCoord(i, S), sampleCoord(j, S)}, s) < tol)
                    out.push_back((j / S) * width + i / S);
            }
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

// --- Star annulus ---------------------------------------------------------------------------------------
std::vector<P2> starAnnulusPlanar(const StarAnnulus& s, Elem e, std::vector<int>& conn) {
    const int A = 2 * s.n_rho, B = 2 * s.n_theta;  // half-step grid: a in [0, A], b in [0, B)
    std::map<std::pair<int, int>, int> id;
    std::vector<P2> pts;
    auto node = [&](int a, int b) {
        b = ((b % B) + B) % B;
        auto it = id.find({a, b});
        if (it != id.end()) return it->second;
        const double rho = s.rho0 + (1.0 - s.rho0) * a / static_cast<double>(A);
        const double th = 2.0 * kPi * b / static_cast<double>(B);
        const double r = rho * s.R * (1.0 + s.amplitude * std::cos(s.lobes * th));
        pts.push_back({r * std::cos(th), r * std::sin(th)});
        const int k = static_cast<int>(pts.size()) - 1;
        id[{a, b}] = k;
        return k;
    };
    conn.clear();
    for (int i = 0; i < s.n_rho; ++i) {
        for (int j = 0; j < s.n_theta; ++j) {
            const int a = 2 * i, b = 2 * j;
            if (!isTriangle(e)) {
                std::vector<int> q = {node(a, b), node(a + 2, b), node(a + 2, b + 2), node(a, b + 2)};
                if (isQuadratic(e)) {
                    q.insert(q.end(), {node(a + 1, b), node(a + 2, b + 1), node(a + 1, b + 2), node(a, b + 1)});
                    if (e == Elem::Quad9) q.push_back(node(a + 1, b + 1));
                }
                conn.insert(conn.end(), q.begin(), q.end());
            } else {
                std::vector<int> t1 = {node(a, b), node(a + 2, b), node(a + 2, b + 2)};
                std::vector<int> t2 = {node(a, b), node(a + 2, b + 2), node(a, b + 2)};
                if (isQuadratic(e)) {
                    t1.insert(t1.end(), {node(a + 1, b), node(a + 2, b + 1), node(a + 1, b + 1)});
                    t2.insert(t2.end(), {node(a + 1, b + 1), node(a + 1, b + 2), node(a, b + 1)});
                }
                conn.insert(conn.end(), t1.begin(), t1.end());
                conn.insert(conn.end(), t2.begin(), t2.end());
            }
        }
    }
    return pts;
}

std::vector<P3> place(const std::vector<P2>& planar, const std::array<double, 9>& R, const P3& t) {
    std::vector<P3> out;
    out.reserve(planar.size());
    for (const auto& p : planar)
        out.push_back({R[0] * p.x + R[1] * p.y + t.x, R[3] * p.x + R[4] * p.y + t.y, R[6] * p.x + R[7] * p.y + t.z});
    return out;
}

}  // namespace verify::ref
