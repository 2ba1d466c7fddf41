// The firmware filter (UD, host build) against the dense Joseph-form Eigen reference (double),
// epoch by epoch, on the baseline truth world. Double: 1e-6 of sigma (the acceptance figure;
// measured ~2e-14). Float: 1e-4 of sigma (~800 float ulp; measured ~7e-6 after 49 epochs of
// propagation and updates); the gate decisions and every status must still be identical.
// The consistent-ranging receivers add range-bias states whose slots follow the selected set:
// the reference resets a slot (row and column of P zeroed, P_ii = prior) whenever the firmware
// hands it to another satellite or releases it, so P after every reassignment is checked
// against the dense definition, not against the UD algebra that made it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "reference_filter.hpp"
#include "world.hpp"

using namespace oscnav;

constexpr double kTol = sizeof(on_real) == 8 ? 1e-6 : 1e-4;

TEST(Reference, FirmwareAgreesWithJosephFormEigenFilterEpochByEpoch) {
  int reassigned_total = 0;
  for (const char* kind : {"paper", "modified", "consistent", "consistent_all_in_view"}) {
    SCOPED_TRACE(kind);
    // The consistent receivers fly the baseline with only the 3 highest satellites 200-260 s:
    // satellites leave the set and come back, each time through a slot reassignment.
    const bool slots = std::string(kind).rfind("consistent", 0) == 0;
    sim::Scenario sc =
        sim::load_scenario(slots ? OSCNAV_SOURCE_DIR "/scenarios/faults/few_satellites.toml"
                                 : OSCNAV_SOURCE_DIR "/scenarios/baseline.toml");
    const fwtest::Replay w = fwtest::simulate(sc);
    const on_config cfg = fwtest::receiver_config(kind);
    static on_filter f;
    static on_ephemeris_store eph;
    on_ephemeris_store_clear(&eph);
    ASSERT_EQ(on_init(&f, &cfg, &eph), ON_OK);
    fwtest::ReferenceFilter ref(cfg, f.n);
    double worst_x = 0.0, worst_p = 0.0;
    int epochs = 0, reassigned = 0;
    const double bias_var = static_cast<double>(cfg.range_bias_sigma) * cfg.range_bias_sigma;
    for (const pil_record& r : w.tape) {
      if (r.kind == PIL_EPHEMERIS) ASSERT_EQ(on_load_ephemeris(&f, &r.u.ephemeris), ON_OK);
      if (r.kind == PIL_INS) ASSERT_EQ(on_ins_sample_in(&f, &r.u.ins), ON_OK);
      if (r.kind != PIL_EPOCH) continue;
      const int64_t t_cov = f.epoch_utime;
      int32_t slot_before[ON_MAX_RANGE_BIAS];
      std::copy(f.bias_prn, f.bias_prn + ON_MAX_RANGE_BIAS, slot_before);
      ASSERT_EQ(on_gnss_epoch_in(&f, &r.u.epoch), ON_OK);
      if (f.epoch_utime != t_cov) ref.propagate(f.model);
      const int dop = f.n > f.nb ? on_config_doppler_state(&cfg) : -1;
      if (dop >= 0) {  // the common range-rate clock noise: a fresh draw every epoch
        const double s0 = static_cast<double>(on_config_initial_sigma(&cfg, dop));
        ref.reset_state(dop, s0 * s0);
      }
      for (int k = 0; k < f.n - f.rb0; ++k)
        if (f.bias_prn[k] != slot_before[k]) {  // released or handed to another satellite
          ref.reset_state(f.rb0 + k, bias_var);
          ++reassigned;
        }
      for (int k = 0; k < f.diag.num_meas; ++k) {
        const double u[3] = {f.diag.meas_los[k][0], f.diag.meas_los[k][1], f.diag.meas_los[k][2]};
        const int bias_col =
            f.diag.meas_type[k] == ON_MEAS_PR ? on_range_bias_state(&f, f.diag.meas_prn[k]) : -1;
        const bool applied = ref.update(f.diag.meas_type[k], u, f.diag.meas_z[k], bias_col);
        ASSERT_EQ(applied, f.diag.accepted[k] == 1) << "gate decision differs";
        EXPECT_NEAR(f.diag.innovation[k], ref.last_nu(), kTol * std::sqrt(ref.last_s()));
      }
      on_real p[ON_MAX_STATES][ON_MAX_STATES];
      ASSERT_EQ(on_get_covariance(&f, p), ON_OK);
      for (int i = 0; i < f.n; ++i) {
        const double sig = std::sqrt(ref.p()(i, i));
        worst_x = std::max(worst_x, std::fabs(f.x[i] - ref.x()(i)) / sig);
        for (int j = 0; j < f.n; ++j) {
          const double scale = std::sqrt(ref.p()(i, i) * ref.p()(j, j));
          worst_p = std::max(worst_p, std::fabs(p[i][j] - ref.p()(i, j)) / scale);
        }
      }
      ++epochs;
    }
    std::printf(
        "%s: %d states, %d epochs, %d slot reassignments, worst |x_fw - x_ref| / sigma = %.2e, "
        "worst |P_fw - P_ref| / (sigma_i sigma_j) = %.2e\n",
        kind, f.n, epochs, reassigned, worst_x, worst_p);
    EXPECT_EQ(epochs, 49);
    EXPECT_LT(worst_x, kTol);
    EXPECT_LT(worst_p, kTol);
    reassigned_total += reassigned;
  }
  // The first epoch assigns 4 + 10 slots (10 satellites in view); the outage must add more.
  EXPECT_GT(reassigned_total, 4 + 10 + 8);
}
