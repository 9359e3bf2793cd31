// LoadControllerConfig: what one vehicle's controller reads from a scenario, and what it
// refuses. The leader alone knows the goal and the obstacles (paper Sec. II); a follower's
// entry must not carry them.
#include "uvms/ctrl/controller_config.h"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "controller_load_error.h"
#include "uvms/config/config.h"

namespace uvms {
namespace ctrl {
namespace {

const std::string kSource = UVMS_SOURCE_DIR;
const std::string kPaperScenario = kSource + "/config/scenarios/paper_4uvms.yaml";

// Writes a scenario into the build directory that includes the paper scenario by absolute path
// (includes are relative to the including file; an absolute path stays absolute) and replaces
// its `vehicles` list (a list is replaced, not merged) with `vehicles_yaml`.
std::string WriteScenario(const std::string& name, const std::string& vehicles_yaml) {
  const std::string path = std::string(UVMS_TEST_TMP_DIR) + "/" + name + ".yaml";
  std::ofstream out(path);
  out << "include:\n  - " << kPaperScenario << "\n" << vehicles_yaml;
  out.close();
  return path;
}

const char* kLeaderMission =
    "    mission:\n"
    "      goal_position_m: [20.0, 0.0, 10.0]\n"
    "      workspace: {center_m: [10.0, 0.0, 10.0], radius_m: 16.0}\n"
    "      obstacles:\n"
    "        - {center_m: [7.0, 0.0, 10.0], radius_m: 1.0}\n";

using test::LoadError;

TEST(ControllerConfigTest, PaperScenarioLeaderHasItsMissionFollowerHasNone) {
  const auto root = config::Node::LoadFile(kPaperScenario);
  const ControllerConfig leader = LoadControllerConfig(root, "UVMS0");
  EXPECT_TRUE(leader.leader);
  EXPECT_EQ(leader.vehicle, "UVMS0");
  ASSERT_TRUE(leader.mission.has_value());
  const auto& nav = leader.mission->navigation;
  EXPECT_EQ(nav.p_W_goal, Eigen::Vector3d(20.0, 0.0, 10.0));
  EXPECT_EQ(nav.obstacles.size(), 3u);
  EXPECT_EQ(nav.obstacles[0].p_W_center, Eigen::Vector3d(7.0, 0.0, 10.0));
  EXPECT_DOUBLE_EQ(nav.obstacles[0].radius, 1.0);
  EXPECT_DOUBLE_EQ(nav.v_max, 0.15);
  EXPECT_DOUBLE_EQ(nav.k, 12.0);     // paper Table I
  EXPECT_DOUBLE_EQ(nav.k_nf, 0.5);   // paper Table I
  EXPECT_GT(nav.team_radius, 0.0);   // R = r_o + r_bar, derived from the geometry

  const ControllerConfig follower = LoadControllerConfig(root, "UVMS1");
  EXPECT_FALSE(follower.leader);
  EXPECT_FALSE(follower.mission.has_value());
  EXPECT_EQ(follower.team_size, 4);

  // What both read from config/params/controller_defaults.yaml that docs/CONTROL.md relies on:
  // the paper's 0.1 s and Table II estimator, the estimator sub-step, a force-cancellation
  // gain below 1 (departure 8), K_mu T_s well below 2, the joint-servo arm mode.
  for (const ControllerConfig* c : {&leader, &follower}) {
    EXPECT_DOUBLE_EQ(c->control_period_s, 0.1);
    EXPECT_DOUBLE_EQ(c->estimator.k(0), 1.2);
    EXPECT_DOUBLE_EQ(c->estimator.rho_0(0), 5.0);
    EXPECT_DOUBLE_EQ(c->estimator.rho_0(3), 1.0);
    EXPECT_DOUBLE_EQ(c->estimator.rho_inf(0), 0.03);
    EXPECT_DOUBLE_EQ(c->estimator.lambda, 1.0);
    EXPECT_DOUBLE_EQ(c->estimator.max_substep, 0.02);
    EXPECT_LT(c->impedance.force_cancellation_gain, 1.0);
    EXPECT_LT(c->K_mu.maxCoeff() * c->control_period_s, 1.0);
    EXPECT_TRUE(c->arm_servo);
  }
}

TEST(ControllerConfigTest, FollowerWithAMissionIsRefusedNamingTheKey) {
  const std::string path = WriteScenario(
      "follower_with_mission",
      std::string("vehicles:\n"
                  "  - name: UVMS0\n"
                  "    role: leader\n"
                  "    grasp_point_m: [0.6, 0.6, 0.0]\n") +
          kLeaderMission +
          "  - name: UVMS1\n"
          "    role: follower\n"
          "    grasp_point_m: [0.6, -0.6, 0.0]\n"
          "    mission: {goal_position_m: [20.0, 0.0, 10.0]}\n");
  const std::string what = LoadError(path, "UVMS1");
  EXPECT_NE(what.find("vehicles[1].mission"), std::string::npos) << what;
  EXPECT_NE(what.find("followers know neither the goal nor the obstacles"), std::string::npos)
      << what;
  EXPECT_NE(what.find(path), std::string::npos) << what;  // names the file
  // The leader of the same file loads: the refusal is about the follower's entry only.
  EXPECT_EQ(LoadError(path, "UVMS0"), "no throw");
}

TEST(ControllerConfigTest, LeaderWithoutMissionIsRefused) {
  const std::string path = WriteScenario("leader_without_mission",
                                         "vehicles:\n"
                                         "  - name: UVMS0\n"
                                         "    role: leader\n"
                                         "    grasp_point_m: [0.6, 0.6, 0.0]\n"
                                         "  - name: UVMS1\n"
                                         "    role: follower\n"
                                         "    grasp_point_m: [0.6, -0.6, 0.0]\n");
  const std::string what = LoadError(path, "UVMS0");
  EXPECT_NE(what.find("vehicles[0]"), std::string::npos) << what;
  EXPECT_NE(what.find("mission"), std::string::npos) << what;
  // A follower does not read the leader's entry, so the same file loads for it.
  EXPECT_EQ(LoadError(path, "UVMS1"), "no throw");
}

TEST(ControllerConfigTest, UnknownVehicleIsRefusedNamingIt) {
  const std::string what = LoadError(kPaperScenario, "NOPE");
  EXPECT_NE(what.find("'NOPE'"), std::string::npos) << what;
  EXPECT_NE(what.find("vehicles"), std::string::npos) << what;
}

TEST(ControllerConfigTest, LoadShareDefaultsToOneOverTeamSize) {
  // eq. C_I: c_i = 1/(N+1). Four vehicles in the paper scenario.
  const auto root = config::Node::LoadFile(kPaperScenario);
  for (const char* v : {"UVMS0", "UVMS1", "UVMS2", "UVMS3"}) {
    EXPECT_DOUBLE_EQ(LoadControllerConfig(root, v).load_share, 0.25) << v;
  }
  // Three vehicles: 1/3.
  const std::string path = WriteScenario(
      "three_vehicles",
      std::string("vehicles:\n"
                  "  - name: UVMS0\n"
                  "    role: leader\n"
                  "    grasp_point_m: [0.6, 0.6, 0.0]\n") +
          kLeaderMission +
          "  - {name: UVMS1, role: follower, grasp_point_m: [0.6, -0.6, 0.0]}\n"
          "  - {name: UVMS2, role: follower, grasp_point_m: [-0.6, -0.6, 0.0]}\n");
  const auto three = config::Node::LoadFile(path);
  EXPECT_DOUBLE_EQ(LoadControllerConfig(three, "UVMS2").load_share, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(LoadControllerConfig(three, "UVMS0").load_share, 1.0 / 3.0);
}

TEST(ControllerConfigTest, LoadShareFollowsPayloadCapability) {
  // eq. C_I "according to their specific payload capabilities": c_i = C_i / sum C_j, C the
  // upward thrust (4 verticals at max_reverse_n for the Heavy) plus the net buoyancy, from
  // each vehicle's NOMINAL model. UVMS1 believes its thrusters give half the reverse thrust.
  const std::string heavy = kSource + "/config/params/bluerov2_heavy.yaml";
  const std::string path = WriteScenario(
      "load_share_capability",
      std::string("vehicles:\n"
                  "  - name: UVMS0\n"
                  "    role: leader\n"
                  "    grasp_point_m: [0.6, 0.6, 0.0]\n") +
          kLeaderMission +
          "  - {name: UVMS1, role: follower, grasp_point_m: [0.6, -0.6, 0.0],\n"
          "     nominal: {include: " + heavy + ", vehicle_model: {thrusters: {max_reverse_n: 20.0}}}}\n"
          "  - {name: UVMS2, role: follower, grasp_point_m: [-0.6, -0.6, 0.0]}\n");
  const auto root = config::Node::LoadFile(path);
  const double g = root["water.gravity_m_s2"].AsDouble(), rho = root["water.density_kg_m3"].AsDouble();
  const double buoyancy = (rho * root["vehicle_model.volume_m3"].AsDouble() -
                           root["vehicle_model.mass_kg"].AsDouble()) * g;
  const double strong = 4 * 40.0 + buoyancy, weak = 4 * 20.0 + buoyancy;
  const double c0 = LoadControllerConfig(root, "UVMS0").load_share;
  const double c1 = LoadControllerConfig(root, "UVMS1").load_share;
  const double c2 = LoadControllerConfig(root, "UVMS2").load_share;
  EXPECT_NEAR(c0, strong / (2 * strong + weak), 1e-12);
  EXPECT_NEAR(c1, weak / (2 * strong + weak), 1e-12);
  EXPECT_NEAR(c2, c0, 1e-15);
  EXPECT_NEAR(c0 + c1 + c2, 1.0, 1e-12);
  // The plant's truth of UVMS1 is untouched: its nominal section is not the plant's to read.
  EXPECT_FALSE(root.Has("vehicles") && root["vehicles"][1].Has("vehicle_model"));
}

TEST(ControllerConfigTest, FRootChoosesTheRootPerAxisAndRefusesOtherWords) {
  const std::string ok = WriteScenario(
      "f_root_ok", "controller:\n  F_root: [larger, larger, larger, smaller, smaller, smaller]\n");
  const ControllerConfig c = LoadControllerConfig(config::Node::LoadFile(ok), "UVMS1");
  EXPECT_FALSE(c.impedance.F_smaller_root[0]);
  EXPECT_TRUE(c.impedance.F_smaller_root[5]);
  const std::string bad = WriteScenario(
      "f_root_bad", "controller:\n  F_root: [larger, larger, larger, smaller, smaller, small]\n");
  const std::string what = LoadError(bad, "UVMS1");
  EXPECT_NE(what.find("controller.F_root[5]"), std::string::npos) << what;
  EXPECT_NE(what.find("'larger' or 'smaller'"), std::string::npos) << what;
  const std::string shortlist = WriteScenario("f_root_short", "controller:\n  F_root: [larger]\n");
  EXPECT_NE(LoadError(shortlist, "UVMS1").find("6 entries"), std::string::npos);
}

}  // namespace
}  // namespace ctrl
}  // namespace uvms
