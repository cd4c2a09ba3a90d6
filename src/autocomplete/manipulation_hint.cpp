#include "autosculpt/autocomplete/manipulation_hint.h"

#include <cmath>
#include <string>

#include <Eigen/SVD>

#include "autosculpt/core/error.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/sculpt/apply_stroke.h"
#include "autosculpt/sculpt/sculpt_mesh.h"

namespace autosculpt {

namespace {

Vec3 log_rotation(const Mat3& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

Mat3 exp_rotation(const Vec3& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Vec3 centroid_of(const TriangleMesh& m) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : m.positions) c += p;
  return m.positions.empty() ? c : Vec3(c / static_cast<double>(m.positions.size()));
}

double diagonal_of(const TriangleMesh& m) {
  const Box3 b = m.bounding_box();
  return b.isEmpty() ? 0.0 : b.diagonal().norm();
}

}  // namespace

Eigen::Affine3d SimilarityMotion::transform() const {
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  const Mat3 l = std::exp(log_scale) * exp_rotation(rotation);
  m.linear() = l;
  m.translation() = pivot + translation - l * pivot;
  return m;
}

SimilarityMotion SimilarityMotion::from_transform(const Eigen::Affine3d& map, const Vec3& pivot) {
  SimilarityMotion s;
  s.pivot = pivot;
  const Mat3 l = map.linear();
  const double det = l.determinant();
  // A reflection or a collapsed map is no manipulation the tools record.
  s.log_scale = det > 0 ? std::log(det) / 3.0 : 0.0;
  Eigen::JacobiSVD<Mat3> svd(l, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Mat3 u = svd.matrixU();
    u.col(2) *= -1.0;
    r = u * svd.matrixV().transpose();
  }
  s.rotation = log_rotation(r);
  s.translation = map * pivot - pivot;
  return s;
}

bool SimilarityMotion::is_identity(double length_scale) const {
  return std::abs(log_scale) <= 1e-12 && rotation.norm() <= 1e-12 &&
         translation.norm() <= 1e-12 * std::max(length_scale, 0.0);
}

Eigen::Affine3d frame_pose(const Session& session, int pos) {
  if (pos < 0 || pos >= static_cast<int>(session.frames.size()))
    throw Error("frame position " + std::to_string(pos) + " is not in the session");
  const Keyframe& f = session.frames[static_cast<std::size_t>(pos)];
  Eigen::Affine3d start = Eigen::Affine3d::Identity();
  if (f.start.kind == StartShape::Kind::Copy) {
    const int src = session.find_frame(f.start.copy_of);
    if (src >= 0 && src < pos) start = frame_pose(session, src);
  }
  return frame_manipulation_transform(f) * start;
}

SimilarityMotion extrapolate_motion(const std::vector<Eigen::Affine3d>& poses, const Vec3& pivot,
                                    const ManipulationHintOptions& options) {
  SimilarityMotion out;
  out.pivot = pivot;
  const std::size_t n = poses.size();
  if (n < 2) return out;
  const SimilarityMotion last = SimilarityMotion::from_transform(poses[n - 1] * poses[n - 2].inverse(), pivot);
  if (n < 3 || !options.use_acceleration) return last;
  const SimilarityMotion before = SimilarityMotion::from_transform(poses[n - 2] * poses[n - 3].inverse(), pivot);
  out.log_scale = 2.0 * last.log_scale - before.log_scale;
  // Linear extrapolation in the rotation's tangent space; the log of the
  // earlier increment is taken on the branch nearest the last one so an angle
  // crossing pi does not flip.
  Vec3 rb = before.rotation;
  const double ab = rb.norm();
  if (ab > 0 && rb.dot(last.rotation) < 0 && ab > 0.5 * M_PI) rb = rb - (2.0 * M_PI) * rb / ab;
  out.rotation = 2.0 * last.rotation - rb;
  out.translation = 2.0 * last.translation - before.translation;
  return out;
}

std::vector<Manipulation> manipulations_for(const Eigen::Affine3d& map, const Vec3& pivot, double length_scale) {
  const SimilarityMotion m = SimilarityMotion::from_transform(map, pivot);
  std::vector<Manipulation> out;
  if (std::abs(m.log_scale) > 1e-12) {
    Manipulation s;
    s.op = ManipulationOp::Scale;
    s.factor = Vec3::Constant(std::exp(m.log_scale));
    s.uniform_factor = true;
    s.center = pivot;
    out.push_back(s);
  }
  const double angle = m.rotation.norm();
  if (angle > 1e-12) {
    Manipulation r;
    r.op = ManipulationOp::Rotate;
    r.axis = m.rotation / angle;
    r.angle = angle;
    r.center = pivot;
    out.push_back(r);
  }
  if (m.translation.norm() > 1e-12 * std::max(length_scale, 0.0)) {
    Manipulation t;
    t.op = ManipulationOp::Translate;
    t.translation = m.translation;
    out.push_back(t);
  }
  return out;
}

namespace {

// Same operation types in the same order (and the same axis for rotations, up
// to sign, so that their rotation vectors extrapolate along one axis).
bool same_structure(const std::vector<Manipulation>& a, const std::vector<Manipulation>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].op != b[i].op || a[i].center.has_value() != b[i].center.has_value()) return false;
  }
  return true;
}

