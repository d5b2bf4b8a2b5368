// visforce contour-fit: the Appendix B contour models (the CFGUI's comparison) on a set of
// contour points or on the ISEF points of an image; profiles of position, tangent and
// curvature as CSV, a summary as `key: value` lines and optionally a PNG plot.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "contour_models.hpp"
#include "vision/curvature.hpp"
#include "pgm.hpp"
#include "number_list.hpp"
#include "subcommand.hpp"

#ifndef VISFORCE_SCRIPTS_DIR
#define VISFORCE_SCRIPTS_DIR "tools/scripts"
#endif

namespace {

using namespace visforce;
using visforce::cli::Failure;
using visforce::cli::UsageError;

struct FitArgs {
  std::string points, image, models = "all", out, rows, circle;
  int tangent_points = 9, curvature_tangents = 9, window = 8, row_step = 2;
  bool uniform_w = false, cw = false, plot = false;
  std::string polarity = "rising";
};


std::vector<contour_fit::Point> read_points(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("cannot open '" + path + "'");
  std::vector<contour_fit::Point> pts;
  std::string line;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "x,y") throw UsageError(path + ": line " + std::to_string(lineno) + ": expected the header 'x,y'");
      header = true;
      continue;
    }
    try {
      const auto v = visforce::cli::parse_number_list(line, 2, "point");
      pts.push_back({v[0], v[1]});
    } catch (const UsageError& e) {
      throw UsageError(path + ": line " + std::to_string(lineno) + ": " + e.what());
    }
  }
  if (!header) throw UsageError(path + ": no header line 'x,y'");
  return pts;
}

