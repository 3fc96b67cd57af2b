#pragma once
// Deterministic particle data for the output tests: rank r's particles of output k.
// tests/engine/check_output.py rebuilds the same values (keep the two in step).

#include "tfsi/output/particle_writer.hpp"

#include <cstdint>
#include <vector>

namespace tfsi::test {

struct RankParticles {
  std::vector<std::int64_t> id;
  std::vector<double> position, velocity, displacement, damage, volume, force, stress;
  output::ParticleView view() const {
    output::ParticleView v;
    v.count = id.size();
    v.id = id.data();
    v.position = position.data();
    v.velocity = velocity.data();
    v.displacement = displacement.data();
    v.damage = damage.data();
    v.extra = {{"volume", volume.data(), 1}, {"force", force.data(), 3}, {"stress", stress.data(), 9}};
    return v;
  }
};

// Local count: differs per rank and per output; rank 1 has none at output 1.
inline std::size_t fixture_count(int rank, int k) { return (rank == 1 && k == 1) ? 0 : static_cast<std::size_t>(4 + 3 * rank + 2 * k); }
inline double fixture_time(int k) { return 0.1 * (k + 1); }
inline std::int64_t fixture_step(int k) { return 10 * (k + 1); }

inline RankParticles fixture(int rank, int k) {
  RankParticles p;
  const std::size_t n = fixture_count(rank, k);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t id = rank * 100000 + k * 1000 + static_cast<std::int64_t>(i);
    const double x = static_cast<double>(id);
    p.id.push_back(id);
    for (int c = 0; c < 3; ++c) {
      p.position.push_back(x + 0.25 * c);
      p.velocity.push_back(-x - 0.5 * c);
      p.displacement.push_back(1e-3 * x * (c + 1));
      p.force.push_back(7.0 * x + c);
    }
    p.damage.push_back(static_cast<double>(id % 7) / 7.0);
    p.volume.push_back(1e-6 * (1 + static_cast<double>(i)));
    for (int c = 0; c < 9; ++c) p.stress.push_back(9.0 * x + c);
  }
  return p;
}

}  // namespace tfsi::test
