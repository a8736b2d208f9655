// mimic hid decode (and, as they land, the other hid subcommands) run as a user would.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "cli_helpers.h"

namespace {

using mimic::testing_cli::runMimic;
using mimic::testing_cli::runMimicSplit;
const std::string kData = MIMIC_TEST_DATA_DIR "/hid/";

TEST(HidCli, DecodeShuttleXpressText) {
  const auto r = runMimic("hid decode " + kData + "shuttlexpress.hid");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("Input report 0: 5 bytes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bit 8: 1 x 8 bits, Data,Var,Rel, logical 0..255, page 0x0001: Dial"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("bit 24: 13 x 1 bits, Data,Var,Abs, logical 0..1, page 0x0009: Button "
                       "1..Button 13"),
            std::string::npos);
  EXPECT_NE(r.out.find("0.600000  Wheel=3  Dial=0"), std::string::npos);
}

TEST(HidCli, DecodeShuttleProJson) {
  const auto r = runMimicSplit("hid decode --json " + kData + "shuttlepro_v2.hid");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["vendor"], "0x0b33");
  EXPECT_EQ(j["product"], "0x0030");
  const auto& report = j["descriptor"]["reports"][0];
  EXPECT_EQ(report["bytes"], 5);
  EXPECT_EQ(report["fields"][3]["count"], 15);
  EXPECT_EQ(report["fields"][3]["bit_offset"], 24);
  EXPECT_EQ(report["fields"][0]["logical"][0], -7);
  ASSERT_EQ(j["events"].size(), 10u);
  EXPECT_EQ(j["bad_events"], 0);
  // Event 8: button 15 (bit 14) down.
  const auto& values = j["events"][8]["values"];
  EXPECT_EQ(values[2 + 14]["usage"], "Button / Button 15");
  EXPECT_EQ(values[2 + 14]["value"], 1);
  EXPECT_EQ(j["events"][5]["values"][0]["value"], -7);
}

TEST(HidCli, DecodeErrors) {
  auto r = runMimicSplit("hid decode /nonexistent.hid");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("mimic hid decode: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/nonexistent.hid"), std::string::npos) << r.err;

  const std::string bad = testing::TempDir() + "bad_descriptor.hid";
  { std::ofstream(bad) << "N: broken\nR: 3 a1 01 c0\nR: 1 c0\n"; }
  r = runMimicSplit("hid decode " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(bad + ":3: a second R: line"), std::string::npos) << r.err;

  { std::ofstream(bad) << "R: 2 a1 01\n"; }
  r = runMimicSplit("hid decode " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("collection(s) left open"), std::string::npos) << r.err;

  EXPECT_EQ(runMimic("hid").code, 2);
}

TEST(HidCli, ListAndRecordWithoutADevice) {
  auto r = runMimicSplit("hid list --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["devices"].is_array());
  for (const auto& d : j["devices"]) {
    EXPECT_TRUE(d.contains("vendor") && d.contains("usage_page") && d.contains("can_open"));
    if (!d["can_open"].get<bool>()) {
      EXPECT_TRUE(d.contains("why_not"));
    }
  }
  EXPECT_EQ(runMimic("hid list").code, 0);
  r = runMimicSplit("hid record --device shuttle --out " + testing::TempDir() + "x.hid");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--device must be VID:PID"), std::string::npos) << r.err;
  r = runMimicSplit("hid record --device /dev/hidraw9999 --out " + testing::TempDir() + "x.hid");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no HID device /dev/hidraw9999"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(testing::TempDir() + "x.hid"));
}

TEST(HidCli, ReplayWritesATakeIntoTheScene) {
  const std::string dir = testing::TempDir();
  const std::string scene = dir + "hid_replay_in.mimic", out = dir + "hid_replay_out.mimic";
  {
    std::ofstream(scene) << R"({"format": "mimic-scene", "version": 1, "fps": 24,
                               "frames": [1, 48], "channels": []})";
  }
  std::filesystem::remove(out);
  const std::string profile = std::string(MIMIC_SOURCE_DIR) + "/data/devices/";
  auto r =
      runMimicSplit("hid replay " + kData + "shuttlexpress.hid --profile " + profile +
                    "contour_shuttlexpress.json --scene " + scene + " --out " + out + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["events"], 11);
  EXPECT_EQ(j["channels"]["action:frontalis_inner_l"]["samples"], 4);
  EXPECT_EQ(j["channels"]["action:frontalis_inner_l"]["keys"], 3);
  // The written scene is valid and has the four brow channels.
  auto check = runMimicSplit("scene check --json " + out);
  ASSERT_EQ(check.code, 0) << check.err;
  const auto s = nlohmann::json::parse(check.out);
  ASSERT_EQ(s["channels"].size(), 4u);
  EXPECT_NEAR(s["channels"][0]["max"].get<double>(), 0.06, 1e-12);

  // The ShuttlePRO recording through the ShuttleXpress profile: refused, naming both ids.
  r = runMimicSplit("hid replay " + kData + "shuttlepro_v2.hid --profile " + profile +
                    "contour_shuttlexpress.json --scene " + scene + " --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is a profile for 0b33:0020"), std::string::npos) << r.err;
  // A profile error names the file and JSON path.
  const std::string bad = dir + "hid_bad_profile.json";
  {
    std::ofstream(bad) << R"({"format": "mimic-hid-profile", "version": 1,
        "match": {"vendor": "0x0b33", "product": "0x0020"},
        "bindings": [{"control": "Dial", "target": "age", "gain": true}]})";
  }
  r = runMimicSplit("hid replay " + kData + "shuttlexpress.hid --profile " + bad + " --scene " +
                    scene + " --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(bad + ": /bindings/0/gain: must be a number"), std::string::npos) << r.err;
  // A binding to an action the scene's mask lacks is refused and nothing is written.
  {
    std::ofstream(bad) << R"({"format": "mimic-hid-profile", "version": 1,
        "match": {"vendor": "0x0b33", "product": "0x0020"},
        "bindings": [{"control": "Dial", "target": "action:no_such_muscle"}]})";
  }
  std::filesystem::remove(out);
  r = runMimicSplit("hid replay " + kData + "shuttlexpress.hid --profile " + bad + " --scene " +
                    scene + " --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no_such_muscle"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
