#include "uvms/ctrl/thruster_allocation.h"

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "test_utilities/eigen_compare.h"
#include "test_utilities/thrown_message.h"

namespace uvms {
namespace ctrl {
namespace {

using test::ThrownMessage;

using test::CompareMatrices;

// The BlueROV2 Heavy layout of config/params/bluerov2_heavy.yaml (vehicle_model.thrusters),
// hard-coded: 4 vectored horizontal thrusters (0-3), 4 vertical (4-7, positive = down).
std::vector<ThrusterGeometry> BlueRov2Heavy(double forward_N = 50.0, double reverse_N = 40.0) {
  const double c = 0.70710678;
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> layout = {
      {{0.156, 0.111, 0.085}, {c, -c, 0.0}},   // front-starboard
      {{0.156, -0.111, 0.085}, {c, c, 0.0}},   // front-port
      {{-0.156, 0.111, 0.085}, {-c, -c, 0.0}},  // rear-starboard
      {{-0.156, -0.111, 0.085}, {-c, c, 0.0}},  // rear-port
      {{0.120, 0.218, 0.0}, {0.0, 0.0, 1.0}},   // front-starboard vertical
      {{0.120, -0.218, 0.0}, {0.0, 0.0, 1.0}},  // front-port vertical
      {{-0.120, 0.218, 0.0}, {0.0, 0.0, 1.0}},  // rear-starboard vertical
      {{-0.120, -0.218, 0.0}, {0.0, 0.0, 1.0}},  // rear-port vertical
  };
  std::vector<ThrusterGeometry> out;
  for (const auto& [r, d] : layout) out.push_back({r, d, forward_N, reverse_N});
  return out;
}

bool WithinLimits(const ThrusterAllocation& a, const Eigen::VectorXd& t) {
  return (t.array() >= a.lower_limits().array()).all() &&
         (t.array() <= a.upper_limits().array()).all();
}

double Cosine(const Vector6d& a, const Vector6d& b) { return a.dot(b) / (a.norm() * b.norm()); }

// A random wrench of "typical" magnitude: forces up to f_max [N], torques up to m_max [N m].
Vector6d RandomWrench(std::mt19937_64* rng, double f_max, double m_max) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6d w;
  for (int j = 0; j < 3; ++j) w(j) = f_max * u(*rng);
  for (int j = 3; j < 6; ++j) w(j) = m_max * u(*rng);
  return w;
}

TEST(ThrusterAllocationTest, BlueRov2HeavyLayoutHasRankSixAndPlantColumns) {
  const ThrusterAllocation alloc(BlueRov2Heavy());
  ASSERT_EQ(alloc.size(), 8);
  const Eigen::MatrixXd B = alloc.allocation_matrix();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B);
  EXPECT_EQ(svd.rank(), 6);
  // Well conditioned enough for control: the smallest singular value is the roll/pitch arm.
  EXPECT_GT(svd.singularValues()(5), 0.1) << svd.singularValues().transpose();
  // Plant convention (ThrusterBank::AllocationMatrix): column i = [d_i; r_i x d_i].
  for (int i = 0; i < alloc.size(); ++i) {
    const ThrusterGeometry& g = alloc.thrusters()[static_cast<size_t>(i)];
    Vector6d col;
    col << g.direction_B, g.position_B.cross(g.direction_B);
    EXPECT_TRUE(CompareMatrices(B.col(i), col, 0.0)) << "thruster " << i;
  }
  EXPECT_EQ(alloc.null_space().cols(), 2);
  EXPECT_TRUE(CompareMatrices(B * alloc.null_space(), Eigen::MatrixXd::Zero(6, 2), 1e-12));
}

TEST(ThrusterAllocationTest, FeasibleWrenchIsReproducedExactlyByTheMinimumNormSolution) {
  for (const auto method :
       {ThrusterAllocationMethod::kExact, ThrusterAllocationMethod::kRedistribution}) {
    const ThrusterAllocation alloc(BlueRov2Heavy(), method);
    const Eigen::MatrixXd B = alloc.allocation_matrix();
    const Eigen::MatrixXd B_pinv_ref = B.transpose() * (B * B.transpose()).inverse();
    std::mt19937_64 rng(7);
    int count = 0;
    for (int trial = 0; trial < 500; ++trial) {
      const Vector6d w = RandomWrench(&rng, 40.0, 4.0);
      const Eigen::VectorXd t_ref = B_pinv_ref * w;
      if (!WithinLimits(alloc, t_ref)) continue;
      ++count;
      const ThrusterAllocationResult r = alloc.Allocate(w);
      EXPECT_FALSE(r.saturated);
      EXPECT_EQ(r.scale, 1.0);
      EXPECT_TRUE(CompareMatrices(B * r.thrust_N, w, 1e-9));
      EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, w, 1e-9));
      // Minimum norm: t = B^T (B B^T)^-1 w, i.e. orthogonal to null(B).
      EXPECT_TRUE(CompareMatrices(r.thrust_N, t_ref, 1e-9));
      EXPECT_LT((alloc.null_space().transpose() * r.thrust_N).norm(), 1e-9);
    }
    EXPECT_GT(count, 100);  // the test exercised the unsaturated branch
  }
}

