#include "oscnav_sim/lcm_output.hpp"

#include <algorithm>
#include <chrono>

#include "oscnav/nav_solution_t.hpp"

namespace oscnav::sim {

LcmPublishSink::LcmPublishSink(const std::string& url) : lcm_(url) {}

void LcmPublishSink::on_solution(const lcm::ReceiveBuffer* rb, const std::string&) {
  oscnav::nav_solution_t m;
  if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0 && m.utime > last_solution_utime_)
    last_solution_utime_ = m.utime;
}

void LcmPublishSink::enable_lockstep() {
  if (solution_sub_) return;
  solution_sub_ = lcm_.subscribe("NAV_SOLUTION", &LcmPublishSink::on_solution, this);
  solution_sub_->setQueueCapacity(100000);
}

bool LcmPublishSink::wait_for_solution(double timeout_s, int window) {
  if (!solution_sub_) return false;
  const size_t w = static_cast<size_t>(std::max(1, window));
  if (ins_utimes_.size() < w) return true;
  const int64_t need = ins_utimes_[ins_utimes_.size() - w];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (last_solution_utime_ < need) {
    const auto left =
        std::chrono::duration<double, std::milli>(deadline - std::chrono::steady_clock::now())
            .count();
    if (left <= 0.0) return false;
    if (lcm_.handleTimeout(static_cast<int>(std::min(left, 100.0)) + 1) < 0) return false;
  }
  return true;
}

LcmLogSink::LcmLogSink(const std::string& path)
    : log_(std::make_unique<lcm::LogFile>(path, "w")), buf_(4096) {}

}  // namespace oscnav::sim
