// Recording takes (take.h) and the replay path (session.h): RDP key reduction against a
// brute-force check, takes written into scene channels and undone bit for bit, and a
// recorded ShuttleXpress session replayed through its shipped profile into a scene.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mimic/anim/curve.h"
#include "mimic/hid/session.h"
#include "mimic/hid/take.h"

namespace mimic::hid {
namespace {

double maxError(const std::vector<glm::dvec2>& pts, const std::vector<size_t>& kept) {
  double worst = 0.0;
  for (size_t k = 0; k + 1 < kept.size(); ++k) {
    const glm::dvec2 a = pts[kept[k]], b = pts[kept[k + 1]];
    for (size_t i = kept[k]; i <= kept[k + 1]; ++i) {
      const double t = (pts[i].x - a.x) / (b.x - a.x);
      worst = std::max(worst, std::abs(pts[i].y - (a.y + t * (b.y - a.y))));
    }
  }
  return worst;
}

TEST(HidTake, ReductionStaysWithinToleranceAndDropsCollinearPoints) {
  std::vector<glm::dvec2> line;
  for (int i = 0; i < 100; ++i) line.push_back({i / 24.0, 0.01 * i});
  EXPECT_EQ(reducePolyline(line, 1e-9), (std::vector<size_t>{0, 99}));
  // A noisy turn: the kept points bound every sample within the tolerance, and are far fewer.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<glm::dvec2> turn;
  for (int i = 0; i < 500; ++i)
    turn.push_back({i / 60.0, 0.5 + 0.4 * std::sin(i / 60.0) + noise(rng)});
  for (double tol : {0.001, 0.01, 0.05}) {
    const std::vector<size_t> kept = reducePolyline(turn, tol);
    EXPECT_LE(maxError(turn, kept), tol + 1e-12);
    EXPECT_EQ(kept.front(), 0u);
    EXPECT_EQ(kept.back(), 499u);
    EXPECT_LT(kept.size(), 500u);
  }
  EXPECT_LT(reducePolyline(turn, 0.05).size(), 20u);
  EXPECT_EQ(reducePolyline({{0, 1}}, 0.1).size(), 1u);
}

Scene sceneWithAge() {
  Scene s;
  s.fps = 24;
  s.frameStart = 1;
  s.frameEnd = 48;
  Channel age{ChannelTarget{ChannelKind::Age, ""}, {}};
  for (double t : {0.0, 1.0, 2.0}) {
    Key k;
    k.time = t;
    k.value = 30 + 10 * t;
    age.curve.keys.push_back(k);
  }
  recalculateHandles(age.curve);
  s.channels.push_back(age);
  return s;
}

TEST(HidTake, WritesKeysInTheTakeSpanAndRevertsExactly) {
  Scene scene = sceneWithAge();
  const Scene before = scene;
  TakeRecorder rec;
  // Age ramps 50 -> 60 linearly from 0.5 s to 1.5 s (a key per frame), an action is new.
  for (int f = 12; f <= 36; ++f) rec.add("age", f / 24.0, 50 + 10 * (f - 12) / 24.0);
  rec.add("action:jaw_open", 0.5, 0.3);
  rec.add("action:jaw_open", 0.6, 0.4);
  rec.add("playhead", 0.5, 12);           // not a channel: ignored
  rec.add("action:jaw_open", 0.55, 0.9);  // back in time (a loop): dropped
  rec.add("age", 1.5, NAN);               // not finite: dropped
  std::unique_ptr<SceneTake> take = rec.finish({0.005, 1 / 24.0});
  EXPECT_TRUE(rec.empty());
  EXPECT_EQ(take->samplesRecorded().at("age"), 25u);
  EXPECT_EQ(take->keysWritten().at("age"), 2u);
  EXPECT_EQ(take->keysWritten().count("playhead"), 0u);
  ASSERT_TRUE(take->apply(scene).ok());
  const Channel* age = scene.findChannel({ChannelKind::Age, ""});
  ASSERT_NE(age, nullptr);
  // Keys: 0 (kept), punch-in at 11/24 holding the old curve, the take's 2, 2.0 (kept); the
  // key at 1.0 inside the take is replaced.
  ASSERT_EQ(age->curve.keys.size(), 5u);
  EXPECT_DOUBLE_EQ(age->curve.keys[1].time, 11 / 24.0);
  EXPECT_DOUBLE_EQ(age->curve.keys[1].value, evaluateCurve(before.channels[0].curve, 11 / 24.0));
  EXPECT_NEAR(evaluateCurve(age->curve, 1.0), 55.0, 1e-9);  // the take's ramp
  // Before the punch-in the curve is the old one (its Bezier segment was split, not redrawn).
  for (double t = -0.5; t <= 11 / 24.0; t += 0.01)
    EXPECT_NEAR(evaluateCurve(age->curve, t), evaluateCurve(before.channels[0].curve, t), 1e-9)
        << t;
  const Channel* jaw = scene.findChannel({ChannelKind::Action, "jaw_open"});
  ASSERT_NE(jaw, nullptr);
  EXPECT_EQ(jaw->curve.keys.size(), 2u);
  EXPECT_TRUE(validateScene(scene).ok());
  EXPECT_EQ(take->label(), "record take (2 channels, 4 keys)");
  take->revert(scene);
  EXPECT_EQ(scene, before);
}

TEST(HidTake, ReplayShuttleXpressSessionIntoAScene) {
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  ASSERT_TRUE(rec.ok());
  Expected<Profile> profile =
      loadProfile(MIMIC_SOURCE_DIR "/data/devices/contour_shuttlexpress.json");
  ASSERT_TRUE(profile.ok()) << profile.error().message;
  Scene scene = sceneWithAge();
  const Scene before = scene;
  Expected<ReplaySummary> r = replayIntoScene(*rec, *profile, scene);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->events, 11u);
  EXPECT_EQ(r->badReports, 0u);
  EXPECT_EQ(r->firstFrame, 1);
  EXPECT_EQ(r->lastFrame, 1 + 28);  // the last event at 1.2 s is in frame 1 + 28
  // Bank 1 (brows): the jog moved +1 +1 +1 -1 detents, gain 0.02 with acceleration 1.5, one
  // detent per frame: 0.02, 0.04, 0.06, 0.04 on frames 2, 3, 4, 8.
  const Channel* brow = scene.findChannel({ChannelKind::Action, "frontalis_inner_l"});
  ASSERT_NE(brow, nullptr);
  EXPECT_EQ(r->samples.at("action:frontalis_inner_l"), 4u);
  EXPECT_EQ(r->keys.at("action:frontalis_inner_l"), 3u);
  EXPECT_NEAR(evaluateCurve(brow->curve, 4 / 24.0), 0.06, 1e-12);
  EXPECT_NEAR(evaluateCurve(brow->curve, 3 / 24.0), 0.04, 1e-12);
  EXPECT_NEAR(evaluateCurve(brow->curve, 8 / 24.0), 0.04, 1e-12);
  // The ring drives the playhead, not a channel; age is untouched.
  EXPECT_EQ(r->samples.count("playhead"), 0u);
  EXPECT_EQ(*scene.findChannel({ChannelKind::Age, ""}), before.channels[0]);
  // Button 5 (previous bank) fired a bank change, not a command for the host.
  EXPECT_TRUE(r->commands.empty());
  r->take->revert(scene);
  EXPECT_EQ(scene, before);
}

TEST(HidTake, ReplayWithAMismatchedProfileNamesTheBinding) {
  Expected<HidRecording> rec = loadHidRecording(MIMIC_TEST_DATA_DIR "/hid/shuttlexpress.hid");
  ASSERT_TRUE(rec.ok());
  Expected<Profile> p = parseProfile(
      R"({"format": "mimic-hid-profile", "version": 1, "match": {"vendor": 1, "product": 2},
          "bindings": [{"control": "Slider", "target": "age"}]})",
      "p.json");
  ASSERT_TRUE(p.ok());
  Scene scene = sceneWithAge();
  Expected<ReplaySummary> r = replayIntoScene(*rec, *p, scene);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("p.json: /bindings/0/control: the device has no control "
                                   "'Slider'"),
            std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace mimic::hid
