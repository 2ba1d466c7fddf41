// oscnav_recorder: records every LCM message to an LCM event log (same format as lcm-logger).
//   oscnav_recorder --url URL FILE
// Unlike lcm-logger it raises the subscription queue above LCM's default of 30 messages, so
// the bursts of a lockstep SIL run are not dropped when the process is briefly descheduled.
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

namespace {
std::atomic<bool> g_stop{false};
std::atomic<bool> g_stats{false};
void on_signal(int) { g_stop = true; }
void on_stats_signal(int) { g_stats = true; }

struct Recorder {
  lcm::LogFile* log;
  int64_t n = 0, failures = 0;
  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    lcm::LogEvent ev;
    ev.eventnum = n;
    ev.timestamp = rb->recv_utime;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(rb->data_size);
    ev.data = rb->data;
    if (log->writeEvent(&ev) != 0) ++failures;
    ++n;
  }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 || std::string(argv[1]) != "--url") {
    std::fprintf(stderr, "usage: oscnav_recorder --url URL FILE\n");
    return 2;
  }
  lcm::LCM lc(argv[2]);
  if (!lc.good()) {
    std::fprintf(stderr, "oscnav_recorder: cannot open LCM URL '%s'\n", argv[2]);
    return 3;
  }
  lcm::LogFile log(argv[3], "w");
  if (!log.good()) {
    std::fprintf(stderr, "oscnav_recorder: cannot open '%s' for writing\n", argv[3]);
    return 3;
  }
  Recorder rec{&log};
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
  std::fprintf(stderr, "[recorder] %lld messages, %lld write failures\n", (long long)rec.n,
               (long long)rec.failures);
  return rec.failures ? 3 : 0;
}
