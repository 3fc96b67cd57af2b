#include "particle_output.hpp"

#include "tfsi/pd/mat3.hpp"
#include "tfsi/pd/stress_measures.hpp"

#include <cmath>
#include <vector>

namespace tfsi::engine {

ParticleOutput::ParticleOutput(MPI_Comm app, const std::string& h5_path)
    : writer_(std::make_unique<output::ParticleWriter>(app, h5_path)) {}

void ParticleOutput::write(const Scene& scene, const Detachment& detachment, double t, long step, bool final_output) {
  const double tol = 1e-9 * std::max(1.0, std::fabs(t));
  const bool due = interval_ > 0 && t >= next_time - tol;
  if (!(due || final_output || step == 0)) return;
  if (final_output && last_time == t && writer_->outputs_written() > 0) return;
  const SolidView& s = scene.solid();
  const std::size_t n = s.size(), n0 = scene.rigid_count();
  std::vector<double> disp(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const double* x0 = scene.reference_position(k);
    for (int a = 0; a < 3; ++a) disp[3 * k + a] = s.x[3 * k + a] - x0[a];
  }
  std::vector<double> body(s.body.begin(), s.body.end());
  output::ParticleView view;
  view.count = n;
  view.id = s.id.data();
  view.position = s.x.data();
  view.velocity = s.v.data();
  view.displacement = disp.data();
  view.damage = s.damage.data();
  view.extra.push_back({"body", body.data(), 1});
  std::vector<double> von_mises, deformed_volume, detach, region(n, 0.0);
  if (const pd_mpi::DistributedModel* pd = scene.pd()) {
    const pd::Model& m = pd->local();
    von_mises.assign(n, 0.0);
    deformed_volume.assign(n, 0.0);
    for (std::size_t k = 0; k < scene.pd_index().size(); ++k) {
      const std::size_t i = scene.pd_index()[k];
      von_mises[n0 + k] = pd::von_mises_stress(m.stress() + 9 * i, m.deformation_gradient() + 9 * i);
      // J V (J = det F of (10)): summed over a region, the region's current volume.
      deformed_volume[n0 + k] = pd::m3::det(m.deformation_gradient() + 9 * i) * m.volumes()[i];
      region[n0 + k] = scene.region()[i];
    }
    view.extra.push_back({"von_mises", von_mises.data(), 1});
    view.extra.push_back({"deformed_volume", deformed_volume.data(), 1});
    view.extra.push_back({"region", region.data(), 1});
    if (scene.has_walls()) {
      detach.assign(n, -1.0);
      for (std::size_t k = 0; k < scene.pd_index().size(); ++k)
        detach[n0 + k] = detachment.particle_time[scene.pd_index()[k]];
      view.extra.push_back({"surface_damage", s.surface_damage.data(), 1});
      view.extra.push_back({"detach_time", detach.data(), 1});
    }
  }
  writer_->write(t, step, view);
  last_time = t;
  if (interval_ > 0)
    while (next_time <= t + 1e-9 * std::max(1.0, std::fabs(t))) next_time += interval_;
}

void ParticleOutput::write_anchors(const Scene& scene, MPI_Comm app) {
  int rank = 0;
  MPI_Comm_rank(app, &rank);
  const std::vector<double>& a = scene.anchors();
  const std::size_t n = rank == 0 ? a.size() / 3 : 0;
  std::vector<std::int64_t> id(n);
  for (std::size_t k = 0; k < n; ++k) id[k] = static_cast<std::int64_t>(k);
  output::TableView t;
  t.count = n;
  t.id = id.data();
  t.columns = {{"position", a.data(), 3}};
  writer_->write_table("anchors", t);
}

void ParticleOutput::write_exits(const std::vector<ExitRecord>& mine) {
  const std::size_t n = mine.size();
  std::vector<std::int64_t> id(n);
  std::vector<double> body(n), time(n), x(3 * n), v(3 * n), patch(n), volume(n);
  for (std::size_t k = 0; k < n; ++k) {
    const ExitRecord& e = mine[k];
    id[k] = e.id;
    body[k] = e.body;
    time[k] = e.time;
    patch[k] = e.patch;
    volume[k] = e.volume;
    for (int a = 0; a < 3; ++a) {
      x[3 * k + a] = e.x[a];
      v[3 * k + a] = e.v[a];
    }
  }
  output::TableView t;
  t.count = n;
  t.id = id.data();
  t.columns = {{"body", body.data(), 1},   {"time", time.data(), 1},     {"position", x.data(), 3},
               {"velocity", v.data(), 3}, {"patch", patch.data(), 1},   {"volume", volume.data(), 1}};
  writer_->write_table("exits", t);
}

}  // namespace tfsi::engine
