// The geometry of a camera rig for display (the VTK filter's "Camera Rig" output): per camera its
// optical centre, the rays through the four sensor corners out to a given depth, the sensor's
// outline at that depth and the optical axis, all in world coordinates.
//
// The rays start at the optical centre c = -R^T t and run through the back-projected sensor
// corners: the corner pixel positions (-1/2, -1/2), (w - 1/2, -1/2), (w - 1/2, h - 1/2),
// (-1/2, h - 1/2) (pixel centres are integers, camera.hpp, so these are the sensor's outer
// corners), taken through the camera's inverse chain (Camera::normalisedFromPixel: for a distorted
// camera the inverse distortion model) to ideal normalised coordinates x_n, and drawn to the point
// of camera depth z = distance on that ray, x_cam = distance (x_n, y_n, 1). The outline is the
// sensor's border back-projected to the same depth: a rectangle for an undistorted camera, the
// curved image of the sensor edges (sampled) for a distorted one.
#pragma once

#include <dicraster/camera.hpp>
#include <dicraster/math.hpp>

#include <array>
#include <optional>
#include <vector>

namespace dicraster {

struct CameraRigGeometry {
    Vec3 centre = Vec3::Zero();   // optical centre, world: -R^T t
    double distance = 0.0;        // the camera depth (z) the rays and the outline are drawn at
    Vec3 axisEnd = Vec3::Zero();  // centre + distance * optical axis (R^T (0, 0, 1))
    // Ray ends through sensorCornerPixels at depth `distance`; empty where the inverse model has
    // no root for that corner (a lens folding before the sensor's corner).
    std::array<std::optional<Vec3>, 4> corners;
    // The sensor border at depth `distance`, from corner 0 through corners 1, 2, 3 (not closed:
    // the last point precedes corner 0); border pixels without a root are left out.
    std::vector<Vec3> outline;
};

// The sensor's outer corners in pixel coordinates, in the rig's order: top left, top right,
// bottom right, bottom left (image y down).
std::array<Vec2, 4> sensorCornerPixels(const Camera& camera);

// The depth a camera's rig is drawn to for a scene centred at `target` (e.g. the centre of the
// mesh's bounds): the target's camera z when it lies in front of the camera (more than 0.06
// degrees from the image plane); otherwise its distance from the optical centre; 1 when there is
// no finite target or it is at the centre (up to rounding).
double rigDistance(const Camera& camera, const std::optional<Vec3>& target);

// The rig of `camera` at depth `distance` (finite, > 0; else InputError). segmentsPerEdge (>= 1)
// is the outline's sampling of each sensor edge for a distorted camera; an undistorted camera's
// edges are straight and drawn with one segment each.
CameraRigGeometry cameraRigGeometry(const Camera& camera, double distance,
                                    int segmentsPerEdge = 16);

}  // namespace dicraster
