# The pipe application's demo layout (paper §3.3): planned pipes at real scale on the front wall
# of the `room` scene (the wall is 2.2 m ahead, the floor 1 m below the rig). Keys:
# resources/content/README.md.
#
# Units: metres; angles in degrees (keys ending in _deg); colours linear RGB in [0, 1].
# World: the front camera at pan = tilt = 0, OpenCV style: x right, y DOWN, z forward, so "up" is
# [0, -1, 0] and a pipe 0.3 m above the rig is at y = -0.3.
name: pipes_demo
description: Three planned pipes and a junction box on the front wall of the room scene
pipes:
  # Rises from the floor, runs along the wall, comes out of the wall towards the viewer and
  # turns down.
  - name: supply
    radius: 0.025
    color: [0.72, 0.30, 0.12]
    start: [-1.4, 1.0, 2.12]
    direction: [0, -1, 0]
    segments:
      - straight: {length: 1.0}
      - bend: {radius: 0.12, angle_deg: 90, toward: [1, 0, 0]}
      - straight: {length: 1.3}
      - bend: {radius: 0.12, angle_deg: 90, toward: [0, 0, -1]}
      - straight: {length: 0.35}
      - bend: {radius: 0.12, angle_deg: 90, toward: [0, 1, 0]}
      - straight: {length: 0.45}
  # A vent: comes down the wall, turns left, then rises at 45 degrees (a turn given by its axis).
  - name: vent
    radius: 0.055
    color: [0.55, 0.57, 0.6]
    start: [1.4, -0.9, 2.14]
    direction: [0, 1, 0]
    segments:
      - straight: {length: 0.7}
      - bend: {radius: 0.2, angle_deg: 90, toward: [-1, 0, 0]}
      - straight: {length: 0.6}
      - bend: {radius: 0.2, angle_deg: 45, axis: [0, 0, 1]}
      - straight: {length: 0.5}
  # A thin conduit out of the left wall with a U-turn, ending in the junction box (both ends
  # hidden, so no caps).
  - name: conduit
    radius: 0.012
    color: [0.1, 0.25, 0.75]
    start: [-2.5, -0.75, 2.17]
    direction: [1, 0, 0]
    caps: false
    segments:
      - straight: {length: 1.8}
      - bend: {radius: 0.1, angle_deg: 180, toward: [0, 1, 0]}
      - straight: {length: 0.5}
meshes:
  - file: meshes/junction_box.obj
    position: [-1.35, -0.55, 2.2]   # its back on the wall; the conduit enters its right side
    rotation_deg: [0, 0, 0]
    scale: 0.001
    color: [0.85, 0.72, 0.18]
