#pragma once
// Small 3-vector used by geometry and particles. Eigen handles the linear algebra elsewhere;
// this alias keeps the hot structs plain and fixed-size.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bridgelb {
using Vec3 = Eigen::Vector3d;
}  // namespace bridgelb
