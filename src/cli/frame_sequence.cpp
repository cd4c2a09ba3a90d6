#include "cli/frame_sequence.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <variant>

#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/animation_export.h"
#include "cli/args.h"

namespace cli {

std::vector<std::string> take_pair(std::vector<std::string>& argv, const std::string& name, const std::string& command) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < argv.size();) {
    if (argv[i] != name) {
      ++i;
      continue;
    }
    if (!out.empty()) throw UsageError(command + ": " + name + " given twice");
    if (i + 2 >= argv.size() || argv[i + 1].rfind("--", 0) == 0 || argv[i + 2].rfind("--", 0) == 0)
      throw UsageError(command + ": " + name + " needs two frames, e.g. " + name + " 0 4");
    out = {argv[i + 1], argv[i + 2]};
    argv.erase(argv.begin() + static_cast<std::ptrdiff_t>(i), argv.begin() + static_cast<std::ptrdiff_t>(i + 3));
  }
  return out;
}

int frame_position(const autosculpt::Session& session, const std::string& text, const std::string& what,
                   const std::string& path) {
  const int index = parse_int(text, what);
  const int pos = session.find_frame(index);
  if (pos < 0) {
    std::string have;
    for (const autosculpt::Keyframe& f : session.frames) have += (have.empty() ? "" : " ") + std::to_string(f.index);
    throw UsageError(what + ": frame " + std::to_string(index) + " is not in " + path + " (frames: " +
                     (have.empty() ? "none" : have) + ")");
  }
  return pos;
}

void require_output_folder(const std::string& path, const std::string& what) {
  if (path.empty()) return;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw UsageError(what + ": the folder '" + parent.string() + "' does not exist");
}

void write_sequence_glb(const std::vector<TimedShape>& shapes, double fps, int subdivisions, const std::string& out,
                        const std::string& obj_dir) {
  autosculpt::Session s;
  long long last = std::numeric_limits<long long>::min();
  for (const TimedShape& t : shapes) {
    const double x = std::round(t.time * subdivisions);
    if (!std::isfinite(x) || std::abs(x) > static_cast<double>(std::numeric_limits<int>::max()))
      throw UsageError("the output's timeline does not fit (time " + std::to_string(t.time) + ")");
    const long long idx = static_cast<long long>(x);
    if (idx <= last) throw UsageError("the output's shapes are too close in time to be told apart");
    last = idx;
    autosculpt::Keyframe f;
    f.index = static_cast<int>(idx);
    f.start.kind = autosculpt::StartShape::Kind::Base;
    f.start_mesh = t.mesh;
    f.current_mesh = t.mesh;
    s.frames.push_back(std::move(f));
  }
  autosculpt::AnimationExportOptions o;
  o.frame_rate = fps * subdivisions;
  autosculpt::write_animation_glb(s, out, o);
  if (!obj_dir.empty()) autosculpt::write_frame_objs(s, obj_dir);
}

autosculpt::Session with_generated_frames(const autosculpt::Session& session, const std::vector<int>& indices,
                                          const std::vector<std::vector<autosculpt::Operation>>& operations,
                                          const autosculpt::StartShape& start) {
  using namespace autosculpt;
  Session o = session;
  for (std::size_t k = 0; k < indices.size() && k < operations.size(); ++k) {
    Keyframe f;
    f.index = indices[k];
    f.start = start;
    f.start.given = true;
    StrokeId id = o.next_id();
    for (Operation op : operations[k]) {
      std::visit([&](auto& x) { x.id = id++; }, op);
      f.operations.push_back(std::move(op));
    }
    std::size_t at = 0;
    while (at < o.frames.size() && o.frames[at].index < f.index) ++at;
    o.frames.insert(o.frames.begin() + static_cast<std::ptrdiff_t>(at), std::move(f));
  }
  o.reindex();
  return o;
}

void write_generated_session(const autosculpt::Session& session, const std::vector<int>& indices,
                             const std::vector<autosculpt::InBetween>& results, autosculpt::StartShape start,
                             bool workflow, int workflow_copy_of, const std::string& path) {
  using namespace autosculpt;
  if (workflow) {
    start.kind = StartShape::Kind::Copy;
    start.copy_of = workflow_copy_of;
  }
  std::vector<std::vector<Operation>> ops;
  for (const InBetween& r : results) ops.push_back(r.operations);
  const Session o = with_generated_frames(session, indices, ops, start);
  write_session(o, path);
  std::printf("wrote %s (%zu frames)\n", path.c_str(), o.frames.size());
}

}  // namespace cli
