# tracking_two_people: head tracking with two people, in the room and rig of tracking_walk. The
# user walks slowly sideways about 2 m behind the rig; a taller passer crosses the view BEHIND the
# user at 3.2 m (their images overlap) and then walks up to 1.5 m from the camera, nearer than
# the user, and back. The primary user must stay the user throughout.
name: tracking_two_people
description: "Head tracking: a user about 2 m away and a passer crossing behind, then coming nearer"
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.78, 0.76, 0.72]}
  - {name: floor, albedo: [0.42, 0.36, 0.30]}
  - {name: ceiling, albedo: [0.85, 0.85, 0.85]}
  - {name: clothes, albedo: [0.35, 0.30, 0.28]}
  - {name: clothes_blue, albedo: [0.15, 0.22, 0.40]}

shapes:
  - name: front_wall
    type: plane
    size: [5.0, 2.6]
    position: [0.0, -0.2, 2.2]
    material: wall
  - name: floor
    type: plane
    size: [5.0, 6.2]
    position: [0.0, 1.1, -0.9]
    rotation_deg: [-90.0, 0.0, 0.0]   # faces up (-y); the plane's height runs along world z
    material: floor
  - name: left_wall
    type: plane
    size: [6.2, 2.6]
    position: [-2.5, -0.2, -0.9]
    rotation_deg: [0.0, -90.0, 0.0]   # faces +x, into the room
    material: wall
  - name: right_wall
    type: plane
    size: [6.2, 2.6]
    position: [2.5, -0.2, -0.9]
    rotation_deg: [0.0, 90.0, 0.0]    # faces -x
    material: wall
  - name: back_wall
    type: plane
    size: [5.0, 2.6]
    position: [0.0, -0.2, -4.0]
    rotation_deg: [0.0, 180.0, 0.0]   # faces +z, towards the rig's back
    material: wall
  - name: ceiling
    type: plane
    size: [5.0, 6.2]
    position: [0.0, -1.5, -0.9]
    rotation_deg: [90.0, 0.0, 0.0]    # faces down (+y)
    material: ceiling

people:
  - name: user
    path: [[0.3, 1.1, -2.05], [-0.3, 1.1, -2.05]]
    speed: 0.4
    height: 1.75
    body_radius: 0.2
    head_radius: 0.10
    head_breadth_ratio: 0.79     # across / front-to-back (adult mean 0.8; people differ)
    head_height_ratio: 1.18      # vertex-to-chin / front-to-back (adult mean 1.15)
    eye_below_top: 0.112        # eyes below the top of the head (people differ)
    eye_forward: 0.092          # eyes in front of the head's axis, towards the rig
    material: clothes
  - name: passer
    path: [[1.3, 1.1, -3.25], [-1.0, 1.1, -3.25], [-0.5, 1.1, -1.55]]
    speed: 1.2
    height: 1.85
    body_radius: 0.2
    head_radius: 0.105
    head_breadth_ratio: 0.84     # across / front-to-back (adult mean 0.8; people differ)
    head_height_ratio: 1.1      # vertex-to-chin / front-to-back (adult mean 1.15)
    eye_below_top: 0.121        # eyes below the top of the head (people differ)
    eye_forward: 0.1          # eyes in front of the head's axis, towards the rig
    material: clothes_blue

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [0.0, -0.6, -2.0], target: [0.0, -0.2, 2.2], width: 1280, height: 720, fov_deg: 60}

# The TRUE rig, deliberately imperfect (what a perfect calibration would find). The rear camera
# is tilted up 22 deg (more than in `room`) so that a 1.75 m person's whole head is in view from
# 1 m to 3 m away.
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
  world_from_rear:                      # on the base, looking backwards, tilted up 22 deg
    position: [0.010, 0.150, -0.050]
    rotation_deg: [22.0, 180.8, 0.4]
  world_up: [0.0, -1.0, 0.0]
