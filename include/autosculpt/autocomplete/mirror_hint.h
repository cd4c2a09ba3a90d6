#pragma once
// Brush hint within a frame: the mirror image of the last stroke. Details of
// a body often come in mirrored pairs (eyes, ears, a pair of legs); once the
// user has brushed one such pair in a frame, the plane it is mirrored about
// says where the partner of the next one-sided stroke goes. Unlike the
// editor's symmetry mode (fixed world planes), the plane is read from the
// strokes themselves, so it follows the body when the frame's manipulations
// turned it.
//
// Two strokes of one brush and mode (radii within 30%, centroids at least a
// radius apart) are a mirror pair when one, reflected across the plane that
// bisects their centroids, lies on average within pair_radii brush radii of
// the other (path_distance, either way round for surface strokes). Each pair
// proposes its plane; planes within plane_angle_deg and plane_offset_radii
// radii of each other are one. A pair of look-alike neighbours in a row
// (bumps, branches up a trunk) passes that test as well as a pair of legs,
// so a plane counts only when the frame's shape is mirrored about it too
// (body_fraction of its vertices, reflected, within body_radii of its
// surface). The plane most pairs propose, when no other such plane is
// proposed as often (no hint then), mirrors the frame's last stroke; the image is snapped to
// the surface (surface strokes onto it, freeform strokes starting on it). No
// hint when the last stroke lies on the plane (its image is itself) or when a
// stroke of the frame already overlaps the image (its partner is brushed: half
// the image's samples within a radius of it).
// Confidence: how closely the plane's pairs mirror each other times how far
// the image had to move to reach the surface. Scale-free: every tolerance is
// in brush radii.
#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/session.h"

namespace autosculpt {

class SurfaceQuery;

struct MirrorHintOptions {
  /// The frame's most recent strokes read for mirror pairs.
  int history = 24;
  /// A mirror pair's tolerance: mean distance in brush radii.
  double pair_radii = 0.5;
  /// Pair planes within this angle (degrees) and this many brush radii of
  /// each other are one plane.
  double plane_angle_deg = 5.0;
  double plane_offset_radii = 0.5;
  /// The body must be mirrored onto itself about the plane: this fraction of
  /// (up to 256 of) its vertices, reflected, within body_radii brush radii
  /// of its surface.
  double body_fraction = 0.75;
  double body_radii = 0.25;
  /// Snap the image to the frame's surface.
  bool place_on_surface = true;
};

/// The mirror image of the last stroke of session.frames[frame]
/// (SuggestionTool::BrushHintWithin; empty when there is none, as above).
/// Snaps to `surface` when it is given (a query over that frame's
/// current_mesh the caller keeps), else to one built over current_mesh when
/// the frame has one; no hint without either (no body to be symmetric).
/// Throws Error when `frame` is not a frame position or an option is out of
/// range (history < 2, tolerances not finite or negative, an angle outside
/// (0, 90) degrees, body_fraction outside (0, 1]).
Suggestion hint_mirror(const Session& session, int frame, const MirrorHintOptions& options = {},
                       const SurfaceQuery* surface = nullptr);

}  // namespace autosculpt
