#pragma once
// Scenario files (host_emu/scenarios/*.toml, docs/user-guide.md): the plant's truth, the
// sensors, the calibration the firmware is given, the firmware's settings, the runner's and
// the task program in the book's language. Loaded with toml++; every key is checked (an unknown
// key is an error naming it), every value may be overridden with `--set key=value`.

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/frames.hpp"
#include "faults/fault_spec.hpp"
#include "kuka361/scaling.hpp"
#include "outlines/turtle.hpp"
#include "plant/contact.hpp"
#include "plant/joint_servo.hpp"
#include "robot/kuka361.hpp"
#include "sensors/camera_models.hpp"

namespace visforce::emu {

/// A malformed scenario or override: the message names the file, key and problem.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct RobotSpec {
  robot::JointSigns joint_signs = robot::kDhSigns;  ///< controller joints → Table A.1
  hal::kuka361::JointSigns hardware_signs = hal::kuka361::kOrocosHardwareSigns;  ///< hw → controller
  JointServoParams servo{};
};

struct ToolSpec {
  double length_mm = 600.0;           ///< flange → tool centre along the flange axis
  Vec3 offset_mm = Vec3::Zero();      ///< further offset of the tool centre (tool frame)
  ToolParams contact{};               ///< radius, lateral compliance, friction, axial stiffness, face
  double mass_kg = 1.5;               ///< what hangs below the sensor (tool, camera mounting)
  Vec3 com_mm = Vec3(0.0, 0.0, 250.0);  ///< its centre of mass in the sensor frame
  /// The tool frame in the end effector: z along the tool axis pointing back to the flange.
  Pose T_ee_tcp() const;
};

struct SensorSpec {
  Vec3 position_mm = Vec3(0.0, 0.0, 30.0);  ///< sensor frame in the flange frame
  Vec3 rpy_deg = Vec3::Zero();
  std::string noise = "book";  ///< book | digital | none
  Pose T_ee_fs() const;
};

struct CameraSpec {
  std::string model = "xc77";           ///< xc77 | xc55bb
  std::string mounting = "none";        ///< none | over_tool | e3 | e4
  double height_mm = 186.0;             ///< over_tool: above the tool centre
  double offset_mm = 55.0;              ///< over_tool: r_AB
  double azimuth_deg = 0.0;             ///< over_tool: direction of the offset in the tool frame;
                                        ///< e3/e4: the printed mounting turned about the tool axis
  double yaw_deg = -90.0;               ///< over_tool: camera axes turned about the tool axis
  double pitch_deg = 0.0;               ///< over_tool: the camera tilted about its own x axis
  double roll_deg = 0.0;                ///< any mounting: a final turn about the optical axis
  int window_w = 128;                   ///< grabbed sub-image (px)
  int window_h = 128;
  double stiffness_n_mm = kCameraSetupStiffness;  ///< camera setup ^cam k (§7.4)
  double noise_sigma = 2.0;             ///< grey levels
  bool interlace = false;
  bool draw_tool = false;               ///< §8.3: the tool end as a dark disc in the image
  bool draw_walls = false;
  double rate_hz = kNaN;                ///< NaN: the camera's own (25 / 30 Hz)
  double f_mm = kNaN, cx = kNaN, cy = kNaN;  ///< NaN: the model's / the mounting's
  double contour_depth_mm = kNaN;       ///< calibration only: NaN = measured at the start pose

  bool present() const { return mounting != "none"; }
  CameraIntrinsics intrinsics() const;
  /// The camera in the tool frame.
  Pose T_tool_cam() const;
};

