// The calibration-target generator against references written here: OpenCV's object-point
// formulas (its calibration sample), the disk area πr², Riemann sums of the disk indicator, and a
// render of the upright target checked for its visible side.
#include <dicraster/calibration_target.hpp>
#include <dicraster/render.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

using namespace dicraster;

namespace {

double darkArea(const CalibrationTarget& t) {
    // Texels hold light + (dark − light) × coverage.
    const auto& shader = std::get<TextureShader>(t.mesh.shader);
    const Texture& tex = *shader.texture;
    const double texel = (t.x_max - t.x_min) / tex.width() * (t.y_max - t.y_min) / tex.height();
    double area = 0.0;
    for (double v : tex.texels()) area += (t.spec.light - v) / (t.spec.light - t.spec.dark) * texel;
    return area;
}

}  // namespace

TEST(CalibrationTarget, ObjectPointsFollowOpenCV) {
    CalibrationTargetSpec spec;
    spec.columns = 4, spec.rows = 11, spec.pitch_mm = 3.5;
    spec.pattern = TargetPattern::AsymmetricCircles, spec.shading = TargetShading::Texture, spec.texel_mm = 0.1;
    const CalibrationTarget a = makeCalibrationTarget(spec);
    ASSERT_EQ(a.object_points.size(), 44u);
    // OpenCV samples/cpp/calibration.cpp, calcChessboardCorners(ASYMMETRIC_CIRCLES_GRID).
    int k = 0;
    for (int i = 0; i < 11; ++i)
        for (int j = 0; j < 4; ++j, ++k) EXPECT_EQ(a.object_points[k], Vec3((2 * j + i % 2) * 3.5, i * 3.5, 0.0));
    spec.pattern = TargetPattern::Chessboard, spec.shading = TargetShading::Geometry, spec.columns = 9, spec.rows = 6;
    const CalibrationTarget c = makeCalibrationTarget(spec);
    ASSERT_EQ(c.object_points.size(), 54u);
    EXPECT_EQ(c.object_points[10], Vec3(3.5, 3.5, 0.0));  // row 1, column 1
    EXPECT_EQ(c.object_points[53], Vec3(8 * 3.5, 5 * 3.5, 0.0));
}

TEST(CalibrationTarget, DiskRectangleAreaIsExact) {
    const double r = 1.3, pi = std::numbers::pi;
    EXPECT_NEAR(diskRectangleArea(0, 0, r, -2, -2, 2, 2), pi * r * r, 1e-14);
    EXPECT_NEAR(diskRectangleArea(0, 0, r, 0, -2, 2, 2), pi * r * r / 2, 1e-14);
    EXPECT_NEAR(diskRectangleArea(0, 0, r, 0, 0, 2, 2), pi * r * r / 4, 1e-14);
    EXPECT_NEAR(diskRectangleArea(5, 5, r, 0, 0, 1, 1), 0.0, 0.0);
    EXPECT_NEAR(diskRectangleArea(0, 0, r, -0.2, -0.3, 0.4, 0.5), 0.6 * 0.8, 1e-15);  // inside
    // Rectangles cutting the rim in every way, against a 4000 x 4000 midpoint sum.
    const double boxes[][4] = {{0.5, 0.2, 1.6, 0.9}, {-1.5, -0.4, -0.9, 1.5}, {0.8, 0.8, 1.0, 1.2}, {-0.1, -1.4, 0.3, -1.1}};
    for (const auto& b : boxes) {
        const int n = 4000;
        double sum = 0.0;
        const double dx = (b[2] - b[0]) / n, dy = (b[3] - b[1]) / n;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const double x = b[0] + (i + 0.5) * dx, y = b[1] + (j + 0.5) * dy;
                sum += x * x + y * y < r * r;
            }
        EXPECT_NEAR(diskRectangleArea(0, 0, r, b[0], b[1], b[2], b[3]), sum * dx * dy, 2e-5 * (b[2] - b[0]) * (b[3] - b[1]) + 1e-6);
    }
}