TEST(ThrusterAllocationTest, PureYawUsesTheHorizontalThrustersOnly) {
  // Yaw arm of each horizontal thruster: (0.156 + 0.111) cos 45 = 0.189 m. B^+ w loads all
  // four equally (two forward, two reverse) and saturates above 4 * 40 N * 0.189 m = 30.2 N m;
  // shifting along the horizontal null vector (1, 1, 1, 1) uses the forward headroom up to
  // 4 * 45 N * 0.189 m = 34.0 N m.
  struct Case {
    double yaw;       // [N m]
    bool saturated;   // B^+ w violates a limit
    bool scaled;      // not achievable at all: scale < 1
  };
  const ThrusterAllocation alloc(BlueRov2Heavy());
  for (const Case& c : {Case{2.0, false, false}, Case{-5.0, false, false},
                        Case{33.0, true, false}, Case{-200.0, true, true}}) {
    Vector6d w = Vector6d::Zero();
    w(5) = c.yaw;
    const ThrusterAllocationResult r = alloc.Allocate(w);
    EXPECT_LT(r.thrust_N.tail<4>().cwiseAbs().maxCoeff(), 1e-9)
        << "yaw " << c.yaw << ": vertical thrust " << r.thrust_N.tail<4>().transpose();
    EXPECT_GT(r.thrust_N.head<4>().cwiseAbs().minCoeff(), 0.1) << "yaw " << c.yaw;
    EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, r.scale * w, 1e-9));
    EXPECT_TRUE(WithinLimits(alloc, r.thrust_N));
    EXPECT_EQ(r.saturated, c.saturated) << "yaw " << c.yaw;
    EXPECT_EQ(r.scale < 1.0, c.scaled) << "yaw " << c.yaw << " scale " << r.scale;
  }
}

TEST(ThrusterAllocationTest, RandomInfeasibleWrenchesStayWithinLimitsAndKeepDirection) {
  for (const auto method :
       {ThrusterAllocationMethod::kExact, ThrusterAllocationMethod::kRedistribution}) {
    const ThrusterAllocation alloc(BlueRov2Heavy(), method);
    std::mt19937_64 rng(11);
    int scaled = 0;
    int exact_saturated = 0;
    for (int trial = 0; trial < 1000; ++trial) {
      const Vector6d w = RandomWrench(&rng, 400.0, 60.0);
      const ThrusterAllocationResult r = alloc.Allocate(w);
      ASSERT_EQ(r.thrust_N.size(), 8);
      EXPECT_TRUE(WithinLimits(alloc, r.thrust_N)) << r.thrust_N.transpose();
      EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, alloc.allocation_matrix() * r.thrust_N,
                                  1e-12, 1e-12));
      EXPECT_GT(r.scale, 0.0);
      EXPECT_LE(r.scale, 1.0);
      if (r.scale < 1.0) {
        ++scaled;
        EXPECT_GT(Cosine(r.achieved_wrench_B, w), 0.999) << w.transpose();
        EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, r.scale * w, 1e-6, 1e-9));
      } else {
        if (r.saturated) ++exact_saturated;
        EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, w, 1e-6, 1e-9));
      }
    }
    EXPECT_GT(scaled, 500);  // most of these requests are infeasible
    RecordProperty(method == ThrusterAllocationMethod::kExact ? "exact_saturated_exact"
                                                              : "redistribution_saturated_exact",
                   exact_saturated);
  }
}

