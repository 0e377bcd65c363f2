# eval_real_boxes: boxes on a table (real geometry, rigid).
# The obstacle is a real Kinect 360 capture, meshes/real_boxes.ply, made by
#   air sim mesh tests/data/kinect-real/mosd-learn0.pcd --keep objects --out resources/scenes/meshes/real_boxes.ply
# from the mOSD data set (meshes/README.md, tests/data/kinect-real/README.md): the objects and
# 5 cm of the table around them as the camera saw them (open at the back, holed where it had no
# depth, its mixed-pixel veils left out), levelled on the table and scaled by 2.0 towards the size
# of the paper's obstacles. It stands on a pedestal in front of the wall; the capture's view
# direction is the projector's (+z), so the projector lights what the Kinect saw and the eyes to
# the sides see where it saw nothing. The layout is the one first set (session 20), kept
# whatever its figures say.
name: eval_real_boxes
description: Wall and a real Kinect capture of boxes on a table, on a pedestal (real geometry 1)
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.78, 0.76, 0.72]}
  - {name: floor, albedo: [0.40, 0.34, 0.28]}
  - {name: pedestal, albedo: [0.70, 0.70, 0.68]}
  - {name: capture, albedo: [0.66, 0.60, 0.52]}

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
  - name: pedestal
    type: box
    size: [0.7, 1.05, 0.6]
    position: [0.0, 0.475, 1.6]
    material: pedestal
  - name: capture
    type: mesh
    file: meshes/real_boxes.ply     # metres, levelled: the table at y = 0, up = -y
    scale: 2.0
    position: [0.0, -0.051, 1.6]
    material: capture

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [0.3, -0.3, -1.4], target: [0.0, -0.25, 1.7], width: 1280, height: 720, fov_deg: 60}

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
