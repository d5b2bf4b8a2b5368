#include "runner/sweep.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "runner/firmware_setup.hpp"
#include "runner/process_pool.hpp"
#include "runner/scenario.hpp"
#include "runner/split.hpp"
#include "runner/whole_file.hpp"
#include "runner/world.hpp"

#ifndef VISFORCE_SCRIPTS_DIR
#define VISFORCE_SCRIPTS_DIR "tools/scripts"
#endif

namespace visforce::emu {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// A folder name from a value: letters, digits, '.', '-', '_'; anything else becomes '_'.
std::string slug(const std::string& s) {
  std::string o;
  for (char c : s) o += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_') ? c : '_';
  return o.empty() ? "_" : o;
}

// The columns of sweep.csv after the grid values and the seed, from a run's summary.json.
struct Metric {
  const char* column;
  const char* section;  // nullptr: top level
  const char* key;
};
constexpr Metric kMetrics[] = {
    {"force_mean_N", "force", "mean_N"},
    {"force_max_abs_error_N", "force", "max_abs_error_N"},
    {"force_rms_error_N", "force", "rms_error_N"},
    {"contact_lost_s", "force", "contact_lost_s"},
    {"truth_contact_lost_s", "truth", "contact_lost_s"},
    {"path_match_max_error_mm", "path", "match_max_error_mm"},
    {"path_match_rms_error_mm", "path", "match_rms_error_mm"},
    {"speed_mean_mm_s", "speed", "mean_mm_s"},
    {"distance_mm", nullptr, "distance_mm"},
    {"sim_time_s", nullptr, "sim_time_s"},
    {"wall_time_s", nullptr, "wall_time_s"},
};

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string number_text(const Json& v) {
  if (!v.is_number()) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v.get<double>());
  return b;
}

Json plan_json(const SweepSpec& spec, const std::vector<SweepRun>& runs) {
  Json keys = Json::array();
  for (const SweepAxis& a : spec.grid) keys.push_back(a.key);
  Json list = Json::array();
  for (const SweepRun& r : runs) {
    list.push_back({{"values", r.values}, {"seed", r.seed}, {"dir", r.dir}, {"argv", r.argv}});
  }
  return {{"scenario", spec.scenario}, {"grid", keys}, {"sets", spec.sets}, {"runs", list}};
}

struct Row {
  std::vector<std::string> values;
  std::uint64_t seed = 0;
  std::string outcome, reason;
  std::vector<std::string> metrics;  // one per kMetrics
  std::string dir;
};

// A run's row; outcome "missing" when it left no summary.
Row read_row(const std::string& base, const Json& run) {
  Row r;
  r.values = run["values"].get<std::vector<std::string>>();
  r.seed = run["seed"].get<std::uint64_t>();
  r.dir = run["dir"].get<std::string>();
  const std::string path = base + "/" + r.dir + "/summary.json";
  std::ifstream f(path);
  if (!f) {
    r.outcome = "missing";
    r.reason = "no " + r.dir + "/summary.json";
    r.metrics.assign(std::size(kMetrics), "");
    return r;
  }
  Json j;
  try {
    j = Json::parse(f);
  } catch (const std::exception& e) {
    r.outcome = "missing";
    r.reason = path + ": " + e.what();
    r.metrics.assign(std::size(kMetrics), "");
    return r;
  }
  r.outcome = j.value("outcome", "");
  r.reason = j.value("reason", "");
  for (const Metric& m : kMetrics) {
    const Json& sec = m.section ? j.value(m.section, Json::object()) : j;
    r.metrics.push_back(sec.contains(m.key) ? number_text(sec[m.key]) : "");
  }
  return r;
}

void write_csv(const std::string& path, const std::vector<std::string>& keys, const std::vector<Row>& rows) {
  std::string t;
  for (const std::string& k : keys) t += csv_field(k) + ",";
  t += "seed,outcome,reason";
  for (const Metric& m : kMetrics) t += std::string(",") + m.column;
  t += ",dir\n";
  for (const Row& r : rows) {
    for (const std::string& v : r.values) t += csv_field(v) + ",";
    t += std::to_string(r.seed) + "," + csv_field(r.outcome) + "," + csv_field(r.reason);
    for (const std::string& m : r.metrics) t += "," + m;
    t += "," + csv_field(r.dir) + "\n";
  }
  write_whole_file(path, t);
}

