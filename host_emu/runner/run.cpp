#include "runner/run.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>

#include "hal/posix/cpu_affinity.hpp"
#include "hal/posix/memory_lock.hpp"
#include "hal/posix/periodic.hpp"
#include "hal/posix/posix_clock.hpp"
#include "partitions/control_partition.hpp"
#include "partitions/vision_partition.hpp"
#include "pil/io_recorder.hpp"
#include "runner/emu_hal.hpp"
#include "runner/firmware_setup.hpp"
#include "runner/frame_log.hpp"
#include "runner/recorder.hpp"
#include "runner/skill_settings.hpp"
#include "runner/start_pose.hpp"
#include "runner/whole_file.hpp"
#include "runner/world.hpp"
#include "core/units.hpp"
#include "safety/supervisor.hpp"
#include "tff/text.hpp"

#ifndef VISFORCE_SCRIPTS_DIR
#define VISFORCE_SCRIPTS_DIR "tools/scripts"
#endif

namespace visforce::emu {

namespace {

using Clock = std::chrono::steady_clock;
using partitions::ControlPhase;
using partitions::StopReason;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct HostTiming {
  SeriesStats control_us, vision_us;
  std::uint64_t control_misses = 0, vision_misses = 0;
  std::uint64_t control_missed_releases = 0, vision_missed_releases = 0;
  // Real time: activation lateness (woke − release, µs) of every activation, kept in buffers
  // reserved before the threads start (no allocation while they run).
  std::vector<TimeUs> control_lateness, vision_lateness;
  std::string control_scheduling, vision_scheduling;  ///< the threads' policy ("SCHED_FIFO priority 50", or why not)
  std::string memory_lock;  ///< what hal::posix::lock_memory_for_realtime() did
  hal::posix::HostStallRecord stalls;  ///< the pauses of emulated time (real time)
  double stall_pause_ms = 0.0;
};

// The CPU the real-time threads share: the scenario's, or the last one this process may use.
int realtime_cpu(int wanted) {
  const std::vector<int> cpus = hal::posix::allowed_cpus();
  if (wanted < 0) return cpus.empty() ? -1 : cpus.back();
  if (std::find(cpus.begin(), cpus.end(), wanted) == cpus.end()) {
    std::string list;
    for (int c : cpus) list += (list.empty() ? "" : " ") + std::to_string(c);
    throw ScenarioError("runner.realtime_cpu = " + std::to_string(wanted) + ": this process may run on CPUs " + list +
                        " only");
  }
  return wanted;
}

// p50 / p99 / max of a sample (nearest rank); zeros for none.
nlohmann::ordered_json lateness_json(std::vector<TimeUs> v) {
  if (v.empty()) return {{"samples", 0}, {"p50", 0}, {"p99", 0}, {"max", 0}};
  std::sort(v.begin(), v.end());
  auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, k > 0 ? k - 1 : 0)];
  };
  return {{"samples", v.size()}, {"p50", rank(0.50)}, {"p99", rank(0.99)}, {"max", v.back()}};
}

// Per-stage statistics of a partition's monitor (timing.<partition>.stages).
template <class Stage>
nlohmann::ordered_json stage_json(const rt::PartitionMonitor<Stage>& m) {
  nlohmann::ordered_json j;
  for (std::size_t i = 0; i < m.kStages; ++i) {
    const rt::StageStats& st = m.stage(i);
    j[m.budget().stages[i].name] = {{"budget_us", m.budget().stages[i].budget_us},
                                    {"count", st.count()},
                                    {"min_us", st.min_us()},
                                    {"max_us", st.max_us()},
                                    {"mean_us", st.mean_us()},
                                    {"rms_us", st.rms_us()},
                                    {"overruns", st.overruns()}};
  }
  return j;
}

// The scenario's injected stage times and the command line's extras, by stage index.
TimingInjection injection_from(const Scenario& s, const RunOptions& opt) {
  TimingInjection inj;
  auto index_of = [](const auto& budget, const std::string& name) -> std::size_t {
    for (std::size_t i = 0; i < budget.kStages; ++i) {
      if (name == budget.stages[i].name) return i;
    }
    throw ScenarioError("timing.inject: no stage '" + name + "'");
  };
  for (const auto& [name, us] : s.timing.control_us) {
    inj.control_us[index_of(rt::kControlBudget, name)] = static_cast<std::uint32_t>(std::llround(us));
  }
  for (const auto& [name, us] : s.timing.vision_us) {
    inj.vision_us[index_of(rt::kVisionBudget, name)] = static_cast<std::uint32_t>(std::llround(us));
  }
  // --extra-control-us / --extra-vision-us: stages every cycle runs.
  inj.control_us[static_cast<std::size_t>(rt::ControlStage::outputs)] += opt.control_extra_us;
  inj.vision_us[static_cast<std::size_t>(rt::VisionStage::grab)] += opt.vision_extra_us;
  inj.from_us = static_cast<TimeUs>(std::llround(s.timing.from_s * 1e6));
  if (std::isfinite(s.timing.to_s)) inj.to_us = static_cast<TimeUs>(std::llround(s.timing.to_s * 1e6));
  return inj;
}

// What makes a partition's cycle late (docs/timing.md, "What is judged"): the board's cycle
// budgets where the stage times are board times (lockstep's charged costs), the deadline where
// they are the host's own (real time), unless the scenario or --board-budgets says otherwise.
rt::TimingJudge timing_judge(const Scenario& s, const RunOptions& opt) {
  if (opt.board_budgets || s.firmware.timing_judge == "cycle_budget") return rt::TimingJudge::cycle_budget;
  if (s.firmware.timing_judge == "deadline") return rt::TimingJudge::deadline;
  return opt.realtime ? rt::TimingJudge::deadline : rt::TimingJudge::cycle_budget;
}

