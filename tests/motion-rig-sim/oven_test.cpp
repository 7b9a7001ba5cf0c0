// The oven's temperature profile: steps, ramps at 0.02 °C/s, holds, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "hil/rig/oven.hpp"
#include "invalid_argument_message.hpp"

namespace {

using namespace hil::rig;

TEST(Oven, RampsAtThePapersRateAndHolds) {
  OvenOptions o;
  o.initial_c = 20.0;
  o.stages = {{OvenStage::Kind::ramp, 30.0, 0.02, 100.0},   // 500 s up, 100 s held
              {OvenStage::Kind::step, 25.0, 0.02, 50.0},    // a step down, held 50 s
              {OvenStage::Kind::ramp, 21.0, 0.02, 0.0}};    // 200 s down
  const OvenProfile oven(o);
  EXPECT_DOUBLE_EQ(oven.duration_s(), 500 + 100 + 50 + 200);
  EXPECT_DOUBLE_EQ(oven.at(-1).temperature_c, 20.0);
  EXPECT_DOUBLE_EQ(oven.at(0).temperature_c, 20.0);
  EXPECT_DOUBLE_EQ(oven.at(0).rate_c_per_s, 0.02);
  EXPECT_NEAR(oven.at(250).temperature_c, 25.0, 1e-12);
  EXPECT_NEAR(oven.at(499.999).temperature_c, 30.0, 1e-4);
  EXPECT_DOUBLE_EQ(oven.at(550).temperature_c, 30.0);
  EXPECT_DOUBLE_EQ(oven.at(550).rate_c_per_s, 0.0);
  EXPECT_DOUBLE_EQ(oven.at(600).temperature_c, 25.0);  // the step applies at its start
  EXPECT_DOUBLE_EQ(oven.at(700).temperature_c, 24.0);
  EXPECT_DOUBLE_EQ(oven.at(700).rate_c_per_s, -0.02);
  EXPECT_DOUBLE_EQ(oven.at(1e6).temperature_c, 21.0);
  // The profile's rate is its derivative.
  for (double t = 1.0; t < oven.duration_s(); t += 13.7) {
    const double fd = (oven.at(t + 1e-3).temperature_c - oven.at(t - 1e-3).temperature_c) / 2e-3;
    if (std::abs(t - 600) > 1e-2) EXPECT_NEAR(fd, oven.at(t).rate_c_per_s, 1e-9) << t;
  }
}

TEST(Oven, StaircaseDefaultsToThePapersRate) {
  const OvenProfile oven(oven_staircase(15.0, 35.0, 5.0, 600.0));
  ASSERT_EQ(oven.options().stages.size(), 5u);
  for (const OvenStage& s : oven.options().stages) EXPECT_DOUBLE_EQ(s.rate_c_per_s, 0.02);
  // 600 s at 15, then four 250-s ramps of 5 °C each followed by 600 s holds.
  EXPECT_DOUBLE_EQ(oven.duration_s(), 600 + 4 * (250 + 600));
  EXPECT_DOUBLE_EQ(oven.at(600 + 125).temperature_c, 17.5);
  EXPECT_DOUBLE_EQ(oven.at(oven.duration_s()).temperature_c, 35.0);
}

TEST(Oven, BadParametersAreRejectedNamingTheField) {
  const auto message = hil::rig::test::invalid_argument_message;
  OvenOptions o;
  o.stages = {{OvenStage::Kind::ramp, 30.0, 0.02, 0.0}, {OvenStage::Kind::ramp, 35.0, -0.02, 0.0}};
  EXPECT_NE(message([&] { OvenProfile p(o); }).find("oven.stages[1].rate_c_per_s"), std::string::npos);
  o.stages = {{OvenStage::Kind::step, 300.0, 0.02, 0.0}};
  EXPECT_NE(message([&] { OvenProfile p(o); }).find("oven.stages[0].target_c"), std::string::npos);
  o.stages = {{OvenStage::Kind::step, 30.0, 0.02, -1.0}};
  EXPECT_NE(message([&] { OvenProfile p(o); }).find("oven.stages[0].hold_s"), std::string::npos);
  o = {};
  o.initial_c = -50;
  EXPECT_NE(message([&] { OvenProfile p(o); }).find("oven.initial_c"), std::string::npos);
}

}  // namespace
