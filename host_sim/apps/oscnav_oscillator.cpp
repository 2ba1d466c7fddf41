// oscnav_oscillator: what an oscillator file says, as JSON on stdout (docs/oscillators.md).
//   oscnav_oscillator PART.toml            the part: its h-coefficients (given or fitted), each
//                                          published point with the fit's value and ratio, the
//                                          Allan deviation of the model over tau = 0.1 .. 1e4 s (10
//                                          per decade), and the environmental figures in SI units
//   oscnav_oscillator --scenario S.toml    the oscillator a scenario simulates (its part with the
//                                          scenario's overrides), the same fields
// Exit codes: 0 ok, 2 bad arguments or a refused file (the message names file:line: key).
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "oscnav_common/oscillator_file.hpp"
#include "oscnav_sim/scenario.hpp"

using oscnav::oscillator_file::Part;
namespace pl = oscnav::power_law;

namespace {

struct CliError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

const char* kind_name(pl::PointKind k) {
  return k == pl::PointKind::kAllan      ? "allan"
         : k == pl::PointKind::kHadamard ? "hadamard"
                                         : "phase_noise";
}

void print_points(const Part& p) {
  std::printf("  \"points\": [");
  for (size_t i = 0; i < p.points.size(); ++i) {
    const pl::Point& q = p.points[i];
    const bool pn = q.kind == pl::PointKind::kPhaseNoise;
    std::printf(
        "%s\n    {\"kind\": \"%s\", \"label\": %s, \"%s\": %.17g, \"value\": %.17g, "
        "\"model\": %.17g, \"ratio\": %.17g, \"confidence\": %.17g",
        i ? "," : "", kind_name(q.kind), quoted(q.label).c_str(), pn ? "offset_hz" : "tau_s", q.x,
        q.value, pl::point_model(p.h, q, p.bandwidth_hz), p.fit.ratio[i], q.confidence);
    if (pn) std::printf(", \"dbc_hz\": %.17g", pl::dbc_from_sy(q.value, q.x, p.nominal_hz));
    std::printf("}");
  }
  std::printf("%s],\n", p.points.empty() ? "" : "\n  ");
}

// gamma_body: with --scenario, the sensitivity vector the simulator applies in body axes
// [1/g] (M' Gamma for the vector model with mounting M; zero without it), else NULL.
void print(const Part& p, const std::string& scenario, const std::array<double, 3>* gamma_body) {
  std::printf("{\n  \"file\": %s,\n  \"scenario\": %s,\n", quoted(p.file).c_str(),
              scenario.empty() ? "null" : quoted(scenario).c_str());
  std::printf("  \"name\": %s,\n  \"class\": %s,\n  \"part\": %s,\n  \"description\": %s,\n",
              quoted(p.name).c_str(), quoted(p.kind).c_str(), quoted(p.part).c_str(),
              quoted(p.description).c_str());
  std::printf("  \"nominal_hz\": %.17g,\n  \"stability_form\": %s,\n", p.nominal_hz,
              quoted(p.stability_form).c_str());
  std::printf(
      "  \"h\": {\"h_plus2\": %.17g, \"h_plus1\": %.17g, \"h0\": %.17g, \"h_1\": %.17g, "
      "\"h_2\": %.17g},\n",
      p.h[0], p.h[1], p.h[2], p.h[3], p.h[4]);
  std::printf(
      "  \"bandwidth_hz\": %.17g,\n  \"flicker_tau_min_s\": %.17g,\n  \"fit_factor\": %.17g,"
      "\n  \"fit_log_rms\": %.17g,\n",
      p.bandwidth_hz, p.flicker_tau_min_s, p.fit_factor, p.fit.log_rms);
  print_points(p);
  std::printf("  \"adev\": [");
  for (int i = 0; i <= 50; ++i) {  // tau = 0.1 .. 1e4 s, ten per decade
    const double tau = std::pow(10.0, i / 10.0 - 1.0);
    pl::Coefficients fm = p.h;  // what the simulator draws: the FM terms
    fm[0] = fm[1] = 0.0;
    std::printf("%s\n    {\"tau_s\": %.17g, \"model\": %.17g, \"simulated_terms\": %.17g}",
                i ? "," : "", tau, pl::allan_deviation(p.h, tau, p.bandwidth_hz),
                pl::allan_deviation(fm, tau, p.bandwidth_hz));
  }
  std::printf("\n  ],\n");
  std::printf(
      "  \"k_tv_per_degc\": %.17g,\n  \"tau_tv_s\": %.17g,\n  \"warmup_sigma2\": %.17g,\n"
      "  \"warmup_tau_s\": %.17g,\n  \"k_v_per_g\": %.17g,\n  \"k_g_per_g\": %.17g,\n"
      "  \"gamma_per_g\": [%.17g, %.17g, %.17g],\n  \"shock_df\": %.17g,\n"
      "  \"aging_sigma_per_s\": %.17g",
      p.k_tv_per_degc, p.tau_tv_s, p.warmup_sigma2, p.warmup_tau_s, p.k_v_per_g, p.k_g_per_g,
      p.gamma_per_g[0], p.gamma_per_g[1], p.gamma_per_g[2], p.shock_df, p.aging_sigma_per_s);
  if (gamma_body)
    std::printf(",\n  \"gamma_body_per_g\": [%.17g, %.17g, %.17g]", (*gamma_body)[0],
                (*gamma_body)[1], (*gamma_body)[2]);
  std::printf("\n}\n");
}

// What the simulator applies in body axes: Gamma . (M f_b) = (M' Gamma) . f_b.
std::array<double, 3> gamma_in_body_axes(const std::string& path) {
  const oscnav::sim::Scenario s = oscnav::sim::load_scenario(path);
  const oscnav::sim::OscillatorParams& o = s.oscillator;
  std::array<double, 3> g{{0.0, 0.0, 0.0}};
  if (!o.acceleration_enabled || !o.accel_vector_model) return g;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) g[j] += o.mounting[3 * i + j] * o.gamma_per_g[i];
  return g;
}

