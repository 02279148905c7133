# Stability map of the JIS 6306 rotor (docs/model.md §3, seed 002 model): shaft speed × radial gap.
# Full seed-style map: 100 speeds × 20 gaps = 2000 points with the docs/model.md §5 windows
# (200 revolutions discarded at a task's first point, 100 at the following ones, 100 kept).
# Measured 2026-12-13: 182.9 s on the 2 local workers (0.18 worker-s/point, 3 min 14 s wall
# with start-up); plot: docs/studies/jis6306_speed_clearance.png. Well under a minute on a
# 32-core Dask cluster.
# Reduced, measured variant: jis6306_speed_clearance_small.yaml.
#   rotorcm study run docs/studies/jis6306_speed_clearance.yaml
#   rotorcm study plot out/studies/jis6306_speed_clearance -o map.png --amplitude disc_x_pp_m
name: jis6306-speed-clearance
model: ball_bearing
preset: jis6306
seed: 0
fixed:
  eccentricity_m: 5.0e-5          # disc unbalance (docs/model.md §2.1, 0.05 mm)
sweep:
  - parameter: shaft_speed_hz     # continuation axis (points of a task go up in speed)
    grid: {from: 10.0, to: 100.0, steps: 100}
  - parameter: radial_gap_m       # γ0 per ball (catalogue Cr = 2 γ0)
    grid: {from: 0.0, to: 2.0e-5, steps: 20}
simulation:
  transient_revolutions: 200
  continued_transient_revolutions: 100
  kept_revolutions: 100
  samples_per_revolution: 64
  section: keyphasor
keep:
  poincare: [disc_x, disc_y]
  motion: true
  lines: {channel: disc_x, count: 5}
  amplitude: [disc_x, disc_y]
execution:
  points_per_task: 10
  continuation: true
output: ../../out/studies/jis6306_speed_clearance
