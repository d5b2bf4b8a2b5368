// visforce-emu: the host emulator's command line (docs/user-guide.md).
//
//   visforce-emu run SCENARIO.toml --out DIR [--realtime] [--seed N] [--set key=value ...]
//                    [--fault KIND[:ARGS][@FROM[-TO]] ...]
//                    [--frames [--frames-every N] [--frames-from S] [--frames-to S]]
//   visforce-emu check SCENARIO.toml [--set key=value ...]
//   visforce-emu sweep SCENARIO.toml --grid KEY=V1,V2,... [--grid ...] --seeds A-B --out DIR [-j N]
//                      [--set key=value ...] [--emit-jobs FILE] [--no-plots]
//   visforce-emu sweep-merge DIR... [--out DIR] [--no-plots]
//   visforce-emu campaign --runs N --seed S --out DIR [-j N] [--scenarios GLOB] [--keep-all]
//
// Exit status: 0 when the run finished and wrote its outputs (whatever the task's outcome,
// which summary.json and the last line report), 2 for a usage or scenario error, 1 otherwise;
// 130 (SIGINT) or 143 (SIGTERM) for an interrupted run, which still flushes its logs and writes
// its summary (outcome "interrupted"). A second signal ends the process at once. sweep and
// sweep-merge: 0 when every run left a summary, 1 otherwise, 2 for a usage or scenario error.
// campaign: 0 when every run kept every invariant, 1 otherwise, 2 for a usage or scenario error.

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>

#include "faults/fault_spec.hpp"
#include "runner/campaign.hpp"
#include "runner/firmware_setup.hpp"
#include "runner/run.hpp"
#include "runner/scenario.hpp"
#include "runner/sweep.hpp"
#include "runner/world.hpp"

