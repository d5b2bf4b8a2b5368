#pragma once
// A contour cut once into short cubic pieces for the camera renderer's fast path
// (docs/emulator.md, "Rendering"): each piece is the cubic Hermite interpolant of the outline
// between two of its points (points and unit tangents from Segment::eval, the tangent length
// chosen so that a circular arc is reproduced: m = chord / cos²(θ/4)), subdivided until it
// stays within `tolerance` of the true outline (checked at interior points). A closest-point
// query on a piece is a few Newton steps on a cubic polynomial instead of the segment's own
// (transcendental) foot search; signs and gradients follow Contour::signed_distance, including
// its pseudo-normal rule at sharp corners.
//
// Built once (allocates); queries are allocation-free.

#include <vector>

#include "plant/contour.hpp"

namespace visforce::emu {

class OutlineTessellation {
 public:
  struct Piece {
    Vec2 c0, c1, c2, c3;  ///< B(t) = c0 + c1·t + c2·t² + c3·t³, t in [0, 1]
    Vec2 a;               ///< chord start (= B(0)); the chord runs to B(1) = a + len·e
    Vec2 e;               ///< unit chord direction
    double len = 0.0;     ///< chord length (mm)
    /// Bound on the distance of the true outline between the piece's ends from its chord (mm).
    double sag = 0.0;
    Vec2 lo, hi;          ///< bounding box of the true outline piece (mm)
    int start_vertex = -1;  ///< sharp corner at t = 0 (index into the vertex tables), or -1
    int end_vertex = -1;    ///< sharp corner at t = 1, or -1
  };
  /// The closest point of one piece to a query point.
  struct Foot {
    double dist2 = 0.0;
    double t = 0.0;
    int piece = -1;
  };

  /// tolerance: largest distance of a piece from the true outline (mm); max_chord: longest
  /// piece (mm); max_turn: largest tangent turn along a piece (rad).
  explicit OutlineTessellation(const Contour& contour, double tolerance = 1e-6,
                               double max_chord = 1.5, double max_turn = 0.2);

  int size() const { return static_cast<int>(pieces_.size()); }
  const Piece& piece(int i) const { return pieces_[static_cast<std::size_t>(i)]; }
  double max_sag() const { return max_sag_; }
  double tolerance() const { return tol_; }
  /// Indices of the pieces whose bounding box meets the box [lo, hi]; appended to out (which
  /// must have the capacity: size() at most). Returns false when out is full.
  bool pieces_in_box(const Vec2& lo, const Vec2& hi, std::vector<int>& out) const;

  /// Closest point of piece i to q (Newton on the cubic from the chord projection, ends as
  /// fallbacks).
  Foot foot(int i, const Vec2& q) const;
  /// Signed distance of q (> 0 outside) and its gradient, given its closest foot on the
  /// outline: the rule of Contour::signed_distance.
  double signed_distance(const Vec2& q, const Foot& f, Vec2& gradient) const;
  /// Distance from q to the chord of piece i (a lower bound of the distance to the piece is
  /// this minus sag).
  double chord_distance(int i, const Vec2& q) const;

 private:
  void add_pieces(const Segment& seg, double ta, double tb, const Vec2& pa, const Vec2& na,
                  const Vec2& pb, const Vec2& nb, int depth);

  std::vector<Piece> pieces_;
  std::vector<Vec2> vertex_point_, vertex_pseudo_;
  // Groups of kChunk consecutive pieces and their boxes, for pieces_in_box().
  static constexpr int kChunk = 32;
  std::vector<Vec2> chunk_lo_, chunk_hi_;
  double tol_, max_chord_, max_turn_;
  double max_sag_ = 0.0;
};

}  // namespace visforce::emu