// The depth of the work plane on the camera's optical axis at the start (what the firmware is
// told when the calibration gives no contour depth: the working distance measured at set-up).
double start_contour_depth(const Scenario& s, const World& w) {
  if (!s.camera.present()) return -200.0;
  double plane_z = s.workpiece.position_mm.z();
  if (w.workpiece() != nullptr) plane_z += w.workpiece()->height;
  const Pose& T = w.state().T_abs_cam;
  const Vec3 o = T.translation();
  const Vec3 d = -T.linear().col(2);  // the scene lies along −z of the camera
  if (std::fabs(d.z()) < 1e-6) return -200.0;
  const double lambda = (plane_z - o.z()) / d.z();
  if (!(lambda > 0.0)) return -200.0;
  return -lambda;
}

class Emulation {
 public:
  Emulation(const Scenario& s, const RunOptions& opt) : s_(s), opt_(opt) {
    std::filesystem::create_directories(opt.out_dir);
    // The start: the tool pose of the scenario, reached by the TRUE robot.
    const std::optional<Workpiece> wp = make_workpiece(s);
    const Pose T_abs_tool = start_tool_pose(s, wp ? &*wp : nullptr);
    const robot::Kuka361 truth(s.robot.joint_signs);
    const Pose T_abs_ee = T_abs_tool * s.tool.T_ee_tcp().inverse();
    const IkResult ik = solve_ik_robust(truth, T_abs_ee, s.start.has_seed ? std::optional<JointVec>(s.start.q_seed) : std::nullopt);
    if (!ik.ok) {
      throw ScenarioError(s.file + ": the start pose (tool at " + std::to_string(T_abs_tool.translation().x()) + ", " +
                          std::to_string(T_abs_tool.translation().y()) + ", " + std::to_string(T_abs_tool.translation().z()) +
                          " mm) has no joint solution inside the joint ranges");
    }
    // A contour is followed with the camera ahead: the flange turns with the direction of
    // travel, by a full turn per lap (left for the object on the left, right when reversed).
    const double lap_turn = s.start.mode == "contour" ? (s.start.reverse ? -kTwoPi : kTwoPi) : 0.0;
    q0_ = start_joints_for_turn(truth, T_abs_ee, ik.q, lap_turn);
    apply_skill_settings(s.firmware.skills, s.file);
    world_ = std::make_unique<World>(s, q0_);
    dev_ = std::make_unique<EmuDevices>(s, *world_);
    world_->faults().attach(dev_->bus(), "firmware", dev_->sensor_node(), "schunk");
    const double lap_path_mm = wp ? offset_path_length(wp->outline, s.tool.contact.radius) : 0.0;
    setup_ = make_firmware_setup(s, world_->window(), start_contour_depth(s, *world_), lap_path_mm);
    setup_.config.timing.judge = timing_judge(s, opt);
    ch_ = std::make_unique<partitions::Channels>();
    if (!opt.record_io_dir.empty()) {
      if (opt.realtime) throw ScenarioError("--record-io records lockstep runs only");
      const auto period_us = [](double hz) { return static_cast<std::uint32_t>(std::llround(1e6 / hz)); };
      io_ = std::make_unique<pil::IoRecorder>(
          opt.record_io_dir, dev_->hal(), setup_.config, setup_.devices,
          pil::RecordingInfo{s.name, period_us(setup_.config.control.rate_hz), period_us(setup_.config.vision.rate_hz)});
    }
    control_ = std::make_unique<partitions::ControlPartition>(io_ ? io_->control_hal() : dev_->hal(), *ch_, setup_.config, setup_.devices);
    hal::Hal& vision_hal = io_ ? io_->vision_hal() : dev_->hal();
    if (opt.frames.enabled) {
      // --frames: the vision partition's grabber is the tap, which copies what it acquires.
      frame_tap_ = std::make_unique<FrameTap>(vision_hal.frame_grabber);
      tapped_hal_ = std::make_unique<hal::Hal>(hal::Hal{vision_hal.clock, vision_hal.can, vision_hal.analog_out,
                                                        vision_hal.encoders, vision_hal.digital_io, *frame_tap_,
                                                        vision_hal.watchdog, vision_hal.stage_clock});
    }
    vision_ = std::make_unique<partitions::VisionPartition>(tapped_hal_ ? *tapped_hal_ : vision_hal, *ch_, setup_.config);
    rec_ = std::make_unique<Recorder>(opt.out_dir, s, setup_, *ch_);
    if (opt.frames.enabled) {
      frames_ = std::make_unique<FrameLog>(opt.out_dir, opt.frames, s, setup_.config, *world_, *frame_tap_);
      rec_->attach_frames(frames_.get());
    }
    dev_->stage_clock().inject = injection_from(s, opt);
    dev_->stage_clock().set_simulated(!opt.realtime);
    control_period_us_ = static_cast<TimeUs>(std::llround(1e6 / setup_.config.control.rate_hz));
    vision_period_s_ = 1.0 / setup_.config.vision.rate_hz;
    const double frame_period_s = 1.0 / world_->camera().frame_rate_hz;
    grab_us_ = static_cast<TimeUs>(std::llround((std::isfinite(s.runner.grab_ms) ? s.runner.grab_ms * 1e-3 : frame_period_s) * 1e6));
    delay_us_ = static_cast<TimeUs>(std::llround(
        (std::isfinite(s.runner.vision_delay_ms) ? s.runner.vision_delay_ms * 1e-3 : 2.0 * vision_period_s_) * 1e6));
    if (delay_us_ < grab_us_) throw ScenarioError(s.file + ": runner.vision_delay_ms is shorter than the grab time");
    frame_period_s_ = frame_period_s;
    field_half_us_ = static_cast<TimeUs>(std::llround(0.5 * world_->camera().field_interval_s * 1e6));
    camera_offset_us_ = s.camera.interlace ? field_half_us_ : 0;
    dev_->set_can_log([this](const hal::CanFrame& f, TimeUs t) { rec_->can_ring().push(CanLogRecord{f}, t); });
  }

