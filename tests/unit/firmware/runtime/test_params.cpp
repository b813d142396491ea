// Parameters: the table is consistent with the struct, validation refuses each kind of bad value
// naming the field, the JSON loader reports field and reason, and config/firmware/*.json load.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "firmware/runtime/config/config_loader.hpp"
#include "firmware/runtime/params.hpp"
#include "firmware/runtime/params_configs.hpp"

namespace gk::fw {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kConfigDir = std::string(GK_SOURCE_DIR) + "/config/firmware/";

TEST(Params, TableIsConsistentAndDefaultsValid) {
  std::set<std::string> names;
  std::set<std::size_t> offsets;
  for (const ParamDesc& d : param_table()) {
    EXPECT_TRUE(names.insert(d.name).second) << "duplicate " << d.name;
    EXPECT_TRUE(offsets.insert(d.offset).second) << "shared offset " << d.name;
    EXPECT_LE(d.min, d.max) << d.name;
    EXPECT_GE(d.count, 1) << d.name;
    EXPECT_GT(std::strlen(d.help), 0u) << d.name;
    EXPECT_EQ(find_param(d.name), &d);
  }
  EXPECT_EQ(find_param("arm.no_such"), nullptr);
  const ParamError e = validate(Params{});
  EXPECT_TRUE(e.ok()) << e.field << ": " << e.reason;
}

TEST(Params, SetAndGetByName) {
  Params p;
  const ParamDesc* rate = find_param("arm.sync_rate_hz");
  ASSERT_NE(rate, nullptr);
  EXPECT_EQ(rate->type, ParamType::kFloat);
  EXPECT_STREQ(rate->unit, "Hz");
  ASSERT_EQ(set_param(p, *rate, 0, 200.0, nullptr), Status::kOk);
  EXPECT_DOUBLE_EQ(p.arm.sync_rate_hz, 200.0);
  const ParamDesc* qmax = find_param("arm.joint_max_rad");
  ASSERT_NE(qmax, nullptr);
  EXPECT_EQ(qmax->count, 6);
  ASSERT_EQ(set_param(p, *qmax, 5, 1.5, nullptr), Status::kOk);
  EXPECT_DOUBLE_EQ(p.arm.joint_max_rad[5], 1.5);
  EXPECT_DOUBLE_EQ(get_param(p, *qmax, 5), 1.5);
  const ParamDesc* node = find_param("arm.first_node");
  ASSERT_EQ(set_param(p, *node, 0, 4.0, nullptr), Status::kOk);
  EXPECT_EQ(p.arm.first_node, 4);
  const ParamDesc* en = find_param("hand.enabled");
  ASSERT_EQ(set_param(p, *en, 0, 1.0, nullptr), Status::kOk);
  EXPECT_TRUE(p.hand.enabled);

  ParamError err;
  EXPECT_EQ(set_param(p, *node, 0, 4.5, &err), Status::kInvalid);
  EXPECT_STREQ(err.field, "arm.first_node");
  EXPECT_STREQ(err.reason, "not an integer");
  EXPECT_EQ(set_param(p, *en, 0, 2.0, &err), Status::kInvalid);
  EXPECT_STREQ(err.reason, "not a boolean");
  EXPECT_EQ(set_param(p, *rate, 0, NAN, &err), Status::kInvalid);
  EXPECT_EQ(set_param(p, *qmax, 6, 1.0, &err), Status::kInvalid);
  EXPECT_EQ(p.arm.first_node, 4);  // unchanged by the failures
}

TEST(Params, ValidateNamesFieldAndReason) {
  Params p;
  p.arm.sync_rate_hz = 5000;
  ParamError e = validate(p);
  EXPECT_STREQ(e.field, "arm.sync_rate_hz");
  EXPECT_STREQ(e.reason, "above maximum");
  EXPECT_DOUBLE_EQ(e.value, 5000);

  p = Params{};
  p.arm.sync_rate_hz = 300;  // 1000 / 300 -> divider 3 = 333 Hz, 11% off
  e = validate(p);
  EXPECT_STREQ(e.field, "arm.sync_rate_hz");
  EXPECT_STREQ(e.reason, "not within 2% of base_rate_hz / an integer");

  p = Params{};
  p.arm.joint_min_rad[2] = 1.0;
  p.arm.joint_max_rad[2] = 0.5;
  e = validate(p);
  EXPECT_STREQ(e.field, "arm.joint_min_rad");
  EXPECT_EQ(e.index, 2);

  p = Params{};
  p.ft.base_id = 0x50;  // 0x500..0x50F: SMP command ids
  e = validate(p);
  EXPECT_STREQ(e.field, "ft.base_id");

  p = Params{};
  p.host.tx_id = p.host.rx_id;
  EXPECT_STREQ(validate(p).field, "host.tx_id");

  p = Params{};
  p.arm.heartbeat_timeout_ms = p.arm.heartbeat_producer_ms;
  EXPECT_STREQ(validate(p).field, "arm.heartbeat_timeout_ms");

  p = Params{};
  p.safety.arm_timeout_ms = 100;  // = the heartbeat period: would trip in normal operation
  EXPECT_STREQ(validate(p).field, "safety.arm_timeout_ms");

  p = Params{};
  p.servo.refine_standoff_m = 0.25;
  e = validate(p);
  EXPECT_STREQ(e.field, "servo.refine_standoff_m");
  EXPECT_STREQ(e.reason, "above maximum");
  p.servo.refine_standoff_m = -0.01;
  EXPECT_STREQ(validate(p).field, "servo.refine_standoff_m");
  p.servo.refine_standoff_m = 0.0;  // refine straight at the grasp pose
  EXPECT_TRUE(validate(p).ok());

  p = Params{};
  p.gripper.max_current_a = -1;
  e = validate(p);
  EXPECT_STREQ(e.field, "gripper.max_current_a");
  EXPECT_STREQ(e.reason, "below minimum");
}

TEST(Params, RateDivider) {
  EXPECT_EQ(rate_divider(1000, 250).value(), 4u);
  EXPECT_EQ(rate_divider(1000, 333).value(), 3u);
  EXPECT_EQ(rate_divider(1000, 30).value(), 33u);
  EXPECT_EQ(rate_divider(1000, 1000).value(), 1u);
  EXPECT_EQ(rate_divider(1000, 2000).status(), Status::kOutOfRange);
  EXPECT_EQ(rate_divider(1000, 0).status(), Status::kInvalid);
}

TEST(ConfigLoader, LoadsNestedObjectsAndArrays) {
  Params p;
  const LoadResult r = load_params_json(R"({
    "_comment": "ignored",
    "arm": {"sync_rate_hz": 200, "joint_max_rad": [1, 2, 3, 1, 2, 3]},
    "hand": {"enabled": true},
    "gripper": {"enabled": false}
  })",
                                        p);
  ASSERT_TRUE(r.ok) << r.message.data();
  EXPECT_DOUBLE_EQ(p.arm.sync_rate_hz, 200);
  EXPECT_DOUBLE_EQ(p.arm.joint_max_rad[2], 3);
  EXPECT_TRUE(p.hand.enabled);
  EXPECT_FALSE(p.gripper.enabled);
  EXPECT_EQ(p.arm.first_node, 3);  // untouched fields keep their defaults
}

