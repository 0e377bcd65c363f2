# eval_curved: the flat wall plus a large vertical cylinder (radius 0.4 m) standing 1.1 m from the
# rig, so the projection wraps around a curved surface.
name: eval_curved
description: Wall at 2.0 m and a large cylinder (r 0.4 m) in front of it (scene 3)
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
    radius: 0.4               # metres
    height: 1.8               # metres, along the cylinder's axis (object y = world vertical)
    position: [0.07, 0.1, 1.5]
    material: column

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [-0.4, -0.25, -1.3], target: [0.1, 0.0, 1.5], width: 1280, height: 720, fov_deg: 60}

# The TRUE rig, deliberately imperfect (what a perfect calibration would find).
rig:
  front:
    model: kinect_v2
  rear:
    model: kinect_360
  pan:                                  # ~1.1 deg off vertical, axis a few cm behind the camera
    direction: [-0.0140, -0.9998, 0.0120]
    point: [-0.008, 0.025, -0.030]
    gain: 0.975
    offset_deg: -1.8
  tilt:                                 # ~1.3 deg off horizontal, axis below the camera
    direction: [0.9998, -0.0120, 0.0150]
    point: [0.004, 0.050, -0.010]
    gain: 1.025
    offset_deg: 1.4
  chain_order: pan_outer
  projector:
    width: 1280
    height: 800
    throw_ratio: 1.5
    cy: 820                            # lens shift: principal point near the bottom edge
  front_from_projector:
    position: [-0.010, -0.065, 0.008]
    rotation_deg: [-1.5, -0.4, 0.2]
  world_from_rear:                      # on the base, looking backwards, tilted up a little
    position: [0.010, 0.150, -0.050]
    rotation_deg: [10.0, 181.2, -0.6]
  world_up: [0.0, -1.0, 0.0]
