#pragma once

/// @file
/// The sphere world the navigation-function tests share, like the paper's Fig. 2: the team
/// (R = 1 m) starts near the origin at 5 m depth and must reach x_d = (20, 0, 5) past three
/// 1 m obstacles that block the straight line; speed limited to 0.3 m/s.

#include <Eigen/Core>

#include "uvms/ctrl/navigation_function.h"

namespace uvms {
namespace ctrl {
namespace test_world {

inline NavigationFunctionConfig PaperLikeWorld() {
  NavigationFunctionConfig c;
  c.p_W_goal = Eigen::Vector3d(20.0, 0.0, 5.0);
  c.p_W_workspace_center = Eigen::Vector3d(10.0, 0.0, 5.0);
  c.workspace_radius = 16.0;
  c.team_radius = 1.0;
  c.obstacles = {{Eigen::Vector3d(6.0, -0.8, 5.0), 1.0},
                 {Eigen::Vector3d(10.0, 2.5, 5.5), 1.0},
                 {Eigen::Vector3d(13.0, -1.5, 4.5), 1.0}};
  c.k = 12.0;
  c.k_nf = 0.5;
  c.v_max = 0.3;
  return c;
}

}  // namespace test_world
}  // namespace ctrl
}  // namespace uvms
