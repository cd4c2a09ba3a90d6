#include "autosculpt/mesh/block_mesh.h"

#include <cmath>
#include <cstring>

#include "autosculpt/mesh/icosphere.h"
#include "mesh/mesh_test_util.h"

using namespace autosculpt;

namespace {

using test::bit_identical;
using test::same_bytes;

std::size_t blocks_for(std::size_t n) { return (n + BlockMesh::kBlockSize - 1) / BlockMesh::kBlockSize; }

}  // namespace

TEST_CASE("a BlockMesh materialises bit for bit the mesh it stores") {
  // 3 subdivisions: 642 vertices, 1,280 triangles (neither a multiple of the block size).
  TriangleMesh m = make_icosphere(3);
  m.positions[7].x() = -0.0;  // signs and odd bit patterns survive
  m.positions[8].y() = 1e-310;
  const BlockMesh b(m);
  CHECK(bit_identical(b.to_triangle_mesh(), m));
  CHECK(b == m);
  CHECK(b.vertex_count() == m.vertex_count());
  CHECK(b.triangle_count() == m.triangle_count());
  CHECK(b.block_count() == 2 * blocks_for(m.vertex_count()) + blocks_for(m.triangle_count()));
  CHECK(b.data_bytes() == m.positions.size() * 48 + m.triangles.size() * 12);

  SECTION("without normals") {
    m.normals.clear();
    const BlockMesh n(m);
    CHECK(n.to_triangle_mesh().normals.empty());
    CHECK(bit_identical(n.to_triangle_mesh(), m));
    CHECK_FALSE(n.has_normals());
  }
  SECTION("empty") {
    const BlockMesh e{TriangleMesh()};
    CHECK(e.to_triangle_mesh() == TriangleMesh());
    CHECK(e.block_count() == 0);
  }
}

TEST_CASE("a BlockMesh made like another shares exactly the blocks that are bitwise equal") {
  const TriangleMesh a = make_icosphere(4);  // 2,562 vertices: 6 blocks; 5,120 triangles: 10 blocks
  const BlockMesh ba(a);
  const std::size_t vb = blocks_for(a.vertex_count()), tb = blocks_for(a.triangle_count());

  SECTION("an equal mesh shares every block and takes no new block memory") {
    const BlockMesh same(a, &ba);
    CHECK(same.blocks_shared_with(ba) == ba.block_count());
    // only its own block pointers
    CHECK(BlockMesh::distinct_bytes({&ba, &same}) - BlockMesh::distinct_bytes({&ba}) ==
          same.block_count() * sizeof(std::shared_ptr<const int>));
  }
  SECTION("one moved vertex: its position and normal blocks are new, the rest shared") {
    TriangleMesh b = a;
    b.positions[1500] += Vec3(0, 0, 1e-12);
    b.normals[1500] = Vec3(0, 0, 1);
    const BlockMesh bb(b, &ba);
    CHECK(bb.blocks_shared_with(ba) == ba.block_count() - 2);
    CHECK(bit_identical(bb.to_triangle_mesh(), b));
    CHECK(bit_identical(ba.to_triangle_mesh(), a));  // the one shared from is untouched
  }
  SECTION("-0.0 is not 0.0: a bitwise compare") {
    TriangleMesh b = a;
    REQUIRE(b.positions[0].x() != 0.0);
    TriangleMesh z = a;
    z.positions[0].x() = 0.0;
    b.positions[0].x() = -0.0;
    const BlockMesh bz(z), bb(b, &bz);
    CHECK(bb.blocks_shared_with(bz) == bz.block_count() - 1);
    CHECK(std::signbit(bb.to_triangle_mesh().positions[0].x()));
  }
  SECTION("vertices and triangles appended at the end (dynamic topology): the leading blocks stay shared") {
    TriangleMesh b = a;
    for (int k = 0; k < 700; ++k) {
      b.positions.push_back(Vec3(0, 0, 2.0 + k));
      b.normals.push_back(Vec3(0, 0, 1));
      b.triangles.push_back({0, 1, static_cast<int32_t>(b.positions.size() - 1)});
    }
    const BlockMesh bb(b, &ba);
    // Every full block of a stays; a's last (partial) blocks and the new tail are new.
    const std::size_t full_v = a.vertex_count() / BlockMesh::kBlockSize, full_t = a.triangle_count() / BlockMesh::kBlockSize;
    CHECK(bb.blocks_shared_with(ba) == 2 * full_v + full_t);
    CHECK(bit_identical(bb.to_triangle_mesh(), b));
  }
  SECTION("a removed vertex filled by the last one (SculptMesh::compact) changes two blocks per array") {
    TriangleMesh b = a;
    b.positions[3] = b.positions.back();
    b.normals[3] = b.normals.back();
    b.positions.pop_back();
    b.normals.pop_back();
    for (auto& t : b.triangles)
      for (int32_t& v : t)
        if (v == static_cast<int32_t>(b.positions.size())) v = 3;
    const BlockMesh bb(b, &ba);
    CHECK(bb.blocks_shared_with(ba) >= 2 * (vb - 2) + (tb - 6));
    CHECK(bit_identical(bb.to_triangle_mesh(), b));
  }
  SECTION("every position moved: only the normals and triangles (unchanged) are shared") {
    TriangleMesh c = a;
    for (Vec3& p : c.positions) p += Vec3(1e-9, 0, 0);
    const BlockMesh bc(c, &ba);
    CHECK(bc.blocks_shared_with(ba) == vb + tb);
    CHECK(bit_identical(bc.to_triangle_mesh(), c));
  }
}

TEST_CASE("distinct_bytes counts each shared block once") {
  const TriangleMesh a = make_icosphere(4);
  const BlockMesh ba(a);
  std::vector<BlockMesh> copies;
  for (int k = 0; k < 10; ++k) {
    TriangleMesh b = a;
    b.positions[static_cast<std::size_t>(100 * k)] += Vec3(1e-9, 0, 0);
    copies.emplace_back(b, &ba);
  }
  std::vector<const BlockMesh*> all{&ba};
  for (const BlockMesh& c : copies) all.push_back(&c);
  const std::size_t one = BlockMesh::distinct_bytes({&ba}), eleven = BlockMesh::distinct_bytes(all);
  // 10 changed position blocks (at most), not 10 meshes.
  CHECK(eleven > one);
  CHECK(eleven < one + 10 * (BlockMesh::kBlockSize * sizeof(Vec3) + 64) + 10 * ba.block_count() * 16);
  CHECK(one >= ba.data_bytes());
}
