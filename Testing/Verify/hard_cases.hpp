// dicraster-verify --hard: the hard-case suite (numerical stability).
//
// Every family builds geometry that stresses one pathway of the renderer, renders it through
// dicraster::Renderer and compares the result, sub-sample by sub-sample, with references computed
// here without Core: boundary-polygon winding masks (references.hpp) where the projection is
// one-to-one, and a forward-sampling reference (hard_reference.cpp) elsewhere: a fine parent grid
// is pushed through the independent map, pinhole and Brown-Conrady model, and every sub-sample that
// a grid cell's image can reach is solved for by an independent Newton iteration, keeping the
// nearest root (the depth test). The Newton solver of Core is also measured on its own
// (solveProjectedResidual with the renderer's settings and seeds) on a dense parent grid.
#pragma once

#include "references.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace verify::hard {

// Entry point: the whole suite, or with `quick` a cheap selection of each family (make test).
// Returns the number of failed rows.
int runHardCases(bool quick);

// ---- Independent geometry (hard_reference.cpp) ---------------------------------------------------
// Shape-function derivatives dN/dxi, dN/deta, written from the formulas independently of Core.
void shapeDerivatives(ref::Elem e, double xi, double eta, double* dxi, double* deta);
// Reference element of singleElement's construction (unit edge) with every midside node moved by
// f (fraction of the edge, > 0 away from the centroid, < 0 towards it).
std::vector<ref::P2> bulgedElement(ref::Elem e, double f);
// Minimum of the planar det J over an (n+1)^2 parent grid including the boundary.
double minDetJ2D(ref::Elem e, const std::vector<ref::P2>& nodes, int n);
// Minimum over the grid of (x_xi x x_eta) . n_c / |n_c| for a 3D element, n_c the normal at the
// parent centroid: negative where the surface folds back on itself, zero where it degenerates.
double minDetJ3D(ref::Elem e, const ref::P3* nodes, int n);
// Bulge fraction f at which min det J first reaches zero, by bisection of minDetJ2D (sign > 0:
// outward, < 0: inward).
double bulgeLimit(ref::Elem e, double sign);
// Radius of the first radial fold of Brown-Conrady: smallest r with d(r (1 + k1 r^2 + k2 r^4 +
// k3 r^6))/dr = 0 (+inf if none), by a fine scan and bisection.
double foldRadius(double k1, double k2, double k3);

// Forward chain: world point to (distorted) sensor pixel; false when not in front of the camera.
bool sensorPoint(const ref::Pinhole& c, const ref::P3& world, ref::P2& px, double& depth);
// Independent inverse distortion: sensor pixel -> normalised ideal coordinate on the unfolded
// branch (|x_n| < foldRadius, det d(x_d)/d(x_n) > 0), by damped Newton from several starts.
bool undistortRef(const ref::Pinhole& c, double u, double v, double& xn, double& yn);

// ---- Per-sub-sample forward-sampling reference ------------------------------------------------
struct SampleRef {
    int W = 0, H = 0, S = 1;
    std::vector<double> depth;          // camera-space z of the nearest root, +inf = none
    std::vector<std::int16_t> mesh;     // -1 = uncovered
    std::vector<std::int32_t> element;  // element of the nearest root
    std::vector<double> xi, eta;        // its parent coordinate
    std::vector<std::uint8_t> ambiguous;  // a root within 1e-9 of the domain boundary, or Newton
                                          // stalled within 1e-6 px (at a fold)
    std::vector<std::uint8_t> invalid;    // distorted cameras: no preimage on the unfolded branch
    std::int64_t invalid_count = 0;
    std::int64_t solves = 0;
    double seconds = 0.0;
};
// With distortion, only roots on the lens model's unfolded branch count (the engine's convention
// for sensor points where the model folds).
// `classify_all`: with distortion, classify every sub-sample of the sensor (SampleRef::invalid),
// not only those a cell's image reaches.
SampleRef sampleReference(const std::vector<ref::RefMesh>& meshes, const ref::Pinhole& cam, int W, int H, int S,
                          double max_cell_samples = 32.0, bool classify_all = false);

// Sub-sample coordinate (pixels) of sub-sample index i at S per pixel (the renderer's positions).
double sampleCoord(std::int64_t i, int S);

// printf-formats one number (the tables' cells).
std::string fmt(const char* format, double v);

// ---- Rows ------------------------------------------------------------------------------------------
enum class Expect {
    Recover,  // admissible: 100 % of covered sub-samples, nothing extra, nearest surface, reprojects
    Report,   // inadmissible or culled: counted in the RenderReport and nothing rendered wrongly
};

struct Case {
    std::string family, elem, param;
    std::vector<ref::RefMesh> meshes;  // values: mesh m is drawn with value m + 1
    ref::Pinhole cam;
    int W = 256, H = 256, S = 2;
    Expect expect = Expect::Recover;
    bool winding = true;     // also check against the boundary-polygon winding mask (one-to-one)
    bool splat = true;       // forward-sampling reference (else the winding mask is the reference)
    bool solver = true;      // Core's solver on a dense parent grid
    bool quick = false;      // part of --hard --quick
    double min_det = 0.0;    // independent min det J (reported), NaN = n/a
    bool admissible = true;
    double area = -1.0;      // analytic (Green) projected area in px^2, < 0 = n/a
    bool determinism = false;  // also render with other threads/tiles and mesh order: bit-identical
    bool tie = false;          // exactly coincident surfaces: the mesh order may decide
    double max_cell_px = 32.0;  // largest image of a reference cell, in sub-samples
    bool check_invalid = false;  // distortion: sensor points where the model folds must be reported
};

// Structured plate in the plane z = 0 of its own frame, [-hx, hx] x [-hy, hy], nx x ny cells
// (triangles: each cell split in two), nodes displaced in-plane by warp * sin(...) so that element
// edges are curved; then rotated by R and translated by t.
ref::RefMesh plateMesh(ref::Elem e, int nx, int ny, double hx, double hy, double warp,
                       const std::array<double, 9>& R, const ref::P3& t);

struct Outcome {
    bool pass = false;
    bool skipped = false;  // filtered out by DICRASTER_HARD_ONLY
    std::string note;  // first mismatch, or why
};

// Renders the case, compares, prints one table row and returns its outcome.
Outcome evaluate(const Case& c);
void printHeader(const char* title, const char* description);

// Placement helpers shared by the families.
ref::Pinhole standardCamera(int W, int H, double fx);
// Element of the planar reference construction (nodes in the unit frame, centred on their mean),
// scaled to `size_px` pixels across at depth z on the optical axis, rotated by R.
ref::RefMesh placeElement(ref::Elem e, const std::vector<ref::P2>& planar, const ref::Pinhole& cam, double size_px,
                          double z, const std::array<double, 9>& R);

// The families (hard_cases.cpp, hard_views.cpp, hard_scale.cpp).
void familyBulge(bool quick, std::vector<Outcome>& out);
void familyGrazing(bool quick, std::vector<Outcome>& out);
void familyCameraPlane(bool quick, std::vector<Outcome>& out);
void familyDistortion(bool quick, std::vector<Outcome>& out);
void familyScale(bool quick, std::vector<Outcome>& out);
void familyDepthFight(bool quick, std::vector<Outcome>& out);
void familySelfOcclusion(bool quick, std::vector<Outcome>& out);
void familyTolerance(bool quick, std::vector<Outcome>& out);  // hard_tolerance.cpp

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

}  // namespace verify::hard