TEST(ThrusterAllocationTest, AchievedMagnitudeIsMonotoneInTheLimits) {
  const std::vector<double> factors = {0.25, 0.5, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0, 5.0};
  std::vector<ThrusterAllocation> allocs;
  for (const double f : factors) allocs.emplace_back(BlueRov2Heavy(50.0 * f, 40.0 * f));
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    const Vector6d w = RandomWrench(&rng, 300.0, 40.0);
    double previous = 0.0;
    for (size_t k = 0; k < allocs.size(); ++k) {
      const ThrusterAllocationResult r = allocs[k].Allocate(w);
      const double magnitude = r.achieved_wrench_B.norm();
      EXPECT_GE(magnitude, previous - 1e-9 * w.norm())
          << "limits x" << factors[k] << " w = " << w.transpose();
      EXPECT_LE(magnitude, w.norm() * (1.0 + 1e-9));
      previous = magnitude;
    }
  }
}

TEST(ThrusterAllocationTest, ExactMethodUsesTheLimitAsymmetryWhereTheHeuristicCannot) {
  // Surge: B^+ w puts +-F/(4 cos 45) on the horizontals (front forward, rear reverse), so the
  // rear pair reaches -40 N at F = 4 cos 45 * 40 = 113.1 N. Adding the horizontal null vector
  // (1, 1, 1, 1) moves load to the front pair (limit +50 N): up to 4 cos 45 * 45 = 127.3 N.
  // (The verticals cancel the pitch moment of the horizontals' 0.085 m lever.)
  const double c45 = 0.70710678;
  const ThrusterAllocation exact(BlueRov2Heavy(), ThrusterAllocationMethod::kExact);
  const ThrusterAllocation heuristic(BlueRov2Heavy(), ThrusterAllocationMethod::kRedistribution);
  Vector6d w = Vector6d::Zero();
  w(0) = 120.0;  // feasible though B^+ w is not: both methods reproduce it
  for (const ThrusterAllocation* a : {&exact, &heuristic}) {
    const ThrusterAllocationResult r = a->Allocate(w);
    EXPECT_TRUE(r.saturated);
    EXPECT_EQ(r.scale, 1.0);
    EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, w, 1e-9));
    EXPECT_NEAR(r.thrust_N(2), -40.0, 1e-9);
  }
  w(0) = 130.0;  // beyond the capacity: exact keeps the most, along +x
  const ThrusterAllocationResult re = exact.Allocate(w);
  EXPECT_NEAR(re.achieved_wrench_B(0), 4.0 * c45 * 45.0, 1e-6);
  EXPECT_TRUE(CompareMatrices(re.achieved_wrench_B, re.scale * w, 1e-9));
  EXPECT_NEAR(re.thrust_N(0), 50.0, 1e-9);
  EXPECT_NEAR(re.thrust_N(3), -40.0, 1e-9);
  // The heuristic's re-solve cannot reach 130 N and it falls back to scaling B^+ w, which
  // stops at the reverse limit.
  const ThrusterAllocationResult rh = heuristic.Allocate(w);
  EXPECT_NEAR(rh.achieved_wrench_B(0), 4.0 * c45 * 40.0, 1e-6);
  EXPECT_TRUE(CompareMatrices(rh.achieved_wrench_B, rh.scale * w, 1e-9));
  // Surge + yaw: exact keeps 93% of the request, the heuristic 82%.
  w << 100.0, 0.0, 0.0, 0.0, 0.0, 10.0;
  EXPECT_GT(exact.Allocate(w).scale, heuristic.Allocate(w).scale + 0.1);
}

