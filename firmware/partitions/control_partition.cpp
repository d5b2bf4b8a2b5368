#include "partitions/control_partition.hpp"

#include <cmath>
#include <limits>

#include "partitions/contour_features.hpp"
#include "tff/feed_limit.hpp"

namespace visforce::partitions {

namespace {

using hal::kuka361::DriveState;
using hal::schunk::SchunkStatus;

// The work the outputs stage reports to the StageClock (hal/stage_clock.hpp), per part.
constexpr std::uint32_t kOutputsSolve = 1;   // relation, (A.9), damped joint solve
constexpr std::uint32_t kOutputsDrives = 2;  // drive sequencing and references
constexpr std::uint32_t kOutputsSkill = 4;   // a skill's relation and end-effector turn

// Whether a startup failure of the SCHUNK driver is final (no retry left).
bool sensor_start_failed(SchunkStatus s) {
  return s == SchunkStatus::startup_timeout || s == SchunkStatus::calibration_rejected ||
         s == SchunkStatus::unsupported_units || s == SchunkStatus::invalid_calibration;
}

bool terminal(ControlPhase p) {
  return p == ControlPhase::finished || p == ControlPhase::stopped || p == ControlPhase::error;
}

// Rotation of `T` about its own z axis by `angle` (the variable relation, §6.4.1 footnote 3).
Pose turn_about_z(const Pose& T, double angle) {
  Pose out = T;
  out.linear() = T.linear() * rot_z(angle);
  return out;
}

// The supervisor's own limits: the configuration's, with the robot's joint limits.
safety::SupervisorConfig supervisor_config(const FirmwareConfig& cfg) {
  safety::SupervisorConfig c = cfg.safety.supervisor;
  c.joints = cfg.robot.limits;
  return c;
}

}  // namespace

Pose task_frame_at_entry(const FirmwareConfig& cfg, std::uint8_t subtask) {
  switch (cfg.frame_origin[subtask]) {
    case TaskFrameOrigin::camera: return cfg.camera.T_ee_cam;
    case TaskFrameOrigin::tool_down: return cfg.tool.T_ee_tcp * make_pose(rot_x(3.14159265358979323846), Vec3::Zero());
    case TaskFrameOrigin::tool: break;
  }
  return cfg.tool.T_ee_tcp;
}

ControlPartition::ControlPartition(hal::Hal& hal, Channels& channels, const FirmwareConfig& config,
                                   const DeviceConfig& devices, const SkillRegistry& skills)
    : hal_(hal),
      ch_(channels),
      cfg_(config),
      skills_(skills),
      own_stage_clock_(hal.clock),
      stage_clock_(hal.stage_clock != nullptr ? *hal.stage_clock : static_cast<hal::StageClock&>(own_stage_clock_)),
      robot_(config.robot.signs),
      drives_(hal.analog_out, hal.encoders, hal.digital_io, hal.watchdog, devices.drives),
      schunk_(hal.can, devices.schunk),
      supervisor_(supervisor_config(config)),
      degradation_(config.timing.control) {
  const double rate = config.control.rate_hz > 0.0 ? config.control.rate_hz : kRateHz;
  period_us_ = static_cast<TimeUs>(std::llround(1e6 / rate));
  const auto filter = butterworth_lowpass2(rate, config.force.filter_cutoff_hz);
  pipeline_ = force::ForcePipeline(config.force.calibration,
                                   filter.ok() ? filter.value() : BiquadCoefficients{});
  sequencer_.max_feature_age_us = config.control.controller.max_feature_age_us;
  T_ee_tf_ = config.tool.T_ee_tcp;
}

void ControlPartition::stop(StopReason reason, TimeUs now, SkillId skill) {
  if (terminal(phase_)) return;
  reason_ = reason;
  reason_skill_ = skill;
  switch (reason) {
    case StopReason::program_finished: phase_ = ControlPhase::finished; break;
    case StopReason::skill_missing:
    case StopReason::skill_unknown:
    case StopReason::no_program: phase_ = ControlPhase::error; break;
    default: phase_ = ControlPhase::stopped; break;
  }
  drives_.request_disable(now);
  V_tf_cmd_.setZero();
  qd_cmd_.setZero();
}

void ControlPartition::process_force(const hal::schunk::FtSample& sample, TimeUs now) {
  force_status_ = sample.status;
  const Mat3 R_abs_fs = kin_.T_abs_ee.linear() * cfg_.force.T_ee_fs.linear();
  if (!sample.valid()) {
    // While running, the supervisor judges the sample's age (ft_sample_stale) and status.
    if (phase_ == ControlPhase::taring) {
      if (++missing_samples_ > cfg_.force.max_missing_samples) stop(StopReason::force_sensor_failed, now);
    }
    return;
  }
  missing_samples_ = 0;
  if (phase_ == ControlPhase::taring) {
    bias_.add(sample.W_fs, R_abs_fs, cfg_.force.calibration.tool, cfg_.force.calibration.gravity_abs);
    if (bias_.count() >= cfg_.force.tare_samples) {
      force::ForceCalibration cal = cfg_.force.calibration;
      cal.bias_fs = bias_.bias().value_or(Wrench::Zero());
      pipeline_.set_calibration(cal);
      pipeline_.restart();
      phase_ = ControlPhase::running;
    }
    return;
  }
  if (phase_ != ControlPhase::running) return;
  const Pose T_fs_tf = cfg_.force.T_ee_fs.inverse() * T_ee_tf_;
  const auto processed = pipeline_.step(sample.W_fs, R_abs_fs, T_fs_tf);
  if (!processed.ok()) return;
  W_tf_ = processed->W_tf;
  W_tf_raw_ = force::wrench_in_task_frame(T_fs_tf, processed->W_fs_contact);  // (A.15)
  have_force_ = true;
}

void ControlPartition::step(TimeUs now) { step(now, now); }

void ControlPartition::step(TimeUs now, TimeUs release_us) {
  // A release that finds the previous cycle unfinished (in lockstep: its simulated end lies
  // after `now`) starts nothing; the monitor counts the slip.
  if (!monitor_.release(release_us)) return;
  cycle_now_ = now;
  stamp_ = stage_clock_.cycle_start(hal::PartitionId::control, now);
  cycle_stamp_ = stamp_;
  monitor_.begin_cycle(stamp_);
  run_cycle(now);
  end_cycle();
}

TimeUs ControlPartition::lap(rt::ControlStage s, std::uint32_t work) {
  const TimeUs t = stage_clock_.stage_end(hal::PartitionId::control, static_cast<std::uint8_t>(s), work);
  const TimeUs d = t - stamp_;
  stamp_ = t;
  monitor_.mark(t);
  return d;
}

void ControlPartition::stage_end(rt::ControlStage s, std::uint32_t work) { monitor_.record_stage(s, lap(s, work)); }

void ControlPartition::push_event(const PartitionEvent& e) { ch_.control_events.push(e, e.t_us); }

void ControlPartition::end_cycle() {
  const rt::CycleReport r = monitor_.end_cycle(stamp_);
  last_cycle_ = r;
  const rt::DegradationEvent d = degradation_.update(r.late(cfg_.timing.judge), r.cycle);
  if (degradation_.level() == rt::DegradationLevel::degraded) ++degraded_cycles_;
  PartitionEvent events[2];
  const int n = timing_events(static_cast<std::uint8_t>(hal::PartitionId::control), cycle_now_, r, d,
                              cfg_.timing.judge, monitor_.budget().cycle_budget_us, monitor_.budget().period_us,
                              monitor_.stage(static_cast<std::size_t>(r.worst_stage)).last_us(), events);
  for (int i = 0; i < n; ++i) push_event(events[i]);
}

void ControlPartition::run_cycle(TimeUs now) {
  ++steps_;
  last_step_us_ = now;
  // The watchdog's state before this cycle's kick: expired means the previous kick is too old.
  const bool watchdog_expired = steps_ > 1 && hal_.watchdog.expired(now);
  hal_.watchdog.kick(now);
  skill_out_ = SkillControlOutput{};

  if (steps_ == 1) {
    started_us_ = now;
    schunk_.start(now);
    drives_.request_enable(now);
    if (cfg_.program == nullptr || cfg_.program->subtask_count == 0) stop(StopReason::no_program, now);
  }

  // Sensors: joints, kinematics, force.
  encoder_status_ = drives_.read_joints(now, q_);
  if (encoder_status_ == hal::HalStatus::ok) {
    // Over the time since the previous reading: a cycle released late (real time on a busy host)
    // sees a period's worth and more of motion, which over the nominal period would read as a
    // joint moving faster than it does (and trip joint_velocity).
    const TimeUs since = have_q_prev_ ? now - q_prev_us_ : 0;
    const double dt = static_cast<double>(since > 0 ? since : period_us_) * 1e-6;
    qdot_ = have_q_prev_ ? JointVec((q_ - q_prev_) / dt) : JointVec::Zero();
    q_prev_ = q_;
    q_prev_us_ = now;
    have_q_prev_ = true;
  }
  kin_ = robot_.kinematics(q_);
  stage_end(rt::ControlStage::kinematics, 1);
  schunk_.cycle(now);
  process_force(schunk_.latest(now), now);
  stage_end(rt::ControlStage::force_acquisition, 1);

  if (phase_ == ControlPhase::starting) {
    if (schunk_.running() && drives_.state() == DriveState::enabled) {
      phase_ = ControlPhase::taring;
      bias_.reset();
    } else if (sensor_start_failed(schunk_.status())) {
      stop(StopReason::force_sensor_failed, now);
    } else if (now - started_us_ > cfg_.control.startup_timeout_us) {
      stop(schunk_.running() ? StopReason::drives_not_enabled : StopReason::force_sensor_failed, now);
    }
  }

  qd_cmd_.setZero();
  if (phase_ == ControlPhase::running) {
    run_program(now);
    if (phase_ == ControlPhase::running) {
      safety::SafetyInputs in = safety_inputs(now, V_tf_cmd_, qd_cmd_);
      in.watchdog_expired = watchdog_expired;
      supervise(now, in);
      stage_end(rt::ControlStage::safety, 1);
    }
  }

  drive_status_ = drives_.step(now, qd_cmd_);
  if (drive_status_.state == DriveState::tripped && phase_ == ControlPhase::running) {
    // The drive layer stopped on its own in this step (emergency stop, drive fault, watchdog,
    // output error): the supervisor names it, so that every stop while running has a trip.
    safety::SafetyInputs in = safety_inputs(now, Twist::Zero(), JointVec::Zero());
    in.watchdog_expired = watchdog_expired || drives_.latched_reason() == hal::kuka361::StopReason::watchdog_expired;
    if (drives_.latched_reason() == hal::kuka361::StopReason::output_error) in.analog_status = hal::HalStatus::io_error;
    supervise(now, in);
  }
  if (drive_status_.state == DriveState::tripped && !terminal(phase_)) stop(StopReason::drives_tripped, now);
  monitor_.record_stage(rt::ControlStage::outputs, solve_us_ + lap(rt::ControlStage::outputs, kOutputsDrives));
  solve_us_ = 0;
  record_.exec_us = rt::clamp_duration_us(stamp_ - cycle_stamp_);
  publish(now);
  stage_end(rt::ControlStage::logging, 1);
}

safety::SafetyInputs ControlPartition::safety_inputs(TimeUs now, const Twist& V_tf_cmd,
                                                     const JointVec& qdot_cmd) const {
  safety::SafetyInputs in;
  in.now_us = now;
  in.cycle = steps_;
  in.ft = schunk_.latest(now);
  in.W_tf = W_tf_;
  in.W_tf_unfiltered = W_tf_raw_;
  in.q = q_;
  in.qdot = qdot_;
  in.V_tf_cmd = V_tf_cmd;
  in.qdot_cmd = qdot_cmd;
  in.vision = vision_input(now);
  in.can_state = hal_.can.state();
  in.encoder_status = encoder_status_;
  // The drive layer trips itself on encoder and output errors; the supervisor has its own
  // names for those (encoder_fault, analog_fault).
  const hal::kuka361::StopReason dr = drives_.latched_reason();
  in.drives_tripped = drives_.state() == DriveState::tripped && dr != hal::kuka361::StopReason::encoder_error &&
                      dr != hal::kuka361::StopReason::output_error &&
                      dr != hal::kuka361::StopReason::watchdog_expired;
  in.timing_safe_stop = degradation_.level() == rt::DegradationLevel::safe_stop;
  return in;
}

void ControlPartition::supervise(TimeUs now, const safety::SafetyInputs& in) {
  verdict_ = supervisor_.check(in);
  const safety::StopCommand cmd = safety::stop_command(verdict_);
  if (cmd.zero_twist) {
    V_tf_cmd_.setZero();
    qd_cmd_.setZero();
    ee_omega_z_ = 0.0;
  }
  if (cmd.trip_drives) drives_.trip(cmd.drive_reason, now);
  if (verdict_.new_trip) {
    PartitionEvent e;
    e.t_us = now;
    e.partition = static_cast<std::uint8_t>(hal::PartitionId::control);
    e.kind = EventKind::safety_trip;
    e.cycle = steps_;
    e.level = degradation_.level();
    e.trip = verdict_.trip;
    push_event(e);
  }
  if (verdict_.tripped && !terminal(phase_)) {
    stop(StopReason::safety_trip, now, skill_);
    V_tf_cmd_.setZero();
    qd_cmd_.setZero();
  }
}

void ControlPartition::enter_subtask(std::uint8_t index, TimeUs now) {
  active_ = index;
  vision_measured_us_ = now;
  vision_exposed_us_ = now;
  spec_ = &cfg_.program->subtasks[index];
  work_spec_ = *spec_;
  entered_ = true;
  T_ee_tf_ = task_frame_at_entry(cfg_, index);
  tf_rel_angle_ = 0.0;
  have_tf_position_ = false;
  skill_ = skill_for(*spec_);
  hooks_ = nullptr;
  if (skill_ == SkillId::unknown) {
    stop(StopReason::skill_unknown, now, skill_);
  } else if (skill_ != SkillId::none) {
    hooks_ = skills_.find(skill_);
    if (hooks_ == nullptr) stop(StopReason::skill_missing, now, skill_);
  }
  set_task_limits(now);
}

void ControlPartition::set_task_limits(TimeUs now) {
  const SafetySettings& ss = cfg_.safety;
  safety::TaskLimits limits = ss.task;
  limits.max_force_n = cfg_.force.force_limit_n;
  limits.max_torque_nmm = cfg_.force.moment_limit_nmm;
  limits.vision.max_age_us = cfg_.control.controller.max_feature_age_us;
  limits.vision.required =
      ss.task.vision.required || uses_vision_features(*spec_) || (hooks_ != nullptr && hooks_->vision_process != nullptr);
  // A program that waits on a vision feature with no timeout of its own: stop rather than wait
  // for ever if vision stops measuring it (VisionPolicy::end_condition_blind_us).
  limits.vision.end_condition_reads_vision = end_condition_reads_features(*spec_) && !(spec_->timeout_s > 0.0);
  if (hooks_ != nullptr && hooks_->safety_limits != nullptr) hooks_->safety_limits(cfg_, *spec_, limits);
  if (ss.subtask_set[active_]) limits = ss.subtask[active_];
  supervisor_.set_task_limits(limits, now);
  vision_measurement_required_ = limits.vision.required && limits.vision.measurement_required;
  vision_stale_logged_ = false;
}

void ControlPartition::log_vision_use(TimeUs now) {
  const bool stale = vision_use_ == safety::VisionUse::hold || vision_use_ == safety::VisionUse::slow_down;
  if (stale == vision_stale_logged_) return;
  vision_stale_logged_ = stale;
  PartitionEvent e;
  e.t_us = now;
  e.partition = static_cast<std::uint8_t>(hal::PartitionId::control);
  e.kind = stale ? EventKind::vision_stale : EventKind::vision_fresh;
  e.cycle = steps_;
  e.level = degradation_.level();
  e.value = static_cast<std::uint8_t>(vision_use_);
  e.consecutive = 0;
  push_event(e);
}

safety::VisionInput ControlPartition::vision_input(TimeUs now) const {
  safety::VisionInput in;
  in.have = vision_info_.status != rt::ReadStatus::no_data;
  in.age_us = vision_info_.age;
  in.measured_age_us = now - vision_measured_us_;
  // Where the task needs measurements (VisionPolicy::measurement_required), the age of what
  // vision last measured, not of the last message: results that keep coming without a
  // measurement (a black or saturated image, the contour out of view) age too.
  if (vision_measurement_required_ && in.have && now - vision_measured_us_ > in.age_us) {
    in.age_us = now - vision_measured_us_;
  }
  // Whatever the task: a camera that gives no picture (black, white) is as old as its last
  // exposed image.
  if (in.have && now - vision_exposed_us_ > in.age_us) in.age_us = now - vision_exposed_us_;
  return in;
}

void ControlPartition::fill_vision_inputs(TimeUs now) {
  vision_info_ = ch_.vision.fetch(now, cfg_.control.controller.max_feature_age_us);
  const VisionResult& v = ch_.vision.value();
  // The task's vision policy first: a result it calls too old is not fed to the controller.
  if (vision_info_.status != rt::ReadStatus::no_data && v.subtask == active_ && v.status == VisionStatus::ok &&
      v.exposure_us > vision_measured_us_) {
    vision_measured_us_ = v.exposure_us;
  }
  if (vision_info_.status != rt::ReadStatus::no_data && v.status != VisionStatus::unexposed && v.exposure_us > vision_exposed_us_) {
    vision_exposed_us_ = v.exposure_us;
  }
  vision_use_ = supervisor_.judge_vision(vision_input(now));
  const bool fresh = vision_use_ == safety::VisionUse::use || vision_use_ == safety::VisionUse::not_required;
  const bool have = fresh && vision_info_.usable() && v.subtask == active_;
  for (int i = 0; i < tff::kAxisCount; ++i) {
    tff::FeatureInput& f = inputs_.feature[i];
    f.valid = have && v.feature_valid[i];
    f.value = f.valid ? v.feature[i] : 0.0;
    f.age_us = vision_info_.age;
    const bool ff = have && vision_info_.usable() && v.feedforward_valid[i];
    inputs_.feedforward[i] = ff ? v.feedforward[i] : 0.0;
    inputs_.feedforward_valid[i] = ff;
  }
}

void ControlPartition::apply_setpoint_scale(const Vec6& scale, double speed_scale) {
  for (int i = 0; i < tff::kAxisCount; ++i) {
    const tff::DirectionSpec& d = spec_->dir[i];
    tff::DirectionSpec& w = work_spec_.dir[i];
    w.velocity = d.velocity * scale(i) * speed_scale;
    w.force.setpoint = d.force.setpoint * scale(i);
    w.vision.setpoint = d.vision.setpoint * scale(i);
  }
}

void ControlPartition::run_program(TimeUs now) {
  const tff::Program& program = *cfg_.program;
  inputs_.W_tf = W_tf_;
  inputs_.V_tf_cmd_prev = V_tf_cmd_;
  inputs_.path_length_mm = path_length_mm_;
  fill_vision_inputs(now);

  if (!program_started_) {
    program_started_ = true;
    supervisor_ = safety::SafetySupervisor(supervisor_config(cfg_));  // the configuration as it is now
    sequencer_.start(program, inputs_, now);
    enter_subtask(sequencer_.active(), now);
    if (phase_ != ControlPhase::running) return;
  }
  const tff::SequencerStep seq = sequencer_.step(program, inputs_, now);
  switch (seq.phase) {
    case tff::SequencerPhase::finished: stop(StopReason::program_finished, now); return;
    case tff::SequencerPhase::aborted: stop(StopReason::program_aborted, now); return;
    case tff::SequencerPhase::timed_out: stop(StopReason::subtask_timeout, now); return;
    default: break;
  }
  if (seq.transitioned) {
    enter_subtask(seq.active, now);
    if (phase_ != ControlPhase::running) return;
    fill_vision_inputs(now);  // a result for the previous subtask no longer applies
  }

  // The cycle's context for the skill.
  const tff::ConditionContext cc = sequencer_.context(inputs_, now);
  ctx_.now_us = now;
  ctx_.dt_s = static_cast<double>(period_us_) * 1e-6;
  ctx_.config = &cfg_;
  ctx_.spec = spec_;
  ctx_.subtask = active_;
  ctx_.entered = entered_;
  ctx_.subtask_time_s = cc.elapsed_s;
  ctx_.relative_distance_mm = cc.relative_distance_mm;
  ctx_.q = q_;
  ctx_.T_abs_ee = kin_.T_abs_ee;
  ctx_.J_ee = &kin_.J_ee;
  ctx_.T_ee_tf = T_ee_tf_;
  ctx_.T_abs_tf = kin_.T_abs_ee * T_ee_tf_;
  ctx_.W_tf = W_tf_;
  ctx_.W_tf_raw = W_tf_raw_;
  ctx_.V_tf_cmd_prev = V_tf_cmd_;
  ctx_.vision = vision_info_.status == rt::ReadStatus::no_data ? nullptr : &ch_.vision.value();
  ctx_.vision_info = vision_info_;

  if (hooks_ != nullptr && entered_ && hooks_->control_enter != nullptr) {
    hooks_->control_enter(hooks_->control_state, ctx_);
  }
  if (hooks_ != nullptr && hooks_->control_prepare != nullptr) {
    hooks_->control_prepare(hooks_->control_state, ctx_, inputs_, skill_out_);
  }
  // Velocity set-points: the stale-vision policy (hold 0, slow_down) times the degradation level.
  speed_scale_ = supervisor_.speed_scale(vision_use_) * degradation_.speed_scale();
  log_vision_use(now);
  apply_setpoint_scale(skill_out_.setpoint_scale, speed_scale_);
  controller_ = tff::compute_command(work_spec_, inputs_, cfg_.control.controller);
  if (hooks_ != nullptr && hooks_->control_finish != nullptr) {
    hooks_->control_finish(hooks_->control_state, ctx_, controller_, skill_out_);
  }
  entered_ = false;
  stage_end(rt::ControlStage::hybrid_controller, hooks_ != nullptr ? 2u : 1u);
  if (skill_out_.fail) {
    stop(StopReason::skill_failed, now, skill_);
    return;
  }

  // The command; the safety supervisor checks it (limits, finiteness) before the drives.
  // The task-frame speed limit: the feed gives way to the corrections (tff/feed_limit.hpp).
  const tff::FeedLimit feed =
      tff::limit_feed(controller_.V_tf_cmd + skill_out_.V_tf_add, controller_, supervisor_.task_limits().max_linear_speed_mm_s);
  Twist V = feed.V_tf_cmd;
  if (feed.feed_scale < 1.0) controller_.flags |= tff::kFeedLimited;
  const bool rotate_ee = skill_out_.ee_rotation;
  ee_omega_z_ = rotate_ee ? skill_out_.ee_omega_z : 0.0;
  V_tf_cmd_ = V;
  if (!V.allFinite() || !std::isfinite(ee_omega_z_)) {
    // Nothing of it reaches the joints; the supervisor trips non_finite on V_tf_cmd.
    if (!std::isfinite(ee_omega_z_)) V_tf_cmd_(5) = ee_omega_z_;
    qd_cmd_.setZero();
    solve_us_ = lap(rt::ControlStage::outputs, 0);
    return;
  }
  if (skill_out_.set_relation) T_ee_tf_ = skill_out_.T_ee_tf;

  // Relation: fixed turns the end effector with the task frame; variable turns the task frame
  // about its z axis relative to the end effector by what the end effector does not turn.
  Twist V_robot = V;
  double relative_rate = 0.0;
  if (spec_->relation != tff::TaskFrameRelation::fixed) {
    V_robot(5) = ee_omega_z_;
    relative_rate = V(5) - ee_omega_z_;
  }
  const Twist V_ee = robot::task_twist_to_ee(T_ee_tf_, V_robot);  // (A.9)
  joint_cmd_ = robot::twist_to_joint_velocities(kin_.J_ee, V_ee, cfg_.robot.limits.qdot_max, cfg_.robot.dls);
  solve_us_ = lap(rt::ControlStage::outputs, hooks_ != nullptr ? kOutputsSolve | kOutputsSkill : kOutputsSolve);
  if (joint_cmd_.status == robot::JointSolveStatus::invalid_input) {
    // A non-finite Jacobian or twist: the supervisor trips non_finite on the command.
    qd_cmd_.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  qd_cmd_ = joint_cmd_.qdot;
  // A joint at an end of its range is held there: its outward command is zeroed, as the drive
  // layer would (the supervisor then sees what reaches the drives and trips only a joint
  // beyond the range by its margin).
  const robot::JointLimits& jl = cfg_.robot.limits;
  for (int i = 0; i < 6; ++i) {
    if ((q_(i) >= jl.q_max(i) && qd_cmd_(i) > 0.0) || (q_(i) <= jl.q_min(i) && qd_cmd_(i) < 0.0)) qd_cmd_(i) = 0.0;
  }
  if (relative_rate != 0.0) {
    // The joint solve may scale the whole twist down (velocity limits): the relation turns
    // by what the robot does, not by what was asked.
    const double angle = relative_rate * joint_cmd_.scale * static_cast<double>(period_us_) * 1e-6;
    T_ee_tf_ = turn_about_z(T_ee_tf_, angle);
    tf_rel_angle_ += angle;
  }
}

void ControlPartition::publish(TimeUs now) {
  const Pose T_abs_tf = kin_.T_abs_ee * T_ee_tf_;
  const Vec3 p = T_abs_tf.translation();
  if (phase_ == ControlPhase::running) {
    if (have_tf_position_) path_length_mm_ += (p - last_tf_position_).norm();
    last_tf_position_ = p;
    have_tf_position_ = true;
  }

  pose_.t_us = now;
  pose_.q = q_;
  pose_.T_abs_ee = kin_.T_abs_ee;
  pose_.T_ee_tf = T_ee_tf_;
  pose_.W_tf = W_tf_;
  pose_.V_tf_cmd = V_tf_cmd_;
  pose_.subtask = active_;
  pose_.skill = skill_;
  pose_.phase = phase_;
  pose_.relation = spec_ != nullptr ? spec_->relation : tff::TaskFrameRelation::fixed;
  pose_.degraded = degradation_.level() != rt::DegradationLevel::nominal;
  ch_.poses.push(pose_, now);

  ControlRecord& r = record_;
  r.t_us = now;
  r.phase = phase_;
  r.reason = reason_;
  r.subtask = active_;
  r.skill = skill_;
  r.q = q_;
  r.abs_tf = xyz_angles_from_pose(T_abs_tf);
  r.abs_ee = xyz_angles_from_pose(kin_.T_abs_ee);
  r.tf_rel_angle = tf_rel_angle_;
  r.W_tf_raw = W_tf_raw_;
  r.W_tf = W_tf_;
  r.V_tf_cmd = V_tf_cmd_;
  r.feedforward_mask = 0;
  for (int i = 0; i < tff::kAxisCount; ++i) {
    const tff::DirectionSpec* d = spec_ != nullptr ? &spec_->dir[i] : nullptr;
    const bool ff = d != nullptr && d->feedforward && inputs_.feedforward_valid[i];
    r.feedforward(i) = ff ? inputs_.feedforward[i] : 0.0;
    if (ff) r.feedforward_mask |= static_cast<std::uint8_t>(1u << i);
    r.dir_type[i] = d != nullptr ? static_cast<std::uint8_t>(d->type) : 0;
    r.dir_form[i] = d != nullptr ? static_cast<std::uint8_t>(tff::form_of(*d)) : 0;
  }
  r.flags = controller_.flags;
  r.ee_omega_z = ee_omega_z_;
  r.path_length_mm = path_length_mm_;
  r.relative_distance_mm =
      program_started_ ? sequencer_.context(inputs_, now).relative_distance_mm : 0.0;
  r.vision_generation = vision_info_.generation;
  r.vision_age_us = vision_info_.usable() ? vision_info_.age : -1;
  r.vision_read = static_cast<std::uint8_t>(vision_info_.status);
  r.drive_state = static_cast<std::uint8_t>(drive_status_.state);
  r.force_status = static_cast<std::uint8_t>(force_status_);
  r.solve_status = static_cast<std::uint8_t>(joint_cmd_.status);
  r.joint_scale = joint_cmd_.scale;
  r.event_count = skill_out_.event_count;
  for (int i = 0; i < kMaxSkillEvents; ++i) {
    r.event_code[i] = skill_out_.events[i].code;
    r.event_value[i] = skill_out_.events[i].value;
  }
  r.trip = supervisor_.trip().reason;
  r.vision_use = static_cast<std::uint8_t>(vision_use_);
  r.speed_scale = speed_scale_;
  r.timing_level = static_cast<std::uint8_t>(degradation_.level());
  ch_.control_log.push(r, now);

  status_.phase = phase_;
  status_.reason = reason_;
  status_.trip = supervisor_.trip().reason;
  status_.timing = degradation_.level();
  status_.skill = reason_skill_;
  status_.subtask = active_;
  status_.steps = steps_;
  status_.path_length_mm = path_length_mm_;
  ch_.status.write(status_, now);
}

}  // namespace visforce::partitions
