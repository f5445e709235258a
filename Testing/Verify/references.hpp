// Independent reference implementations for dicraster-verify (paper sec. 4).
//
// Nothing here uses DICRaster Core: shape functions are written from the textbook Lagrange and
// serendipity formulas, the pinhole projection from its definition, and silhouettes are classified
// against a finely discretised boundary polygon with a winding-number test. The verification driver
// (dicraster_verify.cpp) compares Core against these.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace verify::ref {

struct P2 {
    double x = 0.0, y = 0.0;
};
struct P3 {
    double x = 0.0, y = 0.0, z = 0.0;
};

// Element kinds, VTK node order (see element.hpp's comment; re-derived here, not included).
enum class Elem { Tri3, Tri6, Quad4, Quad8, Quad9 };

const char* name(Elem e);
int nodeCount(Elem e);
int cornerCount(Elem e);
bool isTriangle(Elem e);
bool isQuadratic(Elem e);

// Shape functions N_i(xi, eta), written independently of Core.
void shape(Elem e, double xi, double eta, double* n);
// Isoparametric map x_e(xi) = sum N_i x_i (eq. 19).
P3 mapPoint(Elem e, const P3* nodes, double xi, double eta);
P2 mapPoint(Elem e, const P2* nodes, double xi, double eta);
// Parent domain (eq. 20-21) with tolerance.
bool insideParent(Elem e, double xi, double eta, double tol);
// Parent coordinate of the point at fraction t in [0, 1] along boundary edge k (winding order:
// tri 0->1->2->0, quad 0->1->2->3->0).
void edgeParent(Elem e, int k, double t, double& xi, double& eta);

// Pinhole camera, OpenCV convention: x_cam = R x + t; u = fx x/z + skew y/z + cx, v = fy y/z + cy,
// optionally with Brown-Conrady distortion of (x/z, y/z) before the intrinsics (project() only).
struct Pinhole {
    double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0, skew = 0.0;
    double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
    std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major world -> camera
    std::array<double, 3> t{0, 0, 0};
};
P3 toCamera(const Pinhole& c, const P3& world);
P3 toWorld(const Pinhole& c, const P3& camera);
P2 project(const Pinhole& c, const P3& world);
// Inverse of the intrinsic matrix (K^-1): pixel -> normalised coordinate (ignores distortion).
P2 normalisedFromPixel(const Pinhole& c, const P2& pixel);
// World point on the ray through `pixel` at camera-space depth z (ignores distortion).
P3 backProject(const Pinhole& c, const P2& pixel, double z);

// Rotation matrices (row-major) about the coordinate axes, angle in radians, and products.
std::array<double, 9> rotX(double a);
std::array<double, 9> rotY(double a);
std::array<double, 9> rotZ(double a);
std::array<double, 9> matMul(const std::array<double, 9>& a, const std::array<double, 9>& b);

// --- Single-element geometries of verification cases 1 and 2 -------------------------------------
enum class Variant { Regular, Shear, BulgeOut, BulgeIn };
const char* variantName(Variant v);
// Bulge magnitude (fraction of L) used by the paper's stable cases: tri6 out 0.25 / in 0.1,
// quad8/quad9 out 0.2 / in 0.15.
double bulgeFraction(Elem e, Variant v);
// Nodes (VTK order) of the reference element in its own plane, edge length L = 1: equilateral
// triangle (0,0),(1,0),(1/2,sqrt(3)/2) or unit square centred on the origin. Midside nodes at the
// edge midpoints, quad9's centre node at the centroid. Shear: x += (y - y_min) / H (so the node
// farthest from the base moves by L). Bulge: every midside node moves radially by bulgeFraction(e)
// away from (out) or towards (in) the element centroid; quad9's centre node stays at the centroid.
std::vector<P2> singleElement(Elem e, Variant v);

