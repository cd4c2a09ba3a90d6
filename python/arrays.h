#pragma once
// NumPy conversions of the bindings: (n, 3) float64 arrays of positions and
// normals, (n,) arrays of per-sample values, (m, 3) int32 triangles. An array
// of the wrong shape is refused with a ValueError that names the argument and
// both shapes ("Stroke.positions: expected an array of shape (n, 3), got (4, 2)").
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "autosculpt/core/types.h"

namespace autosculpt_py {

namespace py = pybind11;
using autosculpt::Vec3;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IndexArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

inline std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// Throws ValueError unless `a` is (rows, cols); rows < 0 accepts any count.
inline void require_shape(const py::array& a, py::ssize_t rows, py::ssize_t cols, const char* what) {
  const bool ok = cols < 0 ? (a.ndim() == 1 && (rows < 0 || a.shape(0) == rows))
                           : (a.ndim() == 2 && a.shape(1) == cols && (rows < 0 || a.shape(0) == rows));
  if (ok) return;
  std::string want = rows < 0 ? "n" : std::to_string(rows);
  want = cols < 0 ? "(" + want + ",)" : "(" + want + ", " + std::to_string(cols) + ")";
  throw py::value_error(std::string(what) + ": expected an array of shape " + want + ", got " + shape_text(a));
}

/// #rows x 3 float64 array of `n` vectors taken by `get(i)`.
template <class Get>
DoubleArray vec3_array(std::size_t n, Get get) {
  DoubleArray out({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  auto r = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = get(i);
    for (int k = 0; k < 3; ++k) r(static_cast<py::ssize_t>(i), k) = v[k];
  }
  return out;
}

template <class Get>
DoubleArray scalar_array(std::size_t n, Get get) {
  DoubleArray out(static_cast<py::ssize_t>(n));
  auto r = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) r(static_cast<py::ssize_t>(i)) = get(i);
  return out;
}

/// The rows of an (n, 3) array (ValueError otherwise; rows < 0: any n).
inline std::vector<Vec3> to_vec3s(const DoubleArray& a, py::ssize_t rows, const char* what) {
  require_shape(a, rows, 3, what);
  auto r = a.unchecked<2>();
  std::vector<Vec3> v(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) v[static_cast<std::size_t>(i)] = Vec3(r(i, 0), r(i, 1), r(i, 2));
  return v;
}

inline std::vector<double> to_doubles(const DoubleArray& a, py::ssize_t rows, const char* what) {
  require_shape(a, rows, -1, what);
  return std::vector<double>(a.data(), a.data() + a.shape(0));
}

/// A 3-vector from any sequence of 3 numbers ((3,) array, list, tuple).
inline Vec3 to_vec3(const DoubleArray& a, const char* what) {
  require_shape(a, 3, -1, what);
  return Vec3(a.at(0), a.at(1), a.at(2));
}

inline DoubleArray vec3_to_array(const Vec3& v) {
  return vec3_array(1, [&](std::size_t) { return v; }).reshape({3});
}

}  // namespace autosculpt_py
