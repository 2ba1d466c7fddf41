// oscnav_sil: the firmware core in an LCM main loop (software in the loop).
//   oscnav_sil --scenario FILE [--url URL] [--can-rate-hz 10] [--idle-timeout-s 30] [--quiet]
// Subscribes INS, GPS_EPHEM, GPS_MEAS (and SIM_STATUS to know when a run ends); publishes
// NAV_SOLUTION per accepted INS sample, FILTER_DIAG per GNSS epoch and CAN_TX frames.
// Undecodable, wrong-fingerprint, duplicate and out-of-order messages are counted, logged
// and dropped; gaps in sequence numbers are counted. It exits 0 after SIM_STATUS done (or on
// SIGINT/SIGTERM) and prints a one-line JSON summary on stderr: "[sil] summary {...}".
// Exit codes: 0 ok, 2 bad arguments or scenario, 3 LCM failure, 4 idle timeout.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <string>

#include "lcm_convert.hpp"
#include "oscnav/sim_status_t.hpp"
#include "sil_config.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct ChannelStats {
  int64_t received = 0, accepted = 0, undecodable = 0, wrong_fingerprint = 0, duplicate = 0,
          out_of_order = 0, missing = 0, filter_rejected = 0;
  int64_t last_seq = -1;
};

std::string json(const std::map<std::string, ChannelStats>& stats) {
  std::string s = "{";
  bool first = true;
  for (const auto& [ch, c] : stats) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%s\"%s\": {\"received\": %lld, \"accepted\": %lld, \"undecodable\": %lld, "
                  "\"wrong_fingerprint\": %lld, \"duplicate\": %lld, \"out_of_order\": %lld, "
                  "\"missing\": %lld, \"filter_rejected\": %lld}",
                  first ? "" : ", ", ch.c_str(), (long long)c.received, (long long)c.accepted,
                  (long long)c.undecodable, (long long)c.wrong_fingerprint, (long long)c.duplicate,
                  (long long)c.out_of_order, (long long)c.missing, (long long)c.filter_rejected);
    s += buf;
    first = false;
  }
  return s + "}";
}

class SilNode {
 public:
  SilNode(lcm::LCM& lc, const on_config& cfg, double can_rate_hz, bool quiet)
      : lc_(lc), quiet_(quiet) {
    if (on_init(&filter_, &cfg, &ephemerides_) != ON_OK)
      throw std::runtime_error("on_init rejected the configuration");
    on_can_init(&can_);
    can_every_us_ = can_rate_hz > 0.0 ? static_cast<int64_t>(1e6 / can_rate_hz) : 0;
    for (const char* ch : {"INS", "GPS_EPHEM", "GPS_MEAS", "SIM_STATUS"}) {
      lcm::Subscription* sub = lc_.subscribe(ch, &SilNode::on_message, this);
      sub->setQueueCapacity(100000);  // LCM's default of 30 drops bursts silently
      stats_[ch];
    }
  }
  bool done() const { return done_; }
  const std::map<std::string, ChannelStats>& stats() const { return stats_; }
  const on_filter& filter() const { return filter_; }
  std::chrono::steady_clock::time_point last_message() const { return last_message_; }

