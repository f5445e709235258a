// Planar calibration targets in OpenCV's conventions, as meshes the renderer can image, so that a
// virtual rig can be calibrated from its own images exactly as in the lab (cv::findCirclesGrid /
// cv::findChessboardCorners, then cv::calibrateCamera / cv::stereoCalibrate).
//
// Target frame (OpenCV's object frame): the features lie in the plane z = 0, object point (0, 0, 0)
// is the first point OpenCV reports, x runs along a row of the pattern, y across rows, and z = x × y
// points *into* the target, away from a camera that sees it upright. The plate's visible face is
// therefore its −z side (the element normals point to −z, so back-face culling keeps it).
//
// Patterns and their object points (pitch p, patternSize = (columns, rows) as OpenCV takes it):
//   Chessboard         inner corners (j p, i p, 0), i < rows, j < columns; (columns + 1) x (rows + 1)
//                      squares, the corner squares dark;
//   SymmetricCircles   circle centres (j p, i p, 0);
//   AsymmetricCircles  circle centres ((2 j + i mod 2) p, i p, 0), OpenCV's sample convention: rows
//                      of `columns` circles 2p apart, rows p apart, odd rows shifted by p.
// Each point list is row-major (i outer, j inner), the order OpenCV returns detections in when it
// sees the target upright. Symmetric grids and chessboards look the same rotated by 180 degrees, so
// OpenCV may report them reversed; an asymmetric grid with an odd row count is unambiguous.
#pragma once

#include <dicraster/mesh.hpp>

#include <vector>

namespace dicraster {

enum class TargetPattern { Chessboard, SymmetricCircles, AsymmetricCircles };

// How the pattern is put on the plate.
//   Geometry: one quad4 element per chessboard square and border cell, each a constant NodalShader,
//             so the edges are the element edges themselves, exact to the renderer's Newton
//             tolerance (chessboard only);
//   Texture:  one quad4 plate with a TextureShader whose texels hold the exact area fraction of the
//             pattern inside each texel (circles by closed-form disk-rectangle area), i.e. an
//             anti-aliased texture with a box prefilter of one texel.
enum class TargetShading { Geometry, Texture };

struct CalibrationTargetSpec {
    TargetPattern pattern = TargetPattern::Chessboard;
    int columns = 9;                  // OpenCV patternSize.width, >= 2 (>= 3 for circle grids)
    int rows = 6;                     // OpenCV patternSize.height, >= 2 (>= 3 for circle grids)
    double pitch_mm = 10.0;           // square side / centre spacing (OpenCV's squareSize)
    double circle_diameter_mm = 0.0;  // 0: half the nearest-neighbour centre distance
    double border_mm = 10.0;          // light margin beyond the outermost square or circle, > 0
    double dark = 0.0;                // value of squares and circles
    double light = 1.0;               // value of the plate
    TargetShading shading = TargetShading::Geometry;  // circle grids need Texture
    double texel_mm = 0.05;           // texture resolution (Texture shading)
    TextureKernel kernel = TextureKernel::CatmullRom;
};

struct CalibrationTarget {
    CalibrationTargetSpec spec;
    Mesh mesh;                       // target frame, static, z = 0
    std::vector<Vec3> object_points; // OpenCV's order (see above), target frame
    double x_min = 0, x_max = 0, y_min = 0, y_max = 0;  // plate extent, target frame
    double circle_radius_mm = 0.0;   // circle grids only
};

// Throws InputError for too few rows or columns, a non-positive or non-finite pitch, border,
// diameter or texel size, circles that overlap (diameter >= nearest-neighbour distance), Geometry
// shading of a circle grid, or a texture that would exceed 64 Mtexels.
CalibrationTarget makeCalibrationTarget(const CalibrationTargetSpec& spec);

// A rigid target-to-world transform: x_world = R x_target + t.
struct RigidTransform {
    Mat3 R = Mat3::Identity();
    Vec3 t = Vec3::Zero();
    Vec3 apply(const Vec3& p) const { return R * p + t; }
};

// The target's mesh with its points moved to the world by `pose` (shader and texture shared).
Mesh posedMesh(const CalibrationTarget& target, const RigidTransform& pose);
// The object points in the world.
std::vector<Vec3> posedPoints(const CalibrationTarget& target, const RigidTransform& pose);

// A pose facing a rig that looks along world −z with image up = world +y (stereo_rig's defaults):
// upright, the target's x is world +x, its y world −y and its visible face looks to +z. The target
// is first tilted by `tilt_deg` about the in-plane axis at `tilt_direction_deg` from its x axis,
// then spun by `spin_deg` about its normal, and its point grid's centre is put at `centre`.
RigidTransform targetPose(const CalibrationTarget& target, double tilt_deg, double tilt_direction_deg,
                          double spin_deg, const Vec3& centre);

// `count` varied poses for calibration (deterministic): pose 0 facing the rig at the origin, spun by
// 8 degrees (no edge parallel to the pixel grid), then tilts of
// max_tilt_deg and 0.6 max_tilt_deg alternating, in directions spread by the golden angle, spins of
// ±10 degrees, grid centres within ±max_offset_mm in x and y and ±max_depth_mm along z.
std::vector<RigidTransform> calibrationPoses(const CalibrationTarget& target, int count,
                                             double max_tilt_deg, double max_offset_mm,
                                             double max_depth_mm);

// Exact area of the disk of radius r about (cx, cy) inside the rectangle [x0, x1] x [y0, y1]: what
// a circle target's texels are shaded with.
double diskRectangleArea(double cx, double cy, double r, double x0, double y0, double x1, double y1);

}  // namespace dicraster
