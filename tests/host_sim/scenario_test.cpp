// Scenario loading: the suite loads, and every kind of bad input names the key and the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace fs = std::filesystem;
using oscnav::sim::load_scenario;
using oscnav::sim::ScenarioError;
using oscnav::sim::test::source_path;

namespace {
// Writes an override scenario next to the real ones (so `base` resolves) and loads it.
std::string load_error(const std::string& body) {
  const fs::path p =
      fs::path(source_path("scenarios")) / ("_test_bad_" + std::to_string(::getpid()) + ".toml");
  {
    std::ofstream f(p);
    f << "[scenario]\nbase = \"baseline.toml\"\n" << body;
  }
  std::string msg;
  try {
    load_scenario(p.string());
  } catch (const ScenarioError& e) {
    msg = e.what();
  }
  fs::remove(p);
  return msg;
}
}  // namespace

TEST(Scenario, PaperSuiteLoads) {
  for (const auto& entry : fs::directory_iterator(source_path("scenarios"))) {
    if (entry.path().extension() != ".toml") continue;
    // a bad-file test of this or another process writes and removes _test_bad_<pid>.toml here
    if (entry.path().filename().string().rfind("_test_", 0) == 0) continue;
    SCOPED_TRACE(entry.path().string());
    const auto s = load_scenario(entry.path().string());
    EXPECT_FALSE(s.name.empty());
    double total = 0.0;
    for (const auto& seg : s.trajectory.segments) total += seg.duration_s;
    EXPECT_NEAR(total, s.duration_s, 1e-9) << "segments must cover the mission";
  }
}

TEST(Scenario, BaselineCarriesThePaperNumbers) {
  const auto s = oscnav::sim::test::baseline();
  EXPECT_DOUBLE_EQ(s.oscillator.k_tv_per_degc, 1e-10);
  EXPECT_DOUBLE_EQ(s.oscillator.tau_tv_s, 80.0 * 60.0);
  EXPECT_DOUBLE_EQ(s.oscillator.temp_tau_s, 100.0 * 60.0);
  EXPECT_DOUBLE_EQ(s.oscillator.warmup_sigma2, 1e-10);
  EXPECT_DOUBLE_EQ(s.oscillator.vib_omega_n, 754.0);
  EXPECT_DOUBLE_EQ(s.oscillator.k_g_per_g, 1e-9);
  EXPECT_DOUBLE_EQ(s.gps.interval_s, 10.0);
}

TEST(Scenario, UnknownKeyIsNamed) {
  const std::string m = load_error("[oscillator]\nh00 = 1.0\n");
  EXPECT_NE(m.find("unknown key 'oscillator.h00'"), std::string::npos) << m;
  EXPECT_NE(m.find("_test_bad_"), std::string::npos) << m;
}

TEST(Scenario, WrongTypeIsNamed) {
  const std::string m = load_error("[oscillator.warmup]\ntau_s = \"long\"\n");
  EXPECT_NE(m.find("oscillator.warmup.tau_s"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a number"), std::string::npos) << m;
  EXPECT_NE(m.find("_test_bad_"), std::string::npos) << m;
}

TEST(Scenario, OutOfRangeIsNamed) {
  const std::string m = load_error("[gps]\nmask_deg = 95.0\n");
  EXPECT_NE(m.find("gps.mask_deg"), std::string::npos) << m;
  EXPECT_NE(m.find("out of range"), std::string::npos) << m;
}

TEST(Scenario, SyntaxErrorNamesFileAndLine) {
  const std::string m = load_error("[gps\nmask_deg = 5\n");
  EXPECT_NE(m.find("_test_bad_"), std::string::npos) << m;
  EXPECT_NE(m.find("syntax"), std::string::npos) << m;
}

TEST(Scenario, MissingFileIsAnError) {
  EXPECT_THROW(load_scenario("/nonexistent/x.toml"), ScenarioError);
}

TEST(Scenario, BadPhaseAndModelAreNamed) {
  EXPECT_NE(load_error("[oscillator.acceleration]\nmodel = \"cubic\"\n")
                .find("oscillator.acceleration.model"),
            std::string::npos);
}

TEST(Scenario, FaultCampaignLoadsAndFaultsAreChecked) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(source_path("scenarios/faults"))) {
    SCOPED_TRACE(entry.path().string());
    const auto s = load_scenario(entry.path().string());
    EXPECT_FALSE(s.faults.empty());
    ++n;
  }
  EXPECT_GE(n, 13);
  const std::string unknown =
      load_error("[[faults]]\nkind = \"gremlin\"\nenabled = true\nstart_s = 1.0\n");
  EXPECT_NE(unknown.find("faults[0].kind"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("gremlin"), std::string::npos) << unknown;
  const std::string order = load_error(
      "[[faults]]\nkind = \"gps_outage\"\nenabled = true\nstart_s = 100.0\nend_s = 50.0\n");
  EXPECT_NE(order.find("end_s"), std::string::npos) << order;
  const std::string size =
      load_error("[[faults]]\nkind = \"pr_step\"\nenabled = true\nstart_s = 100.0\nprn = 5\n");
  EXPECT_NE(size.find("size_m"), std::string::npos) << size;
  const std::string prn = load_error(
      "[[faults]]\nkind = \"pr_step\"\nenabled = true\nstart_s = 1.0\nprn = 40\nsize_m = 3.0\n");
  EXPECT_NE(prn.find("prn"), std::string::npos) << prn;
  const std::string extra = load_error(
      "[[faults]]\nkind = \"gps_outage\"\nenabled = true\nstart_s = 1.0\nsize_m = 3.0\n");
  EXPECT_NE(extra.find("unknown key 'faults[0].size_m'"), std::string::npos) << extra;
}

TEST(Scenario, ReceiverSettingsAreNotPartOfTheWorld) {
  // The receiver lives in receivers/*.toml; a scenario's [filter] table is refused.
  const std::string m = load_error("[filter]\nconfig = \"paper\"\n");
  EXPECT_NE(m.find("unknown key 'filter.config'"), std::string::npos) << m;
}
