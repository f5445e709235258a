// The lab's calibration workflow run on our images: render a target at varied poses through a
// stereo pair, let OpenCV find it (findChessboardCorners + cornerSubPix, findCirclesGrid) and
// calibrate (calibrateCamera per camera, stereoCalibrate for the pair), and compare what OpenCV
// recovers with the cameras we rendered through. OpenCV knows nothing of Core, so this checks the
// camera model, the pixel convention and the distortion's direction and size end to end.
//
// Two measures catch a pixel-convention slip. (1) OpenCV's detections against the exact projection
// of the object points: their mean offset is below 0.01 px, a half-pixel slip makes it 0.5. (2) The
// calibrated principal point, which a slip moves by the same half pixel (HalfPixelShiftIsCaught).
//
// The rig keeps the paper's geometry (Table 8: 500 mm standoff, 20 degree stereo angle) on a small
// 640 x 512 sensor with a wide lens (fx = fy = 1000 px, half field 17.7 x 14.3 degrees) so that the
// suite renders in seconds and the calibration is well conditioned: at the paper's 50 mm lens
// (half field 5 degrees) 13 views pin cx only to several pixels, whatever renders them. The
// principal points are off-centre and differ between the cameras.
#include <dicraster/calibration_target.hpp>
#include <dicraster/render.hpp>
#include <dicraster/sensor_model.hpp>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <string>

using namespace dicraster;