TEST(ThrusterAllocationTest, ExactMethodIsNoWorseThanTheHeuristicAndLocallyMinimumNorm) {
  const ThrusterAllocation exact(BlueRov2Heavy(), ThrusterAllocationMethod::kExact);
  const ThrusterAllocation heuristic(BlueRov2Heavy(), ThrusterAllocationMethod::kRedistribution);
  const Eigen::MatrixXd N = exact.null_space();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int saturated_exact = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vector6d w = RandomWrench(&rng, 150.0, 20.0);
    const ThrusterAllocationResult re = exact.Allocate(w);
    const ThrusterAllocationResult rh = heuristic.Allocate(w);
    EXPECT_GE(re.achieved_wrench_B.norm(), rh.achieved_wrench_B.norm() - 1e-9 * w.norm());
    if (re.scale == 1.0 && rh.scale == 1.0) {
      EXPECT_LE(re.thrust_N.norm(), rh.thrust_N.norm() + 1e-9);
    }
    if (!re.saturated) continue;
    ++saturated_exact;
    // No feasible point on the same wrench (t + N z) has a smaller norm: sample many.
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector2d z(gauss(rng), gauss(rng));
      const Eigen::VectorXd t = re.thrust_N + (k % 2 ? 0.01 : 1.0) * N * z;
      if (!WithinLimits(exact, t)) continue;
      EXPECT_GE(t.norm(), re.thrust_N.norm() - 1e-7) << "w = " << w.transpose();
    }
  }
  EXPECT_GT(saturated_exact, 100);
}

TEST(ThrusterAllocationTest, SixThrustersAndLayoutErrors) {
  // A minimal 6-thruster layout (square, full rank): no null space, scaling only.
  const std::vector<ThrusterGeometry> six = {
      {{0.2, 0.2, 0.0}, {1.0, 0.0, 0.0}, 50.0, 40.0},   // surge + yaw
      {{0.2, -0.2, 0.0}, {1.0, 0.0, 0.0}, 50.0, 40.0},  // surge - yaw
      {{0.0, 0.0, 0.1}, {0.0, 1.0, 0.0}, 50.0, 40.0},   // sway (+ roll)
      {{0.2, 0.2, 0.0}, {0.0, 0.0, 1.0}, 50.0, 40.0},   // heave, roll, pitch
      {{0.2, -0.2, 0.0}, {0.0, 0.0, 1.0}, 50.0, 40.0},
      {{-0.2, 0.0, 0.0}, {0.0, 0.0, 1.0}, 50.0, 40.0}};
  const ThrusterAllocation alloc(six);
  EXPECT_EQ(alloc.null_space().cols(), 0);
  Vector6d w;
  w << 500.0, -200.0, 100.0, 10.0, -20.0, 30.0;
  const ThrusterAllocationResult r = alloc.Allocate(w);
  EXPECT_TRUE(WithinLimits(alloc, r.thrust_N));
  EXPECT_LT(r.scale, 1.0);
  EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, r.scale * w, 1e-9));

  auto layout = BlueRov2Heavy();
  EXPECT_NE(ThrownMessage([&] { ThrusterAllocation(std::vector<ThrusterGeometry>{}); })
                .find("no thrusters"),
            std::string::npos);
  // Fewer than 6 thrusters are accepted; the rank is reported: the 4 horizontals make
  // F_x, F_y, M_z (their roll and pitch tied to F_y and F_x), one vertical adds one more.
  EXPECT_EQ(ThrusterAllocation({layout.begin(), layout.begin() + 5}).rank(), 4);
  {
    auto bad = layout;
    bad[3].direction_B *= 1.1;
    const std::string msg = ThrownMessage([&] { ThrusterAllocation a(bad); });
    EXPECT_NE(msg.find("thruster 3 direction_B"), std::string::npos) << msg;
  }
  {
    auto bad = layout;
    bad[6].max_reverse_N = 0.0;
    const std::string msg = ThrownMessage([&] { ThrusterAllocation a(bad); });
    EXPECT_NE(msg.find("thruster 6 max_reverse_N"), std::string::npos) << msg;
  }
  {
    auto bad = layout;
    bad[1].position_B.x() = std::nan("");
    EXPECT_NE(ThrownMessage([&] { ThrusterAllocation a(bad); }).find("position_B"),
              std::string::npos);
  }
  {
    // All eight thrusters vertical: heave, roll and pitch only (rank 3, null space 5 >
    // kMaxExactRedundancy for kExact; the heuristic takes it).
    auto bad = layout;
    for (auto& g : bad) g.direction_B = Eigen::Vector3d::UnitZ();
    const ThrusterAllocation a(bad, ThrusterAllocationMethod::kRedistribution);
    EXPECT_EQ(a.rank(), 3);
    EXPECT_EQ(a.null_space().cols(), 5);
    EXPECT_NE(ThrownMessage([&] { ThrusterAllocation e(bad); }).find("rank 3"), std::string::npos);
  }
  {
    auto twelve = layout;
    twelve.insert(twelve.end(), layout.begin(), layout.begin() + 4);
    const std::string msg = ThrownMessage([&] { ThrusterAllocation a(twelve); });
    EXPECT_NE(msg.find("kRedistribution"), std::string::npos) << msg;
    EXPECT_EQ(ThrownMessage([&] {
                ThrusterAllocation a(twelve, ThrusterAllocationMethod::kRedistribution);
              }),
              "no throw");
  }
  const ThrusterAllocation ok(layout);
  Vector6d nan_wrench = Vector6d::Zero();
  nan_wrench(4) = std::nan("");
  EXPECT_NE(ThrownMessage([&] { ok.Allocate(nan_wrench); }).find("wrench_B(4)"),
            std::string::npos);
  Vector6d inf_wrench = Vector6d::Zero();
  inf_wrench(0) = INFINITY;
  EXPECT_NE(ThrownMessage([&] { ok.Allocate(inf_wrench); }), "no throw");
}


