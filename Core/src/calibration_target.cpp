#include <dicraster/calibration_target.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>

namespace dicraster {

namespace {

[[noreturn]] void fail(const std::string& what) { throw InputError("calibration target: " + what); }

void requirePositive(double value, const char* name) {
    if (!(std::isfinite(value) && value > 0.0)) fail(std::string(name) + " must be positive and finite (got " + std::to_string(value) + ")");
}

// ∫ sqrt(r² − x²) dx, the half-chord's primitive.
double halfChordPrimitive(double x, double r) {
    const double s = std::sqrt(std::max(0.0, r * r - x * x));
    return 0.5 * (x * s + r * r * std::asin(std::clamp(x / r, -1.0, 1.0)));
}

// Exact area fraction of a dark pattern inside the texel [x0, x1] x [y0, y1].
struct Coverage {
    TargetPattern pattern;
    double pitch, radius;
    int columns, rows;

    double chessboard(double x0, double y0, double x1, double y1) const {
        // Square (a, b) spans [a p, (a + 1) p] x [b p, (b + 1) p], a = −1 … columns − 1; dark when
        // a + b is even, so the corner square (−1, −1) is dark.
        double dark = 0.0;
        const int a0 = static_cast<int>(std::floor(x0 / pitch)), a1 = static_cast<int>(std::floor(x1 / pitch));
        const int b0 = static_cast<int>(std::floor(y0 / pitch)), b1 = static_cast<int>(std::floor(y1 / pitch));
        for (int b = std::max(b0, -1); b <= std::min(b1, rows - 1); ++b)
            for (int a = std::max(a0, -1); a <= std::min(a1, columns - 1); ++a) {
                if ((a + b) % 2 != 0) continue;
                const double wx = std::min(x1, (a + 1) * pitch) - std::max(x0, a * pitch);
                const double wy = std::min(y1, (b + 1) * pitch) - std::max(y0, b * pitch);
                if (wx > 0.0 && wy > 0.0) dark += wx * wy;
            }
        return dark / ((x1 - x0) * (y1 - y0));
    }

    double circles(double x0, double y0, double x1, double y1) const {
        // Circles never overlap (checked), so the texel's coverage is the sum over the few circle
        // centres near it. Rows are `pitch` apart; within a row, centres are pitch (symmetric) or
        // 2 pitch (asymmetric, odd rows shifted by pitch) apart.
        const bool asym = pattern == TargetPattern::AsymmetricCircles;
        const double step = asym ? 2.0 * pitch : pitch;
        double dark = 0.0;
        const int i0 = std::max(0, static_cast<int>(std::floor((y0 - radius) / pitch)));
        const int i1 = std::min(rows - 1, static_cast<int>(std::ceil((y1 + radius) / pitch)));
        for (int i = i0; i <= i1; ++i) {
            const double shift = asym && (i % 2) ? pitch : 0.0;
            const int j0 = std::max(0, static_cast<int>(std::floor((x0 - radius - shift) / step)));
            const int j1 = std::min(columns - 1, static_cast<int>(std::ceil((x1 + radius - shift) / step)));
            for (int j = j0; j <= j1; ++j)
                dark += diskRectangleArea(shift + j * step, i * pitch, radius, x0, y0, x1, y1);
        }
        return dark / ((x1 - x0) * (y1 - y0));
    }

