#pragma once
// The camera renderer (docs/emulator.md, "Rendering"): one ray per pixel through the pinhole
// of eq. 3.22 onto the scene; dark objects on a bright background with edges anti-aliased by the
// exact area of the pixel on the object side of the (locally straight) edge; seeded Gaussian
// grey-level noise; optional interlace (even and odd lines exposed at two camera poses); a
// sub-image window; optionally the tool drawn as a dark disc. Writes into a caller-owned 8-bit
// buffer and allocates nothing per frame.
//
// Two paths give the same image within the documented tolerance (docs/emulator.md, "Rendering"):
// the reference path shades 8 × 8 blocks from one sample where the scene proves the block is far
// from every edge and pixel by pixel elsewhere, each with an exact closest-point query on the
// contour; the fast path (a planar scene of one prism, no walls, no tool disc) marks in each
// image row the pixels near the projected chords of a tessellated outline
// (sensors/outline_tessellation.hpp), shades only those with the tessellation, and gives every
// other pixel the grey of its side, which it knows from a shaded neighbour in the row.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <memory>

#include "plant/workpieces.hpp"
#include "sensors/camera_models.hpp"
#include "sensors/grey_noise.hpp"
#include "sensors/outline_tessellation.hpp"

namespace visforce::emu {

/// A pixel's ray: origin and direction (abs), and the change of the direction per pixel step
/// in u and in v (so that the scene can linearise what the pixel covers).
struct PixelRay {
  Vec3 origin;
  Vec3 dir;
  Vec3 dir_du;
  Vec3 dir_dv;
};

/// What the scene sees along a pixel's ray.
struct PixelShade {
  double grey = 0.0;       ///< area-weighted grey level of the pixel (no noise)
  double clearance = 0.0;  ///< lower bound on the image distance (px) to the nearest edge
};

/// Anything the renderer can look at. shade() may keep warm-start state (it is called in scan
/// order), so one scene is rendered by one thread at a time.
class PlanarScene;
class RenderScene {
 public:
  virtual ~RenderScene() = default;
  virtual PixelShade shade(const PixelRay& ray) const = 0;
  /// The scene as a PlanarScene (for the renderer's fast path), or nullptr.
  virtual const PlanarScene* planar() const { return nullptr; }
};

/// Fraction of the unit pixel square [−½, ½]² where a + g·x < 0 (exact for a straight edge):
/// the anti-aliasing coverage of the object side of a linearised signed distance.
double pixel_coverage(double a, double gx, double gy);

/// Prisms (workpieces) standing on a bright table, seen from above: the top face at the
/// workpiece height in the object's grey, the side walls (where the camera sees them, i.e. a
/// ray that enters the outline between the top plane and the table) in the wall grey, the
/// table in the background grey. Rays that miss every object show the table.
class PlanarScene final : public RenderScene {
 public:
  struct Object {
    const Workpiece* workpiece;
    Pose T_abs_wp;
  };
  /// draw_walls: also show the side walls (a second plane test per pixel). Off by default: the
  /// book's cameras look straight down on the followed edge, where its wall is seen edge-on.
  explicit PlanarScene(double background_grey = 200.0, bool draw_walls = false)
      : background_(background_grey), walls_(draw_walls) {}
  /// Adds an object (the workpiece must outlive the scene). Allocates; do it at set-up.
  void add(const Workpiece& wp, const Pose& T_abs_wp);
  /// Replaces the pose of object i (e.g. a moving part); allocation-free.
  void set_pose(int i, const Pose& T_abs_wp);
  PixelShade shade(const PixelRay& ray) const override;
  const PlanarScene* planar() const override { return this; }

 private:
  friend class CameraRenderer;
  struct Entry {
    const Workpiece* wp;
    Pose T_wp_abs;
    // Warm starts for the scan-ordered queries on the top and bottom planes.
    mutable ClosestHint top_hint, bottom_hint;
    std::shared_ptr<const OutlineTessellation> tess;  // for the renderer's fast path
  };
  std::vector<Entry> objects_;
  double background_;
  bool walls_;
};

/// The car door of §8.4 in front of a bright background.
class DoorScene final : public RenderScene {
 public:
  DoorScene(const DoorSurface& door, const Pose& T_abs_door, double background_grey = 200.0)
      : door_(&door), T_door_abs_(T_abs_door.inverse()), background_(background_grey) {}
  PixelShade shade(const PixelRay& ray) const override;

