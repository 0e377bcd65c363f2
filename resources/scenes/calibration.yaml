# calibration: the scene the calibration wizards run in. A wall 2.6 m ahead and the floor, plus
# four printed chessboards (cols x rows = inner corners):
#   axis_board       9x6, 55 mm squares, fixed at 1.5 m straight ahead, turned 25 deg about the
#                    vertical: seen by the front color camera at every pose the motor-axis sweeps
#                    visit (pan -30..30 deg at tilt 0, tilt -20..20 at pan 0, combined poses up to
#                    2/3 of both; SweepPlan::poses) and the servo-lag step's moves, by the depth
#                    camera too within pan -20..20. At 1.5 m, not 2, its parallax tells a shift of
#                    the pan axis along the camera's axis from a turn (pan point 2.2 -> 0.6 mm,
#                    README, session 18). Turned, not square on: a frontal flat
#                    board shows a small sideways shift of the camera almost exactly as a small
#                    turn, which leaves the pan axis's position poorly determined (1.04 mm frontal,
#                    0.41 mm turned; see the README's calibration section);
#   intrinsics_board 9x6, 50 mm squares, 22 poses 0.8-1.3 m ahead tilted up to 35 deg (intrinsics);
#                    hidden at start (active_pose -1), select a pose with setBoardPose;
#   depth_board      the intrinsics board again, 12 poses 1.4-2.3 m ahead tilted 15-35 deg: with
#                    the intrinsics board's poses, the front depth camera and depth-to-colour step's
#                    (its depth correction needs distances over the working range); hidden at start;
#   rear_board       9x6, 40 mm squares, 8 poses 1.3-2.0 m BEHIND the rig facing it: seen by the rear
#                    camera and by the front camera with the platform turned ~180 deg (rear extrinsics);
#   rear_intrinsics_board 9x6, 50 mm squares, 18 poses 0.8-1.3 m BEHIND the rig tilted up to 35 deg,
#                    seen by the rear camera alone (rear colour intrinsics, rear depth-to-colour);
#                    hidden at start;
#   graycode_board   9x6, 30 mm squares, 8 poses 0.8-1.0 m ahead tilted up to 30 deg, where the
#                    projector lights them (Gray-code projector calibration); hidden at start.
name: calibration
description: Calibration room with a fixed axis board, an intrinsics board and a rear board
ambient: 0.35
color_noise: 1.5
materials:
  - {name: wall, albedo: [0.70, 0.70, 0.68]}
  - {name: floor, albedo: [0.40, 0.36, 0.32]}

shapes:
  - name: wall
    type: plane
    size: [5.0, 2.6]
    position: [0.0, -0.3, 2.6]
    material: wall
  - name: floor
    type: plane
    size: [5.0, 6.0]
    position: [0.0, 1.0, 0.0]
    rotation_deg: [-90.0, 0.0, 0.0]
    material: floor

