// The time-step advice (rods/time_step_advice.hpp): silent at the defaults and at the dt the
// calibration used for stiffer contacts, a warning naming the dt to take where the contact law
// outruns the step.
#include "rods/time_step_advice.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rods {
namespace {

TEST(TimeStepAdvice, TheDefaultsResolveEveryContactWithFortySteps) {
  const Params p;
  EXPECT_NEAR(steps_per_contact(p), 40.0, 1e-9);
  EXPECT_EQ(time_step_advice(p), "");
}

TEST(TimeStepAdvice, ScalesAsTheHertzContactTime) {
  Params p;
  p.k_n = 2e7;  // ten times stiffer: t_c × 10^(−2/5)
  EXPECT_NEAR(steps_per_contact(p), 40.0 * std::pow(10.0, -0.4), 1e-9);
  p.dt = 8e-5;  // the dt CALIBRATION's twelfth round took for it
  EXPECT_NEAR(steps_per_contact(p), 40.0 * std::pow(10.0, -0.4) * 2e-4 / 8e-5, 1e-9);
  EXPECT_EQ(time_step_advice(p), "");
  Params grown;
  grown.a = 4.0;  // contact law × a², speeds × a: t_c ∝ 1/a
  EXPECT_NEAR(steps_per_contact(grown), 10.0, 1e-9);
  grown.contact_scales_with_growth = false;  // material contacts: only the speeds, a^(−1/5)
  EXPECT_NEAR(steps_per_contact(grown), 40.0 * std::pow(4.0, -0.2), 1e-9);
  Params core;
  core.contact_core_overlap = 0.2;
  core.contact_core_stiffness = 2e8;  // the stiffest law in force sets the step
  EXPECT_NEAR(steps_per_contact(core), 40.0 * std::pow(100.0, -0.4), 1e-9);
}

TEST(TimeStepAdvice, WarnsWithTheDtToTake) {
  Params p;
  p.a = 4.0;
  const std::string advice = time_step_advice(p);
  EXPECT_NE(advice.find("dt = 0.0002"), std::string::npos) << advice;
  EXPECT_NE(advice.find("about 10 steps"), std::string::npos) << advice;
  EXPECT_NE(advice.find("a = 4"), std::string::npos) << advice;
  EXPECT_NE(advice.find("take dt <= 5e-05"), std::string::npos) << advice;
  p.dt = 5e-5;  // what it advises
  EXPECT_EQ(time_step_advice(p), "");
  p.dt = 2e-4;
  p.overdamped = true;  // another criterion (MODEL.md §6): no estimate
  EXPECT_EQ(time_step_advice(p), "");
}

}  // namespace
}  // namespace rods
