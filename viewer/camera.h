#pragma once
// Camera: an orbit camera as Blender's: it turns around a target point (orbit),
// slides the target in the view plane (pan), moves towards it (zoom), and
// frames a bounding box so the whole box fits the view (frame selected).
//
// Scale-free: distances are kept relative to the framed box, so a scene
// multiplied by 1000 shows the same picture. Conventions: right-handed world,
// +Z up (the sessions' shapes are built around the origin with +Z up),
// screen pixels with (0, 0) at the top-left corner, y down.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "autosculpt/core/types.h"

namespace autosculpt::viewer {

using Mat4 = Eigen::Matrix4d;

struct Ray {
  Vec3 origin = Vec3::Zero();
  Vec3 direction = Vec3::UnitX();  ///< unit
};

class Camera {
public:
  /// Vertical field of view, radians.
  double fov_y = 0.8;
  /// Orbit angles, radians: yaw about +Z, pitch above the XY plane (clamped to +-89.9 degrees).
  double yaw = 0.6, pitch = 0.35;
  Vec3 target = Vec3::Zero();
  double distance = 3.0;
  /// Size of the last framed box (its diagonal): pan and zoom steps scale with it.
  double scene_size = 1.0;

  /// Points at the box's centre from a distance at which its bounding sphere
  /// fills the smaller view extent (with a margin), keeping yaw and pitch.
  void frame(const Box3& box, double aspect);
  /// Turns by (dx, dy) pixels of mouse motion; `pixels_per_turn` pixels give a half turn.
  void orbit(double dx, double dy, double pixels_per_turn = 600.0);
  /// Slides the target so the point under the cursor follows it (dx, dy in pixels,
  /// viewport height in pixels).
  void pan(double dx, double dy, double viewport_height);
  /// Moves towards the target by factor 0.85^steps (steps > 0 zooms in).
  void zoom(double steps);

  Vec3 eye() const;
  /// Unit vectors of the view frame in world space.
  Vec3 forward() const;
  Vec3 right() const;
  Vec3 up() const;

  Mat4 view() const;
  /// OpenGL clip-space projection with near/far planes relative to the scene size.
  Mat4 projection(double aspect) const;
  double near_plane() const;
  double far_plane() const;

  /// Screen pixel (x, y) (top-left origin) of a world point; z is the depth in
  /// [0, 1] as OpenGL writes it. Returns false behind the camera.
  bool project(const Vec3& world, int width, int height, Vec3& screen) const;
  /// The ray from the eye through pixel (x, y).
  Ray ray(double x, double y, int width, int height) const;
  /// The point on the plane through `anchor` facing the camera under pixel (x, y).
  Vec3 unproject_on_plane(double x, double y, int width, int height, const Vec3& anchor) const;
};

}  // namespace autosculpt::viewer
