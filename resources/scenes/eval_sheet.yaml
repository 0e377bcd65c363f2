# eval_sheet: the flat wall plus a deforming sheet (a curtain hanging from a rod) 1.6 m from the
# rig. A wave travels along it (SheetMotion); projected content must follow it over time.
name: eval_sheet
description: Wall at 2.0 m and a waving curtain-like sheet at 1.6 m (scene 6)
ambient: 0.3
color_noise: 2.0
materials:
  - {name: wall, albedo: [0.78, 0.76, 0.72]}
  - {name: cloth, albedo: [0.80, 0.79, 0.76]}

shapes:
  - name: wall
    type: plane
    size: [4.0, 3.0]
    position: [0.0, -0.3, 2.0]
    material: wall
  - name: curtain
    type: sheet
    size: [1.6, 1.4]          # metres, width x height
    position: [0.0, -0.1, 1.6]
    material: cloth
    motion:
      amplitude: 0.06         # metres, along the sheet's normal
      wavelength: 0.8         # metres
      frequency: 0.25         # Hz
      resolution: 96          # grid vertices per side
      pinned_top: true        # fixed at its top edge like a curtain

front_sensor: {model: kinect_v2, noise_scale: 1.0, rate_hz: 30}
rear_sensor: {model: kinect_360, noise_scale: 1.0, rate_hz: 30}
projector_light: {brightness: 1.0, blur_px: 0.6, gamma: 2.2}
servos: {quantization_deg: 0.1, max_speed_deg_s: 300, settle_time_s: 0.15}
observer: {eye: [0.35, -0.25, -1.4], target: [0.0, -0.1, 1.6], width: 1280, height: 720, fov_deg: 60}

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