  RunOutcome run() {
    const auto t0 = Clock::now();
    if (opt_.realtime) {
      run_realtime();
    } else {
      run_lockstep();
    }
    if (io_) io_->finish();
    wall_s_ = seconds_since(t0);
    rec_->finish();
    if (frames_) frames_->finish();
    RunOutcome out = summarise();
    write_json(opt_.out_dir + "/summary.json", out.summary);
    write_host_timing();
    return out;
  }

 private:
  // ---- camera timing: frame k is exposed at exposure(k) ----
  // Frame k is exposed at exposure(k) (the middle of its exposure; with interlace the first
  // field is half a field interval earlier, so the first frame waits for it); the vision step k
  // runs `delay` after the k-th vision period's exposure.
  TimeUs exposure(std::int64_t k) const {
    return camera_offset_us_ + static_cast<TimeUs>(std::llround(static_cast<double>(k) * frame_period_s_ * 1e6));
  }
  TimeUs vision_time(std::int64_t k) const {
    return camera_offset_us_ + static_cast<TimeUs>(std::llround(static_cast<double>(k) * vision_period_s_ * 1e6)) + delay_us_;
  }

  void push_world_record(TimeUs t) {
    const WorldState& w = world_->state();
    WorldRecord r;
    r.t_us = t;
    r.tool = w.T_abs_tool.translation();
    r.tool_nominal = w.T_abs_tool_nominal.translation();
    r.cam = w.T_abs_cam.translation();
    double plane_z = s_.workpiece.position_mm.z() + (world_->workpiece() ? world_->workpiece()->height : 0.0);
    const Vec3 d = -w.T_abs_cam.linear().col(2);
    const double lambda = std::fabs(d.z()) > 1e-6 ? (plane_z - r.cam.z()) / d.z() : 0.0;
    r.axis_point = r.cam + lambda * d;
    r.F_abs = w.contact.W_abs.head<3>();
    r.normal_force = w.contact.lateral ? w.contact.normal_force : (w.contact.vertical ? w.contact.W_abs(2) : 0.0);
    r.tangential_force = w.contact.planar.tangential_force;
    r.lateral = w.contact.lateral;
    r.vertical = w.contact.vertical;
    r.path_error_mm = world_->path_error_mm(r.tool);
    r.contact_s = w.contact.planar.contact.s;
    // The tool-centre path is the outline offset by r_t: κ_path = κ / (1 + r_t κ) (0 at a
    // vertex, where the path is an arc of radius r_t: κ = 1/r_t).
    const double k = w.contact.planar.contact.curvature;
    const double rt = s_.tool.contact.radius;
    r.kappa_path = !w.contact.lateral ? 0.0 : (std::isfinite(k) ? k / (1.0 + rt * k) : (k > 0.0 ? 1.0 / rt : 0.0));
    r.powered = w.powered;
    rec_->world_ring().push(r, t);
  }

  // The camera's events up to t (both schedulers): the first field's pose, a frame complete in
  // the grabber, the next frame rendered once the grabber has a buffer for it.
  struct CameraState {
    std::int64_t field_k = 0, render_k = 0, complete_k = 0;
    Pose first_field_pose = Pose::Identity();
  };
  void service_camera(TimeUs t, CameraState& c) {
    const bool interlaced = s_.camera.interlace;
    while (interlaced && exposure(c.field_k) - field_half_us_ <= t) {
      c.first_field_pose = world_->state().T_abs_cam;
      ++c.field_k;
    }
    const ImageWindow& w = world_->window();
    if (c.complete_k < c.render_k && exposure(c.complete_k) + grab_us_ <= t) {
      if (!world_->faults().camera().drop_frame(exposure(c.complete_k))) {  // cam_drop: the grabber loses it
        dev_->frames().complete_grab(exposure(c.complete_k), static_cast<std::uint16_t>(w.width),
                                     static_cast<std::uint16_t>(w.height), static_cast<std::uint32_t>(w.width));
      }
      ++c.complete_k;
    }
    if (c.render_k == c.complete_k && exposure(c.render_k) + (interlaced ? field_half_us_ : 0) <= t) {
      const Pose now_pose = world_->state().T_abs_cam;
      world_->render(dev_->frames().grab_target(), w.width, interlaced ? c.first_field_pose : now_pose, now_pose,
                     interlaced);
      if (frame_tap_) frame_tap_->note_render(exposure(c.render_k), now_pose);
      ++c.render_k;
    }
  }
  TimeUs next_camera_event(const CameraState& c) const {
    TimeUs next = INT64_MAX;
    if (s_.camera.interlace) next = std::min(next, exposure(c.field_k) - field_half_us_);
    if (c.complete_k < c.render_k) next = std::min(next, exposure(c.complete_k) + grab_us_);
    if (c.render_k == c.complete_k) next = std::min(next, exposure(c.render_k) + (s_.camera.interlace ? field_half_us_ : 0));
    return next;
  }

