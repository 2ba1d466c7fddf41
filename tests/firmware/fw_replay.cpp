// fw_replay: runs the firmware filter (host build) on a truth-simulator log.
//   fw_replay SCENARIO LOG OUT_PREFIX [RECEIVER_FILE]
//   fw_replay --layout      (prints the pil_output record layout for the Python reader's check)
// (the receiver: the scenario's pair in suite.toml unless a file is given)
// writes OUT_PREFIX.tape (PIL input), OUT_PREFIX.host.bin (pil_output per epoch),
// OUT_PREFIX.errors.bin (rows: utime, status, n, then n x [estimate, sigma, truth]) and
// OUT_PREFIX.solution.bin (rows of 12 doubles: the INS-rate output of the last sample before
// each epoch, after its longest propagation: utime [us], lat, lon [rad], h [m], v_ned [m/s],
// roll, pitch, yaw [rad], clock bias [m], clock drift [m/s]).
#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>

#include "fw_io.hpp"

using namespace oscnav;

namespace {
// One "name offset size" line per pil_output field, then "sizeof N" (oscnav_tools.pil_format
// is checked against this by tests/python/test_pil_format.py).
void print_layout() {
#define FIELD(m) std::printf("%s %zu %zu\n", #m, offsetof(pil_output, m), sizeof(pil_output::m))
  FIELD(utime);
  FIELD(status);
  FIELD(num_states);
  FIELD(state);
  FIELD(sigma);
  FIELD(lat);
  FIELD(lon);
  FIELD(h);
  FIELD(nis);
  FIELD(min_d);
  FIELD(accepted);
  FIELD(pad);
  FIELD(cycles);
  FIELD(ins_cycles);
#undef FIELD
  std::printf("sizeof %zu\n", sizeof(pil_output));
}
}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--layout") == 0) {
    print_layout();
    return 0;
  }
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr, "usage: fw_replay SCENARIO LOG OUT_PREFIX [RECEIVER_FILE]\n");
    return 2;
  }
  try {
    const sim::Scenario sc = sim::load_scenario(argv[1]);
    fwtest::Replay rp = fwtest::read_log(argv[2]);
    pil_record cfg_rec{};
    cfg_rec.kind = PIL_CONFIG;
    cfg_rec.u.config = argc == 5 ? sil::load_receiver(argv[4]).config : fwtest::config_for(sc);
    rp.tape.insert(rp.tape.begin(), cfg_rec);
    pil_record end{};
    end.kind = PIL_END;
    rp.tape.push_back(end);

    const std::string prefix = argv[3];
    FILE* tape = std::fopen((prefix + ".tape").c_str(), "wb");
    FILE* host = std::fopen((prefix + ".host.bin").c_str(), "wb");
    FILE* errs = std::fopen((prefix + ".errors.bin").c_str(), "wb");
    FILE* sols = std::fopen((prefix + ".solution.bin").c_str(), "wb");
    if (!tape || !host || !errs || !sols) throw std::runtime_error("cannot open outputs");
    std::fwrite(rp.tape.data(), sizeof(pil_record), rp.tape.size(), tape);

    std::map<int64_t, const truth_t*> truth;
    for (const truth_t& t : rp.truth) truth[t.utime] = &t;
    static on_filter f;
    static on_ephemeris_store eph;
    if (on_init(&f, &cfg_rec.u.config, &eph) != ON_OK) throw std::runtime_error("on_init failed");
    long rejected = 0;
    for (const pil_record& r : rp.tape) {
      if (r.kind == PIL_EPHEMERIS) {
        if (on_load_ephemeris(&f, &r.u.ephemeris) != ON_OK) ++rejected;
      } else if (r.kind == PIL_INS) {
        if (on_ins_sample_in(&f, &r.u.ins) != ON_OK) ++rejected;
      } else if (r.kind == PIL_EPOCH) {
        on_solution out;  // the INS-rate output just before the epoch's update
        on_get_solution(&f, &out);
        const double srow[12] = {static_cast<double>(out.utime),
                                 out.lat,
                                 out.lon,
                                 out.h,
                                 out.v_ned[0],
                                 out.v_ned[1],
                                 out.v_ned[2],
                                 out.attitude[0],
                                 out.attitude[1],
                                 out.attitude[2],
                                 out.clock_bias,
                                 out.clock_drift};
        std::fwrite(srow, sizeof(double), 12, sols);
        const on_status st = on_gnss_epoch_in(&f, &r.u.epoch);
        on_solution sol;
        on_diagnostics dg;
        on_get_solution(&f, &sol);
        on_get_diagnostics(&f, &dg);
        pil_output o{};
        o.utime = r.u.epoch.utime;
        o.status = st;
        o.num_states = f.n;
        for (int i = 0; i < f.n; ++i) {
          o.state[i] = f.x[i];
          o.sigma[i] = sol.sigma[i];
        }
        o.lat = sol.lat;
        o.lon = sol.lon;
        o.h = sol.h;
        o.nis = dg.nis;
        o.min_d = f.ud.d[0];
        for (int i = 1; i < f.n; ++i) o.min_d = std::min<double>(o.min_d, f.ud.d[i]);
        for (int k = 0; k < dg.num_meas; ++k) o.accepted += dg.accepted[k];
        std::fwrite(&o, sizeof o, 1, host);
        const auto it = truth.find(o.utime);
        if (it != truth.end()) {
          double tr[ON_MAX_STATES];
          for (double& v : tr) v = std::numeric_limits<double>::quiet_NaN();  // range biases
          fwtest::truth_state(*it->second, f.nb, tr);
          double row[3 + 3 * ON_MAX_STATES] = {static_cast<double>(o.utime),
                                               static_cast<double>(st), static_cast<double>(f.n)};
          for (int i = 0; i < f.n; ++i) {
            row[3 + 3 * i] = o.state[i];
            row[4 + 3 * i] = o.sigma[i];
            row[5 + 3 * i] = tr[i];
          }
          std::fwrite(row, sizeof(double), 3 + 3 * static_cast<size_t>(f.n), errs);
        }
      }
    }
    std::fclose(tape);
    std::fclose(host);
    std::fclose(errs);
    std::fclose(sols);
    std::printf("fw_replay: %lld epochs, %lld INS samples, %ld rejected calls\n",
                static_cast<long long>(f.diag.epochs), static_cast<long long>(f.diag.ins_samples),
                rejected);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fw_replay: error: %s\n", e.what());
    return 1;
  }
}
