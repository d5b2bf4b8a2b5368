#pragma once
// Control partition (100 Hz): robot control and force acquisition (the T801's job in the book,
// §6.5.1). A plain step over the HAL bundle, so that the board's run loop, the emulator and the
// tests drive it the same way; it talks to the vision partition only through Channels.
//
// One step (docs/architecture.md, "Partitions and skills"):
//   watchdog kick → encoders → q (Kuka361Drives) → SCHUNK driver cycle → force pipeline (bias,
//   gravity, Butterworth, (A.15) to tf) → FK and Jacobian → newest vision result (stale ones
//   rejected) → sequencer (until / abort / timeout) → skill prepare → hybrid controller →
//   skill finish → relation update (fixed / variable) → twist → joint velocities (A.9), DLS →
//   SafetySupervisor::check → Kuka361Drives → AnalogOut → publish PoseSample, ControlRecord,
//   ControlStatus.
//
// Safety (docs/safety.md): while running, the SafetySupervisor checks every cycle after the
// controller and the joint solve and before the drives. A trip zeroes the twist and the joint
// command of this cycle, then trips the drives (0 V, disabled, brakes on) in the same cycle;
// the partition stops with StopReason::safety_trip and trip() holds the reason and the values.
// A drive-layer stop while running (watchdog, emergency stop, encoder or output error) goes
// through the supervisor too, so that every stop while running has a trip reason. The limits
// of each subtask come from FirmwareConfig::safety and the skill's SkillHooks::safety_limits;
// a vision result the task's policy calls too old is never fed to the controller (hold or
// slow_down scale the velocity set-points; stop trips).
//
// Timing (docs/timing.md): every cycle is measured stage by stage with rt::ControlMonitor
// against rt::kControlBudget, stamped by the HAL's StageClock (Hal::clock without one), and
// rt::DegradationPolicy turns consecutive cycle overruns into the degraded level (velocity
// set-points scaled, the vision partition told to reduce) and then a safe stop (the supervisor's
// timing_overrun trip). Overruns, level changes and trips go to Channels::control_events.
//
// Phases: starting (SCHUNK start-up, drive enable) → taring (rest readings → force bias) →
// running (the program) → finished | stopped | error, after which the drives are disabled
// and the robot stays still.
//
// Relations (§4.3, §6.4.1): `fixed` keeps T_ee_tf constant, so a task-frame rotation turns the
// end effector; `variable` (and `variable - visual servoing`) lets the task frame turn about
// its own z axis (the tool axis) relative to the end effector: its orientation integrates the
// commanded θz rate while the end effector turns about that axis only as a skill commands
// (SkillControlOutput::ee_rotation), 0 without one.
//
// Static: no allocation, no exceptions; all state lives in the object.

#include <cstdint>

#include "core/frames.hpp"
#include "core/types.hpp"
#include "force/force_pipeline.hpp"
#include "kuka361/drives.hpp"
#include "partitions/firmware_config.hpp"
#include "partitions/messages.hpp"
#include "partitions/skill_hooks.hpp"
#include "robot/joint_velocity.hpp"
#include "robot/kuka361.hpp"
#include "rt/stage_monitor.hpp"
#include "safety/stop.hpp"
#include "safety/supervisor.hpp"
#include "schunk/driver.hpp"
#include "tff/hybrid_controller.hpp"
#include "tff/sequencer.hpp"
#include "visforce/hal/hal.hpp"

namespace visforce::partitions {

/// Settings of the devices the control partition drives.
struct DeviceConfig {
  hal::kuka361::DriveConfig drives{};
  hal::schunk::DriverConfig schunk{};
};

/// The task frame a subtask starts with (FirmwareConfig::frame_origin).
Pose task_frame_at_entry(const FirmwareConfig& cfg, std::uint8_t subtask);

class ControlPartition {
 public:
  static constexpr double kRateHz = 100.0;

  /// The references must outlive the partition. `skills` is copied.
  ControlPartition(hal::Hal& hal, Channels& channels, const FirmwareConfig& config,
                   const DeviceConfig& devices, const SkillRegistry& skills = builtin_skills());

  /// One control cycle at time `now_us` (monotonic µs, the HAL clock).
  void step(TimeUs now_us);
  /// The same, released at `release_us` (<= now_us): a host thread that woke late tells the
  /// monitor when it was due, so that the deadline counts the activation lateness too.
  void step(TimeUs now_us, TimeUs release_us);

  std::uint32_t steps() const { return steps_; }
  TimeUs last_step_us() const { return last_step_us_; }
  ControlPhase phase() const { return phase_; }
  StopReason reason() const { return reason_; }
  /// The skill a skill_* reason refers to.
  SkillId reason_skill() const { return reason_skill_; }
  const ControlRecord& last_record() const { return record_; }
  const ControlStatus& status() const { return status_; }
  const hal::schunk::SchunkDriver& force_sensor() const { return schunk_; }
  const hal::kuka361::Kuka361Drives& drives() const { return drives_; }
  const Pose& T_ee_tf() const { return T_ee_tf_; }
  const force::ForceCalibration& force_calibration() const { return pipeline_.calibration(); }

