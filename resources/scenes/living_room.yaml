# living_room: the default demo. A 5 x 6.5 m living room, the rig on a sideboard 1.0 m above the
# floor facing the front wall 2.5 m away, which carries a printed poster (textures/poster.png).
# A sofa (seat, back and arms as boxes) stands against the left wall, a coffee table (box top on
# cylinder legs) in front of it with a vase (meshes/vase.ply) on it, a floor lamp (cylinder pole,
# cylinder shade) in the right corner and a ball. A person walks back and forth BEHIND the rig,
# 1.6-2.8 m from it, in view of the rear camera (which looks backwards, tilted up ~12 deg).
name: living_room
description: Living room with sofa, table, lamp, poster, a vase mesh and a person walking behind the rig
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.80, 0.77, 0.70]}
  - {name: floor, type: checker, albedo: [0.45, 0.33, 0.22], albedo2: [0.38, 0.28, 0.19], square: 0.25}
  - {name: ceiling, albedo: [0.88, 0.88, 0.88]}
  - {name: fabric, albedo: [0.25, 0.32, 0.45]}
  - {name: wood, albedo: [0.50, 0.36, 0.22]}
  - {name: metal, albedo: [0.60, 0.60, 0.62]}
  - {name: shade, albedo: [0.90, 0.86, 0.75]}
  - {name: ceramic, albedo: [0.70, 0.30, 0.25]}
  - {name: clothes, albedo: [0.35, 0.30, 0.28]}
  - {name: poster, type: image, image: textures/poster.png, image_size: [1.2, 0.825]}

shapes:
  - name: front_wall
    type: plane
    size: [5.0, 2.6]
    position: [0.0, -0.3, 2.5]
    material: wall
  - name: floor
    type: plane
    size: [5.0, 6.5]
    position: [0.0, 1.0, -0.75]
    rotation_deg: [-90.0, 0.0, 0.0]   # faces up (-y); the plane's height runs along world z
    material: floor
  - name: left_wall
    type: plane
    size: [6.5, 2.6]
    position: [-2.5, -0.3, -0.75]
    rotation_deg: [0.0, -90.0, 0.0]   # faces +x, into the room
    material: wall
  - name: right_wall
    type: plane
    size: [6.5, 2.6]
    position: [2.5, -0.3, -0.75]
    rotation_deg: [0.0, 90.0, 0.0]    # faces -x
    material: wall
  - name: back_wall
    type: plane
    size: [5.0, 2.6]
    position: [0.0, -0.3, -4.0]
    rotation_deg: [0.0, 180.0, 0.0]   # faces +z, towards the rig's back
    material: wall
  - name: ceiling
    type: plane
    size: [5.0, 6.5]
    position: [0.0, -1.6, -0.75]
    rotation_deg: [90.0, 0.0, 0.0]    # faces down (+y)
    material: ceiling
  - name: poster
    type: plane
    size: [1.2, 0.825]        # the image covers the plane exactly (uv origin at its top-left)
    position: [0.3, -0.45, 2.495]
    material: poster
  - name: sofa_seat
    type: box
    size: [0.9, 0.45, 2.0]
    position: [-1.95, 0.775, 0.6]
    material: fabric
  - name: sofa_back
    type: box
    size: [0.2, 0.5, 2.0]
    position: [-2.3, 0.3, 0.6]
    material: fabric
  - name: sofa_arm_front
    type: box
    size: [0.9, 0.25, 0.2]
    position: [-1.95, 0.425, 1.5]
    material: fabric
  - name: sofa_arm_back
    type: box
    size: [0.9, 0.25, 0.2]
    position: [-1.95, 0.425, -0.3]
    material: fabric
  - name: table_top
    type: box
    size: [1.0, 0.04, 0.6]
    position: [-0.6, 0.56, 1.1]
    material: wood
  - {name: table_leg_1, type: cylinder, radius: 0.025, height: 0.42, position: [-1.05, 0.79, 0.85], material: wood}
  - {name: table_leg_2, type: cylinder, radius: 0.025, height: 0.42, position: [-0.15, 0.79, 0.85], material: wood}
  - {name: table_leg_3, type: cylinder, radius: 0.025, height: 0.42, position: [-1.05, 0.79, 1.35], material: wood}
  - {name: table_leg_4, type: cylinder, radius: 0.025, height: 0.42, position: [-0.15, 0.79, 1.35], material: wood}
  - name: vase
    type: mesh
    file: meshes/vase.ply
    position: [-0.75, 0.54, 1.1]
    material: ceramic
  - name: lamp_pole
    type: cylinder
    radius: 0.02
    height: 1.5
    position: [1.9, 0.25, 2.0]
    material: metal
  - name: lamp_base
    type: cylinder
    radius: 0.15
    height: 0.03
    position: [1.9, 0.985, 2.0]
    material: metal
  - name: lamp_shade
    type: cylinder
    radius: 0.2
    height: 0.3
    position: [1.9, -0.55, 2.0]
    material: shade
  - name: ball
    type: sphere
    radius: 0.12
    position: [0.9, 0.88, 1.3]
    material: ceramic

people:
  - name: visitor
    path: [[-0.6, 1.0, -1.6], [0.6, 1.0, -2.8]]   # floor points (y = floor), behind the rig
    speed: 0.7                # m/s, back and forth
    height: 1.75              # metres, floor to top of head
    body_radius: 0.2
    head_radius: 0.11
    head_breadth_ratio: 0.83     # across / front-to-back (adult mean 0.8; people differ)
    head_height_ratio: 1.16      # vertex-to-chin / front-to-back (adult mean 1.15)
    eye_below_top: 0.115        # eyes below the top of the head (people differ)
    eye_forward: 0.095          # eyes in front of the head's axis, towards the rig
    material: clothes

initial_pan_deg: 0.0
initial_tilt_deg: 0.0
front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [0.0, -0.55, -2.0], target: [0.0, -0.3, 2.5], width: 1280, height: 720, fov_deg: 60}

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
    dist: [-0.022, 0.010, 0.0, 0.0]        # projection lens: radial k1 k2 (README, Imperfections)
  front_from_projector:
    position: [-0.010, -0.065, 0.008]
    rotation_deg: [-1.5, -0.4, 0.2]
  world_from_rear:                      # on the base, looking backwards, tilted up a little
    position: [0.010, 0.150, -0.050]
    rotation_deg: [10.0, 181.2, -0.6]
  world_up: [0.0, -1.0, 0.0]