namespace {

std::atomic<int> g_interrupt{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_interrupt(int sig) { g_interrupt.store(sig, std::memory_order_relaxed); }

// SIGINT and SIGTERM ask the run to stop cleanly; SA_RESETHAND: the second one kills.
void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int check(const std::string& path, const std::vector<std::string>& sets) {
  using namespace visforce;
  const emu::Scenario s = emu::load_scenario(path, sets);
  emu::ImageWindow w;
  const emu::FirmwareSetup f = emu::make_firmware_setup(s, w, -200.0);
  std::printf("%s: %s\n", s.name.c_str(), s.description.c_str());
  std::printf("  book: %s\n", s.book.c_str());
  std::printf("  subtasks: %d, main: '%s'", f.program->subtask_count, f.main_title.c_str());
  if (f.normal_axis >= 0) std::printf(" (force %.1f N along %c)", f.desired_force_n, "xyz"[f.normal_axis]);
  std::printf("\n");
  const partitions::SkillRegistry reg = partitions::builtin_skills();
  for (int i = 0; i < f.program->subtask_count; ++i) {
    const tff::SubtaskSpec& sp = f.program->subtasks[i];
    const partitions::SkillId id = partitions::skill_for(sp);
    std::printf("  [%d] %s: task frame %s, frame at %s", i, sp.title.c_str(), tff::to_string(sp.relation),
                partitions::to_string(f.config.frame_origin[i]));
    if (id != partitions::SkillId::none) {
      std::printf(", skill %s (%s)", partitions::to_string(id), reg.find(id) ? "available" : "NOT AVAILABLE");
    }
    std::printf("\n");
  }
  // The workpiece: what was done building it, what its outline is made of.
  emu::WorkpieceReport report;
  const std::optional<emu::Workpiece> wp = emu::make_workpiece(s, &report);
  if (wp) {
    std::printf("  workpiece: %s, %.1f mm high, at [%.1f, %.1f, %.1f] mm, yaw %.1f°\n", wp->name.c_str(), wp->height,
                s.workpiece.position_mm.x(), s.workpiece.position_mm.y(), s.workpiece.position_mm.z(), s.workpiece.yaw_deg);
    for (const std::string& n : report.notes) std::printf("    %s\n", n.c_str());
    // Where the tool goes round it: the reach the robot needs (its first axis is abs z).
    if (wp->outline.segment_count() > 0) {
      const Pose T_abs_wp = s.workpiece.T_abs_wp();
      double r_lo = 1e300, r_hi = 0.0;
      Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
      for (double at = 0.0; at < wp->outline.length(); at += 1.0) {
        const emu::ContourPoint cp = wp->outline.at_arc_length(at);
        const Vec2 c = cp.point + s.tool.contact.radius * cp.normal;
        const Vec3 p = T_abs_wp * Vec3(c.x(), c.y(), 0.0);
        r_lo = std::min(r_lo, p.head<2>().norm());
        r_hi = std::max(r_hi, p.head<2>().norm());
        lo = lo.cwiseMin(p.head<2>());
        hi = hi.cwiseMax(p.head<2>());
      }
      std::printf("    tool path in abs: x %.0f..%.0f mm, y %.0f..%.0f mm, %.0f..%.0f mm from the robot's first axis\n",
                  lo.x(), hi.x(), lo.y(), hi.y(), r_lo, r_hi);
    }
    for (std::size_t i = 0; i < report.features.size(); ++i) {
      std::printf(i == 0 ? "    outline: %s\n" : "      %s\n", report.features[i].c_str());
    }
  } else {
    std::printf("  workpiece: %s\n", s.workpiece.type.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"visforce-emu: the firmware partitions closed-loop against a simulated KUKA361, tool, workpiece, camera and F/T sensor"};
  app.require_subcommand(1);

  std::string scenario, out;
  std::vector<std::string> sets, faults;
  bool realtime = false, board_budgets = false, no_plots = false, quiet = false;
  std::uint64_t seed = 0;
  std::uint32_t extra_control = 0, extra_vision = 0;
  std::string record_io;
  visforce::emu::FrameOptions frames;
  CLI::App* run = app.add_subcommand("run", "run a scenario and write summary.json, CSV logs, can.log and plots into DIR");
  run->add_option("scenario", scenario, "scenario file (host_emu/scenarios/*.toml)")->required();
  run->add_option("--out", out, "output directory (created)")->required();
  run->add_flag("--realtime", realtime, "partitions on periodic threads at their rates (default: lockstep, simulated time)");
  run->add_flag("--board-budgets", board_budgets,
                "judge cycles against the board's cycle budgets in real time too (default there: the host deadline; "
                "docs/timing.md)");
  CLI::Option* seed_opt = run->add_option("--seed", seed, "random seed (camera and force noise, CAN faults); default: scenario.seed");
  run->add_option("--set", sets, "override any scenario value: key=value (TOML value); task.<axis>.<field>=v edits the main subtask");
  run->add_option("--fault", faults,
                  "inject a fault: KIND[:ARGS][@FROM[-TO]], e.g. can_drop:0.05, ft_stuck@3, cam_black@4-6, "
                  "overload:control.hybrid_controller=300@2-4 (docs/user-guide.md, Faults); repeatable");
  run->add_flag("--no-plots", no_plots, "do not run the plot script");
  run->add_flag("--quiet", quiet, "no progress line");
  run->add_option("--extra-control-us", extra_control, "lockstep: extra execution time charged to every control step");
  run->add_option("--extra-vision-us", extra_vision, "lockstep: extra execution time charged to every vision step");
  run->add_option("--record-io", record_io, "lockstep: record the partitions' HAL calls and outputs into this folder (docs/timing.md, PIL)");
  CLI::Option* frames_opt = run->add_flag("--frames", frames.enabled,
                                          "lockstep: write the vision partition's images and results into DIR/frames, "
                                          "outline.csv, and plot frames.png and top_view.gif (docs/user-guide.md)");
  run->add_option("--frames-every", frames.every, "--frames: write every N-th image (default 1)")
      ->needs(frames_opt)
      ->check(CLI::Range(1u, 1000000u));
  run->add_option("--frames-from", frames.from_s, "--frames: only images exposed at or after S seconds")->needs(frames_opt);
  run->add_option("--frames-to", frames.to_s, "--frames: only images exposed before S seconds")->needs(frames_opt);

  std::string check_scenario;
  std::vector<std::string> check_sets;
  CLI::App* chk = app.add_subcommand("check", "load a scenario and its program and list its subtasks and skills");
  chk->add_option("scenario", check_scenario, "scenario file")->required();
  chk->add_option("--set", check_sets, "overrides, as for run");

  visforce::emu::SweepSpec sweep;
  std::vector<std::string> sweep_grid;
  std::string sweep_seeds = "1", emit_jobs;
  bool sweep_no_plots = false;
  CLI::App* sw = app.add_subcommand("sweep", "run every combination of a grid of scenario values over a range of seeds, in "
                                             "parallel; DIR/sweep.csv, plots and a table (docs/user-guide.md, Sweeps)");
  sw->add_option("scenario", sweep.scenario, "scenario file")->required();
  sw->add_option("--grid", sweep_grid, "KEY=V1,V2,...: a scenario key and its values (repeatable; every combination runs)")
      ->required();
  sw->add_option("--seeds", sweep_seeds, "seed range A-B (default 1)");
  sw->add_option("--out", sweep.out_dir, "output directory (created)")->required();
  sw->add_option("-j,--jobs", sweep.jobs, "runs at a time (default: the number of CPUs)")->check(CLI::Range(1, 4096));
  sw->add_option("--set", sweep.sets, "overrides for every run, as for run");
  sw->add_option("--emit-jobs", emit_jobs, "write one command line per run into FILE instead of running them");
  sw->add_flag("--no-plots", sweep_no_plots, "do not plot the metrics");
  sw->add_flag("--quiet", quiet, "no progress lines");
  std::vector<std::string> merge_dirs;
  std::string merge_out;
  bool merge_no_plots = false;
  CLI::App* mg = app.add_subcommand("sweep-merge", "collect the results of sweep folders (e.g. run from --emit-jobs) into one "
                                                   "sweep.csv");
  mg->add_option("dirs", merge_dirs, "sweep folders (each with its sweep_plan.json)")->required();
  mg->add_option("--out", merge_out, "where sweep.csv goes (default: the first folder)");
  mg->add_flag("--no-plots", merge_no_plots, "do not plot the metrics");

  visforce::emu::CampaignSpec campaign;
  CLI::App* cp = app.add_subcommand("campaign", "seeded random fault campaign: scenarios, seeds and one to three faults per run, "
                                                "judged on invariants of the logs (docs/safety.md, Fault campaign)");
  cp->add_option("--runs", campaign.runs, "number of runs")->required()->check(CLI::Range(1, 10'000'000));
  cp->add_option("--seed", campaign.seed, "campaign seed (the same seed gives the same runs)")->required();
  cp->add_option("--out", campaign.out_dir, "output directory (created)")->required();
  cp->add_option("-j,--jobs", campaign.jobs, "runs at a time (default: the number of CPUs)")->check(CLI::Range(1, 4096));
  cp->add_option("--scenarios", campaign.scenarios, "glob(s) on host_emu/scenarios file names, comma-separated (default: all)");
  cp->add_option("--timeout", campaign.timeout_s, "wall seconds per run before it counts as a hang (default 300)")
      ->check(CLI::PositiveNumber);
  cp->add_flag("--keep-all", campaign.keep_all, "keep the outputs of the runs that kept every invariant too");
  cp->add_flag("--quiet", quiet, "no progress lines");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*chk) return check(check_scenario, check_sets);
    if (*sw) {
      for (const std::string& g : sweep_grid) sweep.grid.push_back(visforce::emu::parse_sweep_axis(g));
      std::tie(sweep.seed_from, sweep.seed_to) = visforce::emu::parse_seed_range(sweep_seeds);
      sweep.plots = !sweep_no_plots;
      sweep.progress = !quiet;
      if (!emit_jobs.empty()) {
        visforce::emu::emit_sweep_jobs(sweep, emit_jobs);
        return 0;
      }
      return visforce::emu::run_sweep(sweep) == 0 ? 0 : 1;
    }
    if (*cp) {
      campaign.progress = !quiet;
      return visforce::emu::run_campaign(campaign) == 0 ? 0 : 1;
    }
    if (*mg) {
      return visforce::emu::merge_sweeps(merge_dirs, merge_out.empty() ? merge_dirs.front() : merge_out, !merge_no_plots) == 0 ? 0 : 1;
    }
    std::vector<std::string> overrides;
    for (const std::string& f : faults) {
      const std::vector<std::string> o = visforce::emu::fault_overrides(f);
      overrides.insert(overrides.end(), o.begin(), o.end());
    }
    overrides.insert(overrides.end(), sets.begin(), sets.end());
    const visforce::emu::Scenario s = visforce::emu::load_scenario(scenario, overrides);
    visforce::emu::RunOptions opt;
    opt.out_dir = out;
    opt.realtime = realtime;
    opt.board_budgets = board_budgets;
    if (*seed_opt) opt.seed = seed;
    opt.plots = !no_plots;
    opt.progress = !quiet;
    opt.control_extra_us = extra_control;
    opt.vision_extra_us = extra_vision;
    opt.interrupt = &g_interrupt;
    install_interrupt_handlers();
    opt.record_io_dir = record_io;
    opt.frames = frames;
    const visforce::emu::RunOutcome r = visforce::emu::run_scenario(s, opt);
    const auto& j = r.summary;
    std::printf("%s: %s (%s); %.1f s simulated in %.2f s (%.0fx real time); distance %.0f mm",
                s.name.c_str(), r.outcome.c_str(), r.reason.c_str(), j["sim_time_s"].get<double>(),
                j["wall_time_s"].get<double>(), j["realtime_factor"].get<double>(), j["distance_mm"].get<double>());
    if (j["force"]["samples"].get<std::uint64_t>() > 0) {
      std::printf("; force mean %.1f N (desired %.0f N), rms error %.1f N, contact lost %.2f s",
                  j["force"]["mean_N"].get<double>(), j["force"]["desired_N"].get<double>(),
                  j["force"]["rms_error_N"].get<double>(), j["force"]["contact_lost_s"].get<double>());
    }
    std::printf("\n  outputs in %s\n", out.c_str());
    if (r.outcome == "interrupted") return 128 + g_interrupt.load();
    return 0;
  } catch (const visforce::emu::FaultError& e) {
    std::fprintf(stderr, "visforce-emu: %s\n", e.what());
    return 2;
  } catch (const visforce::emu::ScenarioError& e) {
    std::fprintf(stderr, "visforce-emu: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "visforce-emu: error: %s\n", e.what());
    return 1;
  }
}
