// The particle output of a run (tfsi/output/particle_writer.hpp): when an output is due, and the fields of the
// coupled view it writes (positions, velocity, displacement, damage, body; for deformable bodies the von Mises
// stress, the deformed volume J V and the material region; with walls the surface damage and detachment time).
#pragma once

#include "detachment.hpp"
#include "domain_exits.hpp"
#include "scene.hpp"
#include "tfsi/output/particle_writer.hpp"

#include <mpi.h>

#include <memory>
#include <string>

namespace tfsi::engine {

class ParticleOutput {
 public:
  ParticleOutput(MPI_Comm app, const std::string& h5_path);

  // output_interval <= 0: only the first and the final outputs.
  void set_interval(double output_interval) { interval_ = output_interval; }
  // Restart: keep the outputs up to t (the checkpoint's), drop the later ones.
  void resume(double t) { writer_->resume(t); }
  double last_file_time() const { return writer_->last_output_time(); }
  std::size_t outputs_written() const { return writer_->outputs_written(); }

  // Writes when due (every interval, at step 0) or when `final_output` (once per time). Collective.
  void write(const Scene& scene, const Detachment& detachment, double t, long step, bool final_output = false);

  // The wall anchors as the table /anchors of the particle file (written once, by rank 0's copy). Collective.
  void write_anchors(const Scene& scene, MPI_Comm app);
  // The particles of this rank that left the fluid domain, as the table /exits of the particle file. Collective.
  void write_exits(const std::vector<ExitRecord>& mine);

  // Checkpointed schedule.
  double next_time = 0;       // next due output time
  double last_time = -1;      // time of the last output written

 private:
  std::unique_ptr<output::ParticleWriter> writer_;
  double interval_ = -1;
};

}  // namespace tfsi::engine
