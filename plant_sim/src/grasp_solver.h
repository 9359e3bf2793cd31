#pragma once
// The grasp constraints of the team, solved exactly (GraspSolver), and Bullet's multibody world
// with that solve inserted into its step (GraspWorld). Internal to the plant (plant_sim/src).
#include <vector>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <Eigen/Core>

#include "arm_dynamics.h"

namespace uvms::plant::internal {

// Baumgarte factor of the grasp constraints [-]: the fraction of the position/orientation
// error removed per physics step (Bullet's m_erp2 for the Bullet path). 0.2 removes a drift in
// about 5 steps, well inside one control period, without stiffening the velocity solve.
inline constexpr double kGraspErp = 0.2;

// Each grasp g fixes the end-effector frame E_g (a frame on the last arm link of vehicle g,
// body A) to a frame on the object (body B): 6 velocity rows per grasp,
//   [v_A(p_E) - v_B(p_E); w_A - w_B] = -(kGraspErp / h) [p_A - p_B; theta(R_A R_B^T)]   (W),
// with generalized velocities u = [w (W); v of the COM (W); qdot] (Bullet's layout) and row
// Jacobians J_A (6 x 10) and J_B (6 x 6). The impulses lambda_g act on A along the
// rows and on B opposite. All grasps share the object, so the Delassus matrix is
//   A = blockdiag(K_g) + W M_B^-1 W^T,  K_g = J_A,g M_A,g^-1 J_A,g^T,  W = [J_B,1; ...; J_B,N],
// solved in O(N) with the Woodbury identity: with y_g = K_g^-1 b_g,
//   (M_B + sum_g J_B,g^T K_g^-1 J_B,g) z = sum_g J_B,g^T y_g,   lambda_g = y_g - K_g^-1 J_B,g z.
// This is the exact solution of the linear system that Bullet's sequential-impulse solver
// iterates on for btMultiBodyFixedConstraint (no iteration error, cost independent of
// sim.solver_iterations). M_A is the vehicle's joint-space mass matrix (composite rigid bodies,
// Bullet's folded link inertias), M_B the object's folded rigid inertia.
struct GraspRow {
  btMultiBody* mb = nullptr;  // vehicle (body A)
  const ArmDynamics* dyn = nullptr;  // its mass matrix at the start of the step (Plant updates it)
  int link = 3;               // last arm link
  Eigen::Vector3d pivot_L = Eigen::Vector3d::Zero();        // E in the link's COM frame
  Eigen::Matrix3d R_LE = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pivot_O = Eigen::Vector3d::Zero();        // E in the object frame
  Eigen::Matrix3d R_OE = Eigen::Matrix3d::Identity();
  Vector6d impulse_W = Vector6d::Zero();  // last step: [linear; angular] impulse on A (W) [N s; N m s]
};

class GraspSolver {
 public:
  explicit GraspSolver(btMultiBody* object) : object_(object) {}
  std::vector<GraspRow>& grasps() { return grasps_; }

  // Projects the velocities after Bullet's unconstrained step and contacts onto the grasp
  // constraints. Positions are those at the start of the step (Bullet's forwardKinematics).
  void Solve(double h);


 private:
  btMultiBody* object_;
  std::vector<GraspRow> grasps_;
  // Fixed-size storage (no heap traffic per step): a grasping vehicle has 6 base and 4 joint
  // velocities.
  using JacobianA = BoundedCholesky<ArmDynamics::kMaxDof>::Rows<6>;  // 6 x (6 + m)
  std::vector<JacobianA> jac_;
  std::vector<JacobianA> l_jt_;  // (L^-1 J^T)^T, M = L L^T
  std::vector<Matrix6d> kinv_;  // K_g^-1
  std::vector<Matrix6d> jb_;
  std::vector<Vector6d> y_;
};

// Bullet's multibody world with the grasp solve inserted between the velocity solve
// (unconstrained dynamics and contacts) and the position update of the step.
class GraspWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
  void SetGraspSolver(GraspSolver* s) { grasp_solver_ = s; }
  double grasp_seconds() const { return grasp_seconds_; }
  void set_profiling(bool on) {
    profiling_ = on;
    grasp_seconds_ = 0.0;
  }
  // Bullet's predictUnconstraintMotion also predicts every multibody's positions at the end of
  // the step (predictPositionsMultiDof) and sets its colliders' interpolation transforms from
  // them (~7% of the step); only continuous collision detection and predictive contacts of
  // rigid bodies (btRigidBody) read those, and this world has none (its bodies are multibodies;
  // the world's chunks are static objects). Rigid bodies, if any, keep Bullet's prediction.
  void predictUnconstraintMotion(btScalar timeStep) override {
    btDiscreteDynamicsWorld::predictUnconstraintMotion(timeStep);
  }

  void solveConstraints(btContactSolverInfo& info) override;


 private:
  GraspSolver* grasp_solver_ = nullptr;
  bool profiling_ = false;
  double grasp_seconds_ = 0.0;
};

}  // namespace uvms::plant::internal