// Each refusal names the field and the reason, and leaves the parameters untouched.
void expect_refused(const char* json, const char* field, const char* reason_part) {
  Params p;
  p.arm.first_node = 5;
  const LoadResult r = load_params_json(json, p);
  EXPECT_FALSE(r.ok) << json;
  EXPECT_STREQ(r.field.data(), field) << r.message.data();
  EXPECT_NE(std::strstr(r.message.data(), reason_part), nullptr) << r.message.data();
  if (field[0] != '\0') {
    EXPECT_EQ(std::strncmp(r.message.data(), field, std::strlen(field)), 0) << r.message.data();
  }
  EXPECT_EQ(p.arm.first_node, 5);
}

TEST(ConfigLoader, RefusesBadFilesWithFieldAndReason) {
  expect_refused(R"({"arm": {"first_node": 3, "sync_rate_hz": 5000}})", "arm.sync_rate_hz",
                 "above maximum (allowed 10..1000 Hz)");
  expect_refused(R"({"arm": {"syncrate": 250}})", "arm.syncrate", "unknown parameter");
  expect_refused(R"({"arm": {"sync_rate_hz": "fast"}})", "arm.sync_rate_hz", "expected a number, got string");
  expect_refused(R"({"arm": {"enabled": 1}})", "arm.enabled", "expected a boolean");
  expect_refused(R"({"arm": {"first_node": 3.5}})", "arm.first_node", "not an integer");
  expect_refused(R"({"arm": {"joint_min_rad": [0, 0]}})", "arm.joint_min_rad",
                 "expected an array of 6 numbers, got 2");
  expect_refused(R"({"arm": {"joint_min_rad": 0}})", "arm.joint_min_rad", "expected an array");
  expect_refused(R"({"arm": {"joint_min_rad": [0, 0, 5, 0, 0, 0]}})", "arm.joint_min_rad",
                 "[2] 5: not below");
  expect_refused(R"({"arm": {"sync_rate_hz": 250,}})", "", "invalid JSON");
  expect_refused(R"([1, 2])", "", "expected an object");
}

