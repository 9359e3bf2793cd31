// The kinematics of an m-joint arm run in inline (fixed-capacity) storage: forward kinematics,
// the Jacobian and its derivative allocate nothing on the heap, whatever m is (the controller
// calls them every tick). Counted by replacing the global operator new in this test binary.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "uvms/common/uvms_kinematics.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace uvms::math {
namespace {

TEST(UvmsKinematicsAllocation, NoHeapAllocationForAnyJointCount) {
  for (int m = 1; m <= kMaxArmJoints; ++m) {
    ArmParams p = ReachAlpha5Default();
    p.dh.resize(static_cast<size_t>(m), DhRow{0.1, 0.3, 0.02, 0.1});
    const UvmsVector q = UvmsVector::Constant(6 + m, 0.2);
    const UvmsVector zeta = UvmsVector::Constant(6 + m, -0.1);
    const long before = g_allocations.load();
    const Eigen::Isometry3d X = ForwardKinematics(p, q);
    const UvmsJacobian J = GeometricJacobian(p, q);
    const UvmsJacobian Jd = GeometricJacobianDot(p, q, zeta);
    const UvmsVector tau = J.transpose() * Vector6d::Ones();
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0) << m << " joints";
    EXPECT_EQ(J.cols(), 6 + m);
    EXPECT_EQ(Jd.cols(), 6 + m);
    EXPECT_EQ(tau.size(), 6 + m);
    EXPECT_TRUE(X.matrix().allFinite());
  }
}

}  // namespace
}  // namespace uvms::math
