#pragma once
// Workflow clone (the paper's "Workflow clone" tool and its implementation
// note: "we normalize the gesture stroke parameterization w.r.t. the gesture
// arc length"). A source gesture, a stroke-like polyline drawn on a frame's
// surface, marks the strokes under it; a target gesture, in the same frame or
// another one, says where they go.
//
// Each sample s of a marked stroke is mapped by
//   u      = the arc length of the source-gesture point c_s closest to p(s),
//   d      = F_s(u)^T (p(s) - c_s)         its offset in the source gesture's frame,
//   u'     = (u / L_s) L_t                  the same normalised arc length on the target,
//   p'(s)  = c_t(u') + k F_t(u') d          (orientation FollowGesture)
//          = c_t(u') + k (p(s) - c_s)       (orientation Keep)
// with F(u) the gesture's moving frame (tangent, surface normal, binormal), L
// the gestures' arc lengths and k = L_t / L_s (size ScaleWithLength) or 1
// (size Keep); normals turn with F_t F_s^T (FollowGesture), radii scale by k.
// The clones are then put on the target frame's surface (surface strokes on
// it, freeform strokes starting on it).
//
// A rigid motion of the shape, the strokes and both gestures together leaves
// the map equivariant: cloning onto a rigidly moved copy reproduces the
// source strokes moved (tests/autocomplete/test_clone.cpp).
#include <memory>
#include <vector>

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/session.h"

namespace autosculpt {

/// A gesture: a polyline brushed on the surface of frame `frame`.
struct CloneGesture {
  int frame = -1;              ///< position in Session::frames
  std::vector<Vec3> points;    ///< #P >= 2 positions, scene units, in brushing order
  std::vector<Vec3> normals;   ///< empty, or #P unit normals (empty: the surface's)
  /// The gesture brush's radius (scene units): a stroke is under the source
  /// gesture when its samples lie within radius + their own radius of the
  /// polyline. <= 0: CloneOptions::region_radius_factor times the median
  /// brush radius of the frame's strokes.
  double radius = 0.0;
};

enum class CloneOrientation {
  FollowGesture,  ///< offsets and normals turn with the target gesture's frame
  Keep,           ///< offsets keep their direction in space
};
enum class CloneSize {
  Keep,             ///< radii and offsets across the gesture unchanged
  ScaleWithLength,  ///< radii and offsets scaled by L_target / L_source
};

struct CloneOptions {
  CloneOrientation orientation = CloneOrientation::FollowGesture;
  CloneSize size = CloneSize::Keep;
  /// Automatic gesture radius, in median brush radii of the source frame.
  double region_radius_factor = 2.0;
  /// A stroke is marked when at least this fraction of its samples is under the gesture.
  double min_inside_fraction = 0.5;
  /// Project the gesture points onto their frame's surface first (gestures
  /// typed by hand or drawn on a stale preview need not lie exactly on it).
  bool project_gestures = true;
  /// Put the clones on the target frame's surface.
  bool place_on_surface = true;
};

/// The workflow clone as the paper's interface drives it: the source gesture
/// is set once (its marked strokes and their parameterisation are cached, and
/// each frame's surface query is kept), and every target gesture replaces
/// the preview.
class CloneTool {
public:
  explicit CloneTool(const CloneOptions& options = {});
  ~CloneTool();
  CloneTool(CloneTool&&) noexcept;
  CloneTool& operator=(CloneTool&&) noexcept;

  /// Marks the strokes of `gesture.frame` under the gesture and drops any
  /// preview. Throws Error when the frame is not in `session`, or the gesture
  /// has fewer than two distinct points, non-finite values, or normals of the
  /// wrong count. No stroke under the gesture is not an error: marked() is empty.
  void set_source(const Session& session, const CloneGesture& gesture);
  /// As above, but marks exactly the strokes of the frame with ids in
  /// `strokes` (wherever they are), parameterised by the gesture: e.g. the
  /// details brushed along one rib, cloned onto the others.
  void set_source(const Session& session, const CloneGesture& gesture, const std::vector<StrokeId>& strokes);
  /// Ids of the marked source strokes, in operation order.
  const std::vector<StrokeId>& marked() const;

  /// Clones the marked strokes onto `gesture` (in its frame) and returns the
  /// preview, replacing the previous one. Throws Error as set_source does, or
  /// when no source was set. The session must be the one given to set_source
  /// (or an edited copy that still holds the source frame).
  const Suggestion& set_target(const Session& session, const CloneGesture& gesture);
  /// Changes the options and recomputes the preview for the last target.
  void set_options(const Session& session, const CloneOptions& options);
  const CloneOptions& options() const;

  /// The current preview (empty before set_target).
  const Suggestion& preview() const;
  void clear_target();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  void set_source(const Session& session, const CloneGesture& gesture, const std::vector<StrokeId>& strokes,
                  bool explicit_strokes);
};

/// One-shot: the clone of the strokes under `source` onto `target`.
Suggestion clone_workflow(const Session& session, const CloneGesture& source, const CloneGesture& target,
                          const CloneOptions& options = {});

}  // namespace autosculpt
