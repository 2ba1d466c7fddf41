// Host benchmark: ns per 10-s filter epoch (propagation + 8 scalar updates) for the firmware
// UD filter and the dense Joseph-form Eigen reference, in the same run on the same inputs;
// plus the full on_gnss_epoch_in (geometry, selection, filter) and one INS sample.
#include <chrono>
#include <cstdio>
#include <string>

#include "reference_filter.hpp"
#include "world.hpp"

using namespace oscnav;
using clk = std::chrono::steady_clock;

// RAM of the caller-owned on_filter by part (host layout; the M7 total is checked against
// this in the `make firmware` size report, same types and alignment).
static void print_memory() {
  const on_filter* f = nullptr;
  const size_t diag = sizeof f->diag, sol = sizeof f->sol;
  const size_t estimator = sizeof f->x + sizeof f->x_out + sizeof f->ud + sizeof f->model +
                           sizeof f->clock + sizeof f->work;
  std::printf(
      "on_filter RAM (%s): total %zu B (target <= 16384) = estimator %zu (U,D %zu; Phi and noise "
      "columns %zu; clock cache %zu; shared scratch %zu; x %zu) + diagnostics %zu + solution %zu "
      "+ epoch/INS/config %zu; the caller's ephemeris store (on_ephemeris_store, 32 SVs, shared "
      "with the receiver's navigation-data layer) is another %zu B\n",
      sizeof(on_real) == 8 ? "double" : "float", sizeof(on_filter), estimator, sizeof f->ud,
      sizeof f->model, sizeof f->clock, sizeof f->work, sizeof f->x + sizeof f->x_out, diag, sol,
      sizeof(on_filter) - estimator - diag - sol, sizeof(on_ephemeris_store));
}

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--memory") {  // memory report only
    print_memory();
    return 0;
  }
  const char* scenario = argc > 1 ? argv[1] : OSCNAV_SOURCE_DIR "/scenarios/baseline.toml";
  for (const char* kind : {"paper", "modified"}) {
    sim::Scenario sc = sim::load_scenario(scenario);
    const fwtest::Replay w = fwtest::simulate(sc);
    const on_config cfg = fwtest::receiver_config(kind);
    static on_filter f, copy;
    static on_ephemeris_store eph;
    on_ephemeris_store_clear(&eph);
    on_init(&f, &cfg, &eph);
    double full_ns = 0.0, ins_ns = 0.0, fw_ns = 0.0, ref_ns = 0.0;
    long epochs = 0, ins = 0, measured = 0;
    for (const pil_record& r : w.tape) {
      if (r.kind == PIL_EPHEMERIS) on_load_ephemeris(&f, &r.u.ephemeris);
      if (r.kind == PIL_INS) {
        const auto t0 = clk::now();
        on_ins_sample_in(&f, &r.u.ins);
        ins_ns += std::chrono::duration<double, std::nano>(clk::now() - t0).count();
        ++ins;
      }
      if (r.kind != PIL_EPOCH) continue;
      if (epochs > 0) {  // filter-only cost on copies, with the previous epoch's geometry
        const on_diagnostics prev = f.diag;
        constexpr int kRepeat = 20;
        for (int rep = 0; rep < kRepeat; ++rep) {
          copy = f;
          const auto t0 = clk::now();
          on_propagate(&copy);
          on_begin_epoch(&copy);
          for (int k = 0; k < prev.num_meas && k < 8; ++k) {
            const double u[3] = {prev.meas_los[k][0], prev.meas_los[k][1], prev.meas_los[k][2]};
            on_update_scalar(&copy, prev.meas_prn[k], prev.meas_type[k], u, prev.meas_z[k]);
          }
          fw_ns += std::chrono::duration<double, std::nano>(clk::now() - t0).count();
          // Reference: same model matrices, dense Joseph form.
          fwtest::ReferenceFilter ref(cfg, f.n);
          const auto t1 = clk::now();
          ref.propagate(copy.model);
          for (int k = 0; k < prev.num_meas && k < 8; ++k) {
            const double u[3] = {prev.meas_los[k][0], prev.meas_los[k][1], prev.meas_los[k][2]};
            ref.update(prev.meas_type[k], u, prev.meas_z[k]);
          }
          ref_ns += std::chrono::duration<double, std::nano>(clk::now() - t1).count();
          ++measured;
        }
      }
      const auto t0 = clk::now();
      on_gnss_epoch_in(&f, &r.u.epoch);
      full_ns += std::chrono::duration<double, std::nano>(clk::now() - t0).count();
      ++epochs;
    }
    std::printf(
        "host %-8s (%d states): filter epoch (propagation + 8 updates) %8.0f ns firmware UD, "
        "%8.0f ns Eigen Joseph reference; full on_gnss_epoch_in %8.0f ns; INS sample %5.0f ns\n",
        kind, f.n, fw_ns / measured, ref_ns / measured, full_ns / epochs, ins_ns / ins);
  }
  print_memory();
  return 0;
}
