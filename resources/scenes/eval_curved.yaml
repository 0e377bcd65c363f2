# eval_curved: the flat wall plus a round pillar standing in it (a vertical cylinder of radius
# 0.3 m whose axis lies in the wall plane, its front 1.7 m from the rig), so the projection wraps
# around a curved surface. Towards its two flanks the pillar turns almost parallel to the depth
# camera's rays, where a Kinect returns nothing (the paper's slopes, its section 4), and a column of
# the board's corners lies on each flank. Because the pillar meets the wall, the projector casts no
# shadow that the eye could see beside it: every corner stays drawable (`reachableCorners`).
name: eval_curved
description: Wall at 2.0 m and a round pillar (r 0.3 m) standing in it (scene 3)
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.78, 0.76, 0.72]}
  - {name: column, albedo: [0.74, 0.74, 0.70]}

shapes:
  - name: wall
    type: plane
    size: [4.0, 3.0]
    position: [0.0, -0.3, 2.0]
    material: wall
  - name: column
    type: cylinder
    radius: 0.3               # metres
    height: 1.8               # metres, along the cylinder's axis (object y = world vertical)
    position: [0.03, 0.1, 2.0]     # the axis in the wall plane
    material: column

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [-0.4, -0.25, -1.3], target: [0.1, 0.0, 1.5], width: 1280, height: 720, fov_deg: 60}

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