namespace {

constexpr int kWidth = 640, kHeight = 512;
constexpr double kFocal = 1000.0;  // a 13.8 mm lens on 13.8 um pixels
constexpr double kStandoff = 500.0, kStereoAngleDeg = 20.0;
constexpr int kSubsampling = 2;
constexpr int kPoses = 18;
constexpr double kPsfSigma = 0.8;

// Bounds reached, with margin over the measured values (printed by each case; see the report).
struct Tolerances {
    double focal, centre;       // px
    double k1, k2, p;           // coefficients
    double field;               // px: distortion displacement at the detected points
    double angle, baseline;     // stereo rotation (degrees) and translation (mm, |T| = 173.6 mm)
};

struct Case {
    std::string name;
    TargetPattern pattern;
    bool distorted;
    Tolerances tol;
};

std::string caseName(const ::testing::TestParamInfo<Case>& info) { return info.param.name; }
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

// OpenCV's distCoeffs order (k1, k2, p1, p2, k3). Over the sensor (|x_n| <= 0.41) k1 moves the
// corners by ~17 px, k2 by ~1.4 px, p1 and p2 by ~0.2 px. k3 is not rendered and is held at zero in
// every fit (CALIB_FIX_K3): left free it only trades off against k1 and k2.
Distortion testDistortion() { return Distortion::brownConrady(-0.25, 0.12, 8e-4, -5e-4); }

std::array<Camera, 2> stereoPair(bool distorted, double shift_px = 0.0) {
    const double half = 0.5 * kStereoAngleDeg * std::numbers::pi / 180.0;
    const Vec3 view(0, 0, -1), right(1, 0, 0), up(0, 1, 0);
    const Intrinsics k0{kFocal, kFocal, 321.3 + shift_px, 253.8 + shift_px, 0.0};
    const Intrinsics k1{kFocal, kFocal, 317.6 + shift_px, 258.2 + shift_px, 0.0};
    const Distortion d = distorted ? testDistortion() : Distortion{};
    // stereo_rig(symmetric=True): centres at −standoff (cos(a/2) view ± sin(a/2) right).
    const Vec3 eye0 = -kStandoff * (std::cos(half) * view - std::sin(half) * right);
    const Vec3 eye1 = -kStandoff * (std::cos(half) * view + std::sin(half) * right);
    return {Camera(kWidth, kHeight, k0, Camera::lookAt(eye0, Vec3::Zero(), up), d),
            Camera(kWidth, kHeight, k1, Camera::lookAt(eye1, Vec3::Zero(), up), d)};
}

// Texture shading for every pattern: its texels are exact area averages, and with texels about
// the sub-sample spacing the rendered edge position varies continuously. The Geometry chessboard's
// edges are exact but seen through S x S point samples, so an edge parallel to the pixel grid is
// only resolved to 1/S px (measured: corners off by up to 0.2 px at S = 3).
CalibrationTarget testTarget(TargetPattern pattern) {
    CalibrationTargetSpec s;
    s.pattern = pattern;
    s.shading = TargetShading::Texture;
    s.dark = 0.05, s.light = 0.95;
    s.texel_mm = 0.25;  // half the 0.5 mm pixel footprint: the sub-sample spacing at S = 2
    switch (pattern) {
    case TargetPattern::Chessboard: s.columns = 9, s.rows = 6, s.pitch_mm = 15.0, s.border_mm = 10.0; break;
    case TargetPattern::SymmetricCircles: s.columns = 9, s.rows = 7, s.pitch_mm = 16.0, s.circle_diameter_mm = 6.0, s.border_mm = 10.0; break;
    case TargetPattern::AsymmetricCircles: s.columns = 5, s.rows = 11, s.pitch_mm = 11.0, s.circle_diameter_mm = 6.0, s.border_mm = 10.0; break;
    }
    return makeCalibrationTarget(s);
}

cv::Mat toMat(const Image& im, int type) {
    cv::Mat m(im.height, im.width, type);
    for (int v = 0; v < im.height; ++v)
        for (int u = 0; u < im.width; ++u) {
            const double g = 255.0 * im.at(v, u);
            if (type == CV_8U) m.at<std::uint8_t>(v, u) = cv::saturate_cast<std::uint8_t>(g);
            else m.at<float>(v, u) = static_cast<float>(g);
        }
    return m;
}

// What OpenCV found in one view, in our object-point order. Symmetric grids and chessboards are
// the same pattern rotated by 180 degrees, so OpenCV may list them reversed: the order closer to
// the exact projection is taken (identity or reversal only, nothing else is relabelled).
struct Detection {
    bool found = false;
    std::vector<cv::Point2f> points;
    double rms_vs_truth = 0.0;  // px, detected vs Camera::project of the posed object points
    Vec2 mean_vs_truth = Vec2::Zero();
};

Detection detect(const Image& rendered, const CalibrationTarget& target, const std::vector<Vec2>& truth) {
    Detection d;
    // A lens's point spread (sigma 0.8 px): without it edges are one pixel wide and cornerSubPix's
    // gradients and the blob detector's contours are biased by up to ~0.05 px; a symmetric blur
    // moves neither straight edges, corners nor circle centroids.
    SensorModel optics;
    optics.psf_sigma_px = kPsfSigma;
    const Image im = applySensorModel(rendered, optics);
    const cv::Size pattern(target.spec.columns, target.spec.rows);
    const cv::Mat grey = toMat(im, CV_8U);
    std::vector<cv::Point2f> pts;
    if (target.spec.pattern == TargetPattern::Chessboard) {
        d.found = cv::findChessboardCorners(grey, pattern, pts, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (d.found)  // refine on the unquantised image: the quantiser is not what is under test
            cv::cornerSubPix(toMat(im, CV_32F), pts, cv::Size(6, 6), cv::Size(-1, -1),
                             cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 200, 1e-6));
    } else {
        d.found = cv::findCirclesGrid(grey, pattern, pts,
                                      target.spec.pattern == TargetPattern::SymmetricCircles ? cv::CALIB_CB_SYMMETRIC_GRID
                                                                                             : cv::CALIB_CB_ASYMMETRIC_GRID);
    }
    if (!d.found || pts.size() != truth.size()) return d.found = false, d;
    auto residual = [&](bool reversed, Vec2& mean) {
        double sum = 0.0;
        mean.setZero();
        for (std::size_t k = 0; k < pts.size(); ++k) {
            const cv::Point2f& p = pts[reversed ? pts.size() - 1 - k : k];
            const Vec2 e(p.x - truth[k].x(), p.y - truth[k].y());
            sum += e.squaredNorm(), mean += e;
        }
        mean /= static_cast<double>(pts.size());
        return std::sqrt(sum / pts.size());
    };
    Vec2 m0, m1;
    const double r0 = residual(false, m0), r1 = residual(true, m1);
    if (r1 < r0) std::reverse(pts.begin(), pts.end());
    d.rms_vs_truth = std::min(r0, r1);
    d.mean_vs_truth = r1 < r0 ? m1 : m0;
    d.points = std::move(pts);
    return d;
}

struct Views {
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image[2];
    double worst_truth_rms = 0.0;  // px, over views and cameras
    Vec2 mean_truth_offset = Vec2::Zero();
};

// Renders every pose through `render` and keeps the views both cameras detected; the detections
// are compared with the projection through `truth` (the same cameras, unless a test emulates a
// renderer that disagrees with its own camera).
Views renderAndDetect(const CalibrationTarget& target, const std::array<Camera, 2>& render,
                      const std::array<Camera, 2>& truth) {
    RenderOptions options;
    options.subsampling = kSubsampling;
    options.background = 0.4;
    const Renderer renderers[2] = {Renderer(render[0], options), Renderer(render[1], options)};
    std::vector<cv::Point3f> object;
    for (const Vec3& p : target.object_points) object.emplace_back(float(p.x()), float(p.y()), float(p.z()));
    Views views;
    int counted = 0;
    for (const RigidTransform& pose : calibrationPoses(target, kPoses, 30.0, 12.0, 40.0)) {
        const Scene scene{{posedMesh(target, pose)}};
        Detection det[2];
        for (int c = 0; c < 2; ++c) {
            // The whole plate must be on the sensor, or the pose set is wrong, not the renderer.
            for (const double x : {target.x_min, target.x_max})
                for (const double y : {target.y_min, target.y_max}) {
                    const auto q = truth[c].project(pose.apply(Vec3(x, y, 0)));
                    EXPECT_TRUE(q && q->x() > 2 && q->y() > 2 && q->x() < kWidth - 3 && q->y() < kHeight - 3)
                        << "plate corner off camera " << c;
                }
            std::vector<Vec2> exact;
            for (const Vec3& w : posedPoints(target, pose)) exact.push_back(*truth[c].project(w));
            det[c] = detect(renderers[c].render(scene).image, target, exact);
        }
        if (!det[0].found || !det[1].found) continue;
        views.object.push_back(object);
        for (int c = 0; c < 2; ++c) {
            views.image[c].push_back(det[c].points);
            views.worst_truth_rms = std::max(views.worst_truth_rms, det[c].rms_vs_truth);
            views.mean_truth_offset += det[c].mean_vs_truth;
            ++counted;
        }
    }
    if (counted) views.mean_truth_offset /= counted;
    return views;
}

struct Calibration {
    cv::Mat K, D;
    double rms = 0.0;
};

const cv::TermCriteria kConverge(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);

// An undistorted camera is calibrated as a lab would a lens known to be distortion-free, with the
// distortion held at zero: fitting k1, k2, p1, p2 as well adds unknowns that correlate with the
// principal point, and at this field cx then scatters by ~0.9 px instead of ~0.2 px over 13 views.
Calibration calibrate(const Views& views, int camera, bool distorted) {
    Calibration c;
    std::vector<cv::Mat> rvecs, tvecs;
    const int flags = distorted ? cv::CALIB_FIX_K3
                                : cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
    c.rms = cv::calibrateCamera(views.object, views.image[camera], cv::Size(kWidth, kHeight), c.K, c.D, rvecs,
                                tvecs, flags, kConverge);
    return c;
}

// Largest distance in pixels between where the rendered and the fitted distortion put the points
// OpenCV saw: k1 and k2 trade off against each other, the displacement field they make over the
// observed region does not (outside it neither model is constrained).
double distortionFieldDifference(const cv::Mat& D, const Camera& camera, const Views& views, int c) {
    const Intrinsics& k = camera.intrinsics();
    const Distortion fitted(std::vector<double>(D.begin<double>(), D.end<double>()));
    double worst = 0.0;
    for (const auto& view : views.image[c])
        for (const cv::Point2f& p : view) {
            const InverseResult xn = camera.normalisedFromPixel(Vec2(p.x, p.y));
            if (!xn.valid) continue;
            const Vec2 a = camera.distortion().distort(xn.normalised), b = fitted.distort(xn.normalised);
            worst = std::max(worst, std::hypot(k.fx * (a.x() - b.x()), k.fy * (a.y() - b.y())));
        }
    return worst;
}

constexpr double kRmsTol = 0.05;         // px, reprojection, calibrateCamera and stereoCalibrate
constexpr double kTruthRmsTol = 0.06;    // px, detections vs exact projection, worst view
constexpr double kTruthMeanTol = 0.01;   // px, mean detection offset: the pixel convention

class Calibrates : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(Calibrates, OpenCVRecoversTheRig) {
    const Case& c = GetParam();
    const CalibrationTarget target = testTarget(c.pattern);
    const auto cams = stereoPair(c.distorted);
    const Views views = renderAndDetect(target, cams, cams);
    ASSERT_GE(views.object.size(), 15u) << "OpenCV found the target in too few views";
    EXPECT_LT(views.worst_truth_rms, kTruthRmsTol);
    EXPECT_LT(views.mean_truth_offset.norm(), kTruthMeanTol);

