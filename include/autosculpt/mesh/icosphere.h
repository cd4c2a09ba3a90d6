#pragma once
#include "autosculpt/config.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

/// A sphere of `radius` centred at `center`, made by subdividing an icosahedron
/// `subdivisions` times (20 * 4^subdivisions triangles, 10 * 4^s + 2 vertices)
/// and projecting onto the sphere. Watertight, manifold, outward CCW winding,
/// normals computed by TriangleMesh::compute_vertex_normals (so a mesh written
/// as OBJ and read back compares equal). Deterministic: the same arguments give the
/// same vertex numbering on every platform. The library's default base shape is
/// make_icosphere(5): 20,480 triangles, 10,242 vertices.
/// Throws Error when subdivisions is outside [0, 8], radius is not finite and
/// positive, or center is not finite.
TriangleMesh make_icosphere(int subdivisions, double radius = 1.0,
                            const Vec3& center = Vec3::Zero());

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/mesh/icosphere.cpp"
#endif
