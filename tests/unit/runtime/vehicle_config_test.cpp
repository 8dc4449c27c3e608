#include "server/runtime/vehicle_config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {
namespace {

std::string writeTemp(const std::string& text) {
  static int counter = 0;
  const std::string path = testing::TempDir() + "vehicle_" + std::to_string(counter++) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

const char* kGood = R"(vehicle:
  name: test
  wheelbase: 1.5
  coupling: {type: linear, k: -0.5}
  limits:
    phi_max: 0.4
  body: {rear_overhang: 0.3, front_overhang: 0.4, width: 1.1}
)";

TEST(VehicleConfig, ShippedFilesLoad) {
  auto cycab = loadVehicleFile("config/vehicle/cycab.yaml");
  ASSERT_TRUE(cycab.ok()) << cycab.error().toString();
  EXPECT_DOUBLE_EQ(cycab->wheelbase, 1.2);
  EXPECT_DOUBLE_EQ(cycab->coupling.k, -1.0);
  auto tpcap = loadVehicleFile("config/vehicle/tpcap_car.yaml");
  ASSERT_TRUE(tpcap.ok()) << tpcap.error().toString();
  EXPECT_DOUBLE_EQ(tpcap->wheelbase, 2.8);
  EXPECT_DOUBLE_EQ(tpcap->coupling.k, 0.0);
  EXPECT_DOUBLE_EQ(tpcap->limits.phi_max, 0.75);
  // Overhangs 0.929 / 0.96 m, width 1.942 m.
  EXPECT_NEAR(tpcap->footprint[0].x(), -0.929, 1e-12);
  EXPECT_NEAR(tpcap->footprint[1].x(), 2.8 + 0.96, 1e-12);
  EXPECT_NEAR(tpcap->footprint[2].y(), 0.971, 1e-12);
}

TEST(VehicleConfig, ParsesValidFile) {
  auto p = loadVehicleFile(writeTemp(kGood));
  ASSERT_TRUE(p.ok()) << p.error().toString();
  EXPECT_EQ(p->name, "test");
  EXPECT_DOUBLE_EQ(p->coupling.k, -0.5);
  EXPECT_DOUBLE_EQ(p->limits.phi_max, 0.4);
  EXPECT_EQ(p->footprint.size(), 4u);
}

void expectError(const std::string& text, const std::vector<std::string>& fragments) {
  const std::string path = writeTemp(text);
  auto p = loadVehicleFile(path);
  ASSERT_FALSE(p.ok()) << "accepted:\n" << text;
  const std::string msg = p.error().message;
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  for (const auto& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
}

TEST(VehicleConfig, OutOfRangeNamesFileLineKeyAndRange) {
  std::string bad = kGood;
  bad.replace(bad.find("k: -0.5"), 7, "k: 1.5");
  expectError(bad, {":4:", "vehicle.coupling.k", "[-1, 1)"});
}

TEST(VehicleConfig, Errors) {
  std::string s = kGood;
  expectError(std::string(kGood).replace(s.find("wheelbase: 1.5"), 14, "wheelbase: abc"), {"vehicle.wheelbase", "not a number"});
  expectError(std::string(kGood).replace(s.find("phi_max: 0.4"), 12, "phi_max: 0"), {"vehicle.limits.phi_max", "out of range"});
  expectError(std::string(kGood) + "  colour: red\n", {"vehicle.colour", "unknown key"});
  expectError("vehicle:\n  name: x\n", {"vehicle.wheelbase", "missing"});
  expectError("vehicle: [1, 2\n", {"YAML syntax error"});
  expectError(std::string(kGood).replace(s.find("type: linear, k: -0.5"), 21, "type: table, table: [[0, 0], [0.2, 0.3], [0.5, 0.6]]"),
              {"coupling"});
  auto missing = loadVehicleFile("/nonexistent/vehicle.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace bisnav