  // Safety and timing, read-only (telemetry).
  const safety::SafetySupervisor& supervisor() const { return supervisor_; }
  /// The latched trip (reason none when the supervisor has not tripped).
  const safety::TripRecord& trip() const { return supervisor_.trip(); }
  const rt::ControlMonitor& monitor() const { return monitor_; }
  const rt::DegradationPolicy& degradation() const { return degradation_; }
  /// The report of the last completed cycle.
  const rt::CycleReport& last_cycle() const { return last_cycle_; }
  /// Releases that found the previous cycle unfinished (the step did nothing).
  std::uint64_t slips() const { return monitor_.slips(); }
  /// Cycles in which the degraded level was in force.
  std::uint64_t degraded_cycles() const { return degraded_cycles_; }
  /// The vision verdict and speed factor of the last running cycle.
  safety::VisionUse vision_use() const { return verdict_.vision; }
  double speed_scale() const { return speed_scale_; }

 private:
  void run_program(TimeUs now);
  void enter_subtask(std::uint8_t index, TimeUs now);
  void stop(StopReason reason, TimeUs now, SkillId skill = SkillId::none);
  void run_cycle(TimeUs now);
  void set_task_limits(TimeUs now);
  /// The supervisor's inputs of this cycle (commands as given).
  safety::SafetyInputs safety_inputs(TimeUs now, const Twist& V_tf_cmd, const JointVec& qdot_cmd) const;
  /// Checks, and carries out a trip: zero command, drives tripped, stop, event.
  void supervise(TimeUs now, const safety::SafetyInputs& in);
  void stage_end(rt::ControlStage s, std::uint32_t work);
  void end_cycle();
  void push_event(const PartitionEvent& e);
  void process_force(const hal::schunk::FtSample& sample, TimeUs now);
  void fill_vision_inputs(TimeUs now);
  safety::VisionInput vision_input(TimeUs now) const;
  void apply_setpoint_scale(const Vec6& scale, double speed_scale);
  void log_vision_use(TimeUs now);
  /// Stamps the end of (a part of) stage `s`; returns the time since the previous stamp.
  TimeUs lap(rt::ControlStage s, std::uint32_t work);
  void publish(TimeUs now);

  hal::Hal& hal_;
  Channels& ch_;
  const FirmwareConfig& cfg_;
  SkillRegistry skills_;
  hal::ClockStageClock own_stage_clock_;
  hal::StageClock& stage_clock_;
  robot::Kuka361 robot_;
  hal::kuka361::Kuka361Drives drives_;
  hal::schunk::SchunkDriver schunk_;
  force::ForcePipeline pipeline_;
  force::BiasEstimator bias_;
  tff::Sequencer sequencer_;

  TimeUs period_us_ = 10'000;
  std::uint32_t steps_ = 0;
  TimeUs last_step_us_ = 0;
  TimeUs started_us_ = 0;
  ControlPhase phase_ = ControlPhase::starting;
  StopReason reason_ = StopReason::none;
  SkillId reason_skill_ = SkillId::none;
  bool program_started_ = false;
  std::uint16_t missing_samples_ = 0;

  // Kinematics and force of this cycle.
  JointVec q_ = JointVec::Zero();
  robot::Kinematics kin_{};
  Pose T_ee_tf_ = Pose::Identity();
  double tf_rel_angle_ = 0.0;
  Wrench W_tf_ = Wrench::Zero();
  Wrench W_tf_raw_ = Wrench::Zero();
  bool have_force_ = false;
  hal::schunk::SchunkStatus force_status_ = hal::schunk::SchunkStatus::not_started;
  double path_length_mm_ = 0.0;
  Vec3 last_tf_position_ = Vec3::Zero();
  bool have_tf_position_ = false;

  // Program execution.
  std::uint8_t active_ = 0;
  bool entered_ = false;
  const tff::SubtaskSpec* spec_ = nullptr;
  tff::SubtaskSpec work_spec_{};  // the active spec with this cycle's set-point scaling
  SkillId skill_ = SkillId::none;
  const SkillHooks* hooks_ = nullptr;
  tff::TaskInputs inputs_{};
  ControlContext ctx_{};
  SkillControlOutput skill_out_{};
  tff::ControllerOutput controller_{};
  Twist V_tf_cmd_ = Twist::Zero();
  double ee_omega_z_ = 0.0;
  rt::ReadInfo vision_info_{};
  /// Exposure time of the newest result that measured something (status ok) in this subtask,
  /// or the subtask's entry: a result whose image gave no measurement (a black image, a lost
  /// contour) is no fresher than that for the vision policy.
  TimeUs vision_measured_us_ = 0;
  bool vision_measurement_required_ = false;
  TimeUs vision_exposed_us_ = 0;  ///< exposure of the newest result from an exposed image
  robot::JointVelocityCommand joint_cmd_{};
  JointVec qd_cmd_ = JointVec::Zero();

  hal::kuka361::DriveStatus drive_status_{};

  // Safety.
  safety::SafetySupervisor supervisor_;
  safety::SafetyVerdict verdict_{};
  hal::HalStatus encoder_status_ = hal::HalStatus::ok;
  JointVec q_prev_ = JointVec::Zero();
  TimeUs q_prev_us_ = 0;  ///< when q_prev_ was read
  JointVec qdot_ = JointVec::Zero();
  bool have_q_prev_ = false;
  safety::VisionUse vision_use_ = safety::VisionUse::not_required;
  bool vision_stale_logged_ = false;
  double speed_scale_ = 1.0;

  // Timing.
  rt::ControlMonitor monitor_{rt::kControlBudget};
  rt::DegradationPolicy degradation_;
  rt::CycleReport last_cycle_{};
  TimeUs cycle_now_ = 0;
  TimeUs stamp_ = 0;
  TimeUs cycle_stamp_ = 0;
  TimeUs solve_us_ = 0;
  std::uint64_t degraded_cycles_ = 0;
  ControlRecord record_{};
  PoseSample pose_{};
  ControlStatus status_{};
};

}  // namespace visforce::partitions
