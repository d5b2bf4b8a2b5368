#pragma once
// ISEF edge detection (Shen & Castan; §3.7): the recursive exponential line filter (3.18) gives
// the first and second derivatives D1 and D2 of a line of grey values; the step edge is the
// zero crossing of D2 next to the extremum of D1, located between pixels by linear
// interpolation (Fig. 3.26). Two refinements remove the interpolation bias of very sharp edges
// (docs/vision.md gives the numbers): the first moment of |D1| around that crossing, or (the
// optional) the area of the step: with the grey levels L and R of the two sides measured beside
// the edge, a transition over the pixels [u0, u1] puts the edge at u0 - 1/2 + sum (I - R)/(L - R),
// summed over the pixels the transition covers (one pixel for a sharp anti-aliased step).
// The filters run only over the search range plus the span where their exponential tail still
// matters (isef_margin), so that a narrow tracking window costs a few dozen pixels, not a line.

#include <array>
#include <cstdint>
#include <span>

#include "core/status.hpp"

namespace visforce::vision {

/// Which grey-level step to look for along the line (increasing index).
enum class EdgePolarity : std::uint8_t {
  dark_to_bright,  ///< I rises: object (dark) first, then environment
  bright_to_dark,  ///< I falls
  either,          ///< the strongest of both
};

enum class SubpixelMethod : std::uint8_t {
  zero_crossing,  ///< the book's: linear interpolation of the D2 zero crossing (Fig. 3.26)
  d1_moment,      ///< zero crossing, then the first moment of |D1| in a window centred on it
  /// (optional, docs/vision.md: the precise one on sharp edges; not the default while it moves
  /// one §6.5 corner case of the scenario suite over its force band)
  /// zero crossing to pick the edge pixel, then the step area over the pixels the transition
  /// covers (those that differ significantly from both side levels, at most two either side);
  /// a wider transition falls back to d1_moment
  step_area,
};

enum class EdgeStatus : std::uint8_t {
  ok = 0,
  no_edge,           ///< |D1| never reaches min_contrast: no step in the searched range
  no_zero_crossing,  ///< D1 has an extremum but D2 does not change sign next to it
  at_border,         ///< the extremum lies where (3.18) is not defined (the first/last two pixels)
  line_too_short,    ///< fewer than 5 pixels, or more than kMaxLineLength
  invalid_argument,  ///< b_isef outside (0, 1), or a search range outside the line
};

const char* to_string(EdgeStatus s);

struct IsefConfig {
  /// b_isef of (3.18), in (0, 1): larger smooths more (less noise, less locality).
  double b_isef = 0.5;
  /// Smallest |D1| (grey levels; D1 of an ideal step equals its height) that counts as an edge.
  double min_contrast = 12.0;
  EdgePolarity polarity = EdgePolarity::dark_to_bright;
  SubpixelMethod subpixel = SubpixelMethod::d1_moment;
  /// Half width (pixels) of the |D1| moment window; 0 chooses it from b_isef so that the
  /// filter tail left outside is below 5 %.
  int moment_half_width = 0;
  /// step_area: a pixel belongs to the transition when it differs from the side level by more
  /// than this many noise standard deviations (the noise measured on the side levels; at least
  /// one grey level).
  double tail_sigmas = 5.0;
};

/// The grey levels and pixels around an edge that step_area works from (kept by the contour
/// scanner, which refines all lines once the contour's slope is known).
struct StepSamples {
  bool valid = false;
  bool flat = true;     ///< the side levels are flat (no transition reaching 3..10 px out)
  int pixel = 0;        ///< the edge pixel (the zero crossing rounded)
  float left = 0.0f;    ///< mean grey level of pixels pixel-10 .. pixel-3 (those inside the line)
  float right = 0.0f;   ///< mean of pixel+3 .. pixel+10
  float noise = 0.0f;   ///< standard deviation of those pixels about their side's mean
  int n_left = 0;
  int n_right = 0;
  std::array<float, 7> grey{};  ///< I(pixel-3) .. I(pixel+3)
};

/// One located edge on a line.
struct Edge {
  double position = 0.0;       ///< sub-pixel index along the line (pixel centres at 0, 1, ...)
  double zero_crossing = 0.0;  ///< the book's estimate (linear interpolation of D2)
  double strength = 0.0;       ///< |D1| at the extremum (≈ step height in grey levels)
  bool rising = true;          ///< grey level increases through the edge
  StepSamples step{};          ///< step_area's inputs (valid with that method)
};

/// Outcome of a line search: status plus the edge when ok.
struct EdgeResult {
  EdgeStatus status = EdgeStatus::no_edge;
  Edge edge{};
  bool ok() const { return status == EdgeStatus::ok; }
};

/// Filters a line of grey values: D1 and D2 of (3.18) for j = 2 .. l-3 (0-based); the other
/// entries are set to 0. `d1`/`d2` must hold line.size() values. Returns false on bad sizes.
/// (3.18)
bool isef_derivatives(std::span<const float> line, double b_isef, std::span<float> d1, std::span<float> d2);

/// Pixels beyond a range of j where D1/D2 of (3.18) are still computed to within 1e-3 of the
/// grey-level range when the recursions start there instead of at the line's ends (b^margin <=
/// 1e-3: 10 pixels at b = 0.5, D1 within 0.25 grey levels: enough to pick the edge pixel);
/// at least the 10 pixels step_area reads either side. locate_edge reads only
/// [search_begin - margin - 13, search_end + margin + 13) of the line (kIsefReach beyond the
/// margin).
int isef_margin(double b_isef);
inline constexpr int kIsefReach = 13;

/// step_area's position (sub-pixel index) from the samples, with the side levels given (a
/// scanner may pool them over its lines) and `spill`: half the distance the edge moves along
/// the line within one pixel (|slope|/2 for a row scan): an edge that close to a pixel border
/// has part of its transition in the neighbour. Returns false when the transition is wider
/// than step_area covers (the caller keeps its estimate).
bool step_area_position(const StepSamples& s, float left, float right, double spill, double tail_sigmas,
                        double& position);

/// Locates the strongest edge of the requested polarity on `line` with index in
/// [search_begin, search_end) (the tracking window of §6.4.3; the whole line by default).
EdgeResult locate_edge(std::span<const float> line, const IsefConfig& config, int search_begin = 0,
                       int search_end = -1);
/// The same with the margin of isef_margin(config.b_isef) computed once by the caller; and on a
/// line of 8-bit grey values read in place (an image row).
EdgeResult locate_edge(std::span<const float> line, const IsefConfig& config, int search_begin, int search_end,
                       int margin);
EdgeResult locate_edge(std::span<const std::uint8_t> line, const IsefConfig& config, int search_begin, int search_end,
                       int margin);

}  // namespace visforce::vision
