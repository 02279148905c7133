# Bifurcation diagram of the disc x at the keyphasor section against shaft speed (docs/model.md §5,
# seed 002 Fig. "x_d vs rotating speed"): 60 speeds, continuation over runs of 10 speeds.
#   rotorcm study run docs/studies/jis6306_speed_bifurcation.yaml
#   rotorcm study plot out/studies/jis6306_speed_bifurcation -o bifurcation.png
name: jis6306-speed-bifurcation
model: ball_bearing
preset: jis6306
fixed:
  eccentricity_m: 5.0e-5
  radial_gap_m: 1.0e-5
sweep:
  - parameter: shaft_speed_hz
    grid: {from: 10.0, to: 100.0, steps: 60}
simulation:
  transient_revolutions: 200
  continued_transient_revolutions: 100
  kept_revolutions: 100
  samples_per_revolution: 64
keep:
  poincare: [disc_x, disc_y]
  motion: true
  amplitude: [disc_x]
execution:
  points_per_task: 10
output: ../../out/studies/jis6306_speed_bifurcation