 private:
  const DoorSurface* door_;
  Pose T_door_abs_;
  double background_;
  mutable ClosestHint hint_;
};

/// The tool drawn in the image (§8.3's endpoint-closed-loop view): a dark disc of `radius` in
/// the tool frame's xy plane, centred at the tool centre, in front of the scene.
struct ToolDisc {
  Pose T_abs_tool = Pose::Identity();
  double radius = 12.5;
  double grey = 25.0;
};

/// The part of the full image that is rendered: top-left pixel (u0, v0), size width × height.
struct ImageWindow {
  int u0 = 0, v0 = 0, width = 128, height = 128;
  /// A window of w × h centred on the principal point.
  static ImageWindow centred(const CameraIntrinsics& c, int w, int h);
};

struct RenderSettings {
  double noise_sigma = 2.0;  ///< Gaussian grey-level noise (grey levels, 0 = none)
  int block = 8;             ///< culling block size (px); also the order of the noise draws
  /// Always the reference path (exact closest points on the contour for every shaded pixel);
  /// otherwise the fast path where the scene allows it.
  bool reference = false;
};

class CameraRenderer {
 public:
  CameraRenderer(const CameraIntrinsics& intrinsics, const RenderSettings& settings = {},
                 std::uint64_t seed = 1);

  /// Renders the window into out (row r of the window at out + r·stride). Progressive scan:
  /// one camera pose for every line.
  void render(const RenderScene& scene, const Pose& T_abs_cam, const ImageWindow& window,
              std::uint8_t* out, std::ptrdiff_t stride, const ToolDisc* tool = nullptr);
  /// Interlaced: even full-image lines exposed at T_abs_cam_even, odd lines at T_abs_cam_odd
  /// (one field interval later); the tool (if any) is drawn at the same pose in both.
  void render_interlaced(const RenderScene& scene, const Pose& T_abs_cam_even,
                         const Pose& T_abs_cam_odd, const ImageWindow& window, std::uint8_t* out,
                         std::ptrdiff_t stride, const ToolDisc* tool = nullptr);

  const CameraIntrinsics& intrinsics() const { return cam_; }
  /// Reseeds the noise generator.
  void seed(std::uint64_t s);
  /// Fields rendered so far by the fast path and by the reference path.
  std::uint64_t fast_fields() const { return fast_fields_; }
  std::uint64_t reference_fields() const { return reference_fields_; }

 private:
  void render_field(const RenderScene& scene, const Pose& T_abs_cam, const ImageWindow& w,
                    int first_row, int row_step, std::uint8_t* out, std::ptrdiff_t stride,
                    const ToolDisc* tool);
  void render_field_reference(const RenderScene& scene, const Pose& T_abs_cam,
                              const ImageWindow& w, int first_row, int row_step,
                              std::uint8_t* out, std::ptrdiff_t stride, const ToolDisc* tool);
  bool render_field_fast(const PlanarScene& scene, const Pose& T_abs_cam, const ImageWindow& w,
                         int first_row, int row_step, std::uint8_t* out, std::ptrdiff_t stride);
  PixelShade shade_pixel(const RenderScene& scene, const PixelRay& ray, const ToolDisc* tool) const;
  CameraIntrinsics cam_;
  RenderSettings settings_;
  GreyNoise noise_;
  std::uint64_t fast_fields_ = 0, reference_fields_ = 0;
  // Fast-path scratch, sized for the full image at construction.
  struct Span {
    int row, c_lo, c_hi, piece;
  };
  struct Marked {
    int col;
    bool exact, inside;
    double cov;
  };
  std::size_t pixel_capacity_ = 0;
  std::vector<std::uint8_t> cls_;  // per pixel: 0 outside, 1 inside, 2 mixed (grey in mixed_)
  std::vector<double> mixed_;
  std::vector<Span> spans_, sorted_;
  std::vector<int> row_begin_, visible_;
  std::vector<Vec2> proj_a_, proj_b_;
  std::vector<Marked> marked_;
  struct RowRef {
    int state;  // 0 unknown, 1 known with a reference pixel, 2 known without one
    int col;
    bool inside;
  };
  std::vector<RowRef> row_ref_;
  std::vector<std::uint8_t*> row_out_;
};

}  // namespace visforce::emu