// --- Areas and centroids by Green's theorem --------------------------------------------------------
struct AreaCentroid {
    double area = 0.0;  // signed (positive for a counter-clockwise boundary in x-right, y-up axes)
    double cx = 0.0, cy = 0.0;
};
// Of a single element given its nodes in a plane (pixel or local units): every edge is the quadratic
// through corner a, midside m, corner b (linear elements: m at the chord midpoint), so
//   A = 1/2 sum_edges int (x y' - y x') ds          degree 3 in s: 2-point Gauss is exact,
//   M_x = 1/2 int x^2 y' ds, M_y = -1/2 int y^2 x' ds  degree 5 in s: 3-point Gauss is exact.
AreaCentroid greenAreaCentroid(Elem e, const std::vector<P2>& nodes);

// --- Boundary polygons and winding-number masks ----------------------------------------------------
struct Segment {
    P2 a, b;
};
struct Outline {
    std::vector<Segment> segments;  // oriented; closed loops (possibly several)
    double chord_error = 0.0;       // bound on the distance between the polygon and the true curve
    std::int64_t points = 0;        // number of boundary points
};

// Minimal mesh for the reference side: node coordinates in world space, VTK connectivity.
struct RefMesh {
    Elem type = Elem::Tri3;
    std::vector<P3> nodes;
    std::vector<int> conn;
    int elements() const { return static_cast<int>(conn.size()) / nodeCount(type); }
};

// Projects the mesh's free boundary (edges belonging to one element only), each edge sampled
// uniformly in its parent coordinate with at least `min_points` segments and enough to make the
// chord error below `chord_tol` pixels (estimated from second differences), through the independent
// map and pinhole projection.
Outline meshOutline(const RefMesh& mesh, const Pinhole& cam, int min_points, double chord_tol);
// Same for a single planar element given directly by its pixel-space nodes (the image of an
// element in a plane parallel to the sensor is the similarity image of its nodes).
Outline elementOutline2D(Elem e, const std::vector<P2>& pixel_nodes, int min_points, double chord_tol);

double shoelaceArea(const Outline& o);

// Coverage by S x S sub-samples per pixel at the renderer's positions
// (c - 1/2 + (2k+1)/(2S), r - 1/2 + (2l+1)/(2S)): fraction of sub-samples with non-zero winding
// number with respect to `o`. Row-major, row 0 at the top (y = 0). The winding number is evaluated
// with Sunday's crossing rule along each sub-sample row (exactly the winding-number test of every
// sub-sample, organised per row).
std::vector<double> windingCoverage(const Outline& o, int width, int height, int S);
// The same classification per sub-sample: (height S) x (width S), row-major, 1 = inside.
std::vector<std::uint8_t> windingSamples(const Outline& o, int width, int height, int S);

// Pixels (row-major indices) having a sub-sample within `tol` pixels of the polygon: the samples
// whose classification is genuinely ambiguous at that tolerance.
std::vector<std::int64_t> nearBoundaryPixels(const Outline& o, int width, int height, int S,
                                             double tol);

// --- Structured meshes of a curved outline (verification cases 3 and 4) ------------------------------
// A star-shaped annulus: (rho, theta) -> rho * R * (1 + a cos(k theta)) * (cos theta, sin theta),
// rho in [rho0, 1], meshed with n_rho x n_theta cells (quads, or each split into two triangles);
// quadratic elements take their midside (and centre) nodes at the mapped parametric midpoints, so
// the boundary midside nodes lie on the curved outline. Nodes in the plane z = 0, counter-clockwise.
struct StarAnnulus {
    double R = 10.0, amplitude = 0.2, rho0 = 0.4;
    int lobes = 5, n_rho = 3, n_theta = 40;
};
std::vector<P2> starAnnulusPlanar(const StarAnnulus& s, Elem e, std::vector<int>& conn);
// Places planar points (x, y, 0) in 3D: rotate by R (row-major), then translate.
std::vector<P3> place(const std::vector<P2>& planar, const std::array<double, 9>& R, const P3& t);

}  // namespace verify::ref