TEST(CalibrationTarget, TexturesHoldTheExactDarkArea) {
    CalibrationTargetSpec spec;
    spec.shading = TargetShading::Texture;
    spec.texel_mm = 0.07;
    spec.pitch_mm = 5.0;
    spec.columns = 7, spec.rows = 5;
    for (const auto pattern : {TargetPattern::SymmetricCircles, TargetPattern::AsymmetricCircles}) {
        spec.pattern = pattern;
        spec.circle_diameter_mm = 2.4;
        const CalibrationTarget t = makeCalibrationTarget(spec);
        EXPECT_NEAR(darkArea(t), 35 * std::numbers::pi * 1.2 * 1.2, 1e-9);
    }
    spec.pattern = TargetPattern::Chessboard;
    const CalibrationTarget t = makeCalibrationTarget(spec);
    // 8 x 6 squares, half of them dark (both counts even).
    EXPECT_NEAR(darkArea(t), 24 * 25.0, 1e-9);
}

TEST(CalibrationTarget, ChessboardGeometryHasExactSquares) {
    CalibrationTargetSpec spec;
    spec.columns = 9, spec.rows = 6, spec.pitch_mm = 5.0, spec.border_mm = 4.0;
    const CalibrationTarget t = makeCalibrationTarget(spec);
    EXPECT_EQ(t.mesh.elementCount(), 12 * 9);
    const auto& values = std::get<NodalShader>(t.mesh.shader).values;
    double dark = 0.0, total = 0.0;
    for (std::int64_t e = 0; e < t.mesh.elementCount(); ++e) {
        const double* p0 = &t.mesh.points[3 * t.mesh.connectivity[4 * e]];
        const double* p2 = &t.mesh.points[3 * t.mesh.connectivity[4 * e + 2]];
        const double area = (p2[0] - p0[0]) * (p2[1] - p0[1]);
        total += area;
        if (values[4 * e] == spec.dark) {
            dark += area;
            // Dark squares: (a + b) even, a = floor(x / p), the corner square (−1, −1) among them.
            const int a = static_cast<int>(std::floor(p0[0] / 5.0 + 0.5)), b = static_cast<int>(std::floor(p0[1] / 5.0 + 0.5));
            EXPECT_EQ(((a + b) % 2 + 2) % 2, 0) << a << "," << b;
            EXPECT_DOUBLE_EQ(area, 25.0);
        }
    }
    EXPECT_DOUBLE_EQ(dark, 35 * 25.0);  // 10 x 7 squares, half dark
    EXPECT_DOUBLE_EQ(total, (50.0 + 8.0) * (35.0 + 8.0));
    EXPECT_DOUBLE_EQ(t.x_min, -9.0);
    EXPECT_DOUBLE_EQ(t.y_max, 34.0);
}

TEST(CalibrationTarget, PosesAreRigidAndUprightFacesTheRig) {
    CalibrationTargetSpec spec;
    spec.pitch_mm = 4.0;
    const CalibrationTarget t = makeCalibrationTarget(spec);
    const auto poses = calibrationPoses(t, 13, 30.0, 6.0, 25.0);
    ASSERT_EQ(poses.size(), 13u);
    for (const auto& pose : poses) {
        EXPECT_LT((pose.R.transpose() * pose.R - Mat3::Identity()).norm(), 1e-14);
        EXPECT_NEAR(pose.R.determinant(), 1.0, 1e-14);
        // The visible face's normal, −z of the target, makes at most the tilt with world +z.
        EXPECT_GE(pose.apply(Vec3(0, 0, -1)).dot(Vec3::UnitZ()) - pose.apply(Vec3::Zero()).dot(Vec3::UnitZ()),
                  std::cos(30.0 * std::numbers::pi / 180.0) - 1e-12);
    }
    const RigidTransform facing = targetPose(t, 0.0, 0.0, 0.0, Vec3::Zero());
    const auto upright = posedPoints(t, facing);
    EXPECT_LT((upright[0] - Vec3(-16.0, 10.0, 0.0)).norm(), 1e-12);  // grid centre (16, 10) at 0
    EXPECT_LT((upright[8] - Vec3(16.0, 10.0, 0.0)).norm(), 1e-12);   // x along world +x
    EXPECT_LT((upright[9] - Vec3(-16.0, 6.0, 0.0)).norm(), 1e-12);   // y along world −y

    // Seen by a camera looking down −z, upright, with back-face culling on: nothing is culled, the
    // first object point lands top left of the last.
    Intrinsics K{800.0, 800.0, 99.5, 79.5, 0.0};
    const Camera camera(200, 160, K, Camera::lookAt(Vec3(0, 0, 300), Vec3::Zero(), Vec3::UnitY()));
    RenderOptions options;
    options.cull_back_faces = true;
    const auto result = Renderer(camera, options).render(Scene{{posedMesh(t, facing)}});
    EXPECT_EQ(result.report.back_facing, 0);
    EXPECT_EQ(result.report.rasterised, t.mesh.elementCount());
    const Vec2 first = *camera.project(upright.front()), last = *camera.project(upright.back());
    EXPECT_LT(first.x(), last.x());
    EXPECT_LT(first.y(), last.y());
}

