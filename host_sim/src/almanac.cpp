#include "oscnav_sim/almanac.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>

#include "oscnav_sim/constants.hpp"

namespace oscnav::sim {
namespace {

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  const size_t e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

GpsEphemeris to_ephemeris(const std::map<std::string, double>& f, const std::string& where,
                          int reference_week, int week_override) {
  auto get = [&](const char* prefix) {
    for (const auto& [k, v] : f)
      if (k.rfind(prefix, 0) == 0) return v;
    throw std::runtime_error(where + ": almanac entry lacks field '" + prefix + "'");
  };
  GpsEphemeris e;
  e.prn = static_cast<int>(get("ID"));
  e.health = static_cast<int>(get("Health"));
  e.e = get("Eccentricity");
  e.toe = e.toc = get("Time of Applicability");
  e.i0 = get("Orbital Inclination");
  e.omega_dot = get("Rate of Right Ascen");
  e.sqrt_a = get("SQRT(A)");
  const double raan = get("Right Ascen at");
  // "Right Ascen at TOA" (DO-229 file) is Omega at toa; IS-GPS-200's Omega0 is at the weekly
  // epoch: Omega(toa) = Omega0 - w_e toa  =>  Omega0 = Omega(toa) + w_e toa.
  bool at_toa = false;
  for (const auto& [k, v] : f)
    if (k.rfind("Right Ascen at TOA", 0) == 0) at_toa = true;
  e.omega0 = at_toa ? raan + kEarthRate * e.toe : raan;
  e.omega = get("Argument of Perigee");
  e.m0 = get("Mean Anom");
  e.af0 = get("Af0");
  e.af1 = get("Af1");
  const int week_mod = static_cast<int>(get("week")) % 1024;
  if (week_override >= 0) {
    e.week = week_override;
  } else {
    const int base = reference_week - ((reference_week - week_mod) % 1024 + 1024) % 1024;
    e.week = (reference_week - base > 512) ? base + 1024 : base;
  }
  e.iode = static_cast<int>(std::lround(e.toe / 16.0)) & 0xFF;
  if (e.prn < 1 || e.prn > 32) throw std::runtime_error(where + ": PRN out of range 1..32");
  if (!(e.sqrt_a > 5000.0 && e.sqrt_a < 5300.0) || !(e.e >= 0.0 && e.e < 0.1))
    throw std::runtime_error(where + ": orbit elements out of the GPS range");
  return e;
}

}  // namespace

std::vector<GpsEphemeris> load_yuma(const std::string& path, int reference_week,
                                    int week_override) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open almanac");
  std::vector<GpsEphemeris> out;
  std::map<std::string, double> fields;
  std::string line;
  int lineno = 0, entry_line = 0;
  auto flush = [&]() {
    if (fields.empty()) return;
    out.push_back(to_ephemeris(fields, path + ":" + std::to_string(entry_line), reference_week,
                               week_override));
    fields.clear();
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find("********") != std::string::npos) {
      flush();
      entry_line = lineno;
      continue;
    }
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = trim(line.substr(0, colon));
    const std::string val = trim(line.substr(colon + 1));
    try {
      size_t used = 0;
      const double v = std::stod(val, &used);
      if (used != val.size() || !std::isfinite(v)) throw std::invalid_argument("trailing text");
      fields[key] = v;
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": bad number for '" + key +
                               "': '" + val + "'");
    }
  }
  flush();
  if (out.empty()) throw std::runtime_error(path + ": no almanac entries");
  return out;
}

}  // namespace oscnav::sim