 private:
  // Decodes with the expected type; classifies failures (fingerprint vs malformed).
  template <typename T>
  bool decode(const lcm::ReceiveBuffer* rb, const std::string& ch, T& msg) {
    ChannelStats& st = stats_[ch];
    if (msg.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0) return true;
    int64_t fp = 0;
    if (rb->data_size >= 8) {
      const auto* b = static_cast<const uint8_t*>(rb->data);
      for (int i = 0; i < 8; ++i) fp = (fp << 8) | b[i];
    }
    if (rb->data_size >= 8 && fp != T::getHash()) {
      ++st.wrong_fingerprint;
      log("%s: wrong fingerprint, message dropped", ch.c_str());
    } else {
      ++st.undecodable;
      log("%s: undecodable message (%u bytes), dropped", ch.c_str(), rb->data_size);
    }
    return false;
  }
  bool sequence_ok(const std::string& ch, int64_t seq) {
    ChannelStats& st = stats_[ch];
    if (st.last_seq >= 0) {
      if (seq == st.last_seq) {
        ++st.duplicate;
        log("%s: duplicate seq %lld dropped", ch.c_str(), (long long)seq);
        return false;
      }
      if (seq < st.last_seq) {
        ++st.out_of_order;
        log("%s: out-of-order seq %lld after %lld dropped", ch.c_str(), (long long)seq,
            (long long)st.last_seq);
        return false;
      }
      if (seq > st.last_seq + 1) {
        st.missing += seq - st.last_seq - 1;
        log("%s: %lld messages missing before seq %lld", ch.c_str(),
            (long long)(seq - st.last_seq - 1), (long long)seq);
      }
    }
    st.last_seq = seq;
    return true;
  }
  void on_message(const lcm::ReceiveBuffer* rb, const std::string& ch) {
    last_message_ = std::chrono::steady_clock::now();
    ChannelStats& st = stats_[ch];
    ++st.received;
    if (ch == "INS") {
      oscnav::ins_t m;
      if (!decode(rb, ch, m) || !sequence_ok(ch, m.seq)) return;
      const on_ins_sample s = oscnav::sil::to_ins(m);
      if (on_ins_sample_in(&filter_, &s) != ON_OK) {
        ++st.filter_rejected;
        return;
      }
      ++st.accepted;
      publish_solution();
    } else if (ch == "GPS_MEAS") {
      oscnav::gps_measurement_t m;
      if (!decode(rb, ch, m) || !sequence_ok(ch, m.seq)) return;
      if (m.num_channels < 0 || m.num_channels > ON_MAX_CHANNELS) {
        ++st.undecodable;
        return;
      }
      const on_gnss_epoch e = oscnav::sil::to_epoch(m);
      const auto t0 = std::chrono::steady_clock::now();
      const on_status status = on_gnss_epoch_in(&filter_, &e);
      const double us =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      if (status != ON_OK)
        ++st.filter_rejected;
      else
        ++st.accepted;
      on_diagnostics d;
      on_get_diagnostics(&filter_, &d);
      d.status = status;
      if (status != ON_OK) d.utime = m.utime;
      oscnav::filter_diag_t out = oscnav::sil::to_filter_diag(d, seq_diag_++, d.epochs, us);
      lc_.publish("FILTER_DIAG", &out);
    } else if (ch == "GPS_EPHEM") {
      oscnav::gps_ephemeris_t m;
      if (!decode(rb, ch, m) || !sequence_ok(ch, m.seq)) return;
      const on_ephemeris e = oscnav::sil::to_ephemeris(m);
      if (on_load_ephemeris(&filter_, &e) != ON_OK)
        ++st.filter_rejected;
      else
        ++st.accepted;
    } else if (ch == "SIM_STATUS") {
      oscnav::sim_status_t m;
      if (!decode(rb, ch, m) || !sequence_ok(ch, m.seq)) return;
      ++st.accepted;
      if (m.done) done_ = true;
    }
  }
  void publish_solution() {
    on_solution s;
    on_get_solution(&filter_, &s);
    const oscnav::nav_solution_t nav = oscnav::sil::to_nav_solution(s, seq_nav_++);
    lc_.publish("NAV_SOLUTION", &nav);
    if (can_every_us_ > 0 && s.utime >= next_can_us_) {
      next_can_us_ = s.utime + can_every_us_;
      on_diagnostics d;
      on_get_diagnostics(&filter_, &d);
      on_can_frame frames[ON_CAN_NUM_FRAMES];
      int32_t n = 0;
      if (on_can_encode(&can_, &s, &d, frames, ON_CAN_NUM_FRAMES, &n) == ON_OK)
        for (int32_t i = 0; i < n; ++i) {
          const oscnav::can_frame_t f = oscnav::sil::to_can_frame(frames[i], s.utime, seq_can_++);
          lc_.publish("CAN_TX", &f);
        }
    }
  }
  template <typename... A>
  void log(const char* fmt, A... a) {
    if (quiet_ || logged_ > 200) return;  // bounded log; the counters keep the full story
    ++logged_;
    std::fprintf(stderr, "[sil] ");
    std::fprintf(stderr, fmt, a...);
    std::fprintf(stderr, "\n");
  }

  lcm::LCM& lc_;
  bool quiet_;
  on_filter filter_{};
  on_ephemeris_store ephemerides_{};  // the receiver's ephemeris store, shared by pointer
  on_can_encoder can_{};
  int64_t can_every_us_ = 0, next_can_us_ = 0;
  int64_t seq_nav_ = 0, seq_diag_ = 0, seq_can_ = 0;
  int logged_ = 0;
  bool done_ = false;
  std::map<std::string, ChannelStats> stats_;
  std::chrono::steady_clock::time_point last_message_ = std::chrono::steady_clock::now();
};

}  // namespace

int main(int argc, char** argv) {
  std::string scenario, url = "udpm://239.255.76.67:7667?ttl=0";
  double can_rate = 10.0, idle_timeout = 30.0;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "oscnav_sil: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scenario")
      scenario = next();
    else if (a == "--url")
      url = next();
    else if (a == "--can-rate-hz")
      can_rate = std::atof(next().c_str());
    else if (a == "--idle-timeout-s")
      idle_timeout = std::atof(next().c_str());
    else if (a == "--quiet")
      quiet = true;
    else {
      std::fprintf(
          stderr,
          "oscnav_sil: unknown argument '%s'\nusage: oscnav_sil --scenario FILE [--url URL] "
          "[--can-rate-hz HZ] [--idle-timeout-s S] [--quiet]\n",
          a.c_str());
      return 2;
    }
  }
  if (scenario.empty()) {
    std::fprintf(stderr, "oscnav_sil: --scenario is required (the filter tuning comes from it)\n");
    return 2;
  }
  on_config cfg;
  try {
    cfg = oscnav::sil::config_for(oscnav::sim::load_scenario(scenario));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "oscnav_sil: scenario error: %s\n", e.what());
    return 2;
  }
  lcm::LCM lc(url);
  if (!lc.good()) {
    std::fprintf(stderr, "oscnav_sil: cannot open LCM URL '%s'\n", url.c_str());
    return 3;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  SilNode node(lc, cfg, can_rate, quiet);
  std::fprintf(stderr, "[sil] ready (%s filter, %d states)\n",
               cfg.kind == ON_FILTER_MODIFIED ? "modified" : "paper", on_config_num_states(&cfg));
  int rc = 0;
  while (!g_stop && !node.done()) {
    if (lc.handleTimeout(100) < 0) {
      rc = 3;
      break;
    }
    const double idle =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - node.last_message())
            .count();
    if (idle > idle_timeout) {
      std::fprintf(stderr, "oscnav_sil: no input for %.0f s, exiting\n", idle);
      rc = 4;
      break;
    }
  }
  // Drain what is already queued (bounded) so a done status does not cut off the last samples.
  for (int i = 0; i < 1000 && lc.handleTimeout(0) > 0; ++i) {
  }
  std::fprintf(stderr, "[sil] summary %s\n", json(node.stats()).c_str());
  return rc;
}
