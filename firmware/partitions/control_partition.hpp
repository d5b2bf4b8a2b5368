#pragma once
// Control partition (100 Hz): robot control and force acquisition (the T801's job in the book,
// §6.5.1). A plain step over the HAL bundle, so that the board's run loop, the emulator and the
// tests drive it the same way; it talks to the vision partition only through Channels.
//
// One step (docs/architecture.md, "Partitions and skills"):
//   watchdog kick → encoders → q (Kuka361Drives) → SCHUNK driver cycle → force pipeline (bias,
//   gravity, Butterworth, (A.15) to tf) → FK and Jacobian → newest vision result (stale ones
//   rejected) → sequencer (until / abort / timeout) → skill prepare → hybrid controller →
//   skill finish → safety checks → relation update (fixed / variable) → twist → joint
//   velocities (A.9), DLS → Kuka361Drives → AnalogOut → publish PoseSample, ControlRecord,
//   ControlStatus.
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

 private:
  void run_program(TimeUs now);
  void enter_subtask(std::uint8_t index, TimeUs now);
  void stop(StopReason reason, TimeUs now, SkillId skill = SkillId::none);
  void process_force(const hal::schunk::FtSample& sample, TimeUs now);
  void fill_vision_inputs(TimeUs now);
  void apply_setpoint_scale(const Vec6& scale);
  void publish(TimeUs now);

  hal::Hal& hal_;
  Channels& ch_;
  const FirmwareConfig& cfg_;
  SkillRegistry skills_;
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
  robot::JointVelocityCommand joint_cmd_{};
  JointVec qd_cmd_ = JointVec::Zero();

  hal::kuka361::DriveStatus drive_status_{};
  ControlRecord record_{};
  PoseSample pose_{};
  ControlStatus status_{};
};

}  // namespace visforce::partitions
