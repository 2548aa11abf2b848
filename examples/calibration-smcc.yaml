# Calibration: the particle-particle static and rolling friction of SMCC 90 against its
# dynamic angle of repose in the study's rotating drum (400 mm, 30 % fill, 25 rpm), at the
# coarse-graining of examples/demo-lab-v.yaml (7 mm particles), which is what the parameters
# must work at. The study published only the relative biases of its bulk tests (NOTES.md,
# Table 6), not the measured angles: `measured: 38` below is an example value; put your own
# measurement (and its standard deviation) there.
# The fitted parameters are the particle-wall static friction and the particle-particle
# rolling friction: in this drum (50 mm long, 7 particle diameters; mantle and end walls of
# the wall material) the angle follows the particle-wall friction. Measured on this engine
# (bench/results/2026-12-18-drum-wall-friction.md): with the walls at 0.4/0.3 the angle was
# 56.9-59.9 deg over particle-particle mu_s 0.24-0.75 and mu_r 0.12-0.57 (six trials), and
# with the walls at 0.1/0.05 it fell to 29.5 +- 9.3 and 31.4 +- 12 deg (the bed slips on the
# mantle). With one measured angle and two frictions the tests cannot fix both; the result
# says so (calibration.json "statements": which parameters trade off along a ridge).
# Run to the end (bench/results/2026-12-18-example-calibration.md): converged after 6 trials,
# particle-wall mu_s 0.13 giving 37.2 +- 3.4 deg (bias -2.0 %); the rolling friction is
# reported as not identified.
#   blendsim run --check examples/calibration-smcc.yaml   # cost of one trial and the budget
#   blendsim submit examples/calibration-smcc.yaml        # then: blendsim status ID
name: calibration-smcc
calibration:
  tolerance: 0.10
  trial_budget: 20
  trials_in_flight: 2
  seed: 1
  parameters:
    - {field: "interactions[0].params.static_friction", lower: 0.1, upper: 0.6}
    - {field: "materials[0].self.rolling_friction", lower: 0.05, upper: 0.5}
  targets:
    - {test: drum, measurement: dynamic_angle_of_repose, measured: 38, measured_sd: 1.5, unit: deg}
  tests:
    - name: drum
      spec:
        name: drum-smcc
        materials:
          - name: smcc_90
            density_kg_m3: 1610
            poisson_ratio: 0.25
            shear_modulus_pa: 1e+07
            self: {restitution: 0.30, static_friction: 0.40, rolling_friction: 0.20, contact_model: hertz_mindlin}
          - name: stainless_steel_geometry
            density_kg_m3: 7800
            poisson_ratio: 0.30
            shear_modulus_pa: 7e+10
        interactions:
          - {material_a: smcc_90, material_b: stainless_steel_geometry, params: {restitution: 0.50, static_friction: 0.40, rolling_friction: 0.30, contact_model: hertz_mindlin}}
        engine: {rayleigh_fraction: 0.25}
        drum_test:
          powder:
            components:
              - {material: smcc_90, mass_fraction_pct: 100, size: {d10_m: 6.5e-3, d50_m: 7.0e-3, d90_m: 7.5e-3}, scale_factor: 1}
          diameter_m: 0.4
          length_m: 0.05
          wall_material: stainless_steel_geometry
          fill_level_pct: 30
          speed_rpm: 25
          spin_up_revolutions: 1
          revolutions: 2
          samples_per_revolution: 8
          settle_max_s: 1