// ---- rank-deficient layouts (docs/CONTROL.md, "Thruster allocation")

// The BlueROV2 standard frame (config/params/bluerov2_standard.yaml): the Heavy's 4 vectored
// horizontal thrusters and 2 vertical ones abeam the CoG at (0, +-0.111, 0), pushing down.
// `horizontal_z` is the horizontals' height (0.085 m below the CoG in the shipped file).
std::vector<ThrusterGeometry> BlueRov2Standard(double horizontal_z = 0.085) {
  const std::vector<ThrusterGeometry> heavy = BlueRov2Heavy();
  std::vector<ThrusterGeometry> out(heavy.begin(), heavy.begin() + 4);
  for (auto& g : out) g.position_B.z() = horizontal_z;
  out.push_back({{0.0, 0.111, 0.0}, {0.0, 0.0, 1.0}, 50.0, 40.0});
  out.push_back({{0.0, -0.111, 0.0}, {0.0, 0.0, 1.0}, 50.0, 40.0});
  return out;
}

// With the horizontals in the CoG's plane (z = 0) no thruster makes a pitch moment: columns
// [d; r x d] have M_y = r_z d_x - r_x d_z = 0 for every one, so range(B) = {M_y = 0} exactly
// (rank 5) and P = I - e5 e5^T. The expectations below follow from that alone.
TEST(ThrusterAllocationRankDeficient, PurePitchIsDroppedAndReported) {
  const ThrusterAllocation a(BlueRov2Standard(0.0));
  EXPECT_EQ(a.rank(), 5);
  EXPECT_EQ(a.null_space().cols(), 1);  // n - r = 6 - 5
  Eigen::Matrix<double, 6, 6> P_expected = Eigen::Matrix<double, 6, 6>::Identity();
  P_expected(4, 4) = 0.0;
  EXPECT_TRUE(CompareMatrices(a.range_projector(), P_expected, 1e-12));
  Vector6d pitch = Vector6d::Zero();
  pitch(4) = 3.0;  // N m
  const ThrusterAllocationResult r = a.Allocate(pitch);
  EXPECT_EQ(r.rank, 5);
  EXPECT_LT(r.thrust_N.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(CompareMatrices(r.unachievable_wrench_B, pitch, 1e-12));
  EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, Vector6d::Zero(), 1e-12));
  EXPECT_FALSE(r.saturated);
}