  bool terminal(const partitions::ControlStatus& st) const {
    return st.phase == ControlPhase::finished || st.phase == ControlPhase::stopped || st.phase == ControlPhase::error;
  }

  void progress(double sim_s, double wall_s, double distance_mm, bool final_line) {
    if (!opt_.progress || wall_s < 2.0) return;
    if (!final_line && wall_s - last_progress_wall_ < 1.0) return;
    last_progress_wall_ = wall_s;
    const bool tty = isatty(2) != 0;
    std::fprintf(stderr, "%s[%s] t = %.1f / %.0f s, distance %.0f mm, %.1fx real time%s", tty ? "\r" : "",
                 s_.name.c_str(), sim_s, s_.runner.duration_s, distance_mm, sim_s / std::max(wall_s, 1e-9),
                 tty && !final_line ? "   " : "\n");
    std::fflush(stderr);
  }

  void run_lockstep() {
    const TimeUs end_limit = static_cast<TimeUs>(std::llround(s_.runner.duration_s * 1e6));
    const TimeUs tick = static_cast<TimeUs>(std::llround(1e6 / s_.runner.physics_rate_hz));
    const auto wall0 = Clock::now();
    TimeUs t = 0;
    TimeUs next_tick = 0, next_control = 0, apply_at = -1;
    std::int64_t vision_k = 0;
    CameraState cam;
    const bool camera = world_->has_camera();
    TimeUs end_at = end_limit;
    bool ending = false;
    dev_->clock().set(0);
    for (;;) {
      // The next event (all event times are handled as "due when <= t").
      TimeUs next = std::min(next_tick, next_control);
      if (apply_at >= 0) next = std::min(next, apply_at);
      next = std::min(next, dev_->next_can_event());
      if (camera) next = std::min({next, next_camera_event(cam), vision_time(vision_k)});
      t = std::max(next, t);
      if (t > end_at) break;
      dev_->clock().set(t);
      world_->advance_to(t);
      const bool apply = apply_at >= 0 && t >= apply_at;
      if (apply) apply_at = -1;
      dev_->sync(t, apply);
      dev_->run_can(t);
      if (camera) {
        service_camera(t, cam);
        if (vision_time(vision_k) <= t) {
          const auto h0 = Clock::now();
          if (io_) io_->begin_vision(t);
          vision_->step(t);
          if (io_) io_->end_vision(*vision_);
          host_.vision_us.add(seconds_since(h0) * 1e6);
          ++vision_k;
        }
      }
      if (next_control <= t) {
        const auto h0 = Clock::now();
        const std::uint64_t cycles = control_->monitor().cycles();
        if (io_) io_->begin_control(t);
        control_->step(t);
        if (io_) io_->end_control(*control_);
        host_.control_us.add(seconds_since(h0) * 1e6);
        // The references reach the servos when the cycle's charged execution ends (a slipped
        // release ran nothing and sends nothing new).
        if (control_->monitor().cycles() != cycles) apply_at = t + control_->last_cycle().duration_us;
        next_control += control_period_us_;
        push_world_record(t);
        rec_->drain();
        if (!ending && terminal(control_->status())) {
          ending = true;
          end_at = std::min(end_limit, t + static_cast<TimeUs>(std::llround(s_.runner.tail_s * 1e6)));
        }
        progress(static_cast<double>(t) * 1e-6, seconds_since(wall0), rec_->stats().distance_mm, false);
        if (interrupted()) break;
      }
      while (next_tick <= t) next_tick += tick;
    }
    sim_end_us_ = std::min(t, end_at);
    progress(static_cast<double>(sim_end_us_) * 1e-6, seconds_since(wall0), rec_->stats().distance_mm, true);
  }