struct WorkpieceSpec {
  std::string type = "none";  ///< sine_e1 | constant_curvature_e2 | corner | rectangle_marker |
                              ///< circle_marker | ellipse_marker | door | outline | dxf | svg |
                              ///< random | none
  Vec3 position_mm = Vec3(900.0, 0.0, 300.0);  ///< wp origin in abs (table top at wp z = 0)
  double yaw_deg = 0.0;                         ///< wp frame about abs z
  double turn_deg = 90.0;                       ///< corner: turning angle
  double leg_mm = 200.0;                        ///< corner: straight legs
  double height_mm = kNaN;                      ///< NaN: the workpiece's own
  bool table = true;                            ///< the tool may touch the table
  double door_radius_mm = 1000.0;
  double door_stiffness_n_mm = 150.0;
  // Parts from data (docs/user-guide.md, "Bring your own part").
  std::vector<TurtleStep> segments;     ///< outline: the turtle steps
  std::string file;                     ///< dxf | svg: relative to the scenario's folder, or absolute
  std::string layer;                    ///< dxf: only this layer ("" = all)
  std::string units;                    ///< dxf: instead of $INSUNITS (mm, cm, m, inch, ft, ...)
  double scale_mm_per_unit = kNaN;      ///< dxf | svg: mm per drawing unit (NaN: the file's)
  std::string path;                     ///< svg: path data instead of a file
  std::string id;                       ///< svg: the <path>'s id ("" = the first drawn)
  std::string origin = "start";         ///< dxf | svg: start (the loop's start at the wp origin, heading +x) | file
  double tolerance_mm = 0.01;           ///< outline | dxf | svg: ends closer than this meet
  std::uint64_t seed = 1;               ///< random
  double size_mm = 400.0;               ///< random: bounding box limit
  double min_tool_path_radius_mm = 30.0;  ///< random
  double feature_spacing_mm = 60.0;     ///< random: straight between features
  double start_straight_mm = 100.0;     ///< random
  Pose T_abs_wp() const;
};

struct StartSpec {
  std::string mode = "contour";      ///< contour | pose
  Vec2 point_wp = Vec2::Zero();      ///< contour: near this wp point (projected on the outline)
  double s_mm = kNaN;                ///< contour: at this arc length of the outline instead (finite: used)
  double standoff_mm = 2.0;          ///< contour: gap between tool and edge
  double tool_height_mm = 10.0;      ///< contour: tool centre above the table
  bool reverse = false;              ///< contour: tool x against the arc length (object on the right)
  Vec3 tool_position_mm = Vec3(900.0, 0.0, 500.0);  ///< pose: tool frame in abs
  Vec3 tool_rpy_deg = Vec3(0.0, 0.0, 0.0);          ///< pose: [αx αy αz] of the tool frame
  bool has_seed = false;
  JointVec q_seed = JointVec::Zero();
};

struct FirmwareSpec {
  double control_rate_hz = 100.0;
  double force_filter_hz = 2.5;
  int tare_samples = 20;
  double force_limit_n = 200.0;
  double moment_limit_nmm = 20000.0;
  int max_missing_samples = 5;
  /// The SCHUNK driver's stuck-gauge check (DriverConfig::stuck_gauge_cycles): a gauge
  /// unchanged for this many replies while others moved; 0 disables it. With the sensor's
  /// noise (3.5 N peak to peak against 0.35 N resolution) a working gauge never holds still
  /// for 0.2 s.
  int stuck_gauge_cycles = 20;
  double max_feature_age_ms = 200.0;
  double startup_timeout_s = 2.0;
  // vision
  double vision_rate_hz = kNaN;  ///< NaN: the camera's rate
  int n_lines = 9;
  int line_spacing = 2;
  int search_half_width = 6;
  int min_points = 5;
  double max_residual = 0.5;
  double b_isef = 0.5;
  double min_contrast = 12.0;
  std::string polarity = "dark_to_bright";  ///< dark_to_bright | bright_to_dark | either
  std::string object_side = "left";         ///< left | right (of the contour in the image)
  bool always_scan_contour = false;
  bool tls = true;
  // [firmware.safety] (docs/safety.md): the supervisor's task policies for every subtask.
  std::string vision_stale = "hold";  ///< hold | slow_down | stop
  double vision_slow_scale = 0.25;
  double vision_stop_age_s = 2.0;     ///< hold / slow_down that lasts this long trips (0: never)
  double vision_end_blind_s = 5.0;    ///< an untimed end condition on a feature unseen this long trips (0: never)
  double contact_lost_s = 0.0;        ///< > 0: every subtask must keep contact; lost this long trips
  double max_ft_age_ms = 60.0;        ///< F/T sample age limit (safety/limits.hpp)
  double task_speed_mm_s = 100.0;     ///< task_speed_linear: |v| of the task-frame command (ceiling 250)
  // [firmware.timing] (docs/timing.md): the degradation policy of both partitions.
  int degrade_after = 2;
  int stop_after = 5;
  int recover_after = 100;
  double degraded_speed_scale = 0.5;
  /// What makes a cycle late (docs/timing.md): "auto" (the board's cycle budgets in lockstep,
  /// the host deadline in real time), "cycle_budget" or "deadline".
  std::string timing_judge = "auto";
  /// [firmware.skills]: the skill layer's parameters by dotted key (skill_settings.hpp);
  /// booleans as 0/1.
  std::vector<std::pair<std::string, double>> skills;
};

