# eval_tilted_box: the flat wall of eval_flat_wall plus a rigid box (a pillar, 0.65 x 1.35 x
# 0.54 m) in front of it, turned 65 deg about the vertical so that one visible face is nearly
# frontal and the other is seen at a grazing angle by the depth camera (where a Kinect v2 loses
# most pixels, Sarbolandi et al.). The board's corners all fall on its two faces.
name: eval_tilted_box
description: Wall at 2.0 m and a box with one face at ~18 deg to the depth rays (scene 2)
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.78, 0.76, 0.72]}
  - {name: box, albedo: [0.70, 0.66, 0.58]}

shapes:
  - name: wall
    type: plane
    size: [4.0, 3.0]
    position: [0.0, -0.3, 2.0]
    material: wall
  - name: tilted_box
    type: box
    # A pillar taller and wider than the projection, so that no silhouette of it cuts through the
    # board: the board's corners fall on its two faces, the edge between them runs between two
    # columns of corners (a corner on a silhouette lies in the projector's shadow as the eye sees
    # it, or on wall the depth camera cannot see: no correction could draw it).
    size: [0.65, 1.35, 0.54]   # metres, x y z
    position: [-0.03, -0.275, 1.571]
    rotation_deg: [0.0, 65.0, 0.0]
    material: box

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [0.35, -0.25, -1.4], target: [0.0, 0.0, 2.0], width: 1280, height: 720, fov_deg: 60}

# The TRUE rig, deliberately imperfect (what a perfect calibration would find).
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