// host.key: 32 hex digits in one string; anything else is refused with one line that does not echo it.
TEST(ConfigLoader, HostKeyIsThirtyTwoHexDigits) {
  Params p;
  const LoadResult r =
      load_params_json(R"({"host": {"key": "00112233445566778899AABBCCDDEEff", "boot_nonce": 7}})", p);
  ASSERT_TRUE(r.ok) << r.message.data();
  EXPECT_EQ(p.host.key[0], 0x00);
  EXPECT_EQ(p.host.key[9], 0x99);
  EXPECT_EQ(p.host.key[15], 0xFF);
  EXPECT_EQ(p.host.boot_nonce, 7);
  expect_refused(R"({"host": {"key": "0011223344556677"}})", "host.key",
                 "expected exactly 32 hex digits, got 16 characters");
  expect_refused(R"({"host": {"key": "00112233445566778899aabbccddeefg"}})", "host.key",
                 "character 32 is not a hex digit");
  expect_refused(R"({"host": {"key": 12345}})", "host.key", "expected a string of 32 hex digits, got number");
  expect_refused(R"({"host": {"key": [0, 1]}})", "host.key", "expected a string");
  expect_refused(R"({"host": {"boot_nonce": -1}})", "host.boot_nonce", "below minimum");
  const LoadResult bad = load_params_json(R"({"host": {"key": "secretsecretsecretsecretsecretXX"}})", p);
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ(std::strstr(bad.message.data(), "secret"), nullptr) << bad.message.data();
}

TEST(ConfigLoader, FileNotFound) {
  Params p;
  const LoadResult r = load_params_file("/nonexistent/params.json", p);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(std::strstr(r.message.data(), "cannot open"), nullptr);
}

TEST(ConfigLoader, ShippedParameterFilesLoad) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kConfigDir)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    Params p;
    const LoadResult r = load_params_file(entry.path().c_str(), p);
    EXPECT_TRUE(r.ok) << entry.path() << ": " << r.message.data();
  }
  EXPECT_GE(files, 2);
}

