/// World::Save and World::Load (.bt files): round trip and the error messages.

#include <algorithm>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "uvms/plant/world.h"
#include "world_test_util.h"

namespace uvms::plant {
namespace {

using test::PaperWorldSpec;
using test::TempPath;

std::vector<std::tuple<double, double, double, double>> SortedLeaves(const World& world) {
  std::vector<std::tuple<double, double, double, double>> v;
  for (const OccupiedBox& b : world.OccupiedLeaves()) {
    v.emplace_back(b.center_W.x(), b.center_W.y(), b.center_W.z(), b.edge_m);
  }
  std::sort(v.begin(), v.end());
  return v;
}

/// Runs f, expects a std::runtime_error whose message contains every one of `parts`.
template <class F>
void ExpectRuntimeError(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message: " << e.what() << "\nexpected to contain: " << part;
    }
  }
}

TEST(WorldIo, SaveThenLoadGivesIdenticalWorld) {
  const World original = World::Rasterize(PaperWorldSpec());
  const std::string path = TempPath("paper_world.bt");
  original.Save(path);
  const World loaded = World::Load(path);

  EXPECT_EQ(loaded.resolution(), original.resolution());
  EXPECT_EQ(loaded.tree().size(), original.tree().size());
  EXPECT_EQ(SortedLeaves(loaded), SortedLeaves(original));
  EXPECT_EQ(loaded.OccupiedLeaves().size(), original.OccupiedLeaves().size());

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-20.0, 20.0), z(0.0, 25.0);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(x(rng), x(rng), z(rng));
    ASSERT_EQ(loaded.Distance(p), original.Distance(p)) << "at " << p.transpose();
    ASSERT_EQ(loaded.Occupied(p), original.Occupied(p)) << "at " << p.transpose();
  }
  // Saving the loaded world again writes the same bytes.
  const std::string again = TempPath("paper_world_again.bt");
  loaded.Save(again);
  std::ifstream a(path, std::ios::binary), b(again, std::ios::binary);
  const std::string bytes_a((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string bytes_b((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes_a, bytes_b);
  std::printf("[ io ] paper world .bt: %zu bytes\n", bytes_a.size());
}

TEST(WorldIo, LoadHonoursMaxDistance) {
  const std::string path = TempPath("sphere.bt");
  World::Rasterize(test::OneSphereSpec(Eigen::Vector3d(0, 0, 5), 1.0)).Save(path);
  const World world = World::Load(path, 2.0);
  EXPECT_EQ(world.max_distance(), 2.0);
  EXPECT_EQ(world.Distance(Eigen::Vector3d(0, 0, 10)), 2.0);
  EXPECT_THROW(World::Load(path, 0.0), std::invalid_argument);
}

TEST(WorldIo, LoadMissingFileNamesThePath) {
  const std::string path = TempPath("does_not_exist.bt");
  ExpectRuntimeError([&] { World::Load(path); }, {path, "does not exist"});
}

TEST(WorldIo, LoadEmptyFileNamesThePath) {
  const std::string path = TempPath("empty.bt");
  { std::ofstream(path, std::ios::binary); }
  ExpectRuntimeError([&] { World::Load(path); }, {path, "empty"});
}

TEST(WorldIo, LoadGarbageFileNamesThePath) {
  const std::string path = TempPath("garbage.bt");
  { std::ofstream(path, std::ios::binary) << "this is not an octree\n"; }
  ExpectRuntimeError([&] { World::Load(path); }, {path, "not a valid OctoMap binary OcTree"});
}

TEST(WorldIo, LoadTruncatedFileNamesThePath) {
  const std::string good = TempPath("full.bt");
  World::Rasterize(PaperWorldSpec()).Save(good);
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = TempPath("truncated.bt");
  { std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2); }
  ExpectRuntimeError([&] { World::Load(cut); }, {cut, "not a valid OctoMap binary OcTree"});
}

TEST(WorldIo, LoadDirectoryNamesThePath) {
  const std::string dir = ::testing::TempDir();
  ExpectRuntimeError([&] { World::Load(dir); }, {dir, "not a regular file"});
}

TEST(WorldIo, SaveToMissingDirectoryNamesThePath) {
  const World world = World::Rasterize(test::OneSphereSpec(Eigen::Vector3d(0, 0, 5), 1.0));
  const std::string path = TempPath("no_such_dir") + "/world.bt";
  ExpectRuntimeError([&] { world.Save(path); }, {path, "cannot be opened for writing"});
}

}  // namespace
}  // namespace uvms::plant
