#include <gtest/gtest.h>

#include "oscnav_sim/scenario.hpp"

TEST(Scenario, BaselineLoads) {
  const auto s = oscnav::sim::load_scenario(OSCNAV_SOURCE_DIR "/scenarios/baseline.toml");
  EXPECT_EQ(s.name, "baseline");
  EXPECT_EQ(s.trajectory.segments.size(), 12u);
}