// The final table: one line per grid combination, over its seeds.
void print_table(const std::vector<std::string>& keys, const std::vector<Row>& rows) {
  std::map<std::vector<std::string>, std::vector<const Row*>> groups;
  std::vector<std::vector<std::string>> order;
  for (const Row& r : rows) {
    if (groups.find(r.values) == groups.end()) order.push_back(r.values);
    groups[r.values].push_back(&r);
  }
  std::string head;
  for (const std::string& k : keys) head += k + "  ";
  std::printf("%-40s %5s %9s %12s %10s %10s\n", head.c_str(), "runs", "completed", "max|e| N", "lost s", "v mm/s");
  for (const auto& key : order) {
    const auto& g = groups[key];
    int completed = 0;
    double worst_error = 0.0, lost = 0.0, speed = 0.0;
    int n_speed = 0;
    for (const Row* r : g) {
      completed += r->outcome == "completed";
      if (!r->metrics[1].empty()) worst_error = std::max(worst_error, std::stod(r->metrics[1]));
      if (!r->metrics[3].empty()) lost = std::max(lost, std::stod(r->metrics[3]));
      if (!r->metrics[7].empty()) speed += std::stod(r->metrics[7]), ++n_speed;
    }
    std::string label;
    for (const std::string& v : key) label += v + "  ";
    std::printf("%-40s %5zu %9d %12.1f %10.2f %10.1f\n", label.c_str(), g.size(), completed, worst_error, lost,
                n_speed ? speed / n_speed : 0.0);
  }
}

void plot(const std::string& dir) {
  const std::string cmd = "/usr/bin/python3 '" + std::string(VISFORCE_SCRIPTS_DIR) + "/plot_sweep.py' '" + dir + "' > '" +
                          dir + "/plot.log' 2>&1";
  if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "visforce-emu: the sweep plots failed (see %s/plot.log)\n", dir.c_str());
}

}  // namespace

SweepAxis parse_sweep_axis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 >= text.size()) {
    throw ScenarioError("--grid " + text + ": expected KEY=V1,V2,...");
  }
  SweepAxis a;
  a.key = text.substr(0, eq);
  // Values are split on commas outside brackets and quotes, so a TOML array is one value.
  std::string cur;
  int depth = 0;
  bool quoted = false;
  for (char c : text.substr(eq + 1)) {
    if (c == '"') quoted = !quoted;
    if (!quoted && (c == '[' || c == '{')) ++depth;
    if (!quoted && (c == ']' || c == '}')) --depth;
    if (c == ',' && depth == 0 && !quoted) {
      a.values.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  a.values.push_back(cur);
  for (const std::string& v : a.values) {
    if (v.empty()) throw ScenarioError("--grid " + text + ": an empty value");
  }
  return a;
}

std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text) {
  const std::vector<std::string> p = split(text, '-');
  auto num = [&](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18) {
      throw ScenarioError("--seeds " + text + ": expected A-B or A (whole numbers)");
    }
    return static_cast<std::uint64_t>(std::stoull(s));
  };
  if (p.size() == 1) return {num(p[0]), num(p[0])};
  if (p.size() != 2) throw ScenarioError("--seeds " + text + ": expected A-B or A (whole numbers)");
  const auto a = num(p[0]), b = num(p[1]);
  if (b < a) throw ScenarioError("--seeds " + text + ": the range runs backwards");
  if (b - a >= 100000) throw ScenarioError("--seeds " + text + ": more than 100000 seeds");
  return {a, b};
}

std::vector<SweepRun> plan_sweep(const SweepSpec& spec) {
  if (spec.grid.empty()) throw ScenarioError("sweep: at least one --grid KEY=V1,V2,...");
  for (std::size_t i = 0; i < spec.grid.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (spec.grid[k].key == spec.grid[i].key) throw ScenarioError("--grid " + spec.grid[i].key + ": given twice");
    }
  }
  // Every value loads and builds the firmware set-up, each axis on its own and then all first
  // values together: a typo fails now, naming its --grid, not in run 37.
  auto check = [&](const std::vector<std::string>& extra, const std::string& what) {
    std::vector<std::string> sets = spec.sets;
    sets.insert(sets.end(), extra.begin(), extra.end());
    try {
      // As `check` does: the task edits (task.<axis>.*) are applied to the program here.
      const Scenario s = load_scenario(spec.scenario, sets);
      ImageWindow window;
      (void)make_firmware_setup(s, window, -200.0);
    } catch (const ScenarioError& e) {
      throw ScenarioError(what + ": " + e.what());
    }
  };
  std::vector<std::string> firsts;
  for (const SweepAxis& a : spec.grid) {
    for (const std::string& v : a.values) check({a.key + "=" + v}, "--grid " + a.key + "=" + v);
    firsts.push_back(a.key + "=" + a.values[0]);
  }
  check(firsts, "--grid (the first values together)");
  const std::string emu = spec.emu_binary.empty() ? self_executable() : spec.emu_binary;
  std::vector<SweepRun> runs;
  std::vector<std::size_t> idx(spec.grid.size(), 0);
  for (;;) {
    for (std::uint64_t seed = spec.seed_from; seed <= spec.seed_to; ++seed) {
      SweepRun r;
      r.seed = seed;
      std::string name;
      for (std::size_t k = 0; k < spec.grid.size(); ++k) {
        r.values.push_back(spec.grid[k].values[idx[k]]);
        name += (name.empty() ? "" : "_") + slug(spec.grid[k].key.substr(spec.grid[k].key.rfind('.') + 1)) + "-" +
                slug(spec.grid[k].values[idx[k]]);
      }
      char num[16];
      std::snprintf(num, sizeof num, "%04zu_", runs.size());
      r.dir = "runs/" + std::string(num) + name + "_seed" + std::to_string(seed);
      r.argv = {emu, "run", spec.scenario, "--out", (fs::path(spec.out_dir) / r.dir).string(), "--no-plots", "--quiet",
                "--seed", std::to_string(seed)};
      for (const std::string& s : spec.sets) r.argv.insert(r.argv.end(), {"--set", s});
      for (std::size_t k = 0; k < spec.grid.size(); ++k) r.argv.insert(r.argv.end(), {"--set", spec.grid[k].key + "=" + r.values[k]});
      runs.push_back(std::move(r));
    }
    // Next combination, the last axis fastest.
    std::size_t k = spec.grid.size();
    while (k > 0) {
      --k;
      if (++idx[k] < spec.grid[k].values.size()) break;
      idx[k] = 0;
      if (k == 0) return runs;
    }
  }
}

