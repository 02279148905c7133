# Seed-002-style bifurcation run: JIS 6306 rotor, disc horizontal displacement x_d at the
# Poincaré section against shaft speed, with and without outer-race waviness (N = 7,
# Pmax = 1 µm), linear (k3 = 0) and cubic (k3 = 1e16 N/m^3) shaft. Balanced rotor, so the
# section is taken once per VC period (section: auto, docs/model.md §5).
#   rotorcm study run docs/figures/seed002_speed_sweep.yaml && \
#     rotorcm report out/seed002_speed_sweep -o out/seed002
name: seed002_speed_sweep
model: ball_bearing
preset: jis6306
seed: 0
fixed:
  eccentricity_m: 0.0
  outer_waviness_order: 7
sweep:
  - parameter: shaft_speed_hz
    grid: {from: 5.0, to: 300.0, steps: 119, spacing: linear}
  - parameter: outer_waviness_pmax_m
    values: [0.0, 1.0e-6]
  - parameter: cubic_stiffness_n_per_m3
    values: [0.0, 1.0e16]
simulation:
  transient_revolutions: 200
  continued_transient_revolutions: 100
  kept_revolutions: 100
  samples_per_revolution: 64
  section: auto
keep:
  poincare: [disc_x]
  motion: true
  lines: false
  amplitude: []
  diagnosis: false
execution:
  points_per_task: 17
  continuation: true
output: ../../out/seed002_speed_sweep
