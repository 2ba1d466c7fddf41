// oscnav_recorder: records every LCM message to an LCM event log (same format as lcm-logger).
//   oscnav_recorder --url URL [--ack] FILE
// Unlike lcm-logger it raises the subscription queue above LCM's default of 30 messages, so
// the bursts of a lockstep SIL run are not dropped when the process is briefly descheduled.
// --ack: after writing each NAV_SOLUTION it publishes a recorder_status_t on RECORDER_STATUS
// (not logged), which a lockstep truth simulator waits for (host_sim --lockstep-recorder): a
// recorder descheduled for longer than its socket buffer lasts then holds the simulator back
// instead of losing messages in the kernel (seen with an unprivileged user on 2 cores, where
// the recorder cannot run at real-time priority).
// Stops on SIGINT/SIGTERM; prints "[recorder] ready" once subscribed and a count at the end.
// On SIGUSR1 it drains its queue, then prints "[recorder] stats messages N heap_in_use_bytes B":
// the heap in use after the drain, which a leak raises and a transient backlog does not (the
// resident size keeps the backlog's high-water mark, so it cannot tell the two apart).
#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <string>

#include "oscnav/nav_solution_t.hpp"
#include "oscnav/recorder_status_t.hpp"

namespace {
constexpr const char* kAckChannel = "RECORDER_STATUS";

std::atomic<bool> g_stop{false};
std::atomic<bool> g_stats{false};
void on_signal(int) { g_stop = true; }
void on_stats_signal(int) { g_stats = true; }

struct Recorder {
  lcm::LogFile* log;
  lcm::LCM* ack = nullptr;  // publishes RECORDER_STATUS after each NAV_SOLUTION when set
  int64_t n = 0, failures = 0, ack_seq = 0, ack_failures = 0;
  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    if (channel == kAckChannel) return;  // its own acknowledgements are not the mission's
    lcm::LogEvent ev;
    ev.eventnum = n;
    ev.timestamp = rb->recv_utime;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(rb->data_size);
    ev.data = rb->data;
    if (log->writeEvent(&ev) != 0) ++failures;
    ++n;
    if (ack && channel == "NAV_SOLUTION") acknowledge(rb);
  }
  void acknowledge(const lcm::ReceiveBuffer* rb) {
    oscnav::nav_solution_t nav;
    if (nav.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;  // not a solution
    oscnav::recorder_status_t st;
    st.utime = nav.utime;
    st.seq = ack_seq++;
    st.messages = n;
    st.write_failures = failures;
    if (ack->publish(kAckChannel, &st) != 0) ++ack_failures;
  }
};
}  // namespace

int main(int argc, char** argv) {
  const bool with_ack = argc == 5 && std::string(argv[3]) == "--ack";
  if ((argc != 4 && !with_ack) || std::string(argv[1]) != "--url") {
    std::fprintf(stderr, "usage: oscnav_recorder --url URL [--ack] FILE\n");
    return 2;
  }
  const char* path = argv[argc - 1];
  lcm::LCM lc(argv[2]);
  if (!lc.good()) {
    std::fprintf(stderr, "oscnav_recorder: cannot open LCM URL '%s'\n", argv[2]);
    return 3;
  }
  lcm::LogFile log(path, "w");
  if (!log.good()) {
    std::fprintf(stderr, "oscnav_recorder: cannot open '%s' for writing\n", path);
    return 3;
  }
  Recorder rec{&log};
  if (with_ack) rec.ack = &lc;
  lcm::Subscription* sub = lc.subscribe(".*", &Recorder::on_message, &rec);
  sub->setQueueCapacity(1000000);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGUSR1, on_stats_signal);
  std::fprintf(stderr, "[recorder] ready\n");
  while (!g_stop) {
    // A signal interrupts the wait (EINTR): that is the stats request, not an error.
    if (lc.handleTimeout(100) < 0 && errno != EINTR) break;
    if (g_stats.exchange(false)) {
      while (lc.handleTimeout(0) > 0) {
      }
      const struct mallinfo2 mi = mallinfo2();
      std::fprintf(stderr, "[recorder] stats messages %lld heap_in_use_bytes %zu\n",
                   (long long)rec.n, mi.uordblks);
      std::fflush(stderr);
    }
  }
  while (lc.handleTimeout(0) > 0) {
  }
  std::fprintf(stderr,
               "[recorder] %lld messages, %lld write failures, %lld acknowledgements"
               " (%lld failed to publish)\n",
               (long long)rec.n, (long long)rec.failures, (long long)rec.ack_seq,
               (long long)rec.ack_failures);
  return rec.failures || rec.ack_failures ? 3 : 0;
}
