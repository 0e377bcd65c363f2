# eval_complex_2: a second cluttered scene: tilted boxes, two spheres, a lying cylinder and a
# torus-knot sculpture (meshes/torus_knot.obj) in front of the wall, on a checkered floor.
name: eval_complex_2
description: Wall, checker floor, tilted boxes, spheres, a lying cylinder and an OBJ sculpture (scene 5)
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.78, 0.76, 0.72]}
  - {name: tiles, type: checker, albedo: [0.60, 0.58, 0.55], albedo2: [0.25, 0.24, 0.22], square: 0.3}
  - {name: wood, albedo: [0.55, 0.40, 0.25]}
  - {name: plaster, albedo: [0.82, 0.80, 0.78]}
  - {name: red, albedo: [0.65, 0.20, 0.15]}

shapes:
  - name: wall
    type: plane
    size: [4.0, 3.0]
    position: [0.0, -0.5, 2.2]
    material: wall
  - name: floor
    type: plane
    size: [4.0, 4.0]
    position: [0.0, 1.0, 0.6]
    rotation_deg: [-90.0, 0.0, 0.0]
    material: tiles
  - name: leaning_box
    type: box
    size: [0.5, 0.9, 0.3]
    position: [-0.55, 0.55, 1.8]
    rotation_deg: [10.0, 30.0, 8.0]
    material: wood
  - name: crate
    type: box
    size: [0.45, 0.45, 0.45]
    position: [0.5, 0.775, 1.4]
    rotation_deg: [0.0, 45.0, 0.0]
    material: wood
  - name: log
    type: cylinder
    radius: 0.15
    height: 1.2
    position: [0.0, 0.85, 1.9]
    rotation_deg: [0.0, 0.0, 90.0]   # lying along x
    material: plaster
  - name: big_ball
    type: sphere
    radius: 0.25
    position: [-0.05, 0.12, 1.93]   # its grazing top rim below the board's lowest corners
    material: plaster
  - name: small_ball
    type: sphere
    radius: 0.1
    position: [0.5, 0.45, 1.4]
    material: red
  - name: sculpture
    type: mesh
    file: meshes/torus_knot.obj
    scale: 1.2
    position: [0.58, -0.2, 1.85]
    rotation_deg: [70.0, 0.0, 0.0]
    material: plaster

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [-0.3, -0.3, -1.4], target: [0.0, 0.3, 1.9], width: 1280, height: 720, fov_deg: 60}

# The TRUE rig, deliberately imperfect (what a perfect calibration would find).
# The same physical rig as every evaluation scene and the calibration scene, so that a rig
# calibrated there (`air calibrate all --sim`) is the rig here.
rig:
  front:
    model: kinect_v2
  rear:
    model: kinect_360
  pan:                                  # ~1.1 deg off vertical, axis a few cm behind the camera
    direction: [0.0175, -0.9998, 0.0087]
    point: [0.010, 0.030, -0.025]
    gain: 1.03
    offset_deg: 1.5
  tilt:                                 # ~1.3 deg off horizontal, axis below the camera
    direction: [0.9997, 0.0157, -0.0175]
    point: [0.000, 0.045, -0.015]
    gain: 0.97
    offset_deg: -1.2
  chain_order: pan_outer
  projector:
    width: 1280
    height: 800
    throw_ratio: 1.5
    cy: 790                            # lens shift: principal point near the bottom edge
    dist: [-0.030, 0.015, 0.0, 0.0]        # projection lens: radial k1 k2 (README, Imperfections)
  front_from_projector:
    position: [0.012, -0.070, 0.005]
    rotation_deg: [-1.0, 0.6, 0.3]
  world_from_rear:                      # on the base, looking backwards, tilted up a little
    position: [0.000, 0.160, -0.060]
    rotation_deg: [12.0, 178.5, 0.5]
  world_up: [0.0, -1.0, 0.0]