TEST(ThrusterAllocationRankDeficient, RequestInRangeIsReproducedExactly) {
  const ThrusterAllocation a(BlueRov2Standard(0.0));
  Vector6d w;
  w << 20.0, -10.0, 15.0, 1.5, 0.0, -2.0;  // surge, sway, heave, roll, no pitch, yaw
  const ThrusterAllocationResult r = a.Allocate(w);
  EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, w, 1e-9));
  EXPECT_TRUE(CompareMatrices(r.unachievable_wrench_B, Vector6d::Zero(), 1e-12));
  EXPECT_DOUBLE_EQ(r.scale, 1.0);
  EXPECT_TRUE(WithinLimits(a, r.thrust_N));
}

TEST(ThrusterAllocationRankDeficient, MixedRequestGivesExactlyItsProjection) {
  const ThrusterAllocation a(BlueRov2Standard(0.0));
  Vector6d w;
  w << 20.0, -10.0, 15.0, 1.5, 4.0, -2.0;
  Vector6d projected = w;
  projected(4) = 0.0;
  const ThrusterAllocationResult r = a.Allocate(w);
  EXPECT_TRUE(CompareMatrices(r.requested_wrench_B, projected, 1e-12));
  EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, projected, 1e-9));
  EXPECT_NEAR(r.unachievable_wrench_B(4), 4.0, 1e-12);
  EXPECT_NEAR((r.unachievable_wrench_B - 4.0 * Vector6d::Unit(4)).norm(), 0.0, 1e-12);
  // The same thrust as for the projected request: the dropped part changes nothing else.
  EXPECT_TRUE(CompareMatrices(r.thrust_N, a.Allocate(projected).thrust_N, 1e-12));
}

// A saturating request: the exact method keeps its guarantees on the projected request (the
// direction of P w exactly, scale s* in (0, 1), limits respected, nothing gained by any
// other thrust vector: the LP optimum).
TEST(ThrusterAllocationRankDeficient, SaturationScalesTheProjection) {
  const ThrusterAllocation a(BlueRov2Standard(0.0));
  Vector6d w;
  w << 400.0, 0.0, 30.0, 0.0, 10.0, 5.0;
  const ThrusterAllocationResult r = a.Allocate(w);
  Vector6d projected = w;
  projected(4) = 0.0;
  EXPECT_TRUE(r.saturated);
  EXPECT_GT(r.scale, 0.0);
  EXPECT_LT(r.scale, 1.0);
  EXPECT_TRUE(WithinLimits(a, r.thrust_N));
  EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B, r.scale * projected, 1e-9));
  EXPECT_NEAR(Cosine(r.achieved_wrench_B, projected), 1.0, 1e-12);
}

// The shipped layout (horizontals 0.085 m below the CoG): still rank 5, but a surge force from
// the horizontals also pitches the vehicle (M_y = r_z F_x), so the one direction no thrust
// makes is u = (-h, 0, 0, 0, 1, 0) / sqrt(1 + h^2), h = 0.085 m: a pitch moment the vehicle
// cannot produce without surging. Its pure pitch request keeps the part along range(B).
TEST(ThrusterAllocationRankDeficient, BlueRov2StandardLosesPitch) {
  const double h = 0.085;
  const ThrusterAllocation a(BlueRov2Standard(h));
  EXPECT_EQ(a.rank(), 5);
  ASSERT_EQ(a.unreachable_directions().cols(), 1);
  Vector6d u;
  u << -h, 0.0, 0.0, 0.0, 1.0, 0.0;
  u.normalize();
  const Vector6d got = a.unreachable_directions().col(0);
  EXPECT_NEAR(std::abs(got.dot(u)), 1.0, 1e-12);
  Vector6d pitch = Vector6d::Zero();
  pitch(4) = 2.0;
  const ThrusterAllocationResult r = a.Allocate(pitch);
  EXPECT_TRUE(CompareMatrices(r.unachievable_wrench_B, u.dot(pitch) * u, 1e-12));
  EXPECT_TRUE(CompareMatrices(r.achieved_wrench_B + r.unachievable_wrench_B, pitch, 1e-9));
  // A BlueROV2 Heavy has no unreachable direction.
  EXPECT_EQ(ThrusterAllocation(BlueRov2Heavy()).unreachable_directions().cols(), 0);
}

}  // namespace
}  // namespace ctrl
}  // namespace uvms