TEST(CalibrationTarget, BadSpecsAreInputErrors) {
    auto expectError = [](CalibrationTargetSpec spec, const std::string& fragment) {
        try {
            makeCalibrationTarget(spec);
            ADD_FAILURE() << "no InputError for " << fragment;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    CalibrationTargetSpec spec;
    spec.columns = 1;
    expectError(spec, "columns and rows");
    spec = {};
    spec.pitch_mm = 0.0;
    expectError(spec, "pitch_mm");
    spec = {};
    spec.border_mm = -1.0;
    expectError(spec, "border_mm");
    spec = {};
    spec.pattern = TargetPattern::SymmetricCircles;
    expectError(spec, "need TargetShading::Texture");
    spec.shading = TargetShading::Texture;
    spec.circle_diameter_mm = 10.0;
    expectError(spec, "below the centre distance");
    spec.circle_diameter_mm = 0.0;
    spec.texel_mm = 1e-4;
    expectError(spec, "exceeds 64 Mtexels");
}

// Where the rendered image puts an edge, measured without any detector: across a straight edge
// between levels L and R, sum (I − R) / (L − R) over a window is the distance from the window's
// start to the edge, for any symmetric blur. The texture's edges are where the projection says to
// a few thousandths of a pixel; the Geometry board's exact edges, seen through S x S point
// samples, are quantised to 1/S px when parallel to the pixel grid (the reason the OpenCV round
// trip uses Texture shading).
TEST(CalibrationTarget, RenderedEdgesAreWhereTheProjectionSaysTheyAre) {
    for (const auto shading : {TargetShading::Texture, TargetShading::Geometry}) {
        CalibrationTargetSpec spec;
        spec.pitch_mm = 15.0, spec.shading = shading, spec.texel_mm = 0.25;
        const CalibrationTarget t = makeCalibrationTarget(spec);
        const RigidTransform pose = targetPose(t, 0.0, 0.0, 0.0, Vec3::Zero());
        const Camera camera(640, 512, Intrinsics{1000.0, 1000.0, 321.3, 253.8, 0.0},
                            Camera::lookAt(Vec3(0, 0, 500), Vec3::Zero(), Vec3::UnitY()));
        RenderOptions options;
        options.subsampling = shading == TargetShading::Texture ? 2 : 4;
        const Image im = Renderer(camera, options).render(Scene{{posedMesh(t, pose)}}).image;
        double worst = 0.0;
        for (int j = 0; j < spec.columns; ++j)
            for (const double y : {7.5, 37.5}) {  // mid-height of square rows 0 and 2
                const Vec2 q = *camera.project(pose.apply(Vec3(j * 15.0, y, 0.0)));
                const int v = static_cast<int>(std::lround(q.y())), u0 = static_cast<int>(std::lround(q.x())) - 8;
                const double L = im.at(v, u0), R = im.at(v, u0 + 16);
                ASSERT_GT(std::fabs(L - R), 0.5);
                double edge = u0 - 0.5;  // left boundary of pixel u0
                for (int u = u0; u <= u0 + 16; ++u) edge += (im.at(v, u) - R) / (L - R);
                worst = std::max(worst, std::fabs(edge - q.x()));
            }
        if (shading == TargetShading::Texture) EXPECT_LT(worst, 1e-3);
        else EXPECT_LE(worst, 1.0 / 8.0 + 1e-9);  // half a sub-sample spacing
        std::printf("[edges] %s: worst edge offset %.2e px\n", shading == TargetShading::Texture ? "texture S=2" : "geometry S=4", worst);
    }
}
