// Bad input is refused with an InputError naming the problem and the offending index.
#include "test_scenes.hpp"

#include <dicraster/render.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

using namespace dicraster;
using dicraster::testing::frontCamera;
using dicraster::testing::gridMesh;

namespace {

Mesh goodMesh() {
    return gridMesh(ElementType::Quad8, 2, 2, -1, 1, -1, 1, [](double x, double y) { return Vec3(x, y, 5.0); });
}

// Renders `scene` and returns the InputError message ("" if none was thrown).
std::string renderError(const Scene& scene, RenderOptions o = {}, int frame = 0) {
    try {
        Renderer(frontCamera(32, 32, 30.0), o).render(scene, frame);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Validation, ConnectivityOutOfRange) {
    Mesh m = goodMesh();
    m.connectivity[5] = m.nodeCount();
    const auto msg = renderError(Scene{{m}});
    EXPECT_NE(msg.find("connectivity[5]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
    m.connectivity[5] = -1;
    EXPECT_NE(renderError(Scene{{m}}).find("connectivity[5] = -1"), std::string::npos);
}

TEST(Validation, ConnectivityNotAMultipleOfTheElementSize) {
    Mesh m = goodMesh();
    m.connectivity.pop_back();
    EXPECT_NE(renderError(Scene{{m}}).find("not a multiple of 8 (quad8)"), std::string::npos);
}

TEST(Validation, RepeatedNodeInAnElement) {
    Mesh m = goodMesh();
    m.connectivity[1] = m.connectivity[0];
    EXPECT_NE(renderError(Scene{{m}}).find("element 0 uses node"), std::string::npos);
}

TEST(Validation, NonFiniteCoordinates) {
    Mesh m = goodMesh();
    m.points[7] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(renderError(Scene{{m}}).find("points[7] is not finite"), std::string::npos);
    m = goodMesh();
    m.points[4] = std::numeric_limits<double>::infinity();
    EXPECT_NE(renderError(Scene{{m}}).find("points[4] is not finite"), std::string::npos);
}

TEST(Validation, DisplacementShapeAndValues) {
    Mesh m = goodMesh();
    m.displacements = {std::vector<double>(m.points.size() - 3, 0.0)};
    EXPECT_NE(renderError(Scene{{m}}).find("displacements[0] has"), std::string::npos);
    m.displacements = {std::vector<double>(m.points.size(), 0.0), std::vector<double>(m.points.size(), 0.0)};
    m.displacements[1][11] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(renderError(Scene{{m}}).find("displacements[1][11] is not finite"), std::string::npos);
    Mesh other = goodMesh();
    other.displacements = {std::vector<double>(other.points.size(), 0.0)};
    m.displacements[1][11] = 0.0;
    EXPECT_NE(renderError(Scene{{m, other}}).find("displacement frames"), std::string::npos);
}

TEST(Validation, FrameOutOfRange) {
    EXPECT_NE(renderError(Scene{{goodMesh()}}, {}, 3).find("frame 3 is out of range"), std::string::npos);
    EXPECT_NE(renderError(Scene{{goodMesh()}}, {}, -1).find("frame -1"), std::string::npos);
}

TEST(Validation, ShaderArrays) {
    Mesh m = goodMesh();
    NodalShader nodal;
    nodal.channels = 2;
    nodal.values.assign(m.nodeCount() * 2 - 1, 0.0);
    m.shader = nodal;
    EXPECT_NE(renderError(Scene{{m}}).find("nodal values has"), std::string::npos);
    nodal.channels = 9;
    m.shader = nodal;
    EXPECT_NE(renderError(Scene{{m}}).find("9 channels"), std::string::npos);
    TextureShader tex;
    m.shader = tex;
    EXPECT_NE(renderError(Scene{{m}}).find("no texture"), std::string::npos);
}

TEST(Validation, ChannelCountsMustAgree) {
    Mesh grey = goodMesh();
    Mesh rgb = goodMesh();
    NodalShader s;
    s.channels = 3;
    s.values.assign(rgb.nodeCount() * 3, 0.5);
    rgb.shader = s;
    EXPECT_NE(renderError(Scene{{grey, rgb}}).find("all meshes of a scene must agree"), std::string::npos);
}

TEST(Validation, EmptyMesh) {
    Mesh m;
    m.type = ElementType::Tri3;
    EXPECT_NE(renderError(Scene{{m}}).find("has no elements"), std::string::npos);
}

TEST(Validation, BadOptions) {
    RenderOptions o;
    o.subsampling = 0;
    EXPECT_THROW(Renderer(frontCamera(8, 8, 10.0), o), InputError);
    o.subsampling = 1;
    o.background = std::nan("");
    EXPECT_THROW(Renderer(frontCamera(8, 8, 10.0), o), InputError);
    o.background = 0.0;
    o.threads = -2;
    EXPECT_THROW(Renderer(frontCamera(8, 8, 10.0), o), InputError);
}

TEST(Validation, EmptySceneRendersBackground) {
    RenderOptions o;
    o.background = 3.0;
    const auto image = Renderer(frontCamera(8, 8, 10.0), o).render(Scene{}).image;
    for (double v : image.values) EXPECT_EQ(v, 3.0);
}

TEST(Validation, PrefilteredTextureNeedsItsKernel) {
    Mesh m = goodMesh();
    TextureShader tex;
    tex.texture = std::make_shared<Texture>(Texture(4, 4, 1, std::vector<double>(16, 1.0)).prefiltered(TextureKernel::CubicBSpline));
    tex.kernel = TextureKernel::CatmullRom;
    tex.uv.assign(m.nodeCount() * 2, 0.5);
    m.shader = tex;
    EXPECT_NE(renderError(Scene{{m}}).find("prefiltered for another kernel"), std::string::npos);
    std::get<TextureShader>(m.shader).kernel = TextureKernel::CubicBSpline;
    EXPECT_EQ(renderError(Scene{{m}}), "");
}

// Fuzz finding 1 (Testing/Fuzz/README.md): finite values near DBL_MAX overflowed to +-inf in the
// interpolation, the shader or the resolve. They are refused, naming the array and index.
TEST(Validation, HugeValuesAreRefused) {
    Mesh m = goodMesh();
    NodalShader nodal;
    nodal.values.assign(m.nodeCount(), 1.0);
    nodal.values[8] = -1.797e308;
    m.shader = nodal;
    std::string msg = renderError(Scene{{m}});
    EXPECT_NE(msg.find("nodal values[8]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("too large"), std::string::npos) << msg;
    nodal.values[8] = 1e299;  // large but safe: rendered, and finite
    m.shader = nodal;
    EXPECT_EQ(renderError(Scene{{m}}), "");
    const auto image = Renderer(frontCamera(32, 32, 30.0), RenderOptions{.subsampling = 3}).render(Scene{{m}}).image;
    for (double v : image.values) EXPECT_TRUE(std::isfinite(v));

    m = goodMesh();
    AnalyticShader linear;
    linear.function = AnalyticFunction::Linear;
    linear.domain = AnalyticDomain::Texture;
    linear.uv.assign(m.nodeCount() * 2, 0.5);
    linear.uv[37] = -1.797e308;
    m.shader = linear;
    msg = renderError(Scene{{m}});
    EXPECT_NE(msg.find("texture coordinates[37]"), std::string::npos) << msg;
    linear.uv[37] = 0.5;
    linear.parameters[1] = 1e200;
    m.shader = linear;
    EXPECT_NE(renderError(Scene{{m}}).find("analytic shader parameter 1 is too large"), std::string::npos);

    m = goodMesh();
    m.points[5] = 1e150;
    EXPECT_NE(renderError(Scene{{m}}).find("points[5] = 1e+150 is too large"), std::string::npos);
    m = goodMesh();
    m.displacements = {std::vector<double>(m.points.size(), 0.0)};
    m.displacements[0][2] = -3e101;
    EXPECT_NE(renderError(Scene{{m}}).find("displacements[0][2]"), std::string::npos);
}

TEST(Validation, MaximumGeometricErrorOption) {
    RenderOptions o;
    o.max_geometric_error_px = -1e-3;
    EXPECT_THROW(Renderer(frontCamera(8, 8, 10.0), o), InputError);
    o.max_geometric_error_px = std::numeric_limits<double>::infinity();
    EXPECT_THROW(Renderer(frontCamera(8, 8, 10.0), o), InputError);
    o.max_geometric_error_px = 0.01;
    EXPECT_NO_THROW(Renderer(frontCamera(8, 8, 10.0), o));
}

// Fuzz finding 1c: a background near DBL_MAX overflowed in the resolve's sum.
TEST(Validation, HugeBackgroundIsRefused) {
    RenderOptions o;
    o.background = -1.7e308;
    EXPECT_THROW(Renderer(frontCamera(8, 8, 10.0), o), InputError);
    o.background = 1e299;
    EXPECT_NO_THROW(Renderer(frontCamera(8, 8, 10.0), o));
}
