// visforce fk Q1 Q2 Q3 Q4 Q5 Q6: KUKA361 forward kinematics (Appendix A.3). Joint values in rad,
// the pose of the end effector in the absolute frame as a 4x4 homogeneous matrix, mm.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "robot/kuka361.hpp"
#include "subcommand.hpp"

namespace {

struct FkOptions {
  std::vector<std::string> joints;
  bool comrade = false;
  bool orocos = false;
};

double parse_joint(const std::string& text, int index) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || errno == ERANGE || !std::isfinite(v)) {
    throw visforce::cli::UsageError("Q" + std::to_string(index + 1) + ": '" + text +
                                    "' is not a finite number (joint values are in rad)");
  }
  return v;
}

void run_fk(const FkOptions& o) {
  using namespace visforce;
  if (o.joints.size() != robot::kJoints) {
    throw cli::UsageError("fk needs 6 joint values Q1 .. Q6 (rad), got " +
                          std::to_string(o.joints.size()));
  }
  JointVec q;
  for (int j = 0; j < robot::kJoints; ++j) q[j] = parse_joint(o.joints[j], j);
  const robot::JointSigns& signs = o.comrade  ? robot::kComradeSigns
                                   : o.orocos ? robot::kOrocosSigns
                                              : robot::kDhSigns;
  const robot::Kuka361 model(signs);
  const int out = robot::first_joint_out_of_range(q, robot::kuka361_default_limits());
  if (out >= 0) {
    std::cerr << "visforce: note: Q" << out + 1
              << " is outside the default joint range (docs/kinematics.md)\n";
  }
  const Mat4 T = model.fk(q).matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double v = std::abs(T(r, c)) < 5e-10 ? 0.0 : T(r, c);  // no "-0.000000"
      std::printf("%s%.9f", c ? " " : "", v);
    }
    std::printf("\n");
  }
}

void setup_fk(CLI::App& app) {
  auto opts = std::make_shared<FkOptions>();
  auto* cmd = app.add_subcommand(
      "fk", "KUKA361 forward kinematics: Q1..Q6 (rad) -> T_abs_ee, 4 rows of 4 numbers (mm)");
  cmd->add_option("joints", opts->joints, "six joint values Q1 .. Q6 in rad");
  auto* comrade = cmd->add_flag(
      "--comrade-signs", opts->comrade,
      "joint values counted as the original COMRADE controller: q4, q5, q6 inverted");
  auto* orocos = cmd->add_flag("--orocos-signs", opts->orocos,
                               "joint values with the OROCOS sign vector [-1 1 1 -1 1 -1]");
  comrade->excludes(orocos);
  cmd->callback([opts] { run_fk(*opts); });
}

}  // namespace

VISFORCE_SUBCOMMAND(setup_fk)