boards:
  - name: axis_board
    cols: 9
    rows: 6
    square: 0.055             # metres
    margin: 0.02              # white border, metres
    bow_mm: 0.8               # out of flat at the centre (board_warp; printed boards: ~1 mm)
    poses:
      - {center: [0.0, 0.0, 1.5], rotation_deg: [0, 25, 0]}
  - name: intrinsics_board
    cols: 9
    rows: 6
    square: 0.05
    margin: 0.03
    bow_mm: 0.6               # out of flat at the centre (board_warp; printed boards: ~1 mm)
    active_pose: -1
    poses:
      - {center: [0.0, 0.0, 1.0], rotation_deg: [0, 0, 0]}
      - {center: [-0.25, -0.15, 1.1], rotation_deg: [20, -25, 5]}
      - {center: [0.25, -0.15, 1.1], rotation_deg: [20, 25, -5]}
      - {center: [-0.25, 0.15, 1.0], rotation_deg: [-20, -25, 0]}
      - {center: [0.25, 0.15, 1.0], rotation_deg: [-20, 25, 0]}
      - {center: [0.0, 0.0, 0.8], rotation_deg: [30, 0, 10]}
      - {center: [0.0, 0.0, 1.3], rotation_deg: [-30, 0, -10]}
      - {center: [-0.3, 0.0, 1.2], rotation_deg: [0, -35, 0]}
      - {center: [0.3, 0.0, 1.2], rotation_deg: [0, 35, 0]}
      - {center: [0.0, -0.2, 1.2], rotation_deg: [35, 0, 0]}
      - {center: [0.0, 0.2, 1.2], rotation_deg: [-35, 0, 0]}
      - {center: [0.1, 0.05, 0.9], rotation_deg: [15, 15, 30]}
      # towards the image corners and edges, where the lens distortion shows most
      - {center: [-0.55, -0.28, 1.2], rotation_deg: [15, -20, 0]}
      - {center: [0.55, -0.28, 1.2], rotation_deg: [15, 20, 0]}
      - {center: [-0.55, 0.28, 1.2], rotation_deg: [-15, -20, 0]}
      - {center: [0.55, 0.28, 1.2], rotation_deg: [-15, 20, 0]}
      - {center: [-0.6, 0.0, 1.3], rotation_deg: [0, -30, 10]}
      - {center: [0.6, 0.0, 1.3], rotation_deg: [0, 30, -10]}
      - {center: [0.0, -0.32, 1.3], rotation_deg: [30, 0, -15]}
      - {center: [0.0, 0.32, 1.3], rotation_deg: [-30, 0, 15]}
      - {center: [-0.3, 0.15, 0.85], rotation_deg: [-25, -30, 20]}
      - {center: [0.3, -0.15, 0.85], rotation_deg: [25, 30, -20]}
  - name: depth_board         # the intrinsics board again (the same print), held farther
    print: intrinsics_board   # one sheet: the same print's errors (board_print)
    cols: 9
    rows: 6
    square: 0.05
    margin: 0.03
    bow_mm: 0.6               # the intrinsics board's
    active_pose: -1
    poses:
      # 1.4-2.3 m ahead (the intrinsics board's 22 poses are 0.8-1.3 m), near and far in turn,
      # tilted 15-35 deg a different way each time
      - {center: [0.3, -0.1, 2.3], rotation_deg: [15, 20, -5]}
      - {center: [0.0, -0.2, 1.5], rotation_deg: [35, 0, 0]}
      - {center: [0.4, 0.15, 2.0], rotation_deg: [-20, 25, 0]}
      - {center: [-0.3, 0.0, 1.45], rotation_deg: [0, -35, 5]}
      - {center: [0.0, 0.2, 1.8], rotation_deg: [-30, 0, 0]}
      - {center: [-0.3, 0.1, 2.2], rotation_deg: [0, -25, 0]}
      - {center: [0.35, 0.0, 1.7], rotation_deg: [0, 30, -5]}
      - {center: [0.0, -0.25, 2.1], rotation_deg: [30, 0, 10]}
      - {center: [-0.35, 0.15, 1.6], rotation_deg: [-10, -30, 10]}
      - {center: [-0.4, -0.15, 1.9], rotation_deg: [20, -25, 0]}
      - {center: [0.0, 0.0, 2.3], rotation_deg: [-20, 0, 0]}
      - {center: [0.45, 0.0, 1.4], rotation_deg: [0, 30, -10]}
  - name: rear_board
    cols: 9
    rows: 6
    square: 0.04
    margin: 0.03
    bow_mm: -0.7               # out of flat at the centre (board_warp; printed boards: ~1 mm)
    poses:
      - {center: [0.0, 0.05, -1.5], rotation_deg: [0, 180, 0]}
      - {center: [-0.3, 0.0, -1.6], rotation_deg: [10, 160, 0]}
      - {center: [0.3, 0.0, -1.6], rotation_deg: [-10, 200, 0]}
      - {center: [0.0, -0.2, -1.4], rotation_deg: [20, 180, 5]}
      - {center: [0.0, 0.25, -1.7], rotation_deg: [-20, 180, -5]}
      - {center: [-0.2, 0.1, -1.3], rotation_deg: [0, 165, 15]}
      - {center: [0.2, -0.1, -1.8], rotation_deg: [15, 195, -10]}
      - {center: [0.0, 0.0, -2.0], rotation_deg: [0, 180, 0]}
  - name: rear_intrinsics_board
    cols: 9
    rows: 6
    square: 0.05
    margin: 0.03
    bow_mm: 0.5               # out of flat at the centre (board_warp; printed boards: ~1 mm)
    active_pose: -1
    poses:
      - {center: [0.0, -0.05, -1.0], rotation_deg: [0, 180, 0]}
      - {center: [-0.2, -0.15, -1.1], rotation_deg: [20, 155, 5]}
      - {center: [0.2, -0.15, -1.1], rotation_deg: [20, 205, -5]}
      - {center: [-0.2, 0.05, -1.0], rotation_deg: [-20, 155, 0]}
      - {center: [0.2, 0.05, -1.0], rotation_deg: [-20, 205, 0]}
      - {center: [0.0, -0.05, -0.8], rotation_deg: [30, 180, 10]}
      - {center: [0.0, -0.05, -1.3], rotation_deg: [-30, 180, -10]}
      - {center: [-0.3, -0.05, -1.2], rotation_deg: [0, 145, 0]}
      - {center: [0.3, -0.05, -1.2], rotation_deg: [0, 215, 0]}
      - {center: [0.0, -0.25, -1.2], rotation_deg: [35, 180, 0]}
      - {center: [0.0, 0.15, -1.2], rotation_deg: [-35, 180, 0]}
      - {center: [0.1, 0.0, -0.9], rotation_deg: [15, 195, 30]}
      # towards the image corners, where the lens distortion shows most
      - {center: [-0.42, -0.25, -1.3], rotation_deg: [15, 160, 0]}
      - {center: [0.42, -0.25, -1.3], rotation_deg: [15, 200, 0]}
      - {center: [-0.42, 0.15, -1.3], rotation_deg: [-15, 160, 0]}
      - {center: [0.42, 0.15, -1.3], rotation_deg: [-15, 200, 0]}
      - {center: [-0.25, 0.05, -0.9], rotation_deg: [-25, 150, 20]}
      - {center: [0.25, -0.15, -0.9], rotation_deg: [25, 210, -20]}
  - name: graycode_board
    cols: 9
    rows: 6
    square: 0.03
    margin: 0.03
    bow_mm: -0.4               # out of flat at the centre (board_warp; printed boards: ~1 mm)
    active_pose: -1
    poses:
      # 0.8-1.0 m ahead, high in the view, where the projector (lens shift upwards) lights it
      - {center: [-0.12, -0.21, 0.85], rotation_deg: [0, -30, 0]}
      - {center: [0.12, -0.21, 0.85], rotation_deg: [0, 30, 0]}
      - {center: [0.0, -0.18, 0.80], rotation_deg: [-30, 0, 5]}
      - {center: [0.0, -0.23, 0.90], rotation_deg: [30, 0, -5]}
      - {center: [-0.10, -0.19, 0.90], rotation_deg: [20, -20, 10]}
      - {center: [0.10, -0.22, 0.82], rotation_deg: [-20, 20, -10]}
      - {center: [0.0, -0.20, 1.0], rotation_deg: [15, 15, 20]}
      - {center: [0.0, -0.20, 0.85], rotation_deg: [0, 0, 0]}

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
# The projector focused on the Gray-code board (0.8-1.0 m), as a user focuses it before
# calibrating: focused at 2 m (the other scenes'), its 1-pixel stripes blur away on the board
# (sigma ~1.9 px at 0.8 m) and the Gray code is not decoded at all. Full brightness, as a
# projector runs: with the inverse square the near board gets 2.4-3.8 (ambient 0.35) and its
# white clips in the virtual colour camera's fixed exposure (a real camera's auto exposure would
# not let it); what that costs the Gray-code calibration is reported, not tuned away.
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2, focus_distance_m: 0.9}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [0.3, -0.6, -1.8], target: [0.0, -0.2, 2.6], width: 1280, height: 720, fov_deg: 60}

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