    Calibration cal[2];
    for (int k = 0; k < 2; ++k) {
        cal[k] = calibrate(views, k, c.distorted);
        const Intrinsics& in = cams[k].intrinsics();
        const double fx = cal[k].K.at<double>(0, 0), fy = cal[k].K.at<double>(1, 1);
        const double cx = cal[k].K.at<double>(0, 2), cy = cal[k].K.at<double>(1, 2);
        const double* d = cal[k].D.ptr<double>();
        const Distortion& dt = cams[k].distortion();
        const double field = distortionFieldDifference(cal[k].D, cams[k], views, k);
        std::printf("[%s cam%d] views %zu rms %.4f px  detections vs truth: worst view rms %.4f, mean (%+.4f, %+.4f) px\n"
                    "    error fx %+.3f fy %+.3f cx %+.3f cy %+.3f px  k1 %+.1e k2 %+.1e p1 %+.1e p2 %+.1e  field %.4f px\n",
                    c.name.c_str(), k, views.object.size(), cal[k].rms, views.worst_truth_rms, views.mean_truth_offset.x(),
                    views.mean_truth_offset.y(), fx - in.fx, fy - in.fy, cx - in.cx, cy - in.cy, d[0] - dt.k1(),
                    d[1] - dt.k2(), d[2] - dt.p1(), d[3] - dt.p2(), field);
        EXPECT_LT(cal[k].rms, kRmsTol);
        EXPECT_NEAR(fx, in.fx, c.tol.focal);
        EXPECT_NEAR(fy, in.fy, c.tol.focal);
        EXPECT_NEAR(cx, in.cx, c.tol.centre);
        EXPECT_NEAR(cy, in.cy, c.tol.centre);
        EXPECT_NEAR(d[0], dt.k1(), c.tol.k1);
        EXPECT_NEAR(d[1], dt.k2(), c.tol.k2);
        EXPECT_NEAR(d[2], dt.p1(), c.tol.p);
        EXPECT_NEAR(d[3], dt.p2(), c.tol.p);
        EXPECT_EQ(d[4], 0.0);
        EXPECT_LT(field, c.tol.field);
    }