  void run_realtime() {
    dev_->enable_can_locking();
    // Emulated time: the monotonic clock, held still while the host does not run the world
    // (docs/timing.md, "Host stalls").
    hal::posix::PausableTimeBase time_base(hal::posix::monotonic_now_us());
    dev_->clock().use_time_base(time_base);
    const int cpu = realtime_cpu(s_.runner.realtime_cpu);
    const TimeUs pause_beyond = static_cast<TimeUs>(std::llround(s_.runner.host_stall_pause_ms * 1e3));
    const TimeUs end_limit = static_cast<TimeUs>(std::llround(s_.runner.duration_s * 1e6));
    std::atomic<bool> stop_writer{false};
    std::mutex stats_mutex;
    SeriesStats control_measured, vision_measured;
    std::uint64_t control_over = 0, vision_over = 0;
    const double control_period = static_cast<double>(control_period_us_);
    const double vision_period = vision_period_s_ * 1e6;
    const bool camera = world_->has_camera();
    host_.control_lateness.reserve(static_cast<std::size_t>(s_.runner.duration_s * 1e6 / control_period) + 16);
    host_.vision_lateness.reserve(static_cast<std::size_t>(s_.runner.duration_s * 1e6 / vision_period) + 16);

    // The encoders and the sensor hold the initial state before any thread runs, as real ones
    // do at power-up: otherwise a control step scheduled before the world's first step reads
    // no encoders and trips the drives (encoder_error).
    dev_->sync(dev_->clock().now_us(), false);

    // The world at 1 kHz: physics, devices, CAN, camera.
    CameraState cam;
    TimeUs next_record = 0;
    hal::posix::PeriodicThread::Options wo;
    wo.name = "world";
    wo.period_us = static_cast<TimeUs>(std::llround(1e6 / s_.runner.physics_rate_hz));
    wo.fifo_priority = 60;
    wo.quiet = true;
    wo.cpu = cpu;
    wo.time_base = &time_base;
    wo.pause_beyond_us = pause_beyond;
    auto world_step = [&](const hal::Activation&) {
      const TimeUs t = dev_->clock().now_us();
      world_->advance_to(t);
      dev_->sync(t, true);
      {
        std::lock_guard<std::mutex> g(dev_->can_mutex());
        dev_->run_can(t);
      }
      if (camera) service_camera(t, cam);
      if (t >= next_record) {
        push_world_record(t);
        next_record += control_period_us_;
      }
    };
    hal::posix::PeriodicThread::Options co;
    co.name = "control";
    co.period_us = control_period_us_;
    co.fifo_priority = 50;
    co.quiet = true;
    co.cpu = cpu;
    co.time_base = &time_base;
    // The partitions get their release (the board's tick) besides the time they run at, so
    // that their monitors' deadlines include the activation lateness.
    auto control_step = [&](const hal::Activation& a) {
      const auto h0 = Clock::now();
      control_->step(dev_->clock().now_us(), a.release_us);
      const double us = seconds_since(h0) * 1e6;
      std::lock_guard<std::mutex> g(stats_mutex);
      if (host_.control_lateness.size() < host_.control_lateness.capacity()) {
        host_.control_lateness.push_back(a.woke_us - a.release_us);
      }
      control_measured.add(us);
      if (us > control_period || a.missed > 0) ++control_over;
    };
    hal::posix::PeriodicThread::Options vo;
    vo.name = "vision";
    vo.period_us = static_cast<TimeUs>(std::llround(vision_period));
    vo.fifo_priority = 40;
    vo.quiet = true;
    vo.cpu = cpu;
    vo.time_base = &time_base;
    auto vision_step = [&](const hal::Activation& a) {
      const auto h0 = Clock::now();
      vision_->step(dev_->clock().now_us(), a.release_us);
      const double us = seconds_since(h0) * 1e6;
      std::lock_guard<std::mutex> g(stats_mutex);
      if (host_.vision_lateness.size() < host_.vision_lateness.capacity()) {
        host_.vision_lateness.push_back(a.woke_us - a.release_us);
      }
      vision_measured.add(us);
      if (us > vision_period || a.missed > 0) ++vision_over;
    };
    host_.memory_lock = hal::posix::lock_memory_for_realtime();
    std::thread writer([&] {
      while (!stop_writer.load()) {
        rec_->drain();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
    {
      hal::posix::PeriodicThread world_thread(wo, world_step);
      hal::posix::PeriodicThread control_thread(co, control_step);
      hal::posix::PeriodicThread vision_thread(vo, vision_step);
      TimeUs end_at = end_limit;
      bool ending = false;
      const auto wall0 = Clock::now();
      for (;;) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        const TimeUs t = dev_->clock().now_us();
        partitions::ControlStatus st;
        const rt::ReadInfo info = ch_->status.read(st, t, INT64_MAX);
        if (!ending && info.status != rt::ReadStatus::no_data && terminal(st)) {
          ending = true;
          end_at = std::min(end_limit, t + static_cast<TimeUs>(std::llround(s_.runner.tail_s * 1e6)));
        }
        progress(static_cast<double>(t) * 1e-6, seconds_since(wall0), st.path_length_mm, false);
        if (t >= end_at || interrupted()) break;
      }
      control_thread.stop();
      vision_thread.stop();
      world_thread.stop();
      host_.control_scheduling = control_thread.scheduling_note();
      host_.vision_scheduling = vision_thread.scheduling_note();
      host_.control_missed_releases = control_thread.missed_releases();
      host_.vision_missed_releases = vision_thread.missed_releases();
      host_.stalls = time_base.stalls();
      host_.stall_pause_ms = s_.runner.host_stall_pause_ms;
      sim_end_us_ = dev_->clock().now_us();
      progress(static_cast<double>(sim_end_us_) * 1e-6, seconds_since(wall0), 0.0, true);
    }
    stop_writer.store(true);
    writer.join();
    host_.control_us = control_measured;
    host_.vision_us = vision_measured;
    host_.control_misses = control_over;
    host_.vision_misses = vision_over;
  }

  // Written under a temporary name and renamed: a reader sees the old file or the whole new one.
  static void write_json(const std::string& path, const nlohmann::ordered_json& j) {
    write_whole_file(path, j.dump(2) + "\n");
  }

  bool interrupted() {
    if (opt_.interrupt == nullptr || interrupt_signal_ != 0) return interrupt_signal_ != 0;
    interrupt_signal_ = opt_.interrupt->load(std::memory_order_relaxed);
    return interrupt_signal_ != 0;
  }

  void write_host_timing() {
    nlohmann::ordered_json j;
    j["mode"] = opt_.realtime ? "realtime" : "lockstep";
    j["note"] = "host wall-clock step times (not deterministic); summary.json timing.* in lockstep is the charged model";
    j["control"] = {{"steps", host_.control_us.n}, {"max_us", host_.control_us.max}, {"mean_us", host_.control_us.mean()}};
    j["vision"] = {{"steps", host_.vision_us.n}, {"max_us", host_.vision_us.max}, {"mean_us", host_.vision_us.mean()}};
    j["wall_time_s"] = wall_s_;
    write_json(opt_.out_dir + "/host_timing.json", j);
  }

  // timing.host_stalls: the times the host did not run the world for longer than the pause
  // limit, during which emulated time stood still (docs/timing.md, "Host stalls").
  nlohmann::ordered_json host_stalls_json() const {
    const hal::posix::HostStallRecord& r = host_.stalls;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < std::min<std::size_t>(r.count, hal::posix::HostStallRecord::kKept); ++i) {
      list.push_back({{"at_s", static_cast<double>(r.at_us[i]) * 1e-6}, {"ms", static_cast<double>(r.length_us[i]) * 1e-3}});
    }
    return {{"pause_beyond_ms", host_.stall_pause_ms},
            {"count", r.count},
            {"total_ms", static_cast<double>(r.total_us) * 1e-3},
            {"max_ms", static_cast<double>(r.max_us) * 1e-3},
            {"first", list}};
  }

  // timing.control / timing.vision: the partitions' own monitors (lockstep: the charged and
  // injected stage times of cost_model.hpp; real time: measured), the degradation, and in real
  // time the activation lateness.
  nlohmann::ordered_json timing_json() const {
    const RunStats& st = rec_->stats();
    const bool rt_mode = opt_.realtime;
    nlohmann::ordered_json timing;
    timing["model"] = rt_mode ? "measured on the host (stage times from the monotonic clock)"
                              : "lockstep: charged stage times (cost_model.hpp) plus injected ones";
    const rt::TimingJudge judge = setup_.config.timing.judge;
    timing["judge"] = rt::to_string(judge);
    timing["judged"] = judge == rt::TimingJudge::deadline
                           ? "a cycle is late when it ends more than a period after its release; the stage and cycle "
                             "times are reported beside the board's budgets (overruns, stage_overruns) without tripping"
                           : "a cycle is late when its execution time exceeds the board's cycle budget";
    const rt::ControlMonitor& cm = control_->monitor();
    const rt::VisionMonitor& vm = vision_->monitor();
    const hal::PartitionId pc = hal::PartitionId::control, pv = hal::PartitionId::vision;
    nlohmann::ordered_json c = {{"period_us", control_period_us_},
                                {"cycle_budget_us", cm.budget().cycle_budget_us},
                                {"steps", cm.cycles()},
                                {"max_us", cm.cycle().max_us()},
                                {"mean_us", cm.cycle().mean_us()},
                                {"deadline_misses", cm.deadline_misses() + (rt_mode ? host_.control_missed_releases : 0)},
                                {"overruns", cm.cycle().overruns()},
                                {"slips", cm.slips()},
                                {"stage_overruns", cm.stage_overruns()},
                                {"level", rt::to_string(control_->degradation().level())},
                                {"degraded_cycles", control_->degraded_cycles()},
                                {"degraded_at_s", st.control_events.degraded_at_s >= 0.0 ? nlohmann::ordered_json(st.control_events.degraded_at_s) : nlohmann::ordered_json()},
                                {"safe_stop_at_s", st.control_events.safe_stop_at_s >= 0.0 ? nlohmann::ordered_json(st.control_events.safe_stop_at_s) : nlohmann::ordered_json()},
                                {"injected_us", dev_->stage_clock().injected_us(pc)}};
    c["stages"] = stage_json(cm);
    if (rt_mode) {
      c["lateness_us"] = lateness_json(host_.control_lateness);
      c["scheduling"] = host_.control_scheduling;
      c["memory_lock"] = host_.memory_lock;
    }
    timing["control"] = c;
    nlohmann::ordered_json v = {{"period_us", std::llround(vision_period_s_ * 1e6)},
                                {"cycle_budget_us", vm.budget().cycle_budget_us},
                                {"steps", vm.cycles()},
                                {"frames", st.vision_records},
                                {"frames_skipped", vision_->frames_skipped()},
                                {"max_us", vm.cycle().max_us()},
                                {"mean_us", vm.cycle().mean_us()},
                                {"deadline_misses", vm.deadline_misses() + (rt_mode ? host_.vision_missed_releases : 0)},
                                {"overruns", vm.cycle().overruns()},
                                {"slips", vm.slips()},
                                {"stage_overruns", vm.stage_overruns()},
                                {"level", rt::to_string(vision_->degradation().level())},
                                {"degraded_at_s", st.vision_events.degraded_at_s >= 0.0 ? nlohmann::ordered_json(st.vision_events.degraded_at_s) : nlohmann::ordered_json()},
                                {"safe_stop_at_s", st.vision_events.safe_stop_at_s >= 0.0 ? nlohmann::ordered_json(st.vision_events.safe_stop_at_s) : nlohmann::ordered_json()},
                                {"injected_us", dev_->stage_clock().injected_us(pv)},
                                {"delay_us", delay_us_}};
    v["stages"] = stage_json(vm);
    if (rt_mode) {
      v["lateness_us"] = lateness_json(host_.vision_lateness);
      v["scheduling"] = host_.vision_scheduling;
    }
    timing["vision"] = v;
    if (rt_mode) timing["host_stalls"] = host_stalls_json();
    return timing;
  }

  // safety: the supervisor's trip (reason, the values that caused it, describe()) and counts.
  nlohmann::ordered_json safety_json() const {
    const safety::SafetySupervisor& sv = control_->supervisor();
    const safety::TripRecord& t = sv.trip();
    nlohmann::ordered_json j;
    j["trips"] = sv.stats().trips;
    j["checks"] = sv.stats().checks;
    j["vision_not_used_cycles"] = sv.stats().vision_not_used;
    j["vision_stale_events"] = rec_->stats().vision_stale_events;
    if (t.reason == safety::TripReason::none) {
      j["reason"] = nullptr;
      return j;
    }
    tff::FixedText<256> text;
    safety::describe(t, text);
    j["reason"] = safety::to_string(t.reason);
    j["what"] = t.what;
    j["axis"] = t.axis;
    j["value"] = std::isfinite(t.value) ? nlohmann::ordered_json(t.value) : nlohmann::ordered_json(std::to_string(t.value));
    j["limit"] = t.limit;
    j["cycle"] = t.cycle;
    j["time_s"] = static_cast<double>(t.time_us) * 1e-6;
    j["description"] = text.c_str();
    return j;
  }

  RunOutcome summarise() {
    const RunStats& st = rec_->stats();
    const partitions::ControlRecord& last = st.last_control;
    RunOutcome out;
    const double sim_s = static_cast<double>(sim_end_us_) * 1e-6;
    if (interrupt_signal_ != 0 && !terminal(control_->status())) {
      out.outcome = "interrupted";
      char buf[160];
      std::snprintf(buf, sizeof buf, "interrupted by %s at %.2f s (phase %s)",
                    interrupt_signal_ == SIGTERM ? "SIGTERM" : interrupt_signal_ == SIGINT ? "SIGINT" : "a signal", sim_s,
                    partitions::to_string(last.phase));
      out.reason = buf;
    } else if (last.phase == ControlPhase::finished) {
      out.outcome = "completed";
      out.reason = "program finished";
    } else if (last.phase == ControlPhase::error) {
      out.outcome = "error";
    } else if (last.phase == ControlPhase::stopped) {
      out.outcome = "safe_stop";
    } else {
      out.outcome = "error";
      char buf[160];
      std::snprintf(buf, sizeof buf, "simulated time limit %.1f s reached before the program finished (phase %s)",
                    s_.runner.duration_s, partitions::to_string(last.phase));
      out.reason = buf;
    }
    if (out.reason.empty()) {
      const StopReason r = control_->reason();
      const std::string skill = partitions::to_string(control_->reason_skill());
      switch (r) {
        case StopReason::skill_missing: out.reason = "skill '" + skill + "' not available"; break;
        case StopReason::skill_unknown:
          out.reason = "unknown skill '" + std::string(setup_.program->subtasks[last.subtask].skill.c_str()) + "'";
          break;
        case StopReason::skill_failed: out.reason = "skill '" + skill + "' failed"; break;
        case StopReason::force_sensor_failed:
          out.reason = std::string("force sensor failed (") + hal::schunk::to_string(control_->force_sensor().status()) + ")";
          break;
        case StopReason::drives_tripped:
          out.reason = std::string("drives tripped (") + hal::kuka361::to_string(control_->drives().latched_reason()) + ")";
          break;
        case StopReason::safety_trip: {
          const safety::TripRecord& trip = control_->trip();
          out.reason = std::string("safety: ") + safety::to_string(trip.reason);
          if (trip.reason == safety::TripReason::drive_stop) {
            out.reason += std::string(" (") + hal::kuka361::to_string(control_->drives().latched_reason()) + ")";
          }
          break;
        }
        default: out.reason = partitions::to_string(r); break;
      }
    }
    nlohmann::ordered_json j;
    j["scenario"] = s_.name;
    j["file"] = std::filesystem::path(s_.file).filename().string();
    j["seed"] = s_.runner.seed;
    j["mode"] = opt_.realtime ? "realtime" : "lockstep";
    j["outcome"] = out.outcome;
    j["reason"] = out.reason;
    // The stop as a name: the supervisor's trip reason, or the partition's own stop reason
    // (force_sensor_failed, drives_tripped, ... before the program ran); null when it completed.
    if (out.outcome == "safe_stop" || out.outcome == "error") {
      const StopReason r = control_->reason();
      j["stop_reason"] = r == StopReason::safety_trip ? safety::to_string(control_->trip().reason) : partitions::to_string(r);
    } else {
      j["stop_reason"] = nullptr;
    }
    j["main_subtask"] = setup_.main_title;
    j["last_subtask"] = std::string(setup_.program->subtasks[last.subtask].title.c_str());
    j["sim_time_s"] = sim_s;
    j["wall_time_s"] = wall_s_;
    j["realtime_factor"] = wall_s_ > 0.0 ? sim_s / wall_s_ : 0.0;
    j["distance_mm"] = st.distance_mm;
    nlohmann::ordered_json force;
    static const char* axes[] = {"x", "y", "z"};
    force["axis"] = setup_.normal_axis >= 0 ? axes[setup_.normal_axis] : "";
    force["desired_N"] = setup_.desired_force_n;
    const double n = static_cast<double>(st.main_samples);
    force["samples"] = st.main_samples;
    force["mean_N"] = n > 0 ? st.force_sum / n : 0.0;
    force["rms_error_N"] = n > 0 ? std::sqrt(st.force_err2 / n) : 0.0;
    force["max_abs_error_N"] = st.force_max_abs_err;
    force["min_N"] = st.force_min;
    force["max_N"] = st.force_max;
    force["magnitude_min_N"] = st.magnitude_min;
    force["magnitude_max_N"] = st.magnitude_max;
    force["contact_lost_s"] = st.contact_lost_s;
    const double following_s =
        st.main_start_s >= 0.0 ? st.main_end_s - st.main_start_s + 1.0 / setup_.config.control.rate_hz : 0.0;
    force["following_s"] = following_s;
    j["force"] = force;
    // The main subtask's x set-point, and the true tool-centre speed in it: its distance over
    // following_s, and the extremes over 50 ms windows.
    const tff::DirectionSpec& main_x = setup_.program->subtasks[setup_.main_subtask].direction(tff::Axis::x);
    j["speed"] = {{"setpoint_mm_s", main_x.type == tff::ControlType::velocity ? nlohmann::ordered_json(main_x.velocity)
                                                                                : nlohmann::ordered_json(nullptr)},
                  {"mean_mm_s", following_s > 0.0 ? st.truth_distance_mm / following_s : 0.0},
                  {"min_mm_s", st.speed_min_mm_s},
                  {"max_mm_s", st.speed_max_mm_s},
                  {"distance_mm", st.truth_distance_mm}};
    nlohmann::ordered_json path;
    path["logged_entries"] = st.path_entries;
    path["match_samples"] = st.match_samples;
    if (st.match_samples > 0) {
      path["match_max_error_mm"] = st.match_max;
      path["match_rms_error_mm"] = st.match_rms;
    } else {
      path["match_max_error_mm"] = nullptr;
      path["match_rms_error_mm"] = nullptr;
    }
    j["path"] = path;
    nlohmann::ordered_json truth;
    const double tn = static_cast<double>(st.truth_samples);
    truth["contact_lost_s"] = st.truth_contact_lost_s;
    truth["max_normal_force_N"] = st.truth_max_normal_force;
    truth["tool_path_max_error_mm"] = st.truth_path_max_err;
    truth["tool_path_rms_error_mm"] = tn > 0 ? std::sqrt(st.truth_path_err2 / tn) : 0.0;
    j["truth"] = truth;
    j["timing"] = timing_json();
    j["safety"] = safety_json();
    j["vision"] = {{"results", st.vision_results}, {"scan_failures", st.scan_failures}, {"no_pose", st.no_pose}};
    const auto& ds = control_->force_sensor().stats();
    j["can"] = {{"frames", dev_->can_frames()},
                {"errors", dev_->can_error_frames() + ds.faults()},
                {"sensor_samples", ds.samples},
                {"sensor_faults", ds.faults()}};
    j["log"] = {{"records_dropped", st.dropped}, {"control_records", st.control_records}, {"vision_records", st.vision_records}};
    j["faults"] = world_->faults().summary();
    if (frames_) j["frames"] = frames_->summary();
    out.summary = j;
    return out;
  }

  const Scenario& s_;
  const RunOptions& opt_;
  JointVec q0_ = JointVec::Zero();
  std::unique_ptr<World> world_;
  std::unique_ptr<EmuDevices> dev_;
  FirmwareSetup setup_;
  std::unique_ptr<partitions::Channels> ch_;
  std::unique_ptr<pil::IoRecorder> io_;  // before the partitions: they hold its HAL bundles
  std::unique_ptr<partitions::ControlPartition> control_;
  std::unique_ptr<FrameTap> frame_tap_;     // --frames: in front of the vision partition's grabber
  std::unique_ptr<hal::Hal> tapped_hal_;     // the vision HAL with the tap as its grabber
  std::unique_ptr<partitions::VisionPartition> vision_;
  std::unique_ptr<Recorder> rec_;
  std::unique_ptr<FrameLog> frames_;
  TimeUs control_period_us_ = 10000;
  double vision_period_s_ = 0.04, frame_period_s_ = 0.04;
  TimeUs grab_us_ = 40000, delay_us_ = 80000, field_half_us_ = 10000, camera_offset_us_ = 0;
  TimeUs sim_end_us_ = 0;
  double wall_s_ = 0.0;
  double last_progress_wall_ = 0.0;
  int interrupt_signal_ = 0;
  HostTiming host_;
};

// Runs a plot script on the run directory, its output into DIR/plot.log (appended with `append`); a failure is
// reported there and on stderr, and does not fail the run.
void run_plot_script(const std::string& script, const std::string& out_dir, const char* what, bool append) {
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out_dir + "' " + (append ? ">>" : ">") + " '" +
                          out_dir + "/plot.log' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "visforce-emu: %s failed (see %s/plot.log)\n", what, out_dir.c_str());
  }
}

}  // namespace

