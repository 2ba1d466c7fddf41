#include "oscnav_sim/lcm_output.hpp"

namespace oscnav::sim {

LcmPublishSink::LcmPublishSink(const std::string& url) : lcm_(url) {}

LcmLogSink::LcmLogSink(const std::string& path)
    : log_(std::make_unique<lcm::LogFile>(path, "w")), buf_(4096) {}

}  // namespace oscnav::sim
