// In-process truth world for firmware tests: runs host_sim's Simulator for a scenario and
// collects the firmware inputs (as PIL tape records) and the truth, with no LCM in between.
#pragma once
#include <vector>

#include "fw_io.hpp"
#include "oscnav_sim/simulator.hpp"

namespace oscnav::fwtest {

class CaptureSink : public sim::MessageSink {
 public:
  Replay out;
  void on_ins(const oscnav::ins_t& m) override {
    pil_record r{};
    r.kind = PIL_INS;
    r.u.ins = to_ins(m);
    out.tape.push_back(r);
  }
  void on_ephemeris(const oscnav::gps_ephemeris_t& m) override {
    pil_record r{};
    r.kind = PIL_EPHEMERIS;
    r.u.ephemeris = to_ephemeris(m);
    out.tape.push_back(r);
  }
  void on_measurement(const oscnav::gps_measurement_t& m) override {
    pil_record r{};
    r.kind = PIL_EPOCH;
    r.u.epoch = to_epoch(m);
    out.tape.push_back(r);
  }
  void on_truth(const oscnav::truth_t& m) override { out.truth.push_back(m); }
  void on_status(const oscnav::sim_status_t&) override {}
};

inline Replay simulate(const sim::Scenario& sc) {
  sim::Simulator s(sc);
  CaptureSink sink;
  s.start(sink);
  while (s.step(sink)) {
  }
  return sink.out;
}

}  // namespace oscnav::fwtest
