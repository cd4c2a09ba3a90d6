// Tests of include/autosculpt/io/atomic_file.h on a disk that is full or
// read-only: one clear error, the file already there untouched, no temporary
// file left. Needs a small tmpfs of its own, which only root can mount; the
// test says so and checks nothing elsewhere (CI runs as root).
#include <catch2/catch.hpp>

#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/frame_cache.h"

using namespace autosculpt;
namespace fs = std::filesystem;

namespace {
struct SmallDisk {
  std::string dir;
  bool mounted = false;
  SmallDisk() {
    const char* t = std::getenv("AUTOSCULPT_TMP");
    fs::path p = t ? fs::path(t) : fs::temp_directory_path() / "autosculpt_test";
    p /= "small-disk-" + std::to_string(::getpid());
    fs::create_directories(p);
    dir = p.string();
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=256k") == 0;
  }
  ~SmallDisk() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  int temporaries() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().find(".tmp-") != std::string::npos;
    return n;
  }
};

std::string why(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("saving on a full disk: one error, the saved file intact, nothing left over", "[io][disk]") {
  SmallDisk d;
  if (!d.mounted) {
    WARN("cannot mount a small tmpfs here (needs root): the full-disk test checks nothing");
    return;
  }
  const std::string path = d.dir + "/s.autosculpt.json";
  write_file_atomically(path, "saved before\n");
  // Fill the disk.
  const std::string filler(200 * 1024, 'x');
  CHECK(why([&] { write_file_atomically(d.dir + "/filler", filler); }).empty());
  const std::string big(100 * 1024, 'y');
  const std::string e = why([&] { write_file_atomically(path, big); });
  CHECK(e.find(path) != std::string::npos);
  CHECK(e.find("No space left on device") != std::string::npos);
  CHECK(read_file_bytes(path) == "saved before\n");
  CHECK(d.temporaries() == 0);
  // The mesh cache on a full disk: an Error, the session untouched.
  Session s;
  Keyframe k;
  k.index = 0;
  Manipulation m;
  m.id = 1;
  m.translation = Vec3(1, 0, 0);
  k.operations.emplace_back(m);
  k.current_mesh = std::make_shared<const TriangleMesh>(make_icosphere(4));
  s.frames.push_back(k);
  CHECK(!why([&] { write_frame_cache(s, path); }).empty());
  CHECK(read_file_bytes(path) == "saved before\n");
}

TEST_CASE("saving on a read-only disk: one error naming it, the saved file intact", "[io][disk]") {
  SmallDisk d;
  if (!d.mounted) {
    WARN("cannot mount a small tmpfs here (needs root): the read-only test checks nothing");
    return;
  }
  const std::string path = d.dir + "/s.autosculpt.json";
  write_file_atomically(path, "saved before\n");
  REQUIRE(::mount("tmpfs", d.dir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=256k") == 0);
  const std::string e = why([&] { write_file_atomically(path, "new\n"); });
  CHECK(e.find("Read-only file system") != std::string::npos);
  CHECK(read_file_bytes(path) == "saved before\n");
  CHECK(d.temporaries() == 0);
}
