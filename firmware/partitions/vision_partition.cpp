#include "partitions/vision_partition.hpp"

#include <cmath>

#include "partitions/contour_features.hpp"
#include "vision/exposure_check.hpp"

namespace visforce::partitions {

VisionPartition::VisionPartition(hal::Hal& hal, Channels& channels, const FirmwareConfig& config,
                                 const SkillRegistry& skills)
    : grabber_(hal.frame_grabber),
      own_stage_clock_(hal.clock),
      stage_clock_(hal.stage_clock != nullptr ? *hal.stage_clock : static_cast<hal::StageClock&>(own_stage_clock_)),
      ch_(channels),
      cfg_(config),
      skills_(skills),
      robot_(config.robot.signs),
      degradation_(config.timing.vision) {}

void VisionPartition::stage_end(rt::VisionStage s, std::uint32_t work) {
  const TimeUs t = stage_clock_.stage_end(hal::PartitionId::vision, static_cast<std::uint8_t>(s), work);
  monitor_.end_stage(s, t);
  stamp_ = t;
}

void VisionPartition::end_cycle(TimeUs now) {
  const rt::CycleReport r = monitor_.end_cycle(stamp_);
  last_cycle_ = r;
  const rt::DegradationEvent d = degradation_.update(r.late(cfg_.timing.judge), r.cycle);
  PartitionEvent events[2];
  const int n = timing_events(static_cast<std::uint8_t>(hal::PartitionId::vision), now, r, d, cfg_.timing.judge,
                              monitor_.budget().cycle_budget_us, monitor_.budget().period_us,
                              monitor_.stage(static_cast<std::size_t>(r.worst_stage)).last_us(), events);
  for (int i = 0; i < n; ++i) ch_.vision_events.push(events[i], now);
}

void VisionPartition::step(TimeUs now) { step(now, now); }

void VisionPartition::step(TimeUs now, TimeUs release_us) {
  if (!monitor_.release(release_us)) return;  // the previous cycle still runs: a slip, counted
  stamp_ = stage_clock_.cycle_start(hal::PartitionId::vision, now);
  cycle_stamp_ = stamp_;
  monitor_.begin_cycle(stamp_);
  run_cycle(now);
  end_cycle(now);
}

void VisionPartition::process_contour(const VisionContext& ctx, VisionResult& r) {
  vision::ScanConfig sc = cfg_.vision.scan;
  sc.principal.c_x = cfg_.camera.intrinsics.c_x - ctx.window_u0;
  sc.principal.c_y = cfg_.camera.intrinsics.c_y - ctx.window_v0;
  scan_ = vision::scan_contour(ctx.image, sc);
  r.scan_lines = static_cast<std::uint16_t>(sc.n_lines);
  r.pixels = static_cast<std::uint32_t>(sc.n_lines) * static_cast<std::uint32_t>(ctx.image.width());
  stage_end(rt::VisionStage::isef_scan, r.scan_lines);
  measure_contour(scan_, cfg_, r.contour);
  stage_end(rt::VisionStage::fits, 1);
  if (!r.contour.valid) {
    r.status = VisionStatus::scan_failed;
    return;
  }
  const PoseSample& p = ctx.pose_valid ? ctx.pose : ctx.latest;
  const Pose T_cam_tf = cfg_.camera.T_ee_cam.inverse() * p.T_ee_tf;
  contour_features(*ctx.spec, r.contour, T_cam_tf.linear().transpose(), T_cam_tf.translation(), r);
  if (!ctx.pose_valid) {
    stage_end(rt::VisionStage::geometry, 1);
    return;
  }
  PathEntry e = offset_contour_entry(r.contour, cfg_, ctx.pose.T_abs_ee, ctx.pose.T_ee_tf, ctx.pose.W_tf);
  stage_end(rt::VisionStage::geometry, 2);
  if (!e.valid) {
    r.status = VisionStatus::bad_geometry;
    return;
  }
  if (last_path_.valid) path_s_ += std::hypot(e.x - last_path_.x, e.y - last_path_.y);
  e.index = path_count_++;
  e.s = path_s_;
  last_path_ = e;
  r.path = e;
}

void VisionPartition::run_cycle(TimeUs now) {
  ++steps_;
  last_step_us_ = now;
  rt::SpscRing<PoseSample, kPoseRingCapacity>::Message m;
  while (ch_.poses.pop(m)) history_.push(m.value);

  hal::FrameView frame;
  if (grabber_.acquire_newest(frame) != hal::HalStatus::ok) {
    ++idle_;
    stage_end(rt::VisionStage::grab, 0);
    return;
  }
  // Reduced processing: every second frame is released unprocessed; at safe stop every frame is.
  const bool control_degraded = !history_.empty() && history_.newest().degraded;
  const bool stopped = degradation_.level() == rt::DegradationLevel::safe_stop;
  const bool reduced = stopped || !degradation_.run_optional() || control_degraded;
  skip_next_ = reduced && !skip_next_;
  if (stopped || (reduced && !skip_next_)) {
    ++skipped_;
    grabber_.release_processed(false);
    stage_end(rt::VisionStage::grab, 0);
    return;
  }
  VisionContext& ctx = ctx_;
  ctx.now_us = now;
  ctx.config = &cfg_;
  ctx.image = vision::ImageView(frame.pixels, frame.width, frame.height, static_cast<std::ptrdiff_t>(frame.stride));
  ctx.window_u0 = cfg_.camera.window_u0;
  ctx.window_v0 = cfg_.camera.window_v0;
  ctx.exposure_us = frame.exposure_us;
  ctx.frame_sequence = frame.sequence;
  const bool have_state = !history_.empty();
  ctx.latest = have_state ? history_.newest() : PoseSample{};
  ctx.pose_valid = have_state && history_.at_time(frame.exposure_us, robot_, ctx.pose);
  if (ctx.pose_valid) ctx.T_abs_cam = ctx.pose.T_abs_ee * cfg_.camera.T_ee_cam;
  stage_end(rt::VisionStage::grab, 1);

  // The active subtask decides what to do with the image.
  VisionMode mode = VisionMode::none;
  const SkillHooks* hooks = nullptr;
  const bool running = have_state && ctx.latest.phase == ControlPhase::running && cfg_.program != nullptr &&
                       ctx.latest.subtask < cfg_.program->subtask_count;
  if (running) {
    ctx.subtask = ctx.latest.subtask;
    ctx.spec = &cfg_.program->subtasks[ctx.subtask];
    hooks = skills_.find(ctx.latest.skill);
    if (hooks != nullptr && hooks->vision_process != nullptr) {
      mode = VisionMode::skill;
    } else if (uses_vision_features(*ctx.spec) || cfg_.vision.always_scan_contour) {
      mode = VisionMode::contour;
    }
  }
  ctx.entered = running && (ctx.subtask != last_subtask_ || mode != last_mode_ || ctx.latest.skill != last_skill_);
  last_subtask_ = running ? ctx.subtask : 0xFF;
  last_mode_ = mode;
  last_skill_ = running ? ctx.latest.skill : SkillId::none;

  VisionRecord& rec = record_;
  rec = VisionRecord{};
  VisionResult& r = rec.result;
  r.frame_sequence = frame.sequence;
  r.exposure_us = frame.exposure_us;
  r.subtask = ctx.subtask;
  r.skill = running ? ctx.latest.skill : SkillId::none;
  r.mode = mode;
  r.status = mode == VisionMode::none ? VisionStatus::idle : VisionStatus::ok;
  if (mode != VisionMode::none && !ctx.pose_valid) r.status = VisionStatus::no_pose;
  // A black or white image measures nothing, not even that a feature is absent: a search
  // (the generic contour scan, or a skill that asks) would wait on it for ever, an approach
  // would read it as free space.
  const bool judge_exposure = mode == VisionMode::contour || (mode == VisionMode::skill && hooks->needs_exposed_image);
  const bool exposed = !judge_exposure || vision::check_exposure(ctx.image).exposed;
  if (!exposed) r.status = VisionStatus::unexposed;

  if (!exposed) {
    // published as it is: no features, no skill payload
  } else if (mode == VisionMode::contour) {
    process_contour(ctx, r);
  } else if (mode == VisionMode::skill) {
    if (ctx.entered && hooks->vision_enter != nullptr) hooks->vision_enter(hooks->vision_state, ctx);
    r.status = VisionStatus::ok;
    if (!hooks->vision_process(hooks->vision_state, ctx, r)) r.status = VisionStatus::skill_failed;
    // The hook is one span: its front end takes it all on a real clock; the stages after it
    // are stamped from what the result reports (a simulated clock charges each for its work).
    if (r.scan_lines > 0) {
      stage_end(rt::VisionStage::isef_scan, r.scan_lines);
      stage_end(rt::VisionStage::fits, 1);
    } else if (r.pixels > 0) {
      stage_end(rt::VisionStage::relative_area, r.pixels);
    }
    if (r.contour.valid || r.path.valid) stage_end(rt::VisionStage::geometry, r.path.valid ? 2u : 1u);
    if (r.matched_index >= 0) stage_end(rt::VisionStage::matching, 1);
    if (r.curvature_valid) stage_end(rt::VisionStage::feedforward, 1);
  }

  if (mode != VisionMode::none) {
    r.sequence = ch_.vision.published() + 1;
    r.completed_us = now;
    ch_.vision.write(r, frame.exposure_us);
    ++published_;
  }
  if (!reduced) {
    rec.pose_valid = ctx.pose_valid;
    if (ctx.pose_valid) rec.abs_cam = xyz_angles_from_pose(ctx.T_abs_cam);
    rec.exec_us = rt::clamp_duration_us(stamp_ - cycle_stamp_);
    ch_.vision_log.push(rec, now);
    stage_end(rt::VisionStage::logging, 1);
  }
  grabber_.release_processed(false);
}

}  // namespace visforce::partitions