void emit_sweep_jobs(const SweepSpec& spec, const std::string& jobs_file) {
  const std::vector<SweepRun> runs = plan_sweep(spec);
  fs::create_directories(spec.out_dir);
  write_whole_file(spec.out_dir + "/sweep_plan.json", plan_json(spec, runs).dump(2) + "\n");
  std::string t;
  for (const SweepRun& r : runs) {
    t += command_line(r.argv) + " > " + shell_quote((fs::path(spec.out_dir) / r.dir).string() + ".log") + " 2>&1\n";
  }
  write_whole_file(jobs_file, t);
  fs::create_directories(fs::path(spec.out_dir) / "runs");
  std::printf("%zu runs planned: commands in %s, plan in %s/sweep_plan.json; merge with visforce-emu sweep-merge %s\n",
              runs.size(), jobs_file.c_str(), spec.out_dir.c_str(), spec.out_dir.c_str());
}

int run_sweep(const SweepSpec& spec) {
  const std::vector<SweepRun> runs = plan_sweep(spec);
  fs::create_directories(fs::path(spec.out_dir) / "runs");
  write_whole_file(spec.out_dir + "/sweep_plan.json", plan_json(spec, runs).dump(2) + "\n");
  const int jobs = spec.jobs > 0 ? spec.jobs : usable_cpus();
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::vector<ProcessJob> procs;
  for (const SweepRun& r : runs) {
    fs::remove_all(fs::path(spec.out_dir) / r.dir);
    procs.push_back({r.argv, (fs::path(spec.out_dir) / r.dir).string() + ".log"});
  }
  std::size_t done = 0, failed_to_run = 0;
  run_processes(procs, jobs, [&](std::size_t i, int code) {
    ++done;
    if (code != 0) {
      ++failed_to_run;
      std::fprintf(stderr, "visforce-emu sweep: %s exited with %d (see %s.log)\n", runs[i].dir.c_str(), code, runs[i].dir.c_str());
    }
    if (spec.progress) std::fprintf(stderr, "[sweep] %zu/%zu done, %.0f s\n", done, runs.size(), elapsed());
  });
  const int missing = merge_sweeps({spec.out_dir}, spec.out_dir, spec.plots);
  std::printf("%zu runs in %.1f s on %d jobs; %s/sweep.csv\n", runs.size(), elapsed(), jobs, spec.out_dir.c_str());
  return std::max(missing, static_cast<int>(failed_to_run));
}

int merge_sweeps(const std::vector<std::string>& dirs, const std::string& out_dir, bool plots) {
  std::vector<std::string> keys;
  std::vector<Row> rows;
  int missing = 0;
  for (const std::string& d : dirs) {
    const std::string path = d + "/sweep_plan.json";
    std::ifstream f(path);
    if (!f) throw ScenarioError("sweep-merge: " + path + ": no sweep plan (made by visforce-emu sweep or --emit-jobs)");
    Json plan;
    try {
      plan = Json::parse(f);
    } catch (const std::exception& e) {
      throw ScenarioError("sweep-merge: " + path + ": " + e.what());
    }
    const auto k = plan["grid"].get<std::vector<std::string>>();
    if (keys.empty()) keys = k;
    if (k != keys) throw ScenarioError("sweep-merge: " + path + ": another grid than the first folder's");
    for (const Json& run : plan["runs"]) {
      Row r = read_row(d, run);
      if (d != out_dir) r.dir = (fs::path(d) / r.dir).string();
      if (r.outcome == "missing") {
        ++missing;
        std::fprintf(stderr, "visforce-emu: %s\n", r.reason.c_str());
      }
      rows.push_back(std::move(r));
    }
  }
  fs::create_directories(out_dir);
  write_csv(out_dir + "/sweep.csv", keys, rows);
  print_table(keys, rows);
  if (missing > 0) std::printf("%d of %zu runs have no summary\n", missing, rows.size());
  if (plots) plot(out_dir);
  return missing;
}

}  // namespace visforce::emu
