#pragma once
// Shared by `autosculpt interpolate` and `autosculpt extrapolate`: reading a
// "--name A B" frame pair, and writing a sequence of shapes as an animation.
#include <string>
#include <vector>

#include "autosculpt/autocomplete/interpolation.h"
#include "autosculpt/core/session.h"

namespace cli {

/// Removes "--name A B" from argv and returns {A, B}; empty when absent.
/// Throws UsageError when the option is given twice or without two values.
std::vector<std::string> take_pair(std::vector<std::string>& argv, const std::string& name, const std::string& command);

/// Position in session.frames of the frame with timeline index `text`;
/// throws UsageError naming `what` when it is not an integer or not a frame.
int frame_position(const autosculpt::Session& session, const std::string& text, const std::string& what,
                   const std::string& path);

/// Throws UsageError naming `what` when the folder `path` would be written in
/// does not exist, so a bad output path fails before the work, not after.
void require_output_folder(const std::string& path, const std::string& what);

/// `session` with one new keyframe per entry of `indices` (timeline indices,
/// free in the session), each starting as `start` and holding the matching
/// operations under fresh ids, inserted in timeline order.
autosculpt::Session with_generated_frames(const autosculpt::Session& session, const std::vector<int>& indices,
                                          const std::vector<std::vector<autosculpt::Operation>>& operations,
                                          const autosculpt::StartShape& start);

/// Writes `session` with the generated frames of an interpolation or an
/// extrapolation (`results`, one new keyframe per entry of `indices`) to
/// `path` and says so. The new frames start as `start`, or, for the workflow
/// method, as copies of the keyframe `workflow_copy_of`.
void write_generated_session(const autosculpt::Session& session, const std::vector<int>& indices,
                             const std::vector<autosculpt::InBetween>& results, autosculpt::StartShape start,
                             bool workflow, int workflow_copy_of, const std::string& path);

/// A shape of the sequence at a timeline time (in timeline frames).
struct TimedShape {
  double time = 0.0;
  std::shared_ptr<const autosculpt::TriangleMesh> mesh;
};

/// Writes the shapes (strictly increasing times) as a glTF binary animation
/// at `fps` timeline frames per second: times are turned into integer
/// keyframe indices at `subdivisions` steps per timeline frame.
void write_sequence_glb(const std::vector<TimedShape>& shapes, double fps, int subdivisions, const std::string& out,
                        const std::string& obj_dir);

}  // namespace cli
