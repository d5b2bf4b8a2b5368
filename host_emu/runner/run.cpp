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

#include "hal/posix/periodic.hpp"
#include "hal/posix/posix_clock.hpp"
#include "partitions/control_partition.hpp"
#include "partitions/vision_partition.hpp"
#include "pil/io_recorder.hpp"
#include "runner/emu_hal.hpp"
#include "runner/firmware_setup.hpp"
#include "runner/recorder.hpp"
#include "runner/skill_settings.hpp"
#include "runner/start_pose.hpp"
#include "runner/world.hpp"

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
};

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
    const std::optional<Workpiece> wp = make_workpiece(s.workpiece);
    const Pose T_abs_tool = start_tool_pose(s, wp ? &*wp : nullptr);
    const robot::Kuka361 truth(s.robot.joint_signs);
    const Pose T_abs_ee = T_abs_tool * s.tool.T_ee_tcp().inverse();
    const IkResult ik = solve_ik_robust(truth, T_abs_ee, s.start.has_seed ? std::optional<JointVec>(s.start.q_seed) : std::nullopt);
    if (!ik.ok) {
      throw ScenarioError(s.file + ": the start pose (tool at " + std::to_string(T_abs_tool.translation().x()) + ", " +
                          std::to_string(T_abs_tool.translation().y()) + ", " + std::to_string(T_abs_tool.translation().z()) +
                          " mm) has no joint solution inside the joint ranges");
    }
    q0_ = ik.q;
    apply_skill_settings(s.firmware.skills, s.file);
    world_ = std::make_unique<World>(s, q0_);
    dev_ = std::make_unique<EmuDevices>(s, *world_);
    world_->faults().attach(dev_->bus(), "firmware", dev_->sensor_node(), "schunk");
    setup_ = make_firmware_setup(s, world_->window(), start_contour_depth(s, *world_));
    ch_ = std::make_unique<partitions::Channels>();
    if (!opt.record_io_dir.empty()) {
      if (opt.realtime) throw ScenarioError("--record-io records lockstep runs only");
      const auto period_us = [](double hz) { return static_cast<std::uint32_t>(std::llround(1e6 / hz)); };
      io_ = std::make_unique<pil::IoRecorder>(
          opt.record_io_dir, dev_->hal(), setup_.config, setup_.devices,
          pil::RecordingInfo{s.name, period_us(setup_.config.control.rate_hz), period_us(setup_.config.vision.rate_hz)});
    }
    control_ = std::make_unique<partitions::ControlPartition>(io_ ? io_->control_hal() : dev_->hal(), *ch_, setup_.config, setup_.devices);
    vision_ = std::make_unique<partitions::VisionPartition>(io_ ? io_->vision_hal() : dev_->hal(), *ch_, setup_.config);
    rec_ = std::make_unique<Recorder>(opt.out_dir, s, setup_, *ch_);
    rec_->control_costs.extra_us = opt.control_extra_us;
    rec_->vision_costs.extra_us = opt.vision_extra_us;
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
    rec_->set_budgets(static_cast<double>(control_period_us_), vision_period_s_ * 1e6);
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
        if (io_) io_->begin_control(t);
        control_->step(t);
        if (io_) io_->end_control(*control_);
        host_.control_us.add(seconds_since(h0) * 1e6);
        apply_at = t + control_cost_us(rec_->control_costs, control_->last_record());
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
    rec_->set_measured_timing(true);
    const TimeUs start = hal::posix::monotonic_now_us();
    dev_->clock().use_wall_clock(start);
    const TimeUs end_limit = static_cast<TimeUs>(std::llround(s_.runner.duration_s * 1e6));
    std::atomic<bool> stop_writer{false};
    std::mutex stats_mutex;
    SeriesStats control_measured, vision_measured;
    std::uint64_t control_over = 0, vision_over = 0;
    const double control_period = static_cast<double>(control_period_us_);
    const double vision_period = vision_period_s_ * 1e6;
    const bool camera = world_->has_camera();

    // The world at 1 kHz: physics, devices, CAN, camera.
    CameraState cam;
    TimeUs next_record = 0;
    hal::posix::PeriodicThread::Options wo;
    wo.name = "world";
    wo.period_us = static_cast<TimeUs>(std::llround(1e6 / s_.runner.physics_rate_hz));
    wo.fifo_priority = 60;
    wo.quiet = true;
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
    auto control_step = [&](const hal::Activation& a) {
      const auto h0 = Clock::now();
      control_->step(dev_->clock().now_us());
      const double us = seconds_since(h0) * 1e6;
      std::lock_guard<std::mutex> g(stats_mutex);
      control_measured.add(us);
      if (us > control_period || a.missed > 0) ++control_over;
    };
    hal::posix::PeriodicThread::Options vo;
    vo.name = "vision";
    vo.period_us = static_cast<TimeUs>(std::llround(vision_period));
    vo.fifo_priority = 40;
    vo.quiet = true;
    auto vision_step = [&](const hal::Activation& a) {
      const auto h0 = Clock::now();
      vision_->step(dev_->clock().now_us());
      const double us = seconds_since(h0) * 1e6;
      std::lock_guard<std::mutex> g(stats_mutex);
      vision_measured.add(us);
      if (us > vision_period || a.missed > 0) ++vision_over;
    };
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
      host_.control_missed_releases = control_thread.missed_releases();
      host_.vision_missed_releases = vision_thread.missed_releases();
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
    const std::string tmp = path + ".part";
    {
      std::ofstream o(tmp);
      o << j.dump(2) << "\n";
      o.flush();
      if (!o) throw std::runtime_error("cannot write " + path);
    }
    std::filesystem::rename(tmp, path);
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
    force["contact_lost_s"] = st.contact_lost_s;
    force["following_s"] = st.main_start_s >= 0.0 ? st.main_end_s - st.main_start_s + 1.0 / setup_.config.control.rate_hz : 0.0;
    j["force"] = force;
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
    nlohmann::ordered_json timing;
    const bool rt = opt_.realtime;
    const SeriesStats& cc = rt ? host_.control_us : st.control_cost_us;
    const SeriesStats& vc = rt ? host_.vision_us : st.vision_cost_us;
    timing["model"] = rt ? "measured on the host" : "lockstep charged execution times (cost_model.hpp)";
    timing["control"] = {{"period_us", control_period_us_},
                         {"steps", st.control_records},
                         {"max_us", cc.max},
                         {"mean_us", cc.mean()},
                         {"deadline_misses", rt ? host_.control_misses : st.control_over_budget}};
    timing["vision"] = {{"period_us", std::llround(vision_period_s_ * 1e6)},
                        {"steps", vision_->steps()},
                        {"frames", st.vision_records},
                        {"max_us", vc.max},
                        {"mean_us", vc.mean()},
                        {"deadline_misses", rt ? host_.vision_misses : st.vision_over_budget},
                        {"delay_us", delay_us_}};
    j["timing"] = timing;
    j["vision"] = {{"results", st.vision_results}, {"scan_failures", st.scan_failures}, {"no_pose", st.no_pose}};
    const auto& ds = control_->force_sensor().stats();
    j["can"] = {{"frames", dev_->can_frames()},
                {"errors", dev_->can_error_frames() + ds.faults()},
                {"sensor_samples", ds.samples},
                {"sensor_faults", ds.faults()}};
    j["log"] = {{"records_dropped", st.dropped}, {"control_records", st.control_records}, {"vision_records", st.vision_records}};
    j["faults"] = world_->faults().summary();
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
  std::unique_ptr<partitions::VisionPartition> vision_;
  std::unique_ptr<Recorder> rec_;
  TimeUs control_period_us_ = 10000;
  double vision_period_s_ = 0.04, frame_period_s_ = 0.04;
  TimeUs grab_us_ = 40000, delay_us_ = 80000, field_half_us_ = 10000, camera_offset_us_ = 0;
  TimeUs sim_end_us_ = 0;
  double wall_s_ = 0.0;
  double last_progress_wall_ = 0.0;
  int interrupt_signal_ = 0;
  HostTiming host_;
};

}  // namespace

RunOutcome run_scenario(const Scenario& scenario, const RunOptions& options) {
  Scenario s = scenario;
  if (options.seed) s.runner.seed = *options.seed;
  Emulation emu(s, options);
  RunOutcome out = emu.run();
  if (options.plots) {
    const std::string script = options.plot_script.empty() ? std::string(VISFORCE_SCRIPTS_DIR) + "/plot_run.py" : options.plot_script;
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + options.out_dir + "' > '" + options.out_dir + "/plot.log' 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "visforce-emu: the plots failed (see %s/plot.log)\n", options.out_dir.c_str());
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
