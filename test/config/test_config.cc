// The config loader: includes merge deeply, and every error names the file, line and key.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "uvms/config/config.h"

namespace uvms::config {
namespace {

namespace fs = std::filesystem;

class ConfigFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uvms_config_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "params");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& rel, const std::string& text) {
    const fs::path p = dir_ / rel;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string ErrorOf(const std::function<void()>& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(ConfigFiles, IncludesMergeDeeplyAndTheIncludingFileWins) {
  Write("params/vehicle.yaml", "vehicle:\n  mass_kg: 13.5\n  volume_m3: 0.0134\n");
  const std::string top = Write("scenario.yaml",
                                "include: [params/vehicle.yaml]\nvehicle:\n  mass_kg: 14.0\n"
                                "seed: 7\n");
  const Node n = Node::LoadFile(top);
  EXPECT_EQ(n["vehicle.mass_kg"].AsDouble(), 14.0);
  EXPECT_EQ(n["vehicle.volume_m3"].AsDouble(), 0.0134);
  EXPECT_EQ(n["seed"].AsInt(), 7);
  EXPECT_FALSE(n.Has("include"));
  // The included value remembers its own file and line.
  EXPECT_NE(n["vehicle.volume_m3"].file().find("params/vehicle.yaml"), std::string::npos);
  EXPECT_EQ(n["vehicle.volume_m3"].line(), 3);
}

TEST_F(ConfigFiles, NestedIncludesMergeUnderTheirMapAndTheMapsOwnKeysWin) {
  Write("params/heavy.yaml", "vehicle_model:\n  mass_kg: 13.5\n  volume_m3: 0.0134\n");
  Write("params/light.yaml", "vehicle_model:\n  mass_kg: 11.5\n");
  const std::string top = Write(
      "scenario.yaml",
      "include: [params/heavy.yaml]\n"
      "nominal:\n  include: params/heavy.yaml\n  vehicle_model: {volume_m3: 0.02}\n"
      "vehicles:\n  - {name: A}\n  - {name: B, include: [params/light.yaml]}\n");
  const Node n = Node::LoadFile(top);
  EXPECT_EQ(n["nominal.vehicle_model.mass_kg"].AsDouble(), 13.5);
  EXPECT_EQ(n["nominal.vehicle_model.volume_m3"].AsDouble(), 0.02);   // the map's own key wins
  EXPECT_FALSE(n.Has("nominal.include"));
  EXPECT_FALSE(n["vehicles"][0].Has("vehicle_model"));
  EXPECT_EQ(n["vehicles"][1]["vehicle_model.mass_kg"].AsDouble(), 11.5);
  EXPECT_EQ(n["vehicles"][1]["name"].AsString(), "B");
  EXPECT_NE(n["vehicles"][1]["vehicle_model.mass_kg"].file().find("light.yaml"), std::string::npos);
  // A nested include of a missing file is named with the including line.
  const std::string bad = Write("bad.yaml", "nominal:\n  include: params/none.yaml\n");
  const std::string err = ErrorOf([&] { Node::LoadFile(bad); });
  EXPECT_NE(err.find("none.yaml: no such file"), std::string::npos) << err;
  EXPECT_NE(err.find("bad.yaml:2"), std::string::npos) << err;
}

TEST(ConfigString, WithDefaultFillsOnlyWhatIsAbsentAndWithoutRemoves) {
  const Node n = Node::LoadString(
      "vehicle_model: {mass_kg: 13.5}\nnominal: {object: {mass_kg: 1}}\n"
      "vehicles:\n  - {name: A}\n  - {name: B, vehicle_model: {mass_kg: 11.5}}\n");
  Node d = n.WithDefault("nominal.vehicle_model", "vehicle_model");
  d = d.WithDefault("nominal.object", "vehicle_model");           // present: unchanged
  d = d.WithDefault("vehicles[1].nominal.vehicle_model", "vehicles[1].vehicle_model");
  d = d.WithDefault("vehicles[0].nominal.vehicle_model", "vehicles[0].vehicle_model");  // no source
  d = d.WithDefault("vehicles[5].nominal.vehicle_model", "vehicle_model");  // no such vehicle
  EXPECT_EQ(d["nominal.vehicle_model.mass_kg"].AsDouble(), 13.5);
  EXPECT_EQ(d["nominal.object.mass_kg"].AsDouble(), 1.0);
  EXPECT_EQ(d["vehicles"][1]["nominal.vehicle_model.mass_kg"].AsDouble(), 11.5);
  EXPECT_FALSE(d["vehicles"][0].Has("nominal"));
  EXPECT_EQ(d["vehicles"].size(), 2u);
  EXPECT_FALSE(n.Has("nominal.vehicle_model"));                   // the original is untouched
  const Node w = d.Without("vehicle_model").Without("vehicles[1].vehicle_model").Without("nope");
  EXPECT_FALSE(w.Has("vehicle_model"));
  EXPECT_FALSE(w["vehicles"][1].Has("vehicle_model"));
  EXPECT_EQ(w["vehicles"][1]["nominal.vehicle_model.mass_kg"].AsDouble(), 11.5);
  EXPECT_TRUE(d.Has("vehicle_model"));
}

TEST_F(ConfigFiles, NullInTheIncludingFileRemovesAnIncludedKey) {
  Write("params/current.yaml",
        "current:\n  model: sinusoidal\n  amplitude_m_s: [0.3, 0.3, 0]\n  half_period_s: [15, 15, 15]\n");
  const std::string top = Write("scenario.yaml",
                                "include: [params/current.yaml]\ncurrent:\n  model: constant\n"
                                "  velocity_m_s: [0, 0.2, 0]\n  amplitude_m_s: null\n  half_period_s: ~\n"
                                "  not_there: null\n");
  const Node n = Node::LoadFile(top);
  EXPECT_EQ(n["current.model"].AsString(), "constant");
  EXPECT_FALSE(n.Has("current.amplitude_m_s"));
  EXPECT_FALSE(n.Has("current.half_period_s"));
  EXPECT_FALSE(n.Has("current.not_there"));
  EXPECT_EQ(n["current.velocity_m_s"].AsDoubles().at(1), 0.2);
}

TEST_F(ConfigFiles, MissingEmptyAndUnparsableFilesAreNamed) {
  EXPECT_NE(ErrorOf([&] { Node::LoadFile((dir_ / "nope.yaml").string()); }).find("no such file"),
            std::string::npos);
  const std::string empty = Write("empty.yaml", "");
  EXPECT_NE(ErrorOf([&] { Node::LoadFile(empty); }).find("empty.yaml: the file is empty"),
            std::string::npos);
  const std::string bad = Write("bad.yaml", "a: 1\nb: [1, 2\nc: 3\n");
  const std::string e = ErrorOf([&] { Node::LoadFile(bad); });
  EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
  const std::string cyc = Write("cycle.yaml", "include: cycle.yaml\na: 1\n");
  EXPECT_NE(ErrorOf([&] { Node::LoadFile(cyc); }).find("include cycle"), std::string::npos);
  const std::string inc = Write("inc.yaml", "include: [missing.yaml]\n");
  const std::string ei = ErrorOf([&] { Node::LoadFile(inc); });
  EXPECT_NE(ei.find("missing.yaml: no such file"), std::string::npos) << ei;
  EXPECT_NE(ei.find("included from"), std::string::npos) << ei;
}

TEST_F(ConfigFiles, WrongTypesAndMissingKeysNameFileLineAndKey) {
  const std::string f = Write("s.yaml", "sim:\n  step_s: fast\n  mass: -2\nlist: [1, 2]\n");
  const Node n = Node::LoadFile(f);
  std::string e = ErrorOf([&] { n["sim.step_s"].AsDouble(); });
  EXPECT_NE(e.find("s.yaml:2: key 'sim.step_s': expected a number, got 'fast'"), std::string::npos)
      << e;
  e = ErrorOf([&] { n["sim.mass"].AsPositive("[kg]"); });
  EXPECT_NE(e.find("key 'sim.mass': expected a finite number > 0 [kg], got '-2'"),
            std::string::npos)
      << e;
  e = ErrorOf([&] { n["sim.period"]; });
  EXPECT_NE(e.find("key 'sim.period' is missing"), std::string::npos) << e;
  e = ErrorOf([&] { n["list"].AsVector3(); });
  EXPECT_NE(e.find("key 'list': expected a list of 3 numbers, got a list of 2"), std::string::npos)
      << e;
  e = ErrorOf([&] { n["sim"].CheckKeys({"step_s"}); });
  EXPECT_NE(e.find("key 'sim.mass' is not known here; expected one of: step_s"),
            std::string::npos)
      << e;
}

TEST(ConfigString, DefaultsSequencesAndDump) {
  const Node n = Node::LoadString("a: 1\nv: [{name: x}, {name: y}]\nflag: yes\n");
  EXPECT_EQ(n.GetDouble("missing", 2.5), 2.5);
  EXPECT_TRUE(n["flag"].AsBool());
  ASSERT_EQ(n["v"].size(), 2u);
  EXPECT_EQ(n["v"][1]["name"].AsString(), "y");
  EXPECT_EQ(n["v"][1].path(), "v[1]");
  const Node again = Node::LoadString(n.Dump());
  EXPECT_EQ(again["v"][0]["name"].AsString(), "x");
  EXPECT_EQ(again["a"].AsInt(), 1);
}

// ToJson (uvms_plant --print-config): numbers as the loader parses them, true/false, null,
// strings escaped; keys in order (included files first, then the including file's own).
TEST(ConfigString, ToJsonTypesScalarsTheWayTheLoaderReadsThem) {
  const Node n = Node::LoadString(
      "i: 7\nneg: -12\nf: 1e-3\nd: 2.50\nw: 3.0\nhex: 0x10\nlead: 007\nbig: 123456789012345678901\n"
      "t: true\nT: True\nno: false\ny: yes\ninf: .inf\nnul: ~\nempty:\nq: \"1.5\"\n"
      "s: 'a \"b\" \\ c'\nnl: \"x\\ty\\n\"\nlist: [1, two, 3.5]\nnested: [{a: 1}, [2, 3]]\n"
      "m: {}\nl: []\n");
  const std::string j = n.ToJson();
  const std::string expected =
      "{\n"
      "  \"i\": 7,\n  \"neg\": -12,\n  \"f\": 0.001,\n  \"d\": 2.5,\n  \"w\": 3.0,\n"
      "  \"hex\": 16.0,\n  \"lead\": 7.0,\n  \"big\": 1.2345678901234568e+20,\n"
      "  \"t\": true,\n  \"T\": true,\n  \"no\": false,\n  \"y\": \"yes\",\n  \"inf\": \".inf\",\n"
      "  \"nul\": null,\n  \"empty\": null,\n  \"q\": 1.5,\n"
      "  \"s\": \"a \\\"b\\\" \\\\ c\",\n  \"nl\": \"x\\ty\\n\",\n"
      "  \"list\": [1, \"two\", 3.5],\n"
      "  \"nested\": [\n    {\n      \"a\": 1\n    },\n    [2, 3]\n  ],\n"
      "  \"m\": {},\n  \"l\": []\n"
      "}\n";
  EXPECT_EQ(j, expected);
  // Every number reads back as the value AsDouble() gives.
  EXPECT_EQ(n["f"].AsDouble(), 1e-3);
  EXPECT_EQ(Node::LoadString("x: 0.1\n").ToJson(), "{\n  \"x\": 0.1\n}\n");
  EXPECT_EQ(Node::LoadString("x: 1500.0\n").ToJson(), "{\n  \"x\": 1500.0\n}\n");
  EXPECT_EQ(Node::LoadString("x: 1e300\n").ToJson(), "{\n  \"x\": 1e+300\n}\n");
  EXPECT_EQ(Node::LoadString("x: 0.30000000000000004\n").ToJson(),
            "{\n  \"x\": 0.30000000000000004\n}\n");
  EXPECT_EQ(n["list"].ToJson(), "[1, \"two\", 3.5]\n");
}

TEST_F(ConfigFiles, ToJsonIsTheMergedTreeInKeyOrder) {
  Write("params/a.yaml", "m: {x: 1, y: 2}\nonly_a: 1\n");
  const std::string top =
      Write("s.yaml", "include: [params/a.yaml]\nm: {y: 3, z: 4}\nown: x\nonly_a: null\n");
  EXPECT_EQ(Node::LoadFile(top).ToJson(),
            "{\n  \"m\": {\n    \"x\": 1,\n    \"y\": 3,\n    \"z\": 4\n  },\n  \"own\": \"x\"\n}\n");
}

}  // namespace
}  // namespace uvms::config