void setup_contour_fit(CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  auto* cmd = app.add_subcommand("contour-fit", "compare the contour models of Appendix B on points or an image");
  auto* src = cmd->add_option_group("input");
  src->add_option("--points", a->points, "CSV with header x,y (ordered contour points)");
  src->add_option("--image", a->image, "PGM image: ISEF points on every --row-step-th row");
  src->require_option(1);
  cmd->add_option("--models", a->models, "comma-separated models or 'all'")->capture_default_str();
  cmd->add_option("--out", a->out, "directory for profiles.csv, points.csv (and contour_fit.png with --plot)");
  cmd->add_option("--tangent-points", a->tangent_points, "points per tangent (B.1)")->capture_default_str();
  cmd->add_option("--curvature-tangents", a->curvature_tangents, "tangents per curvature (B.3)")->capture_default_str();
  cmd->add_option("--window", a->window, "points per local polynomial (B.5)/(B.6)")->capture_default_str();
  cmd->add_flag("--uniform-w", a->uniform_w, "parameter w = 0..n-1 instead of (B.13)");
  cmd->add_option("--row-step", a->row_step, "rows between scanned rows for --image")->capture_default_str();
  cmd->add_option("--rows", a->rows, "scan only rows V0,V1 (exclusive) for --image");
  cmd->add_option("--polarity", a->polarity, "edge polarity for --image: rising, falling, either")->capture_default_str();
  cmd->add_option("--circle", a->circle, "true circle CX,CY,R (same coordinates as the points) for error statistics");
  cmd->add_flag("--cw", a->cw, "the points run clockwise around --circle");
  cmd->add_flag("--plot", a->plot, "write contour_fit.png with matplotlib (needs --out)");
  cmd->callback([a] {
    if (a->tangent_points < 2 || a->curvature_tangents < 2 || a->curvature_tangents > vision::kMaxCurvatureTangents) {
      throw UsageError("--tangent-points must be >= 2 and --curvature-tangents 2.." +
                       std::to_string(vision::kMaxCurvatureTangents));
    }
    if (a->window < 3) throw UsageError("--window must be >= 3");
    if (a->plot && a->out.empty()) throw UsageError("--plot needs --out DIR");
    std::vector<contour_fit::Model> models;
    if (a->models == "all") {
      models = contour_fit::all_models();
    } else {
      std::stringstream ss(a->models);
      std::string name;
      while (std::getline(ss, name, ',')) {
        const auto m = contour_fit::model_from_string(name);
        if (!m) throw UsageError("unknown model '" + name + "'");
        models.push_back(*m);
      }
    }
    std::vector<contour_fit::Point> pts;
    if (!a->points.empty()) {
      pts = read_points(a->points);
    } else {
      imageio::GreyImage img;
      try {
        img = imageio::read_pgm(a->image);
      } catch (const imageio::PgmError& e) {
        throw UsageError(e.what());
      }
      vision::IsefConfig isef;
      if (a->polarity == "rising") {
        isef.polarity = vision::EdgePolarity::dark_to_bright;
      } else if (a->polarity == "falling") {
        isef.polarity = vision::EdgePolarity::bright_to_dark;
      } else if (a->polarity == "either") {
        isef.polarity = vision::EdgePolarity::either;
      } else {
        throw UsageError("--polarity must be rising, falling or either");
      }
      int v0 = 0, v1 = img.height;
      if (!a->rows.empty()) {
        const auto r = visforce::cli::parse_number_list(a->rows, 2, "--rows V0,V1");
        v0 = static_cast<int>(r[0]);
        v1 = static_cast<int>(r[1]);
        if (v0 < 0 || v1 > img.height || v1 <= v0) throw UsageError("--rows outside the image");
      }
      pts = contour_fit::extract_row_points(img.view(), isef, a->row_step, v0, v1);
    }
    if (pts.size() < 5) throw Failure("fewer than 5 contour points (" + std::to_string(pts.size()) + ")");
    contour_fit::FitOptions fo;
    fo.tangent_points = a->tangent_points;
    fo.curvature_tangents = a->curvature_tangents;
    fo.window = a->window;
    fo.chord_length = !a->uniform_w;

    std::vector<contour_fit::Profile> profiles;
    for (auto m : models) profiles.push_back(contour_fit::fit_profile(pts, m, fo));
    // Compare on the stretch where the tangent model is defined, when it is among the models.
    int first = 0, last = static_cast<int>(pts.size()) - 1;
    for (const auto& p : profiles) {
      if (p.model != contour_fit::Model::tangent) continue;
      first = last + 1;
      int lo = -1, hi = -1;
      for (const auto& s : p.samples) {
        if (!s.valid) continue;
        if (lo < 0) lo = s.index;
        hi = s.index;
      }
      first = lo < 0 ? 0 : lo;
      last = hi < 0 ? static_cast<int>(pts.size()) - 1 : hi;
    }
    std::printf("points: %zu\n", pts.size());
    std::printf("compared_indices: %d %d\n", first, last);
    std::vector<double> circle;
    if (!a->circle.empty()) circle = visforce::cli::parse_number_list(a->circle, 3, "--circle CX,CY,R");
    for (const auto& p : profiles) {
      const char* name = contour_fit::to_string(p.model);
      const auto ks = contour_fit::kappa_stats(p);
      std::printf("%s.valid: %d\n", name, ks.valid);
      if (!p.note.empty()) std::printf("%s.note: %s\n", name, p.note.c_str());
      std::printf("%s.kappa_mean: %.6g\n%s.kappa_std: %.6g\n", name, ks.mean, name, ks.stddev);
      if (!circle.empty()) {
        const auto c = contour_fit::compare_with_circle(p, circle[0], circle[1], circle[2], !a->cw, first, last);
        std::printf("%s.position_rms: %.6g\n%s.theta_rms: %.6g\n%s.kappa_rel_rms: %.6g\n", name, c.position_rms, name,
                    c.theta_rms, name, c.kappa_rel_rms);
      }
    }
    if (a->out.empty()) return;
    std::filesystem::create_directories(a->out);
    const std::string prof = a->out + "/profiles.csv";
    std::ofstream pf(prof);
    if (!pf) throw UsageError("cannot write '" + prof + "'");
    pf << "model,index,s,x,y,theta,kappa,valid\n";
    char line[256];
    for (const auto& p : profiles) {
      for (const auto& s : p.samples) {
        std::snprintf(line, sizeof line, "%s,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%d\n", contour_fit::to_string(p.model), s.index,
                      s.s, s.x, s.y, s.theta, s.kappa, s.valid ? 1 : 0);
        pf << line;
      }
    }
    pf.close();
    std::ofstream ptf(a->out + "/points.csv");
    ptf << "x,y\n";
    for (const auto& q : pts) {
      std::snprintf(line, sizeof line, "%.9g,%.9g\n", q.x, q.y);
      ptf << line;
    }
    std::printf("profiles: %s\n", prof.c_str());
    if (a->plot) {
      const char* env = std::getenv("VISFORCE_SCRIPTS_DIR");
      const std::string script = std::string(env ? env : VISFORCE_SCRIPTS_DIR) + "/plot_contour_fit.py";
      const std::string png = a->out + "/contour_fit.png";
      std::string cmdline = "/usr/bin/python3 '" + script + "' '" + prof + "' '" + png + "'";
      if (!circle.empty()) cmdline += " --kappa-true " + std::to_string((a->cw ? -1.0 : 1.0) / circle[2]);
      if (std::system(cmdline.c_str()) != 0) throw Failure("plot script failed: " + cmdline);
      std::printf("plot: %s\n", png.c_str());
    }
  });
}

}  // namespace

VISFORCE_SUBCOMMAND(setup_contour_fit)
