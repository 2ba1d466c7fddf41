// Python extension oscnav_mission: one in-process mission (harness/mission_runner) per call,
// returned as numpy arrays. Built by CMake with pybind11 into build/harness/python.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "oscnav_harness/mission_runner.hpp"

namespace py = pybind11;
using oscnav::harness::MissionResult;

namespace {

template <typename T>
py::array_t<T> array(std::vector<T>&& v, size_t cols = 1) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  const size_t rows = cols ? heap->size() / cols : 0;
  if (cols == 1) return py::array_t<T>({rows}, {sizeof(T)}, heap->data(), owner);
  return py::array_t<T>({rows, cols}, {cols * sizeof(T), sizeof(T)}, heap->data(), owner);
}

py::dict run(const std::string& scenario, const std::string& receiver, std::optional<uint64_t> seed,
             bool keep_nav_encoded, const std::string& truth) {
  if (truth != "world" && truth != "matched")
    throw std::invalid_argument("truth must be 'world' or 'matched', not '" + truth + "'");
  oscnav::sim::Scenario sc = oscnav::sim::load_scenario(scenario);
  if (seed) sc.seed = *seed;
  const on_config cfg = oscnav::sil::load_receiver(receiver).config;
  MissionResult r;
  {
    py::gil_scoped_release release;
    r = truth == "matched" ? oscnav::harness::run_matched_model(sc, cfg, sc.seed)
                           : oscnav::harness::run_mission(sc, cfg, keep_nav_encoded);
  }
  const size_t n = static_cast<size_t>(r.num_states);
  py::dict d;
  d["num_states"] = r.num_states;
  d["seed"] = sc.seed;
  d["t"] = array(std::move(r.t));
  d["phase"] = array(std::move(r.phase));
  d["truth_lat"] = array(std::move(r.truth_lat));
  d["truth_lon"] = array(std::move(r.truth_lon));
  d["truth_h"] = array(std::move(r.truth_h));
  d["truth_v"] = array(std::move(r.truth_v), 3);
  d["truth_clock_phase"] = array(std::move(r.truth_clock_phase));
  d["truth_state"] = array(std::move(r.truth_state), n);
  d["lat"] = array(std::move(r.lat));
  d["lon"] = array(std::move(r.lon));
  d["h"] = array(std::move(r.h));
  d["v"] = array(std::move(r.v), 3);
  d["clock_bias"] = array(std::move(r.clock_bias));
  d["clock_drift"] = array(std::move(r.clock_drift));
  d["sigma_pos"] = array(std::move(r.sigma_pos), 3);
  d["sigma_vel"] = array(std::move(r.sigma_vel), 3);
  d["sigma_clock_drift"] = array(std::move(r.sigma_clock_drift));
  d["state"] = array(std::move(r.state), n);
  d["sigma"] = array(std::move(r.sigma), n);
  d["hpl"] = array(std::move(r.hpl));
  d["vpl"] = array(std::move(r.vpl));
  d["health"] = array(std::move(r.health));
  d["flags"] = array(std::move(r.flags));
  d["epoch_t"] = array(std::move(r.epoch_t));
  d["epoch_status"] = array(std::move(r.epoch_status));
  d["nis"] = array(std::move(r.nis));
  d["num_accepted"] = array(std::move(r.num_accepted));
  d["num_meas"] = array(std::move(r.num_meas));
  d["rejected_gate"] = array(std::move(r.rejected_gate));
  d["rejected_input"] = array(std::move(r.rejected_input));
  d["excluded_fault"] = array(std::move(r.excluded_fault));
  d["nees"] = array(std::move(r.nees));
  d["nav_count"] = r.nav_count;
  d["nav_encoded"] =
      py::bytes(reinterpret_cast<const char*>(r.nav_encoded.data()), r.nav_encoded.size());
  return d;
}

}  // namespace

PYBIND11_MODULE(oscnav_mission, m) {
  m.doc() = "One oscnav mission in process: truth simulator + firmware core, no LCM";
  m.def("run", &run, py::arg("scenario"), py::arg("receiver"), py::arg("seed") = py::none(),
        py::arg("keep_nav_encoded") = false, py::arg("truth") = "world",
        "Runs SCENARIO (a scenario file) with RECEIVER (a receiver file); seed overrides the "
        "scenario's; truth='matched' draws the error truth from the filter's own model (per-epoch "
        "NEES/NIS only). Returns a dict of numpy arrays per sample and per GNSS epoch. Raises "
        "ValueError for a bad file or a scenario the runner cannot represent.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::runtime_error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}
