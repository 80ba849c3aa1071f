// SPDX-License-Identifier: MIT
#include "perimeter/view/run_scene.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "perimeter/core/error.hpp"

namespace perimeter::view {
namespace {

namespace fs = std::filesystem;

const char* kHeader = "t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda,rho\n";

fs::path write_csv(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / (name + std::to_string(::getpid()) + ".csv");
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// 3 robots (ids 7, 3, 5), 5 steps t = 0, 0.5, ..., 2; robot i at step k is at
// (k, i, -k) with phi = 1, lambda = 0.5, rho = 0 for robot 1, else 1.
std::string small_run() {
  std::string s = kHeader;
  const int ids[3] = {7, 3, 5};
  for (int k = 0; k < 5; ++k)
    for (int i = 0; i < 3; ++i) {
      char row[200];
      std::snprintf(row, sizeof row, "%g,%d,%d,%d,%d,0,0,0,0,0,%g,%g,%g\n", 0.5 * k, ids[i], k, i, -k, 1.0,
                    i == 1 ? 0.5 : 1.0, i == 1 ? 0.0 : 1.0);
      s += row;
    }
  return s;
}

TEST(QuantizeModulation, ExactEndsSurvive) {
  EXPECT_EQ(quantize_modulation(0.0), 0);
  EXPECT_EQ(quantize_modulation(-0.1), 0);
  EXPECT_EQ(quantize_modulation(1.0), 255);
  EXPECT_EQ(quantize_modulation(1e-12), 1);     // 1 + floor(253e-12)
  EXPECT_EQ(quantize_modulation(0.5), 127);     // 1 + floor(126.5)
  EXPECT_EQ(quantize_modulation(0.99999), 253);  // 1 + floor(252.997)
  EXPECT_EQ(quantize_modulation(std::nan("")), 0);
}

TEST(ReadTrajectory, AllFramesWithinBudget) {
  const fs::path p = write_csv("traj_all", small_run());
  const RunFrames f = read_trajectory(p);
  EXPECT_EQ(f.robots, 3u);
  EXPECT_EQ(f.logged_frames, 5u);
  ASSERT_EQ(f.times.size(), 5u);
  EXPECT_EQ(f.times[4], 2.0);
  EXPECT_EQ(f.ids, (std::vector<int>{7, 3, 5}));
  // Frame 3, robot 1: (3, 1, -3); its modulation (1, 0.5, 0) -> (255, 127, 0).
  const std::size_t o = (3 * 3 + 1) * 3;
  EXPECT_EQ(f.positions[o], 3.0f);
  EXPECT_EQ(f.positions[o + 1], 1.0f);
  EXPECT_EQ(f.positions[o + 2], -3.0f);
  EXPECT_EQ(f.modulation[o], 255);
  EXPECT_EQ(f.modulation[o + 1], 127);
  EXPECT_EQ(f.modulation[o + 2], 0);
  const std::string bin = frames_binary(f);
  ASSERT_EQ(bin.size(), 5u * 3 * 3 * 4 + 5u * 3 * 3);
  float x;
  std::memcpy(&x, bin.data() + o * 4, 4);
  EXPECT_EQ(x, 3.0f);
  EXPECT_EQ(static_cast<unsigned char>(bin[5 * 3 * 3 * 4 + o + 1]), 127);
  fs::remove(p);
}

TEST(ReadTrajectory, DecimatesEvenlyKeepingFirstAndLast) {
  const fs::path p = write_csv("traj_dec", small_run());
  FramesParams fp;
  fp.max_robot_frames = 9;  // 9 / 3 robots = 3 frames of 5: steps 0, 2, 4
  const RunFrames f = read_trajectory(p, fp);
  EXPECT_EQ(f.source, (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(f.times, (std::vector<double>{0.0, 1.0, 2.0}));
  EXPECT_EQ(f.positions[(1 * 3 + 2) * 3], 2.0f);  // frame 1 is step 2: x = 2
  fp.max_robot_frames = 1;  // never fewer than 2 frames
  EXPECT_EQ(read_trajectory(p, fp).source, (std::vector<std::size_t>{0, 4}));
  fs::remove(p);
}

TEST(ReadTrajectory, BadFilesNameTheLine) {
  auto message = [](const std::string& text) {
    const fs::path p = write_csv("traj_bad", text);
    std::string m;
    try {
      read_trajectory(p);
    } catch (const InputError& e) {
      m = e.what();
    }
    fs::remove(p);
    return m;
  };
  EXPECT_NE(message("t,x\n").find(":1: header: missing column 'id'"), std::string::npos);
  std::string s = small_run();
  s.replace(s.find("0.5,3,1,1,-1"), 12, "0.5,3,1,zz,-1");
  EXPECT_NE(message(s).find(":6: expected a number, got 'zz'"), std::string::npos);  // step 1, robot 1
  std::string ragged = small_run();
  ragged.resize(ragged.rfind('\n', ragged.size() - 2) + 1);  // drop the last row
  EXPECT_NE(message(ragged).find(":16: the step at t = 2 has 2 rows, expected 3 (the first step's robots)"),
            std::string::npos)
      << message(ragged);
  std::string swapped = small_run();  // step 1 lists robot 5 before robot 3
  swapped.replace(swapped.find("0.5,3,"), 6, "0.5,9,");
  EXPECT_NE(message(swapped).find(":6: robot id 9 where the first step has robot 3"), std::string::npos);
  EXPECT_NE(message(kHeader).find("no frames"), std::string::npos);
  std::string back = small_run();  // step 2 at t = 0.25 < 0.5
  for (std::size_t at = back.find("\n1,"); at != std::string::npos; at = back.find("\n1,")) back.replace(at, 3, "\n0.25,");
  EXPECT_NE(message(back).find(":8: t = 0.25 does not increase from one step to the next"), std::string::npos)
      << message(back);
}

TEST(SceneJson, RobotsCurveAndSurfaceOfTheDefaultScenario) {
  // Given the built-in six-robot scenario and one frame at its start
  const io::Scenario sc = io::parse_scenario(io::default_scenario_yaml(), "<default>");
  RunFrames f;
  f.robots = sc.robots.size();
  f.logged_frames = 1;
  f.source = {0};
  f.times = {0.0};
  for (const auto& r : sc.robots) {
    f.ids.push_back(r.id);
    for (int c = 0; c < 3; ++c) f.positions.push_back(static_cast<float>(r.position[c]));
    for (int c = 0; c < 3; ++c) f.modulation.push_back(255);
  }
  // When the scene is built
  const auto j = nlohmann::json::parse(scene_json(sc, f, "{\"final_W\": 2.5}"));
  // Then robots carry the scenario's radii (r = 0.3, R = 1.4, r~ = 0.6)
  ASSERT_EQ(j["robots"]["id"].size(), 6u);
  EXPECT_EQ(j["robots"]["radius"][0].get<double>(), 0.3);
  EXPECT_EQ(j["robots"]["sensing_radius"][5].get<double>(), 1.4);
  EXPECT_EQ(j["team"]["augmented_radius"].get<double>(), 0.6);
  EXPECT_EQ(j["summary"]["final_W"].get<double>(), 2.5);
  EXPECT_EQ(j["frames"]["count"].get<int>(), 1);
  // and Gamma is one closed loop of points on both surfaces
  ASSERT_EQ(j["curve"]["gamma"].size(), 1u);
  EXPECT_TRUE(j["curve"]["gamma"][0]["closed"].get<bool>());
  const auto& pts = j["curve"]["gamma"][0]["points"];
  ASSERT_GT(pts.size(), 3u * 50);
  for (std::size_t k = 0; k < pts.size(); k += 3) {
    const curve::CurveSample s = sc.curve.evaluate(Vec3(pts[k], pts[k + 1], pts[k + 2]));
    EXPECT_LT(std::abs(s.alpha1), 1e-9);
    EXPECT_LT(std::abs(s.alpha2), 1e-9);
  }
  // and the alpha2 = 0 grid holds z = d (x^2 + y^2) - e at its first node.
  const auto& sf = j["curve"]["surface"];
  const double x0 = sf["x_min"], y0 = sf["y_min"];
  EXPECT_NEAR(sf["z"][0].get<double>(), -0.5 * (x0 * x0 + y0 * y0) - 1.0, 1e-12);
  EXPECT_EQ(sf["z"].size(), sf["nx"].get<std::size_t>() * sf["ny"].get<std::size_t>());
  // No surveillance in that summary: Gamma is not coloured.
  EXPECT_TRUE(j["curve"]["idle"].is_null());
  // With summary.json's surveillance bins (4 bins, the second open), the
  // bin centres lie on Gamma a quarter of L apart, with their idle times.
  const std::string w = R"({"surveillance": {"from": 3, "max_idle": 3, "mean_idle": 2, "ideal_idle": 1.5,
      "bin_max_idle": [1, null, 3, 2], "bin_mean_idle": [1, null, 2, 2]}})";
  const auto jw = nlohmann::json::parse(scene_json(sc, f, w));
  const auto& idle = jw["curve"]["idle"];
  ASSERT_EQ(idle["points"].size(), 12u);
  EXPECT_TRUE(idle["max_idle"][1].is_null());
  EXPECT_EQ(idle["max_idle"][2].get<double>(), 3.0);
  EXPECT_EQ(idle["top"].get<double>(), 3.0);
  EXPECT_EQ(idle["ideal_idle"].get<double>(), 1.5);
  for (std::size_t k = 0; k < 12; k += 3) {
    const curve::CurveSample s = sc.curve.evaluate(Vec3(idle["points"][k], idle["points"][k + 1], idle["points"][k + 2]));
    EXPECT_LT(std::abs(s.alpha1), 1e-4);
    EXPECT_LT(std::abs(s.alpha2), 1e-4);
  }
  // A malformed surveillance object names the field.
  EXPECT_THROW(scene_json(sc, f, R"({"surveillance": {"bin_max_idle": "x"}})"), InputError);
  // A trajectory robot the scenario does not have is an input error.
  f.ids[0] = 999;
  EXPECT_THROW(scene_json(sc, f, ""), InputError);
}

}  // namespace
}  // namespace perimeter::view
