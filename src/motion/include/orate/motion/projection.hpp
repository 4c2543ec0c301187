// A camera's matrices, in the OpenGL conventions (right-handed, looking down -Z, clip space
// [-1, 1]), for any Eigen scalar: the renderer's cameras (float) and the readability measure's
// views of a skeleton (double) share them.
//
//   Eigen::Matrix4f view = orate::motion::look_at<float>(eye, target, Eigen::Vector3f::UnitY());
//   Eigen::Matrix4f projection = orate::motion::perspective<float>(fov_y, 16.0f / 9, 0.1f, 50.0f);
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace orate::motion {

// World to camera: the camera at `eye` looking at `target`, `up` roughly up.
template <typename T>
Eigen::Matrix<T, 4, 4> look_at(const Eigen::Matrix<T, 3, 1>& eye, const Eigen::Matrix<T, 3, 1>& target,
                               const Eigen::Matrix<T, 3, 1>& up) {
  const Eigen::Matrix<T, 3, 1> f = (target - eye).normalized();
  const Eigen::Matrix<T, 3, 1> s = f.cross(up).normalized();
  const Eigen::Matrix<T, 3, 1> u = s.cross(f);
  Eigen::Matrix<T, 4, 4> view = Eigen::Matrix<T, 4, 4>::Identity();
  view.template block<1, 3>(0, 0) = s.transpose();
  view.template block<1, 3>(1, 0) = u.transpose();
  view.template block<1, 3>(2, 0) = -f.transpose();
  view(0, 3) = -s.dot(eye);
  view(1, 3) = -u.dot(eye);
  view(2, 3) = f.dot(eye);
  return view;
}

// Camera to clip space: a vertical field of view `fov_y` (radians), aspect width / height.
template <typename T>
Eigen::Matrix<T, 4, 4> perspective(T fov_y, T aspect, T near, T far) {
  const T f = T(1) / std::tan(fov_y / T(2));
  Eigen::Matrix<T, 4, 4> p = Eigen::Matrix<T, 4, 4>::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (far + near) / (near - far);
  p(2, 3) = T(2) * far * near / (near - far);
  p(3, 2) = T(-1);
  return p;
}

}  // namespace orate::motion