    double operator()(double x0, double y0, double x1, double y1) const {
        return pattern == TargetPattern::Chessboard ? chessboard(x0, y0, x1, y1) : circles(x0, y0, x1, y1);
    }
};

// Appends the quad [x0, x1] x [y0, y1] with its own four nodes, ordered so that the element normal
// (dX/dxi × dX/deta) points to −z, the plate's visible side.
void appendQuad(Mesh& mesh, double x0, double y0, double x1, double y1) {
    const std::int64_t first = mesh.nodeCount();
    const double corners[4][2] = {{x0, y0}, {x0, y1}, {x1, y1}, {x1, y0}};
    for (const auto& c : corners) mesh.points.insert(mesh.points.end(), {c[0], c[1], 0.0});
    for (int k = 0; k < 4; ++k) mesh.connectivity.push_back(first + k);
}

}  // namespace

double diskRectangleArea(double cx, double cy, double r, double x0, double y0, double x1, double y1) {
    if (!(r > 0.0) || !(x1 > x0) || !(y1 > y0)) return 0.0;
    const double X0 = x0 - cx, X1 = x1 - cx, Y0 = y0 - cy, Y1 = y1 - cy;
    const double a = std::max(X0, -r), b = std::min(X1, r);
    if (!(b > a)) return 0.0;
    // The chord's clipped height min(Y1, s) − max(Y0, −s), s = sqrt(r² − x²), changes form only
    // where s = |Y0| or s = |Y1|: split there and integrate each piece in closed form.
    double cuts[6] = {a, b};
    int n = 2;
    for (const double Y : {Y0, Y1})
        if (std::fabs(Y) < r) {
            const double xc = std::sqrt(r * r - Y * Y);
            for (const double x : {-xc, xc})
                if (x > a && x < b) cuts[n++] = x;
        }
    for (int i = 1; i < n; ++i)  // insertion sort of at most six cuts
        for (int k = i; k > 0 && cuts[k - 1] > cuts[k]; --k) std::swap(cuts[k - 1], cuts[k]);
    double area = 0.0;
    for (int k = 0; k + 1 < n; ++k) {
        const double p = cuts[k], q = cuts[k + 1];
        if (!(q > p)) continue;
        const double m = 0.5 * (p + q);
        const double s = std::sqrt(std::max(0.0, r * r - m * m));
        const bool upperIsS = s < Y1, lowerIsS = -s > Y0;
        const double upper = upperIsS ? s : Y1, lower = lowerIsS ? -s : Y0;
        if (!(upper > lower)) continue;
        const double S = halfChordPrimitive(q, r) - halfChordPrimitive(p, r);
        area += (upperIsS ? S : Y1 * (q - p)) - (lowerIsS ? -S : Y0 * (q - p));
    }
    return area;
}

CalibrationTarget makeCalibrationTarget(const CalibrationTargetSpec& spec) {
    const bool circles = spec.pattern != TargetPattern::Chessboard;
    const bool asym = spec.pattern == TargetPattern::AsymmetricCircles;
    const int minCount = circles ? 3 : 2;
    if (spec.columns < minCount || spec.rows < minCount || spec.columns > 1000 || spec.rows > 1000)
        fail("columns and rows must be between " + std::to_string(minCount) + " and 1000 (got " +
             std::to_string(spec.columns) + " x " + std::to_string(spec.rows) + ")");
    requirePositive(spec.pitch_mm, "pitch_mm");
    requirePositive(spec.border_mm, "border_mm");
    if (!std::isfinite(spec.dark) || !std::isfinite(spec.light)) fail("dark and light must be finite");
    if (circles && spec.shading != TargetShading::Texture)
        fail("circle grids need TargetShading::Texture (Geometry is exact only for a chessboard)");

    CalibrationTarget target;
    target.spec = spec;
    const double p = spec.pitch_mm;
    // Nearest-neighbour centre distance: p for a symmetric grid, p sqrt(2) for the asymmetric one.
    const double nearest = asym ? p * std::numbers::sqrt2 : p;
    if (circles) {
        const double d = spec.circle_diameter_mm == 0.0 ? 0.5 * nearest : spec.circle_diameter_mm;
        requirePositive(d, "circle_diameter_mm");
        if (!(d < nearest))
            fail("circle_diameter_mm " + std::to_string(d) + " must be below the centre distance " + std::to_string(nearest));
        target.circle_radius_mm = 0.5 * d;
    }

    for (int i = 0; i < spec.rows; ++i)
        for (int j = 0; j < spec.columns; ++j)
            target.object_points.emplace_back(asym ? (2 * j + i % 2) * p : j * p, i * p, 0.0);

    // Plate extent: the features' extent plus the border.
    double fx0, fx1, fy0, fy1;
    if (circles) {
        const double r = target.circle_radius_mm;
        fx0 = -r, fy0 = -r;
        fx1 = (asym ? 2 * spec.columns - 1 : spec.columns - 1) * p + r;  // odd rows end p further
        fy1 = (spec.rows - 1) * p + r;
    } else {
        fx0 = -p, fy0 = -p, fx1 = spec.columns * p, fy1 = spec.rows * p;
    }
    target.x_min = fx0 - spec.border_mm, target.x_max = fx1 + spec.border_mm;
    target.y_min = fy0 - spec.border_mm, target.y_max = fy1 + spec.border_mm;

    Mesh& mesh = target.mesh;
    mesh.name = circles ? (asym ? "asymmetric circle grid" : "symmetric circle grid") : "chessboard";
    mesh.type = ElementType::Quad4;

    if (spec.shading == TargetShading::Geometry) {
        // Cell lines: border, the (columns + 1) x (rows + 1) squares, border. Each cell is its own
        // element with its own nodes so that neighbouring cells can have different constant values.
        std::vector<double> xs{target.x_min}, ys{target.y_min};
        for (int a = -1; a <= spec.columns; ++a) xs.push_back(a * p);
        for (int b = -1; b <= spec.rows; ++b) ys.push_back(b * p);
        xs.push_back(target.x_max), ys.push_back(target.y_max);
        NodalShader shader;
        for (std::size_t cy = 0; cy + 1 < ys.size(); ++cy)
            for (std::size_t cx = 0; cx + 1 < xs.size(); ++cx) {
                appendQuad(mesh, xs[cx], ys[cy], xs[cx + 1], ys[cy + 1]);
                // Cell 0 and the last are border; cell c in between holds square c − 2 (= −1 …).
                const int a = static_cast<int>(cx) - 2, b = static_cast<int>(cy) - 2;
                const bool board = a >= -1 && a <= spec.columns - 1 && b >= -1 && b <= spec.rows - 1;
                const double value = board && (a + b) % 2 == 0 ? spec.dark : spec.light;
                for (int k = 0; k < 4; ++k) shader.values.push_back(value);
            }
        mesh.shader = std::move(shader);
        return target;
    }

    requirePositive(spec.texel_mm, "texel_mm");
    const double W = target.x_max - target.x_min, H = target.y_max - target.y_min;
    const double tw = std::max(1.0, std::round(W / spec.texel_mm)), th = std::max(1.0, std::round(H / spec.texel_mm));
    if (tw * th > 64.0 * 1024 * 1024)
        fail("texture of " + std::to_string(static_cast<long long>(tw)) + " x " + std::to_string(static_cast<long long>(th)) +
             " texels exceeds 64 Mtexels: increase texel_mm");
    const int w = static_cast<int>(tw), h = static_cast<int>(th);
    const double dx = W / w, dy = H / h;  // texel size, so that the texture spans the plate exactly
    const Coverage coverage{spec.pattern, p, target.circle_radius_mm, spec.columns, spec.rows};
    std::vector<double> texels(static_cast<std::size_t>(w) * h);
    for (int j = 0; j < h; ++j) {
        const double y0 = target.y_min + j * dy, y1 = y0 + dy;
        for (int i = 0; i < w; ++i) {
            const double x0 = target.x_min + i * dx, x1 = x0 + dx;
            const double dark = coverage(x0, y0, x1, y1);
            texels[static_cast<std::size_t>(j) * w + i] = spec.light + (spec.dark - spec.light) * dark;
        }
    }
    appendQuad(mesh, target.x_min, target.y_min, target.x_max, target.y_max);
    // Texture (s, t) = 0 … 1 across the plate: s along x, t along y (texel row 0 at y_min).
    TextureShader shader;
    shader.uv = {0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0};
    shader.texture = std::make_shared<const Texture>(w, h, 1, std::move(texels));
    shader.kernel = spec.kernel;
    mesh.shader = std::move(shader);
    return target;
}

Mesh posedMesh(const CalibrationTarget& target, const RigidTransform& pose) {
    Mesh mesh = target.mesh;
    for (std::size_t i = 0; i + 2 < mesh.points.size(); i += 3) {
        const Vec3 w = pose.apply(Vec3(mesh.points[i], mesh.points[i + 1], mesh.points[i + 2]));
        mesh.points[i] = w.x(), mesh.points[i + 1] = w.y(), mesh.points[i + 2] = w.z();
    }
    return mesh;
}

std::vector<Vec3> posedPoints(const CalibrationTarget& target, const RigidTransform& pose) {
    std::vector<Vec3> out;
    out.reserve(target.object_points.size());
    for (const Vec3& p : target.object_points) out.push_back(pose.apply(p));
    return out;
}

RigidTransform targetPose(const CalibrationTarget& target, double tilt_deg, double tilt_direction_deg,
                          double spin_deg, const Vec3& centre) {
    if (!std::isfinite(tilt_deg) || !std::isfinite(tilt_direction_deg) || !std::isfinite(spin_deg) || !centre.allFinite())
        fail("targetPose: angles and centre must be finite");
    const double deg = std::numbers::pi / 180.0;
    Vec3 gridCentre = Vec3::Zero();
    for (const Vec3& q : target.object_points) gridCentre += q;
    gridCentre /= static_cast<double>(target.object_points.size());
    // Upright: target x -> world x, target y -> world −y, target z -> world −z.
    const Mat3 upright = Vec3(1.0, -1.0, -1.0).asDiagonal();
    const Vec3 axis(std::cos(tilt_direction_deg * deg), std::sin(tilt_direction_deg * deg), 0.0);
    const Mat3 tilt = Eigen::AngleAxisd(tilt_deg * deg, axis).toRotationMatrix();
    const Mat3 spin = Eigen::AngleAxisd(spin_deg * deg, Vec3::UnitZ()).toRotationMatrix();
    RigidTransform pose;
    pose.R = upright * tilt * spin;  // spin and tilt act in the target's own frame
    pose.t = centre - pose.R * gridCentre;
    return pose;
}

std::vector<RigidTransform> calibrationPoses(const CalibrationTarget& target, int count, double max_tilt_deg,
                                             double max_offset_mm, double max_depth_mm) {
    if (count < 1 || count > 1000) fail("calibrationPoses: count must be between 1 and 1000");
    if (!(std::isfinite(max_tilt_deg) && max_tilt_deg >= 0.0 && max_tilt_deg < 80.0))
        fail("calibrationPoses: max_tilt_deg must be in [0, 80)");
    if (!(std::isfinite(max_offset_mm) && max_offset_mm >= 0.0) || !(std::isfinite(max_depth_mm) && max_depth_mm >= 0.0))
        fail("calibrationPoses: offsets must be finite and non-negative");
    std::vector<RigidTransform> poses;
    const double golden = 137.50776405003785;  // degrees: spreads tilt directions evenly
    for (int k = 0; k < count; ++k) {
        if (k == 0) {
            // Facing the rig but spun: edges parallel to the pixel grid make gradient-based corner
            // finders (cv::cornerSubPix) lock onto pixel positions.
            poses.push_back(targetPose(target, 0.0, 0.0, 8.0, Vec3::Zero()));
            continue;
        }
        const double tilt = (k % 2 ? 1.0 : 0.6) * max_tilt_deg;
        const double direction = k * golden;
        const double spin = (k % 4 < 2 ? 10.0 : -10.0);
        const double phase = k * 2.399963229728653;  // the golden angle in radians
        const Vec3 centre(max_offset_mm * std::cos(phase), max_offset_mm * std::sin(phase),
                          max_depth_mm * std::cos(3.0 * phase));
        poses.push_back(targetPose(target, tilt, direction, spin, centre));
    }
    return poses;
}

}  // namespace dicraster
