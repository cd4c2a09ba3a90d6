#pragma once
// Synthetic frame pairs with known stroke correspondence, for the tests and the
// accuracy benchmark of the similarity (benchmarks/bench_similarity_accuracy.cpp).
// Not used by the algorithms themselves.
//
// F(k-1) is a "creature": a capsule-like body along +z (height 4, radius
// about 1, scene units) sculpted with
//   - clusters of nearly parallel longitudinal strokes (draw, crease) a little
//     more than a brush radius apart, of varied lengths (built-up forms);
//   - partial rings (clay) at several heights;
//   - short dabs (inflate);
//   - freeform strokes (snake_hook) leaving the surface along its normal;
//   - longitudinal strokes brushed in two halves (what a merge re-brushes as one).
// F(k) re-brushes a random subset of those strokes after a motion of the body
// (rigid, bend, twist, growth, wave), optionally in another order, split in
// two, merged, resampled at another spacing, and with noise (positions,
// pressure, radius, where strokes start and end).
#include <cstdint>
#include <string>
#include <vector>

#include "autosculpt/core/keyframe.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt::synthetic {

/// How the body moves from F(k-1) to F(k). Joint: articulated, as a limb at
/// an elbow: the body above the joint's band turns rigidly (60 degrees), the
/// body below it stays, the angle blended over the band (a body radius each
/// side of the joint, as skinning blends an elbow).
enum class Motion { Rigid, Bend, Twist, Growth, Wave, Joint };
std::string to_string(Motion m);

struct CreatureOptions {
  int clusters = 3;           ///< clusters of parallel longitudinal strokes
  int strokes_per_cluster = 4;
  int rings = 3;
  int dabs = 5;
  int tentacles = 3;          ///< freeform strokes
  int split_strokes = 2;      ///< longitudinal strokes brushed in two halves
  double radius = 0.15;       ///< brush radius (scene units)
  double spacing = 0.5;       ///< sample spacing along strokes, in brush radii
  std::uint32_t seed = 1;
};

struct FramePairOptions {
  Motion motion = Motion::Rigid;
  double amount = 1.0;            ///< strength of the motion (1: the family's nominal)
  double brushed_fraction = 0.4;  ///< fraction of F(k-1)'s strokes re-brushed in F(k)
  bool shuffle = false;           ///< brush F(k)'s strokes in a random order
  double split = 0.0;             ///< probability that a re-brushed stroke is brushed as two
  bool merge = false;             ///< re-brush both halves of a split F(k-1) stroke as one stroke
  double noise = 0.0;             ///< jitter, in brush radii (positions; ends trimmed up to 4x this)
  double spacing_ratio = 1.0;     ///< F(k) sample spacing / F(k-1) sample spacing
  // How people re-brush (each 0 by default: the frame pairs above are unchanged).
  double reverse = 0.0;           ///< probability that a re-brushed stroke is brushed in the other direction
  double trim = 0.0;              ///< each end trimmed or extended (linearly) by up to trim/2 of the stroke's length
  double radius_change = 0.0;     ///< radius and pressure scaled by a factor in [1 - x, 1 + x] per stroke
  int new_strokes = 0;            ///< strokes that re-brush nothing (new detail, 3+ radii from every source sample)
  std::uint32_t seed = 1;
};

struct FramePair {
  Keyframe source;   ///< F(k-1), timeline index 0
  Keyframe current;  ///< F(k), timeline index 1
  /// For each stroke of `current` (Keyframe::strokes() order), the positions
  /// among source.strokes() of the strokes it re-brushes (two for a merge;
  /// none for a new stroke, FramePairOptions::new_strokes).
  std::vector<std::vector<int>> truth;
};

/// F(k-1) alone (timeline index 0, stroke ids from 1).
Keyframe make_creature(const CreatureOptions& options);

/// A frame pair with its ground truth. Stroke ids of F(k) start at 1001.
FramePair make_frame_pair(const CreatureOptions& creature, const FramePairOptions& options);

/// The motion of the body: where a point of F(k-1) goes in F(k).
Vec3 move_point(Motion m, double amount, const Vec3& p);

/// Applies `m` to positions, and its inverse transpose to normals, of every
/// sample of `stroke`; radii are scaled by the cube root of |det| of the map.
void move_stroke(Stroke& stroke, Motion m, double amount);

/// (transform_stroke, core/stroke.h, maps a stroke by an affine map.)

/// `stroke` resampled by arc length at `spacing` (scene units) from its first
/// sample; attributes interpolated linearly; the last sample kept.
Stroke resample_stroke(const Stroke& stroke, double spacing);

/// The creature's body as a closed triangle mesh (a surface of revolution
/// r(z) = 1 + 0.15 sin(1.3 z), z in [0, 4], closed by hemispherical caps),
/// with `rings` rings along z and `segments` vertices around; normals computed.
TriangleMesh make_body_mesh(int rings = 48, int segments = 48);

/// Sets t(s) of every sample of `frame`'s strokes (frame, stroke position, index).
void reindex(Keyframe& frame);

}  // namespace autosculpt::synthetic
