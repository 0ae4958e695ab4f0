// Tests of dashboard/trace_json.h: the trace CSV of `chainlab replay --trace` as JSON, and
// the errors for traces it cannot read.
#include "dashboard/trace_json.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;

const std::string kHeader =
    "step,time,touch_left,touch_right,distance_left,distance_right,claw_rotation,distance_back,desired_hip,"
    "main_body_x,main_body_y,main_body_z,main_body_qw,main_body_qx,main_body_qy,main_body_qz,"
    "target_x,target_y,target_z,target_qw,target_qx,target_qy,target_qz\n";

std::string Row(int step) {
  const std::string s = std::to_string(step);
  return s + "," + std::to_string(step * 0.005) + ",0,1,0.123456789,0.5,0.008,0.7,0.1," + s +
         ".00004,0,1.5,1,0,0,0,2.5,0,0.7,1,0,0,0\n";
}

TEST(TraceCsvToJson, KeepsEveryStepSensorsAndBodyPosesRounded) {
  auto json = TraceCsvToJson(kHeader + Row(0) + Row(1) + Row(2), "t.csv");
  ASSERT_TRUE(json.ok()) << json.status().message();
  const nlohmann::json& j = json.value();
  EXPECT_EQ(j["rows"], 3);
  EXPECT_EQ(j["stride"], 1);
  EXPECT_EQ(j["step"], nlohmann::json({0, 1, 2}));
  EXPECT_EQ(j["sensors"]["distance_left"][0], 0.1235);  // 4 decimals
  EXPECT_EQ(j["sensors"]["touch_right"][2], 1.0);
  ASSERT_EQ(j["bodies"]["main_body"].size(), 21u);  // 7 numbers per row
  EXPECT_EQ(j["bodies"]["main_body"][7], 1.0);      // x of row 1: 1.00004 rounded
  EXPECT_EQ(j["bodies"]["target"][0], 2.5);
  EXPECT_FALSE(j["bodies"].contains("desired_hip"));
}

TEST(TraceCsvToJson, FootContactsAreKeptPerFootAndAnOlderTraceHasNone) {
  std::string header = kHeader;
  header.insert(header.size() - 1, ",contact_lower_leg_front_left,contact_lower_leg_back_left");
  std::string rows;
  for (int step = 0; step < 3; ++step) {
    std::string row = Row(step);
    row.insert(row.size() - 1, step == 1 ? ",0,1" : ",1,1");
    rows += row;
  }
  auto json = TraceCsvToJson(header + rows, "t.csv");
  ASSERT_TRUE(json.ok()) << json.status().message();
  EXPECT_EQ(json.value()["feet"], nlohmann::json({"lower_leg_front_left", "lower_leg_back_left"}));  // model order
  EXPECT_EQ(json.value()["contacts"]["lower_leg_front_left"], nlohmann::json({1, 0, 1}));
  EXPECT_EQ(json.value()["contacts"]["lower_leg_back_left"], nlohmann::json({1, 1, 1}));
  EXPECT_FALSE(json.value()["bodies"].contains("contact_lower_leg_front_left"));
  auto older = TraceCsvToJson(kHeader + Row(0), "old.csv");
  ASSERT_TRUE(older.ok());
  EXPECT_TRUE(older.value()["contacts"].empty());
  EXPECT_TRUE(older.value()["feet"].empty());
}

TEST(TraceCsvToJson, ALongTraceIsThinnedButKeepsItsLastRow) {
  std::string csv = kHeader;
  for (int i = 0; i < 25; ++i) csv += Row(i);
  auto json = TraceCsvToJson(csv, "t.csv", 10);
  ASSERT_TRUE(json.ok()) << json.status().message();
  EXPECT_EQ(json.value()["stride"], 3);
  EXPECT_EQ(json.value()["step"], nlohmann::json({0, 3, 6, 9, 12, 15, 18, 21, 24}));
}

TEST(TraceCsvToJson, ErrorsNameTheTraceAndTheProblem) {
  EXPECT_TRUE(Contains(TraceCsvToJson("", "a.csv").status().message(), "a.csv: empty trace"));
  EXPECT_TRUE(Contains(TraceCsvToJson("time,x\n", "a.csv").status().message(), "no 'step' column"));
  std::string no_quaternion = kHeader;
  no_quaternion.replace(no_quaternion.find(",target_qz"), 10, "");
  EXPECT_TRUE(Contains(TraceCsvToJson(no_quaternion, "a.csv").status().message(), "'target_qz'"));
  EXPECT_TRUE(Contains(TraceCsvToJson(kHeader + "0,0,1\n", "a.csv").status().message(), "row 1 has 3 fields"));
  std::string bad = Row(0);
  bad.replace(bad.find("0.7,0.1"), 3, "abc");
  auto parsed = TraceCsvToJson(kHeader + bad, "a.csv");
  ASSERT_FALSE(parsed.ok());
  EXPECT_TRUE(Contains(parsed.status().message(), "'distance_back': 'abc' is not a finite number"));
}

}  // namespace
}  // namespace chainlab
