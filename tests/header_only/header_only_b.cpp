// The header-only consumer, part 2: the sample differential, the local
// similarity (Eq. 13-14), the similarity options' checks and the
// nearest-centroid matching. Returns the number of failed checks.
#include <cstdio>

#include "header_only_parts.h"

using namespace autosculpt;

int check_similarity_and_matching() {
  int failures = 0;
  auto check = [&](bool ok, const char* what) {
    std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
    failures += !ok;
  };
  SimilarityOptions o;
  bool threw = false;
  try {
    o.source_neighbourhood_size = -1;
    o.validate();
  } catch (const Error&) {
    threw = true;
  }
  check(threw, "SimilarityOptions::validate refuses a negative size");
  o = SimilarityOptions();

  Sample a, b;
  a.p = Vec3(0, 0, 0);
  b.p = Vec3(1, 0, 0);
  a.radius = b.radius = 0.5;
  const LocalFrame fr = make_local_frame(Vec3(1, 0, 0), Vec3(0, 0, 1), 0.5);
  const Differential d = sample_differential(a, b, fr, true, o);
  check(d.allFinite(), "sample differential (Eq. 13) is finite");
  const std::vector<Differential> n1 = {d}, n2 = {d};
  check(local_neighbourhood_similarity(n1, n2) > 0.999, "Delta of identical neighbourhoods is |n| (Eq. 14)");

  Stroke s1, s2;
  s1.id = 1;
  s2.id = 2;
  s1.samples = {a, b};
  s2.samples = {a, b};
  for (Sample& x : s2.samples) x.p += Vec3(0, 0.01, 0);
  const std::vector<StrokeCorrespondence> m = nearest_centroid_matching({&s1}, {&s2});
  check(m.size() == 1 && m[0].source_id == 1, "nearest-centroid matching");
  return failures;
}