struct RunnerSpec {
  double duration_s = 60.0;       ///< simulated time limit
  std::uint64_t seed = 1;
  double physics_rate_hz = 1000.0;
  double vision_delay_ms = kNaN;  ///< exposure → result; NaN: 2·T_vs (Fig. 3.13)
  double grab_ms = kNaN;          ///< exposure → frame complete; NaN: T_vs
  double can_bitrate = 1e6;
  double tail_s = 0.2;            ///< simulated time after the program ends
  /// Real time: a wake-up of the world thread later than this holds emulated time still for the
  /// stall (the host did not run the emulation); 0 turns the pause off (docs/timing.md).
  double host_stall_pause_ms = 5.0;
  /// Real time: the CPU the world and partition threads share; -1: the last one allowed.
  int realtime_cpu = -1;
};

/// [timing]: execution time injected into the partitions' stages (docs/timing.md), by stage
/// name as in rt::kControlBudget / rt::kVisionBudget: `timing.inject.control.<stage>_us`,
/// `timing.inject.vision.<stage>_us`, the window `timing.inject.from_s` / `to_s` (default: the
/// whole run). Lockstep charges it as simulated time; real time spends it busy-waiting.
struct TimingSpec {
  std::vector<std::pair<std::string, double>> control_us;  ///< stage name → µs
  std::vector<std::pair<std::string, double>> vision_us;
  double from_s = 0.0;
  double to_s = kNaN;  ///< NaN: to the end
};

struct TaskSection {
  std::string program;            ///< the task program (book's language)
  std::string main;               ///< title (or index) of the main subtask; "" = automatic
  /// > 0: the main subtask ends after this many laps of the workpiece's outline: its `until
  /// relative distance` becomes laps × the tool-centre path length of one lap.
  double laps = kNaN;
  std::string frame = "tool";     ///< default task frame: tool | tool_down | camera
  std::vector<std::pair<std::string, std::string>> frames;  ///< subtask title → frame
};

struct Calibration {
  RobotSpec robot;
  ToolSpec tool;
  SensorSpec sensor;
  CameraSpec camera;
};

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  std::string book;
  RunnerSpec runner;
  RobotSpec robot;
  ToolSpec tool;
  SensorSpec sensor;
  CameraSpec camera;
  WorkpieceSpec workpiece;
  StartSpec start;
  Calibration calib;  ///< what the firmware is told; every key defaults to the truth
  FirmwareSpec firmware;
  TimingSpec timing;
  TaskSection task;
  /// [faults]: the faults the emulator injects (host_emu/faults; `--fault` adds to it).
  FaultsSpec faults;
  /// `--set task.<axis>.<field>=value` and `task.until...`: edits of the main subtask's spec,
  /// applied after the program is parsed (firmware_setup.hpp).
  std::vector<std::pair<std::string, std::string>> task_overrides;
};

/// Loads a scenario; `overrides` are "key=value" strings applied to the document before it is
/// interpreted (dotted TOML keys; values in TOML syntax, or a bare string).
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});
/// The same from TOML text (`origin` names it in messages).
Scenario parse_scenario(const std::string& text, const std::string& origin,
                        const std::vector<std::string>& overrides = {});

/// The task-frame direction named in an override key ("x", "thz", "θz", "theta_z"), or -1.
int axis_index_from_name(const std::string& name);

}  // namespace visforce::emu
