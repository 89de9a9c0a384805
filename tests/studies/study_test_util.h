#pragma once
// Helpers of the sail_sweep end-to-end tests: scratch folders, shell commands, CSV reading.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace studytest {

namespace fs = std::filesystem;

// Coarse mesh, 6 modes, 100 s at 1 Hz: the real 150 m sail, cheap to export and run.
constexpr const char* kFastSet =
    "model.export_modes: 6, model.modes: 6, control.rate_hz: 1, simulation.duration_s: 100, "
    "output.interval_s: 2, sail.membrane.divisions: 8, sail.boom.elements: 8";

inline fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(SAIL_BINARY_DIR) / "tests" / "scratch" / ("study_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

inline void writeText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

inline std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
inline std::string bin(const std::string& name) {
  return (fs::path(SAIL_BINARY_DIR) / "bin" / name).string();
}
inline std::string sweep() { return q(bin("sail_sweep")); }

struct Cmd {
  int rc = -1;
  std::string out;  // stdout and stderr
};

inline Cmd sh(const std::string& cmd) {
  Cmd c;
  FILE* p = ::popen(("( " + cmd + " ) 2>&1").c_str(), "r");
  if (!p) return c;
  char buf[4096];
  size_t k;
  while ((k = std::fread(buf, 1, sizeof buf, p)) > 0) c.out.append(buf, k);
  const int st = ::pclose(p);
  c.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return c;
}

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string text;
  // The column \p name, or "name [unit]" (study.csv names a varied key with its unit).
  int col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name || header[i].rfind(name + " [", 0) == 0) return static_cast<int>(i);
    throw std::runtime_error("no column " + name);
  }
};

inline std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        cur += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        cur += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.push_back(cur), cur.clear();
    } else {
      cur += c;
    }
  }
  cells.push_back(cur);
  return cells;
}

inline CsvTable readCsvTable(const fs::path& p) {
  CsvTable t;
  t.text = readText(p);
  std::stringstream ss(t.text);
  std::string line;
  while (std::getline(ss, line)) {
    if (line.empty()) continue;
    if (t.header.empty())
      t.header = splitCsvLine(line);
    else
      t.rows.push_back(splitCsvLine(line));
  }
  return t;
}

// A small Monte Carlo study of the paper maneuver: 2 controllers x runs samples.
inline void writeStudy(const fs::path& d, const std::string& file, int runs,
                       const std::string& extra) {
  writeText(d / file,
            "name: small\nscenario: " +
                (fs::path(SAIL_SOURCE_DIR) / "scenarios/configs/paper_maneuver.yaml").string() +
                "\nset: {" + kFastSet +
                "}\n"
                "grid:\n  controllers: [attitude, av1]\n"
                "monte_carlo:\n  runs: " +
                std::to_string(runs) +
                "\n  seed: 5\n  dispersions:\n"
                "    attitude.initial_euler_deg: {dist: rotation, angle_deg: 5}\n"
                "    attitude.target_euler_deg: {dist: normal, std: 1}\n"
                "    sensors.attitude_sigma_deg: {dist: uniform, low: 0, high: 0.01}\n"
                "    sensors.tip_velocity_sigma_m_s: {dist: uniform, low: 0, high: 1.0e-4}\n" +
                extra);
}

}  // namespace studytest
