# Paper 3.5 at CI resolution: the thick elastic beam (neo-Hookean, E = 1e4 Pa, nu = 0.4) clamped to the floor
# of the channel, two-way coupled, d_p = core cell = 0.05 m (2 x 4 x 8 particles + 3 clamped layers, 3,072
# cells), dt = 2e-3 s, t_s = 0 with a 0.5 s ramp, 2 s simulated. Bounds, from physics and the references:
#  - the probe (0.45, 0.15, 0.15) moves downstream, u_x in [7, 30] mm (Tukovic 14.63 mm, paper 14.51 mm:
#    within a factor 2 at this resolution);
#  - momentum balance: the fluid-side force on the beam (minus the forcing) and the solid-side force (32)
#    summed over the particles agree to 10 % over the last 0.5 s; this is the default coupling.solid_force
#    (auto = reaction for a deformable body, gMax 0.9 in the forcing; slip would give the particles 0.43 of
#    the fluid-side force; a larger gMax feeds the deforming beam's interior pressure back unstably);
#  - no instability: no free particle faster than 0.2 m/s at any output (the beam's own velocity scale is
#    u_x / (T / 4) ~ 0.07 m/s for its first period T ~ 0.8 s).
# The defaults throughout (pd.stabilisation_scale 1/3: docs/pd.md, 'Stabilisation and bending'). Measured: u_x 8.5 mm at 2 s (the
# beam is two particles thick here; 14.65 mm at d_p = 0.025), forces 5.17 / 5.24 N.
if(NOT TFSI_BUILD_FOAM_ADAPTER)
  return()
endif()
add_test(NAME integration.beam.coarse
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/benchmarks/beam/beam.py --dp 0.05 --dt 0.002 --ts 0 --ramp 0.5
                 --t-end 2.0 --output-interval 0.05 --out ${CMAKE_CURRENT_BINARY_DIR}/runs/beam
                 --assert-ux 7 30 --assert-force-balance 0.1 --assert-max-speed 0.2)
set_tests_properties(integration.beam.coarse PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300
                     ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")
