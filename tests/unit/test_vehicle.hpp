#pragma once
// The CyCab's default vehicle model (navigation/kinematics/vehicle_params.hpp cycabDefaults), shared by
// the unit tests that need a car. Fails the calling test when the defaults do not validate.
#include <gtest/gtest.h>

#include <memory>

#include "navigation/kinematics/vehicle_model.hpp"
#include "navigation/kinematics/vehicle_params.hpp"

namespace bisnav::test {

inline std::shared_ptr<const VehicleModel> cycab() {
  auto m = VehicleModel::create(cycabDefaults());
  EXPECT_TRUE(m.ok()) << m.error().message;
  return m.ok() ? m.value() : nullptr;
}

}  // namespace bisnav::test
