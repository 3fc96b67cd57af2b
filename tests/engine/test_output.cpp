// Parallel particle output: write with ParticleWriter on every rank of MPI_COMM_WORLD, read back with
// the serial reader, compare with the fixture. Registered at 1 and 2 ranks.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "particle_fixture.hpp"
#include "tfsi/output/particle_writer.hpp"

#include <mpi.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace tfsi;

namespace {

int world_rank() { int r = 0; MPI_Comm_rank(MPI_COMM_WORLD, &r); return r; }
int world_size() { int s = 0; MPI_Comm_size(MPI_COMM_WORLD, &s); return s; }

// A fresh folder name shared by all ranks (rank 0's pid), not created.
fs::path scratch(const std::string& tag) {
  int pid = static_cast<int>(::getpid());
  MPI_Bcast(&pid, 1, MPI_INT, 0, MPI_COMM_WORLD);
  const fs::path p = fs::temp_directory_path() /
                     ("tfsi_output_" + tag + "_np" + std::to_string(world_size()) + "_" + std::to_string(pid));
  if (world_rank() == 0) fs::remove_all(p);
  MPI_Barrier(MPI_COMM_WORLD);
  return p;
}

// Removes the scratch folder when the test case ends, also when a REQUIRE fails.
struct Cleanup {
  fs::path dir;
  ~Cleanup() {
    MPI_Barrier(MPI_COMM_WORLD);
    std::error_code ec;
    if (world_rank() == 0) fs::remove_all(dir, ec);
  }
};

// The global arrays of output k, rank order, from the fixture.
test::RankParticles global_fixture(int k) {
  test::RankParticles all;
  for (int r = 0; r < world_size(); ++r) {
    const auto p = test::fixture(r, k);
    auto append = [](auto& dst, const auto& src) { dst.insert(dst.end(), src.begin(), src.end()); };
    append(all.id, p.id);
    append(all.position, p.position);
    append(all.velocity, p.velocity);
    append(all.displacement, p.displacement);
    append(all.damage, p.damage);
    append(all.volume, p.volume);
    append(all.force, p.force);
    append(all.stress, p.stress);
  }
  return all;
}

const output::ExtraField* find_extra(const output::StepData& d, const std::string& name) {
  for (const auto& e : d.extra) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

}  // namespace

TEST_CASE("round trip: every rank's particles land at their global offsets", "[output][Parallel]") {
  const fs::path dir = scratch("roundtrip");
  const Cleanup cleanup{dir};
  const std::string h5 = (dir / "sub" / "run.h5").string();
  {
    output::ParticleWriter w(MPI_COMM_WORLD, h5);
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK_FALSE(fs::exists(dir));  // nothing on disk before the first write
    for (int k = 0; k < 3; ++k) {
      const auto p = test::fixture(world_rank(), k);
      w.write(test::fixture_time(k), test::fixture_step(k), p.view());
      CHECK(w.outputs_written() == static_cast<std::size_t>(k + 1));
    }
    CHECK(w.xdmf_path() == (dir / "sub" / "run.xdmf").string());
    w.close();
  }
  MPI_Barrier(MPI_COMM_WORLD);

  REQUIRE(output::output_count(h5) == 3);
  const std::vector<double> times = output::output_times(h5);
  CHECK(times == std::vector<double>{test::fixture_time(0), test::fixture_time(1), test::fixture_time(2)});
  for (int k = 0; k < 3; ++k) {
    INFO("output " << k);
    const output::StepData d = output::read_step(h5, static_cast<std::size_t>(k));
    const auto want = global_fixture(k);
    CHECK(d.time == test::fixture_time(k));
    CHECK(d.step == test::fixture_step(k));
    CHECK(d.id == want.id);
    CHECK(d.position == want.position);
    CHECK(d.velocity == want.velocity);
    CHECK(d.displacement == want.displacement);
    CHECK(d.damage == want.damage);
    REQUIRE(d.extra.size() == 3);
    const auto* vol = find_extra(d, "volume");
    const auto* force = find_extra(d, "force");
    const auto* stress = find_extra(d, "stress");
    REQUIRE(vol);
    REQUIRE(force);
    REQUIRE(stress);
    CHECK(vol->components == 1);
    CHECK(force->components == 3);
    CHECK(stress->components == 9);
    CHECK(vol->values == want.volume);
    CHECK(force->values == want.force);
    CHECK(stress->values == want.stress);
  }
  CHECK_THROWS_AS(output::read_step(h5, 3), output::OutputError);

  // The sidecar lists the three outputs with their times and sizes.
  std::ifstream x(dir / "sub" / "run.xdmf");
  std::stringstream text;
  text << x.rdbuf();
  const std::string s = text.str();
  CHECK(s.find("CollectionType=\"Temporal\"") != std::string::npos);
  for (int k = 0; k < 3; ++k) {
    std::ostringstream n;
    n << "NumberOfElements=\"" << global_fixture(k).id.size() << "\"";
    CHECK(s.find(n.str()) != std::string::npos);
    CHECK(s.find("run.h5:/steps/00000" + std::to_string(k) + "/stress") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(dir / "sub" / "run.xdmf.tmp"));
}

TEST_CASE("a rank with zero particles everywhere and an empty output", "[output][Parallel]") {
  const fs::path dir = scratch("empty");
  const Cleanup cleanup{dir};
  const std::string h5 = (dir / "e.h5").string();
  {
    output::ParticleWriter w(MPI_COMM_WORLD, h5);
    output::ParticleView none;  // count 0, null pointers, no extra fields
    w.write(0.5, 1, none);
    const auto p = test::fixture(0, 0);
    output::ParticleView v = world_rank() == 0 ? p.view() : none;
    v.extra.clear();
    w.write(1.0, 2, v);
  }  // destructor closes
  MPI_Barrier(MPI_COMM_WORLD);
  const auto d0 = output::read_step(h5, 0);
  CHECK(d0.count() == 0);
  CHECK(d0.time == 0.5);
  const auto d1 = output::read_step(h5, 1);
  CHECK(d1.id == test::fixture(0, 0).id);
  CHECK(d1.position == test::fixture(0, 0).position);
  CHECK(d1.extra.empty());
}

TEST_CASE("bad input throws on every rank before touching the file", "[output][Parallel]") {
  const fs::path dir = scratch("bad");
  const Cleanup cleanup{dir};
  const std::string h5 = (dir / "b.h5").string();
  output::ParticleWriter w(MPI_COMM_WORLD, h5);
  const auto p = test::fixture(world_rank(), 0);

  SECTION("a field with 2 components") {
    output::ParticleView v = p.view();
    v.extra[1].components = 2;
    CHECK_THROWS_WITH(w.write(0.1, 1, v), Catch::Contains("allowed: 1, 3, 9"));
  }
  SECTION("an extra field named like a standard one") {
    output::ParticleView v = p.view();
    v.extra[0].name = "velocity";
    CHECK_THROWS_AS(w.write(0.1, 1, v), output::OutputError);
  }
  SECTION("ranks that disagree on the time") {
    if (world_size() > 1) {
      CHECK_THROWS_WITH(w.write(world_rank() == 0 ? 0.1 : 0.2, 1, p.view()), Catch::Contains("disagree"));
    } else {
      // Only one rank: a layout error on "another rank" cannot happen; check the local null pointer.
      output::ParticleView v = p.view();
      v.velocity = nullptr;
      CHECK_THROWS_AS(w.write(0.1, 1, v), output::OutputError);
    }
  }
  MPI_Barrier(MPI_COMM_WORLD);
  CHECK_FALSE(fs::exists(dir));  // rejected before the file was created
  w.close();
  CHECK_THROWS_AS(w.write(0.1, 1, p.view()), output::OutputError);
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  Catch::Session session;
  int rc = session.applyCommandLine(argc, argv);
  if (rc == 0) rc = session.run();
  int worst = 0;
  MPI_Allreduce(&rc, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return worst;
}
