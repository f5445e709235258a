// Small fixed-size linear algebra and the error type shared by all of Core.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <stdexcept>
#include <string>

namespace dicraster {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Every rejection of caller input (bad mesh, camera, texture, option) is an InputError whose
// message names the offending item and index; nothing else in Core throws for input.
class InputError : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

}  // namespace dicraster
