// Checkpoint files (engine/output/checkpoint.hpp): round trip, listing, and what an interrupted write
// leaves behind. Serial.
#include <catch2/catch.hpp>

#include "tfsi/output/checkpoint.hpp"
#include "tfsi/output/particle_writer.hpp"  // OutputError

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace tfsi;

namespace {

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("tfsi_checkpoint_" + std::to_string(::getpid()));
  Scratch() { fs::remove_all(dir); fs::create_directories(dir); }
  ~Scratch() { std::error_code ec; fs::remove_all(dir, ec); }
};

output::Checkpoint sample(double t, std::int64_t step) {
  output::Checkpoint c;
  c.time = t;
  c.step = step;
  c.run = "case";
  c.real["x"] = {1.0, -2.5, t};
  c.real["empty"] = {};
  c.integer["ids"] = {7, 3, step};
  return c;
}

void touch(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST_CASE("a checkpoint reads back exactly what was written", "[checkpoint]") {
  Scratch s;
  const std::string path = output::checkpoint_path(s.dir.string(), "case", 40);
  output::write_checkpoint(path, sample(0.25, 40));
  const auto c = output::read_checkpoint(path);
  CHECK(c.time == 0.25);
  CHECK(c.step == 40);
  CHECK(c.run == "case");
  CHECK(c.real.at("x") == std::vector<double>{1.0, -2.5, 0.25});
  CHECK(c.real.at("empty").empty());
  CHECK(c.integer.at("ids") == std::vector<std::int64_t>{7, 3, 40});
  CHECK_FALSE(fs::exists(path + ".tmp"));
}

TEST_CASE("listing takes complete checkpoints of the run only, sorted by time", "[checkpoint]") {
  Scratch s;
  const std::string d = s.dir.string();
  output::write_checkpoint(output::checkpoint_path(d, "case", 60), sample(0.3, 60));
  output::write_checkpoint(output::checkpoint_path(d, "case", 20), sample(0.1, 20));
  output::write_checkpoint(output::checkpoint_path(d, "other", 20), sample(0.1, 20));
  // What a kill -9 during a write leaves: a truncated .tmp; and a damaged file under a final name.
  touch(output::checkpoint_path(d, "case", 80) + ".tmp", "\x89HDF partial");
  touch(output::checkpoint_path(d, "case", 100), "not hdf5");
  const auto all = output::list_checkpoints(d, "case");
  REQUIRE(all.size() == 2);
  CHECK(all[0].time == 0.1);
  CHECK(all[0].step == 20);
  CHECK(all[1].time == 0.3);
  CHECK(all[1].path == output::checkpoint_path(d, "case", 60));
  CHECK(output::list_checkpoints(d, "missing").empty());
  CHECK(output::list_checkpoints((s.dir / "nowhere").string(), "case").empty());
}

TEST_CASE("interrupted writes are removed, complete checkpoints and other runs' files are kept", "[checkpoint]") {
  Scratch s;
  const std::string d = s.dir.string();
  const std::string done = output::checkpoint_path(d, "case", 20);
  output::write_checkpoint(done, sample(0.1, 20));
  const std::string stale1 = output::checkpoint_path(d, "case", 40) + ".tmp";
  const std::string stale2 = output::checkpoint_path(d, "case", 60) + ".tmp";
  const std::string foreign = output::checkpoint_path(d, "other", 40) + ".tmp";
  for (const auto& p : {stale1, stale2, foreign}) touch(p, "partial");
  touch(s.dir / "case_checkpoint_.h5.tmp", "no index: not one of ours");  // prefix + suffix only
  CHECK(output::remove_interrupted_checkpoints(d, "case") == 2);
  CHECK_FALSE(fs::exists(stale1));
  CHECK_FALSE(fs::exists(stale2));
  CHECK(fs::exists(done));
  CHECK(fs::exists(foreign));
  CHECK(fs::exists(s.dir / "case_checkpoint_.h5.tmp"));
  CHECK(output::read_checkpoint(done).step == 20);
  CHECK(output::remove_interrupted_checkpoints(d, "case") == 0);
  CHECK(output::remove_interrupted_checkpoints((s.dir / "nowhere").string(), "case") == 0);
}

TEST_CASE("reading a damaged checkpoint names the file", "[checkpoint]") {
  Scratch s;
  const std::string bad = (s.dir / "case_checkpoint_000000001.h5").string();
  touch(bad, "not hdf5");
  CHECK_THROWS_WITH(output::read_checkpoint(bad), Catch::Contains(bad));
}
