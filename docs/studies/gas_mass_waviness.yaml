# Gas journal bearing rotor (docs/model.md §6, seed 000): half rotor mass × circumferential bore
# waviness amplitude (N = 5), seed windows 600 + 200 revolutions on the default 72 × 16 film
# grid. 19 masses × 7 amplitudes = 133 points, ≈ 7 worker-s per point (docs/gas_bearing.md):
# ≈ 8 min on 2 idle cores. Reduced, measured variant: gas_mass_waviness_small.yaml.
#   rotorcm study run docs/studies/gas_mass_waviness.yaml
#   rotorcm study plot out/studies/gas_mass_waviness -o gas_map.png --amplitude rotor_x_pp_m
name: gas-mass-waviness
model: gas_journal
preset: default
fixed:
  circ_wave_number: 5
sweep:
  - parameter: half_rotor_mass_kg       # continuation axis
    grid: {from: 0.1, to: 1.0, steps: 19}
  - parameter: circ_wave_amplitude_m
    grid: {from: 0.0, to: 3.0e-6, steps: 7}
simulation:
  transient_revolutions: 600
  continued_transient_revolutions: 300
  kept_revolutions: 200
  samples_per_revolution: 40
keep:
  poincare: [rotor_x, rotor_y]
  motion: true
  lines: {channel: rotor_x, count: 5}
  amplitude: [rotor_x, rotor_y]
execution:
  points_per_task: 5
output: ../../out/studies/gas_mass_waviness
