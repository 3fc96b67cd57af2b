# A soft Ogden block (NOSB peridynamics) carried by the lid-driven cavity flow: two-way coupling through
# F' o F and the force (32) on the particles, B o B' and the forcing (35) on the fluid.
# rho_s = rho_f: stable because the particle velocity in (32) is taken at every PD sub-step, implicitly
# (docs/architecture.md, "Deformable bodies"); run to 4 s the block is carried by the primary vortex.
version: 1
run:
  name: deformable
  output_dir: output
coupling:
  active_margin: 0.05         # two CFD cells of 0.025 m
  # slip, not the default reaction (auto): on this one-cell-thick 2D mesh the reaction force lets a free body
  # drift out of the plane (z), which the mesh cannot resist (docs/architecture.md, "Current limits"); the
  # slip force keeps it in plane and makes the engine-rank comparison exact (tests/integration).
  solid_force: slip
fluid:
  rho: 1000
particles:
  spacing: 0.0125             # two particle layers across the one-cell-thick 2D mesh
pd:
  damping: 0
  courant: 0.01
forcing:
  ramp: {start: 0.0, duration: 0.05}
bodies:
  - name: blob
    kind: deformable
    shape: {type: box, min: [0.4, 0.6, 0.0], max: [0.6, 0.7, 0.025]}
    material: {law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000}