RunOutcome run_scenario(const Scenario& scenario, const RunOptions& options) {
  Scenario s = scenario;
  if (options.seed) s.runner.seed = *options.seed;
  if (options.frames.enabled) {
    if (options.realtime) {
      throw ScenarioError("--frames records lockstep runs only (its images are matched to their records step by step); "
                          "drop --realtime");
    }
    if (options.frames.every < 1) throw ScenarioError("--frames-every must be at least 1");
    if (!(options.frames.to_s > options.frames.from_s)) throw ScenarioError("--frames-to must be later than --frames-from");
  }
  Emulation emu(s, options);
  RunOutcome out = emu.run();
  if (options.plots) {
    const std::string dir = std::string(VISFORCE_SCRIPTS_DIR);
    run_plot_script(options.plot_script.empty() ? dir + "/plot_run.py" : options.plot_script, options.out_dir,
                    "the plots", false);
    if (options.frames.enabled) {
      run_plot_script(options.frames_plot_script.empty() ? dir + "/plot_frames.py" : options.frames_plot_script,
                      options.out_dir, "the frame plots", true);
    }
  }
  return out;
}

std::string deterministic_summary(const nlohmann::ordered_json& summary) {
  nlohmann::ordered_json j = summary;
  j.erase("wall_time_s");
  j.erase("realtime_factor");
  return j.dump(2);
}

}  // namespace visforce::emu
