// OpenCV's longer distortion models (rational k4..k6, thin prism s1..s4, tilted sensor tau_x,
// tau_y) beyond what test_camera.cpp checks for every lens (forward against cv::projectPoints,
// round trip, cv::undistortPoints): the fold radius of the rational model, the reach bound that
// refuses points without a solve, the fuzz findings of the inverse (Testing/Fuzz/README.md), and a
// render through a 14-coefficient camera against OpenCV.
#include "test_distortion.hpp"
#include "test_scenes.hpp"

#include <dicraster/camera.hpp>
#include <dicraster/distortion.hpp>
#include <dicraster/render.hpp>

#include <gtest/gtest.h>

// OpenCV's headers mix enum types, which C++20 deprecates; that is theirs to fix, not ours.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-enum-enum-conversion"
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#pragma GCC diagnostic pop

#include <cmath>
#include <limits>
#include <vector>

namespace dicraster {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> coefficients(std::initializer_list<std::pair<int, double>> set, int n) {
    std::vector<double> c(n, 0.0);
    for (auto [i, v] : set) c[i] = v;
    return c;
}

using testing::detJacobian;

TEST(DistortionModels, ModelIsPickedOncePerLens) {
    EXPECT_EQ(Distortion().model(), Distortion::Model::None);
    EXPECT_EQ(Distortion(std::vector<double>(14, 0.0)).model(), Distortion::Model::None);
    EXPECT_EQ(Distortion(coefficients({{0, -0.1}}, 14)).model(), Distortion::Model::BrownConrady);
    for (int i = 5; i < 14; ++i) {
        const Distortion d(coefficients({{i, 0.01}}, 14));
        EXPECT_EQ(d.model(), Distortion::Model::Full) << "index " << i;
        EXPECT_FALSE(d.isIdentity());
        EXPECT_EQ(d.coefficient(i), 0.01);
    }
}

TEST(DistortionModels, JacobianMatchesFiniteDifferences) {
    const std::vector<std::vector<double>> lenses = {
        {2.1, -8.5, 1e-3, -1e-3, 12.0, 2.4, -7.9, 11.5},
        {-0.28, 0.09, 1e-3, -1e-3, -0.01, 0.05, 0.01, 0.002, 0.02, -0.01, 0.015, 0.005},
        {-0.25, 0.08, 1e-3, -5e-4, -0.01, 0.05, 0.01, 0, 0.01, -0.005, 0.008, 0.002, 0.09, -0.07}};
    for (const auto& c : lenses) {
        SCOPED_TRACE(::testing::Message() << c.size() << " coefficients");
        testing::expectJacobianMatchesFiniteDifferences(Distortion(c));
    }
}

// rho(r) = r / (1 + k4 r^2): d rho/dr = (1 - k4 r^2) / (1 + k4 r^2)^2, so for k4 > 0 the lens
// folds at r* = 1/sqrt(k4) with rho(r*) = r* / 2; for k4 < 0 the denominator has a pole at
// r = 1/sqrt(-k4), where rho runs off to infinity (no fold, but rays beyond land reversed).
TEST(DistortionModels, RationalFoldRadiusAndPole) {
    const Distortion fold(coefficients({{5, 0.5}}, 8));
    EXPECT_NEAR(fold.foldRadius(), std::sqrt(2.0), 1e-14);
    EXPECT_NEAR(fold.unfoldedReach(), std::sqrt(2.0) / 2.0, 1e-8);
    const Distortion pole(coefficients({{5, -0.5}}, 8));
    EXPECT_NEAR(pole.foldRadius(), std::sqrt(2.0), 1e-14);
    EXPECT_EQ(pole.unfoldedReach(), kInf);
    EXPECT_EQ(Distortion(coefficients({{0, 0.1}, {5, 0.05}}, 8)).foldRadius(), kInf);

    // A general rational lens: the first r where the radial image stops increasing, found by a
    // dense march along the x axis through the forward model alone.
    const Distortion d({-0.3, 0.02, 0.0, 0.0, 0.001, 0.2, 0.01, 0.001});  // r* = 0.965
    double previous = 0.0, rFold = kInf;
    for (double r = 1e-4; r < 5.0; r += 1e-4) {
        const double rho = d.distort(Vec2(r, 0.0)).x();
        if (!(rho > previous)) {
            rFold = r - 0.5e-4;
            break;
        }
        previous = rho;
    }
    ASSERT_TRUE(std::isfinite(rFold));
    EXPECT_NEAR(d.foldRadius(), rFold, 1e-4);
    EXPECT_NEAR(d.unfoldedReach(), previous, 1e-7);
}

// A negligible highest coefficient (k3 = -3e-288) puts Cauchy's root bound at 1e288; the fold scan
// must still find the first fold near r = 1 (fuzz: regressions/camera_inverse/6-*, where r* came
// out as 4e142 and a ray at r = 8.3 was "found" at r = 0.79).
TEST(DistortionModels, NegligibleHighestCoefficientDoesNotHideTheFold) {
    EXPECT_NEAR(Distortion::brownConrady(-0.5, 0.0, 0.0, 0.0, -3e-288).foldRadius(), std::sqrt(2.0 / 3.0), 1e-14);
    const Distortion d({0.06085868994705379, 0.015533739700913429, 0, 0, -2.98868604640266e-288, 0,
                        0.17952370783314109, 0});
    double previous = 0.0, rFold = kInf;
    for (double r = 1e-4; r < 5.0; r += 1e-4) {
        const double rho = d.distort(Vec2(r, 0.0)).x();
        if (!(rho > previous)) {
            rFold = r - 0.5e-4;
            break;
        }
        previous = rho;
    }
    EXPECT_NEAR(d.foldRadius(), rFold, 1e-4);
}

// The rational fold above, seen from the sensor: only the unfolded branch is returned.
TEST(DistortionModels, RationalLensReturnsOnlyTheUnfoldedBranch) {
    const Distortion d(coefficients({{5, 0.5}}, 8));
    const double rStar = std::sqrt(2.0), rhoMax = rStar / 2.0;
    int accepted = 0;
    for (double rd = 0.005; rd < 1.0; rd += 0.005) {
        for (double angle : {0.0, 0.7, 2.0, -2.5}) {
            const Vec2 xd(rd * std::cos(angle), rd * std::sin(angle));
            Vec2 q;
            const bool ok = d.undistort(xd, q);
            if (std::abs(rd - rhoMax) > 1e-6) {
                EXPECT_EQ(ok, rd < rhoMax) << "r_d = " << rd;
            }
            if (!ok) continue;
            ++accepted;
            EXPECT_LT(q.norm(), rStar);
            EXPECT_GT(detJacobian(d, q), 0.0);
            EXPECT_LT((d.distort(q) - xd).norm(), 2e-14);
            // rho = r / (1 + r^2 / 2) inverts in closed form on the unfolded branch.
            const double r = (1.0 - std::sqrt(1.0 - 2.0 * rd * rd)) / rd;
            EXPECT_NEAR(q.norm(), r, 1e-12 / (1.0 - rd / rhoMax));
        }
    }
    EXPECT_GT(accepted, 500);
    // A ray beyond the fold lands on the sensor too; the inverse gives the unfolded preimage.
    const Vec2 folded(2.0, 0.3);
    EXPECT_LT(detJacobian(d, folded), 0.0);
    Vec2 q;
    ASSERT_TRUE(d.undistort(d.distort(folded), q));
    EXPECT_LT(q.norm(), rStar);
    EXPECT_LT((d.distort(q) - d.distort(folded)).norm(), 2e-14);
}

// Nothing inside r* maps beyond unfoldedReach(): a point there is refused without a solve (fuzz
// finding 4), and the bound is not so loose that it would refuse nothing.
TEST(DistortionModels, ReachBoundsTheUnfoldedImage) {
    const std::vector<std::vector<double>> lenses = {
        {-0.45, 0.12, 0.01, -0.02, -0.2},  // finding 4's lens, r* = 0.80
        {-0.25, 0.03, 2e-3, -1e-3, 0.005, 0.2, 0.01, 0.002, 0.01, -0.004, 0.006, 0.003}};
    for (const auto& c : lenses) {
        const Distortion d(c);
        ASSERT_TRUE(std::isfinite(d.foldRadius()));
        double largest = 0.0;
        for (double s = 0.0; s < 1.0; s += 0.01)
            for (double a = 0.0; a < 6.3; a += 0.05) {
                const Vec2 q = s * d.foldRadius() * Vec2(std::cos(a), std::sin(a));
                largest = std::max(largest, d.distort(q).norm());
            }
        EXPECT_LE(largest, d.unfoldedReach());
        EXPECT_GT(largest, 0.9 * d.unfoldedReach());
        Vec2 q;
        for (double a = 0.0; a < 6.3; a += 0.1)
            EXPECT_FALSE(d.undistort(1.0001 * d.unfoldedReach() * Vec2(std::cos(a), std::sin(a)), q));
    }
}

// Fuzz finding 2: with k3 r^6 dominant, Newton from x_d shrinks |q| by only ~6/7 a step, and
// near the fold of a strong pincushion it stalls; both ran out of iterations.
TEST(DistortionInverse, StrongPincushionIsInvertedFarFromTheAxis) {
    {
        const Distortion d({1.0, 1.0, 0.0, 0.0, 1.0});  // no fold
        const Vec2 xn(2.336, 0.234);
        Vec2 q;
        ASSERT_TRUE(d.undistort(d.distort(xn), q));
        EXPECT_LT((q - xn).norm(), 1e-13);
    }
    // The hard suite's pincushion (k1 = +0.5, k2 = -0.35): every ray well inside the fold, where
    // the radial image is one-to-one, is found again from its image.
    const Distortion d({0.5, -0.35, 1e-3, 1e-3, 0.02});
    const double rStar = d.foldRadius();
    ASSERT_NEAR(rStar, 1.192, 1e-3);
    int missed = 0, checked = 0;
    double worst = 0.0;
    for (double s = 0.01; s < 0.98; s += 0.01)
        for (double a = 0.0; a < 6.28; a += 0.02) {
            const Vec2 xn = s * rStar * Vec2(std::cos(a), std::sin(a));
            if (!(detJacobian(d, xn) > 0.0)) continue;
            ++checked;
            Vec2 q;
            if (!d.undistort(d.distort(xn), q)) {
                ++missed;
                continue;
            }
            worst = std::max(worst, (d.distort(q) - d.distort(xn)).norm());
        }
    EXPECT_GT(checked, 25000);
    EXPECT_EQ(missed, 0);
    EXPECT_LT(worst, 5e-14);
}

// Fuzz finding 3: a Newton step below 1e-15 (1 + |q|) was taken as convergence, but where |J| is
// huge (p1 = -2.9e81) a tiny step leaves a residual of 1e52 px. A result may be refused; a
// valid one must reproduce its sensor point.
TEST(DistortionInverse, TinyStepIsNoRootWithoutASmallResidual) {
    // The fuzzer's camera (regressions/camera_inverse/3-*): r* = 3e-14, so nearly every pixel is
    // beyond the fold; pixel (-3, -4323) used to come back valid with an image 1e55 px away.
    const double f = 3308.6682281433605;
    const Camera camera(1, 1441, {f, f, 0.95464868564158678, 730.76324819936417, 0.0}, Pose{},
                        Distortion({-200.0, -198.77463886514306, -2.8552764879344773e+81,
                                    0.25078221689909669, -1.692036566384697e+80}));
    EXPECT_FALSE(camera.normalisedFromPixel(Vec2(-3.0, -4323.0)).valid);
    int valid = 0;
    for (double u = -3.0; u < 4.0; u += 0.25)
        for (double v = -4323.0; v < 5000.0; v += 37.0) {
            const InverseResult r = camera.normalisedFromPixel(Vec2(u, v));
            if (!r.valid) continue;
            ++valid;
            const Vec2 back = camera.pixelFromNormalised(r.normalised);
            // Eq. 9-10 round by a few ulps of their largest term, here 3 |p1| |x_n|^2, in pixels.
            const double rounding = 64.0 * std::numeric_limits<double>::epsilon() * f * 3.0 *
                                    2.8552764879344773e+81 * r.normalised.squaredNorm();
            EXPECT_LE((back - Vec2(u, v)).norm(), 1e-6 + rounding) << u << ", " << v;
        }
    std::printf("[finding 3] %d sampled pixels valid, each reproduced\n", valid);
}

// End to end: a renderer with a 14-coefficient camera (rational, thin prism, 5 and 4 degrees of
// tilt) against OpenCV. Pixel values: the field at the ray cv::undistortPoints gives for the pixel
// centre (S = 1); truth: the surface point of the reported parent coordinate projects with
// cv::projectPoints onto the pixel centre.
TEST(DistortionRender, FourteenCoefficientCameraMatchesOpenCV) {
    const std::vector<double> c = {-0.25, 0.08, 1e-3, -5e-4, -0.01, 0.05, 0.01, 0.0,
                                   0.01,  -0.005, 0.008, 0.002, 0.09, -0.07};
    const Camera camera = testing::frontCamera(160, 120, 150.0, Distortion(c));
    // A plane z = 10 + 0.3 x + 0.2 y beyond the field of view, a linear field on it.
    const auto place = [](double x, double y) { return Vec3(x, y, 10.0 + 0.3 * x + 0.2 * y); };
    const auto field = [](const Vec3& p) { return 2.0 * p.x() + 3.0 * p.y() + 1.0; };
    Mesh mesh = testing::gridMesh(ElementType::Quad8, 3, 2, -12, 12, -9, 9, place);
    NodalShader shader;
    for (std::size_t i = 0; i < mesh.points.size(); i += 3)
        shader.values.push_back(field(Vec3(mesh.points[i], mesh.points[i + 1], mesh.points[i + 2])));
    mesh.shader = shader;
    RenderOptions o;
    o.cull_back_faces = false;
    o.background = -1.0;
    o.truth = true;
    const Scene scene{{mesh}};
    const RenderResult result = Renderer(camera, o).render(scene);
    EXPECT_EQ(result.report.invalid_sensor_points, 0);

    const auto& K = camera.intrinsics();
    const cv::Matx33d Kcv(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
    const cv::Mat dist = cv::Mat(c, true).reshape(1, 1);
    std::vector<cv::Point2d> pixels, rays, reprojected;
    for (int v = 0; v < camera.height(); ++v)
        for (int u = 0; u < camera.width(); ++u) pixels.emplace_back(u, v);
    cv::undistortPoints(pixels, rays, Kcv, dist, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-16));
    std::vector<cv::Point3d> rays3;
    for (const auto& r : rays) rays3.emplace_back(r.x, r.y, 1.0);
    cv::projectPoints(rays3, cv::Vec3d::zeros(), cv::Vec3d::zeros(), Kcv, dist, reprojected);

    std::vector<cv::Point3d> truthPoints;
    std::vector<std::size_t> truthPixels;
    int compared = 0;
    double worstValue = 0.0;
    for (std::size_t k = 0; k < pixels.size(); ++k) {
        const int u = static_cast<int>(pixels[k].x), v = static_cast<int>(pixels[k].y);
        ASSERT_GE(result.image.element_id[k], 0) << "the plane covers the sensor: pixel " << u << "," << v;
        truthPoints.emplace_back(0, 0, 0);
        const Vec3 p = surfacePoint(mesh, result.image.element_id[k], result.image.parent[2 * k],
                                    result.image.parent[2 * k + 1], 0);
        truthPoints.back() = cv::Point3d(p.x(), p.y(), p.z());
        truthPixels.push_back(k);
        // Where OpenCV's own iteration has converged (its reprojection is on the pixel).
        if (std::hypot(reprojected[k].x - u, reprojected[k].y - v) > 1e-9) continue;
        const double t = 10.0 / (1.0 - 0.3 * rays[k].x - 0.2 * rays[k].y);
        const double expected = field(Vec3(t * rays[k].x, t * rays[k].y, t));
        worstValue = std::max(worstValue, std::abs(result.image.at(v, u) - expected));
        ++compared;
    }
    EXPECT_GT(compared, 15000);
    EXPECT_LT(worstValue, 1e-8);

    std::vector<cv::Point2d> truthImage;
    cv::projectPoints(truthPoints, cv::Vec3d::zeros(), cv::Vec3d::zeros(), Kcv, dist, truthImage);
    double worstTruth = 0.0;
    for (std::size_t i = 0; i < truthPixels.size(); ++i) {
        const cv::Point2d centre = pixels[truthPixels[i]];
        worstTruth = std::max(worstTruth, std::hypot(truthImage[i].x - centre.x, truthImage[i].y - centre.y));
    }
    EXPECT_LT(worstTruth, 1e-8);
    std::printf("[14-coefficient render] %d pixels vs cv::undistortPoints: max |value error| = %.3g; "
                "truth points through cv::projectPoints: max %.3g px\n",
                compared, worstValue, worstTruth);
}

}  // namespace
}  // namespace dicraster
