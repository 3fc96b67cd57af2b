#pragma once
// Strength of the adhesive law (46)-(49) on the particle lattice (issue 16): what a pull-off experiment
// measures, per unit k_a, so that k_a can be set from a measured interface strength and compared across
// lattices and influence functions.
//
//  * flat_wall_curve: a rigid half-space of particles (simple cubic lattice of spacing d_p) above a flat wall
//    whose anchors fill the layers below it to a given depth, moved rigidly by u along a direction (the wall
//    normal: pull-off; in the wall's plane: shear). The stress the adhesive bonds of one column carry, per unit
//    k_a, as a function of u: a lattice sum, exact for a uniform pull and independent of d_p.
//  * pull_off_test: the virtual experiment on a deformable patch of a given material, built and run with
//    Model (a square patch on an anchor slab reaching a horizon beyond it, its top layers gripped and moved at a
//    slow speed); its rigid form (every particle moved with the grip) reproduces flat_wall_curve.
#include <cstddef>
#include <vector>

#include "tfsi/pd/model.hpp"

namespace tfsi::pd {

// Dimensionless: u in d_p, stress in k_a, work in k_a d_p.
struct WallCurve {
  std::vector<double> u, stress;  // the curve (samples)
  double peak = 0.0;              // largest stress / k_a (the interface strength per unit k_a)
  double u_peak = 0.0;            // where it is reached / d_p
  double work = 0.0;              // work of separation / (k_a d_p): integral of stress du to full separation
  std::size_t bonds = 0;          // adhesive bonds of one column
};

// horizon_factor = delta / d_p; anchor_depth: thickness of the anchor layer / d_p (the engine's default wall
// thickness is the horizon); direction: of the motion of the body (normalised here; z is the wall normal,
// pointing into the body). Bond factors are irreversible over the monotonic motion, as in the model.
WallCurve flat_wall_curve(double horizon_factor, Influence w, double s1a, double s2a, double anchor_depth,
                          const Vec3& direction);

// k_a per unit pull-off strength: the normal flat-wall peak for the horizon of anchor depth (cached by the
// caller where it matters; about 20 ms).
inline double flat_wall_normal_strength(double horizon_factor, Influence w, double s1a, double s2a) {
  return flat_wall_curve(horizon_factor, w, s1a, s2a, horizon_factor, Vec3{0.0, 0.0, 1.0}).peak;
}

struct PullOffSpec {
  Options options;              // lattice (dp, horizon_factor), influence, stabilisation, stability
  MaterialParams material;      // the body's material with its adhesion (k_a, or the strength sa)
  int patch = 0;                // side of the square patch in particles (0: 4 horizons)
  int height = 0;               // particle layers above the wall, the grip included (0: 2 horizons)
  int grip = 0;                 // top layers moved with the grip (0: one horizon)
  double anchor_depth = 0.0;    // anchor layer thickness / d_p (0: the horizon)
  Vec3 direction{0.0, 0.0, 1.0};  // motion of the grip; z is the wall normal (into the body)
  bool rigid = false;           // move every particle with the grip (the set-up of flat_wall_curve)
  double speed = 0.0;           // grip speed, m/s (0: 1e-3 of the P-wave speed; rigid: the P-wave speed)
  double damping = -1.0;        // theta of (22) during the test (< 0: the P-wave speed over the patch height)
  double record = 2e-3;         // grip travel between two recorded samples / d_p
  double tail = 0.0;            // stop once past the peak the traction is below tail * peak (0: at separation)
};

struct PullOffResult {
  std::vector<double> u, stress;  // grip displacement (m), wall traction on the patch along -direction (Pa)
  double peak = 0.0, u_peak = 0.0;  // Pa, m
  double work = 0.0;                // J/m^2
  double ka = 0.0;                  // the k_a the patch used (resolved from the strength if given)
  double area = 0.0;                // contact area patch^2 d_p^2, m^2
  std::size_t particles = 0, anchors = 0, adhesive_bonds = 0;
  long substeps = 0;
  bool separated = false;           // every adhesive bond broken at the end (else: stopped by tail)
};

PullOffResult pull_off_test(const PullOffSpec& spec);

}  // namespace tfsi::pd
