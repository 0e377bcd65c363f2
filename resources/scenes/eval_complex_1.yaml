# eval_complex_1: a cluttered scene in front of the wall: boxes of several sizes and angles, a
# cylinder, a sphere and a mesh (a vase read from meshes/vase.ply) standing on a box.
name: eval_complex_1
description: Wall, floor, boxes, a cylinder, a sphere and a PLY vase (scene 4)
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.78, 0.76, 0.72]}
  - {name: floor, albedo: [0.40, 0.34, 0.28]}
  - {name: cardboard, albedo: [0.62, 0.50, 0.36]}
  - {name: white, albedo: [0.85, 0.85, 0.82]}
  - {name: ceramic, albedo: [0.55, 0.62, 0.72]}

shapes:
  - name: wall
    type: plane
    size: [4.0, 3.0]
    position: [0.0, -0.5, 2.0]
    material: wall
  - name: floor
    type: plane
    size: [4.0, 4.0]
    position: [0.0, 1.0, 0.5]
    rotation_deg: [-90.0, 0.0, 0.0]   # faces up (-y)
    material: floor
  - name: big_box
    type: box
    size: [0.6, 0.7, 0.5]
    position: [-0.45, 0.65, 1.6]
    rotation_deg: [0.0, 20.0, 0.0]
    material: cardboard
  - name: small_box
    type: box
    size: [0.3, 0.3, 0.3]
    position: [-0.40, 0.15, 1.55]
    rotation_deg: [0.0, -35.0, 0.0]
    material: white
  - name: pedestal
    type: box
    size: [0.4, 0.6, 0.4]
    position: [0.45, 0.7, 1.5]
    material: white
  - name: vase
    type: mesh
    file: meshes/vase.ply     # relative to this file; metres, base at y = 0, rising to -y
    scale: 1.0
    position: [0.45, 0.4, 1.5]
    material: ceramic
  - name: pipe
    type: cylinder
    radius: 0.085
    height: 2.2
    position: [0.02, 0.3, 1.8]
    material: white
  - name: ball
    type: sphere
    radius: 0.18
    position: [0.0, 0.82, 1.2]
    material: ceramic

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [0.3, -0.3, -1.4], target: [0.0, 0.2, 1.8], width: 1280, height: 720, fov_deg: 60}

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