// The part a scenario simulates: its oscillator file with the scenario's overrides applied.
Part scenario_part(const std::string& path) {
  const oscnav::sim::Scenario s = oscnav::sim::load_scenario(path);
  const oscnav::sim::OscillatorParams& o = s.oscillator;
  Part p;
  if (!o.part_file.empty()) p = oscnav::oscillator_file::load<CliError>(o.part_file);
  p.h[2] = o.h0, p.h[3] = o.h_1, p.h[4] = o.h_2;
  p.flicker_tau_min_s = o.flicker_tau_min_s;
  p.k_tv_per_degc = o.k_tv_per_degc, p.tau_tv_s = o.tau_tv_s;
  p.warmup_sigma2 = o.warmup_sigma2, p.warmup_tau_s = o.warmup_tau_s;
  p.k_v_per_g = o.vib_k_v_per_g, p.k_g_per_g = o.k_g_per_g, p.gamma_per_g = o.gamma_per_g;
  p.shock_df = o.shock_df, p.aging_sigma_per_s = o.initial_aging_sigma;
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string usage = "usage: oscnav_oscillator PART.toml | --scenario SCENARIO.toml\n";
  try {
    if (argc == 2 && std::string(argv[1]) != "--scenario") {
      print(oscnav::oscillator_file::load<CliError>(argv[1]), "", nullptr);
    } else if (argc == 3 && std::string(argv[1]) == "--scenario") {
      const std::array<double, 3> gb = gamma_in_body_axes(argv[2]);
      print(scenario_part(argv[2]), argv[2], &gb);
    } else {
      std::fputs(usage.c_str(), stderr);
      return 2;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "oscnav_oscillator: %s\n", e.what());
    return 2;
  }
  return 0;
}