    // The lab's second step: the pair's extrinsics with each camera's intrinsics held.
    cv::Mat R, T, E, F;
    const double rms = cv::stereoCalibrate(views.object, views.image[0], views.image[1], cal[0].K, cal[0].D, cal[1].K,
                                           cal[1].D, cv::Size(kWidth, kHeight), R, T, E, F, cv::CALIB_FIX_INTRINSIC,
                                           kConverge);
    // Truth: x1 = R x0 + T with R = R1 R0^T, T = t1 − R t0.
    const Mat3 Rt = cams[1].pose().R * cams[0].pose().R.transpose();
    const Vec3 Tt = cams[1].pose().t - Rt * cams[0].pose().t;
    Mat3 Rc;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Rc(i, j) = R.at<double>(i, j);
    const Vec3 Tc(T.at<double>(0), T.at<double>(1), T.at<double>(2));
    const double angle = Eigen::AngleAxisd(Rc.transpose() * Rt).angle() * 180.0 / std::numbers::pi;
    std::printf("[%s stereo] rms %.4f px  R error %.5f deg  T error %.4f mm (|T| = %.2f mm)\n", c.name.c_str(), rms,
                angle, (Tc - Tt).norm(), Tt.norm());
    EXPECT_LT(rms, kRmsTol);
    EXPECT_LT(angle, c.tol.angle);
    EXPECT_LT((Tc - Tt).norm(), c.tol.baseline);
}

// Bounds: focal, centre (px); k1, k2, p1 and p2; distortion field (px); stereo angle (degrees),
// baseline (mm). Measured maxima over both cameras (this machine) in the comment above each.
INSTANTIATE_TEST_SUITE_P(
    Targets, Calibrates,
    ::testing::Values(
        // fx 0.27, cx 0.11 px; R 0.007 deg, T 0.15 mm
        Case{"Chessboard", TargetPattern::Chessboard, false, {1.0, 0.25, 0, 0, 0, 1e-12, 0.03, 0.4}},
        // fx 0.32, cx 0.66 px; k1 1.9e-3, k2 0.087, p 4.5e-5; field 0.005 px; R 0.045 deg, T 0.03 mm
        Case{"ChessboardDistorted", TargetPattern::Chessboard, true, {1.0, 1.0, 5e-3, 0.2, 2e-4, 0.02, 0.1, 0.4}},
        // fx 0.07, cx 0.07 px; R 0.004 deg, T 0.02 mm
        Case{"SymmetricCircles", TargetPattern::SymmetricCircles, false, {0.5, 0.25, 0, 0, 0, 1e-12, 0.03, 0.2}},
        // fx 0.07, cx 0.09 px; k1 7.6e-4, k2 0.016, p 3.4e-5; field 0.006 px; R 0.006 deg, T 0.04 mm
        Case{"SymmetricCirclesDistorted", TargetPattern::SymmetricCircles, true, {0.5, 0.4, 2e-3, 0.05, 2e-4, 0.02, 0.03, 0.2}},
        // fx 0.11, cx 0.15 px; k1 5.4e-4, k2 0.008, p 5.4e-5; field 0.006 px; R 0.008 deg, T 0.09 mm
        Case{"AsymmetricCirclesDistorted", TargetPattern::AsymmetricCircles, true, {0.5, 0.4, 2e-3, 0.05, 2e-4, 0.02, 0.03, 0.2}}),
    caseName);

// The checks above can fail: render through cameras whose principal point is half a pixel off the
// cameras the truth is projected with — what a pixel-centre convention error in the renderer
// amounts to. The mean detection offset becomes (0.5, 0.5) px, fifty times its bound, and OpenCV's
// calibrated cx, cy land half a pixel from the nominal ones, twice the bound.
TEST(Calibrates, HalfPixelShiftIsCaught) {
    const CalibrationTarget target = testTarget(TargetPattern::SymmetricCircles);
    const auto nominal = stereoPair(false), shifted = stereoPair(false, 0.5);
    const Views views = renderAndDetect(target, shifted, nominal);
    ASSERT_GE(views.object.size(), 15u);
    const Calibration cal = calibrate(views, 0, false);
    const double cx = cal.K.at<double>(0, 2) - nominal[0].intrinsics().cx;
    const double cy = cal.K.at<double>(1, 2) - nominal[0].intrinsics().cy;
    std::printf("[half-pixel] mean detection offset (%+.4f, %+.4f) px; calibrated cx %+.3f, cy %+.3f px from nominal\n",
                views.mean_truth_offset.x(), views.mean_truth_offset.y(), cx, cy);
    EXPECT_NEAR(views.mean_truth_offset.x(), 0.5, kTruthMeanTol);
    EXPECT_NEAR(views.mean_truth_offset.y(), 0.5, kTruthMeanTol);
    EXPECT_GT(std::fabs(cx), 0.25 * 1.5);  // outside the undistorted cases' centre bound, with margin
    EXPECT_GT(std::fabs(cy), 0.25 * 1.5);
    EXPECT_NEAR(cx, 0.5, 0.25);
    EXPECT_NEAR(cy, 0.5, 0.25);
}