// default.json lists every parameter at its default, so it documents the defaults exactly.
TEST(ConfigLoader, DefaultJsonListsEveryParameterAtItsDefault) {
  const nlohmann::json doc = nlohmann::json::parse(read_file(kConfigDir + "default.json"));
  const Params defaults;
  for (const ParamDesc& d : param_table()) {
    std::string path = d.name;
    const nlohmann::json* node = &doc;
    std::size_t start = 0;
    while (true) {
      const std::size_t dot = path.find('.', start);
      const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      ASSERT_TRUE(node->contains(key)) << d.name << " missing from default.json";
      node = &(*node)[key];
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    if (d.type == ParamType::kHex) {  // one string of 2 x count hex digits
      const std::string text = node->get<std::string>();
      ASSERT_EQ(text.size(), 2u * d.count) << d.name;
      for (std::size_t i = 0; i < d.count; ++i) {
        EXPECT_DOUBLE_EQ(static_cast<double>(std::stoi(text.substr(2 * i, 2), nullptr, 16)),
                         get_param(defaults, d, i))
            << d.name << "[" << i << "]";
      }
      continue;
    }
    for (std::size_t i = 0; i < d.count; ++i) {
      const nlohmann::json& v = d.count > 1 ? (*node)[i] : *node;
      const double file_value = v.is_boolean() ? (v.get<bool>() ? 1.0 : 0.0) : v.get<double>();
      EXPECT_DOUBLE_EQ(file_value, get_param(defaults, d, i)) << d.name << "[" << i << "]";
    }
  }
}

// docs/firmware.md has a row for every parameter.
TEST(Params, EveryParameterIsDocumented) {
  const std::string doc = read_file(std::string(GK_SOURCE_DIR) + "/docs/firmware.md");
  ASSERT_FALSE(doc.empty());
  for (const ParamDesc& d : param_table()) {
    EXPECT_NE(doc.find(std::string("| `") + d.name + "` |"), std::string::npos)
        << d.name << " missing from docs/firmware.md";
  }
}

// The builders fill each mapped field from its parameter, and the config structs' own defaults are the
// parameters' defaults: a driver or module configured without Params behaves like the default firmware.
TEST(ConfigBuilders, ConfigDefaultsAreTheParameterDefaults) {
  const Params defaults;
  int fields = 0;
#define GK_EXPECT_DEFAULT(function, field, param)                                                    \
  {                                                                                                  \
    using Config = decltype(function(defaults));                                                     \
    EXPECT_TRUE(function(defaults).field == Config{}.field) << #function "()." #field " vs " #param; \
    ++fields;                                                                                        \
  }
  GK_PARAM_CONFIG_DEFAULTS(GK_EXPECT_DEFAULT)
#undef GK_EXPECT_DEFAULT
  EXPECT_GT(fields, 80);
}

TEST(ConfigBuilders, FieldsFollowTheirParameters) {
  Params p;
  p.arm.max_target_step_rad = 0.02;
  p.arm.boot_timeout_ms = 1234;
  p.gripper.force_constant_n_per_a = 42.0;
  p.servo.converge_ticks = 7;
  p.arm.joint_min_rad[3] = -1.0;
  p.host.boot_nonce = 99;
  EXPECT_DOUBLE_EQ(arm_driver_config(p).max_target_step_rad, 0.02);
  EXPECT_EQ(arm_driver_config(p).boot_timeout_ns, ms(1234));
  EXPECT_DOUBLE_EQ(gripper_driver_config(p).force_constant_n_per_a, 42.0);
  EXPECT_DOUBLE_EQ(force_stop_config(p).newton_per_amp, 42.0);
  EXPECT_EQ(servo_config(p).servo.converge_ticks, 7);
  EXPECT_DOUBLE_EQ(safety_supervisor_config(p).q_min[3], -1.0);
  EXPECT_DOUBLE_EQ(trajectory_config(p).ik.q_min[3], -1.0);
  EXPECT_EQ(host_link_config(p).session, 99u);
}

// Parameter names follow the unit-suffix convention; the older spellings are unknown parameters.
TEST(ConfigLoader, RefusesRetiredUnitSpellings) {
  // Each old name: the file, then the field the refusal names.
  const char* kOld[][2] = {
      {R"({"safety": {"ft_torque_limit_nm": 10}})",     // gk-allow(units): refused
       "safety.ft_torque_limit_nm"},                    // gk-allow(units): refused
      {R"({"collision": {"torque_threshold_nm": 1}})",  // gk-allow(units): refused
       "collision.torque_threshold_nm"},                // gk-allow(units): refused
      {R"({"explore": {"joint_kp_nm_per_rad": 0.5}})",  // gk-allow(units): refused
       "explore.joint_kp_nm_per_rad"},                  // gk-allow(units): refused
  };
  for (const auto& old : kOld) expect_refused(old[0], old[1], "unknown parameter");
  Params p;
  ASSERT_TRUE(load_params_json(R"({"safety": {"ft_torque_limit_n_m": 11}})", p).ok);
  EXPECT_DOUBLE_EQ(p.safety.ft_torque_limit_n_m, 11.0);
}

}  // namespace
}  // namespace gk::fw
