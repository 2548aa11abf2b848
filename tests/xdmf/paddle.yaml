# A short simulation job for the XDMF reader check (check_xdmf_reader.py): eight grains drop
# onto a floor above a square paddle (paddle.stl, two triangles) that turns about z at 100 rpm;
# a snapshot every 0.05 s, 30 degrees of the paddle's turn apart.
name: xdmf-paddle
materials:
  - name: grain
    density_kg_m3: 1500
    poisson_ratio: 0.25
    shear_modulus_pa: 1.0e6
    self: {restitution: 0.3, static_friction: 0.4, rolling_friction: 0.1}
  - name: steel
    density_kg_m3: 7800
    poisson_ratio: 0.3
    shear_modulus_pa: 1.0e8
interactions:
  - {material_a: grain, material_b: steel, params: {restitution: 0.3, static_friction: 0.4}}
engine: {threads: 1}
output: {save_interval_s: 0.05}
simulation:
  duration_s: 0.2
  particles:
    - {position_m: {x: -0.01, y: -0.01, z: 0.01}, radius_m: 0.002, material: grain}
    - {position_m: {x: 0.01, y: -0.01, z: 0.01}, radius_m: 0.002, material: grain}
    - {position_m: {x: -0.01, y: 0.01, z: 0.01}, radius_m: 0.002, material: grain}
    - {position_m: {x: 0.01, y: 0.01, z: 0.01}, radius_m: 0.002, material: grain}
    - {position_m: {x: -0.01, y: -0.01, z: 0.02}, radius_m: 0.0015, material: grain}
    - {position_m: {x: 0.01, y: -0.01, z: 0.02}, radius_m: 0.0015, material: grain}
    - {position_m: {x: -0.01, y: 0.01, z: 0.02}, radius_m: 0.0015, material: grain}
    - {position_m: {x: 0.01, y: 0.01, z: 0.02}, radius_m: 0.0015, material: grain}
  walls:
    - {name: floor, material: steel, plane: {normal: {z: 1}}}
    - name: paddle
      material: steel
      mesh: {stl_path: paddle.stl}
      motion: {rotation: {axis_direction: {z: 1}, speed_rpm: 100}}
