#pragma once
// ISEF edge detection (Shen & Castan; §3.7): the recursive exponential line filter (3.18) gives
// the first and second derivatives D1 and D2 of a line of grey values; the step edge is the
// zero crossing of D2 next to the extremum of D1, located between pixels by linear
// interpolation (Fig. 3.26). An optional refinement re-centres the estimate on the first moment
// of |D1| around that crossing, which removes the interpolation bias of very sharp edges
// (docs/vision.md gives the numbers).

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
};

/// One located edge on a line.
struct Edge {
  double position = 0.0;       ///< sub-pixel index along the line (pixel centres at 0, 1, ...)
  double zero_crossing = 0.0;  ///< the book's estimate (linear interpolation of D2)
  double strength = 0.0;       ///< |D1| at the extremum (≈ step height in grey levels)
  bool rising = true;          ///< grey level increases through the edge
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

/// Locates the strongest edge of the requested polarity on `line` with index in
/// [search_begin, search_end) (the tracking window of §6.4.3; the whole line by default).
EdgeResult locate_edge(std::span<const float> line, const IsefConfig& config, int search_begin = 0,
                       int search_end = -1);

}  // namespace visforce::vision
