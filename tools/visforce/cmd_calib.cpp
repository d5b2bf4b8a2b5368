// visforce calib hand-eye DATA.csv: camera calibration with one calibration point and an
// eye-in-hand camera (§3.9.5–3.9.6); CSV format and output layout in docs/calibration.md.
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "hand_eye.hpp"
#include "number_list.hpp"
#include "subcommand.hpp"

namespace {

using visforce::cli::Failure;
using visforce::cli::UsageError;

struct CalibArgs {
  std::string path;
  std::string point;
  std::string centre = "255.5,255.5";
  double mu_p = 0.011;
  bool fixed_centre = false;
  bool kappa1 = false;
};

visforce::Vec3 parse_vec3(const std::string& text, const char* what) {
  const auto v = visforce::cli::parse_number_list(text, 3, what);
  return visforce::Vec3(v[0], v[1], v[2]);
}

void setup_calib(CLI::App& app) {
  auto* calib = app.add_subcommand("calib", "camera calibration");
  calib->require_subcommand(1);
  auto a = std::make_shared<CalibArgs>();
  auto* he = calib->add_subcommand("hand-eye", "eye-in-hand camera from one calibration point, Tsai-style (3.23)-(3.27)");
  he->add_option("data", a->path, "CSV: x,y,z,alpha_x,alpha_y,alpha_z,u,v per pose (docs/calibration.md)")->required();
  he->add_option("--point", a->point, "calibration point X,Y,Z in absolute coordinates (mm); else '# point:' in the file");
  he->add_option("--mu-p", a->mu_p, "pixel size (mm/pixel)")->capture_default_str();
  he->add_option("--centre", a->centre, "initial principal point C_x,C_y (pixels)")->capture_default_str();
  he->add_flag("--fixed-centre", a->fixed_centre, "keep C_x, C_y at --centre");
  he->add_flag("--kappa1", a->kappa1, "also estimate the radial distortion κ1");
  he->callback([a] {
    std::ifstream in(a->path);
    if (!in) throw UsageError("cannot open '" + a->path + "'");
    std::stringstream buf;
    buf << in.rdbuf();
    visforce::calib::CalibData data;
    try {
      data = visforce::calib::parse_calibration_csv(buf.str());
    } catch (const visforce::calib::CalibError& e) {
      throw UsageError(a->path + ": " + e.what());
    }
    visforce::calib::CalibOptions o;
    if (!a->point.empty()) {
      o.point_abs = parse_vec3(a->point, "--point");
    } else if (data.has_point) {
      o.point_abs = data.point_abs;
    } else {
      throw UsageError("the calibration point is not given: use --point X,Y,Z or a '# point: X,Y,Z' line");
    }
    const auto centre = visforce::cli::parse_number_list(a->centre, 2, "--centre C_x,C_y");
    o.c_x0 = centre[0];
    o.c_y0 = centre[1];
    if (!(a->mu_p > 0)) throw UsageError("--mu-p must be positive");
    o.mu_p = a->mu_p;
    o.refine_centre = !a->fixed_centre;
    o.estimate_kappa1 = a->kappa1;
    try {
      const auto r = visforce::calib::calibrate_hand_eye(data.samples, o);
      std::cout << visforce::calib::format_calibration(r);
    } catch (const visforce::calib::CalibError& e) {
      throw Failure(std::string("calibration rejected: ") + e.what());
    }
  });
}

}  // namespace

VISFORCE_SUBCOMMAND(setup_calib)
