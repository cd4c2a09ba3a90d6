#pragma once
// Helpers shared by the tests in tests/mesh/.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "autosculpt/core/error.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt::test {

/// Scratch folder for files written by tests ($AUTOSCULPT_TMP, created if missing).
inline std::string tmp_dir(const std::string& sub) {
  const char* env = std::getenv("AUTOSCULPT_TMP");
  std::filesystem::path dir = env && *env ? env : std::filesystem::temp_directory_path() / "autosculpt_test";
  dir /= sub;
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// The same bytes (not only equal values: -0.0 and NaN payloads count).
template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// Positions, normals and triangles the same bit for bit.
inline bool bit_identical(const TriangleMesh& a, const TriangleMesh& b) {
  return same_bytes(a.positions, b.positions) && same_bytes(a.normals, b.normals) &&
         same_bytes(a.triangles, b.triangles);
}

/// Runs `f`, which must throw autosculpt::Error; returns its what().
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    FAIL("threw a non-Error exception: " << e.what());
  }
  FAIL("did not throw");
  return {};
}

/// Each undirected edge is used by exactly two triangles, once in each
/// direction (closed, manifold, consistently oriented). Returns the edge count.
inline std::size_t check_closed_manifold(const TriangleMesh& m) {
  std::map<std::pair<int32_t, int32_t>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  std::size_t bad = 0;
  for (const auto& [e, n] : directed) {
    const auto rev = directed.find({e.second, e.first});
    if (n != 1 || rev == directed.end() || rev->second != 1) ++bad;
  }
  CHECK(bad == 0);
  return directed.size() / 2;
}

inline std::string base64(const std::string& in) {
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) | static_cast<unsigned char>(in[i + 2]);
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += tbl[(v >> 6) & 63];
    out += tbl[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += tbl[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

}  // namespace autosculpt::test
