# room: a plain room, 5 m wide, 2.6 m high, the rig 1.0 m above the floor (world y is down, so the
# floor is at y = 1.0) with the front wall 2.2 m in front of it, side walls 2.5 m to either side,
# a back wall 3.5 m behind and a ceiling. A neutral default for demos and quick tests.
name: room
description: Plain room, front wall 2.2 m ahead, floor 1 m below the rig
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.78, 0.76, 0.72]}
  - {name: floor, albedo: [0.42, 0.36, 0.30]}
  - {name: ceiling, albedo: [0.85, 0.85, 0.85]}

shapes:
  - name: front_wall
    type: plane
    size: [5.0, 2.6]
    position: [0.0, -0.3, 2.2]
    material: wall
  - name: floor
    type: plane
    size: [5.0, 5.7]
    position: [0.0, 1.0, -0.65]
    rotation_deg: [-90.0, 0.0, 0.0]   # faces up (-y); the plane's height runs along world z
    material: floor
  - name: left_wall
    type: plane
    size: [5.7, 2.6]
    position: [-2.5, -0.3, -0.65]
    rotation_deg: [0.0, -90.0, 0.0]   # faces +x, into the room
    material: wall
  - name: right_wall
    type: plane
    size: [5.7, 2.6]
    position: [2.5, -0.3, -0.65]
    rotation_deg: [0.0, 90.0, 0.0]    # faces -x
    material: wall
  - name: back_wall
    type: plane
    size: [5.0, 2.6]
    position: [0.0, -0.3, -3.5]
    rotation_deg: [0.0, 180.0, 0.0]   # faces +z, towards the rig's back
    material: wall
  - name: ceiling
    type: plane
    size: [5.0, 5.7]
    position: [0.0, -1.6, -0.65]
    rotation_deg: [90.0, 0.0, 0.0]    # faces down (+y)
    material: ceiling

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [0.3, -0.6, -1.8], target: [0.0, -0.2, 2.2], width: 1280, height: 720, fov_deg: 60}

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