// The identity operations with the structure of `like`.
std::vector<Manipulation> identity_like(const std::vector<Manipulation>& like) {
  std::vector<Manipulation> out = like;
  for (Manipulation& m : out) {
    m.translation = Vec3::Zero();
    m.angle = 0.0;
    m.factor = Vec3::Ones();
  }
  return out;
}

// sum_j c_j ops_j parameter by parameter: translations and centers linearly,
// rotations through their rotation vectors (log), scales through log factors.
std::vector<Manipulation> combine(const std::vector<std::vector<Manipulation>>& ops, const std::vector<double>& c) {
  std::vector<Manipulation> out = ops.front();
  for (std::size_t i = 0; i < out.size(); ++i) {
    Vec3 tr = Vec3::Zero(), rot = Vec3::Zero(), logf = Vec3::Zero(), center = Vec3::Zero();
    for (std::size_t j = 0; j < ops.size(); ++j) {
      const Manipulation& m = ops[j][i];
      tr += c[j] * m.translation;
      const double n = m.axis.norm();
      rot += c[j] * (n > 0 ? Vec3(m.axis / n) : Vec3::UnitZ()) * m.angle;
      logf += c[j] * m.factor.array().log().matrix();
      if (m.center) center += c[j] * *m.center;
    }
    Manipulation& m = out[i];
    m.translation = tr;
    const double angle = rot.norm();
    if (angle > 0) {
      m.axis = rot / angle;
      m.angle = angle;
    } else {
      m.angle = 0.0;
    }
    m.factor = logf.array().exp().matrix();
    if (m.center) m.center = center;
    m.id = 0;
    m.origin = StrokeOrigin::Hint;
  }
  return out;
}

std::vector<Manipulation> manipulations_of(const Keyframe& f) {
  std::vector<Manipulation> out;
  for (const Manipulation* m : f.manipulations()) out.push_back(*m);
  return out;
}

bool is_identity_op(const Manipulation& m, double length_scale) {
  switch (m.op) {
    case ManipulationOp::Translate: return m.translation.norm() <= 1e-12 * length_scale;
    case ManipulationOp::Rotate: return std::abs(m.angle) <= 1e-12;
    case ManipulationOp::Scale: return (m.factor - Vec3::Ones()).norm() <= 1e-12;
  }
  return true;
}

}  // namespace

ManipulationHintResult manipulation_hint(const Session& session, int pos, const ManipulationHintOptions& options) {
  if (pos < 0 || pos >= static_cast<int>(session.frames.size()))
    throw Error("manipulation hint: frame position " + std::to_string(pos) + " is not in the session (" +
                std::to_string(session.frames.size()) + " frames)");
  const Keyframe& f = session.frames[static_cast<std::size_t>(pos)];
  ManipulationHintResult r;
  r.suggestion.tool = SuggestionTool::ManipulationHint;
  r.suggestion.frame = pos;
  if (f.start_mesh) r.initial_shape = *f.start_mesh;
  if (pos < 2 || !f.start_mesh) return r;

  const bool three = options.use_acceleration && pos >= 3;
  const int first = three ? pos - 3 : pos - 2;
  r.frames_used = pos - first;
  const Keyframe& prev = session.frames[static_cast<std::size_t>(pos - 1)];
  const double diag = diagonal_of(*f.start_mesh);

  // The frames' own operations, when they line up, extrapolate parameter by
  // parameter. A frame that copies the one before holds the motion's
  // increment (constant velocity: repeat it; acceleration: 2 m_k - m_(k-1));
  // one that starts afresh holds the whole pose (2 p_k - p_(k-1), or
  // 3 p_k - 3 p_(k-1) + p_(k-2)).
  auto copies_previous = [&](int k) {
    const Keyframe& x = session.frames[static_cast<std::size_t>(k)];
    return k > 0 && x.start.kind == StartShape::Kind::Copy &&
           x.start.copy_of == session.frames[static_cast<std::size_t>(k - 1)].index;
  };
  std::vector<Manipulation> suggested;
  bool by_parameters = false;
  const bool increments = copies_previous(pos);
  {
    std::vector<std::vector<Manipulation>> hist;  // oldest first
    for (int k = increments ? first + 1 : first; k < pos; ++k) hist.push_back(manipulations_of(session.frames[static_cast<std::size_t>(k)]));
    bool consistent = true;
    for (int k = increments ? first + 1 : first; k < pos; ++k) consistent = consistent && (copies_previous(k) == increments);
    const std::vector<Manipulation>* shape = nullptr;
    for (const auto& h : hist)
      if (!h.empty()) shape = &h;
    if (consistent && shape) {
      for (auto& h : hist)
        if (h.empty()) h = identity_like(*shape);
      bool aligned = true;
      for (const auto& h : hist) aligned = aligned && same_structure(h, *shape);
      if (aligned) {
        std::vector<double> c;
        if (increments) c = hist.size() >= 2 ? std::vector<double>{-1.0, 2.0} : std::vector<double>{1.0};
        else c = hist.size() >= 3 ? std::vector<double>{1.0, -3.0, 3.0} : std::vector<double>{-1.0, 2.0};
        if (hist.size() > c.size()) hist.erase(hist.begin(), hist.end() - static_cast<std::ptrdiff_t>(c.size()));
        for (const Manipulation& m : combine(hist, c))
          if (!is_identity_op(m, diag)) suggested.push_back(m);
        by_parameters = true;
      }
    }
  }
  std::vector<Eigen::Affine3d> poses;
  for (int k = first; k < pos; ++k) poses.push_back(frame_pose(session, k));
  const TriangleMesh& prev_mesh = prev.current_mesh ? *prev.current_mesh : *f.start_mesh;
  const Vec3 pivot = centroid_of(prev_mesh);
  Eigen::Affine3d start_pose = Eigen::Affine3d::Identity();
  if (f.start.kind == StartShape::Kind::Copy) {
    const int src = session.find_frame(f.start.copy_of);
    if (src >= 0 && src < pos) start_pose = frame_pose(session, src);
  }
  if (!by_parameters) {
    // Otherwise: the composed poses, as similarities (see the header).
    const SimilarityMotion inc = extrapolate_motion(poses, pivot, options);
    const Eigen::Affine3d target_pose = inc.transform() * poses.back();
    suggested = manipulations_for(target_pose * start_pose.inverse(), centroid_of(*f.start_mesh), diag);
  }
  // What the suggestion does to the start shape.
  Keyframe probe;
  probe.start_mesh = f.start_mesh;
  for (const Manipulation& m : suggested) probe.operations.push_back(m);
  r.start_to_suggested = frame_manipulation_transform(probe);
  r.increment = SimilarityMotion::from_transform(r.start_to_suggested * start_pose * poses.back().inverse(), pivot);
  if (suggested.empty()) return r;

  double confidence = 0.5;  // constant velocity from two frames: a guess
  if (r.frames_used == 3) {
    // Three frames: how steady the motion was (1 when both increments agree).
    const SimilarityMotion a = SimilarityMotion::from_transform(poses[2] * poses[1].inverse(), pivot);
    const SimilarityMotion b = SimilarityMotion::from_transform(poses[1] * poses[0].inverse(), pivot);
    const double scale = std::max(diag, 1e-300);
    const double change = (a.rotation - b.rotation).norm() + std::abs(a.log_scale - b.log_scale) +
                          (a.translation - b.translation).norm() / scale;
    const double size = a.rotation.norm() + std::abs(a.log_scale) + a.translation.norm() / scale;
    confidence = size > 0 ? 1.0 / (1.0 + change / size) : 0.5;
  }
  SculptMesh m(*f.start_mesh);
  for (const Manipulation& x : suggested) {
    SuggestedManipulation sm;
    sm.manipulation = x;
    sm.manipulation.origin = StrokeOrigin::Hint;
    sm.provenance.tool = SuggestionTool::ManipulationHint;
    sm.provenance.source_frame = prev.index;
    for (int k = first; k < pos; ++k)
      for (const Manipulation* pm : session.frames[static_cast<std::size_t>(k)].manipulations())
        sm.provenance.source_strokes.push_back(pm->id);
    sm.confidence = confidence;
    r.suggestion.manipulations.push_back(sm);
    apply_manipulation(m, x);
  }
  r.suggestion.score = confidence;
  r.initial_shape = m.to_triangle_mesh();
  return r;
}

}  // namespace autosculpt
