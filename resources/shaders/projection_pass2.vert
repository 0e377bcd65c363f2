#version 330 core
// Distortion correction, pass 2: the sensed surface from the projector's ideal pinhole.
layout(location = 0) in vec3 a_position;  // world, metres

uniform mat4 u_clip_from_world;  // clipFromCamera(ideal projector) * projector_from_world

out vec3 v_world;

void main() {
  v_world = a_position;
  gl_Position = u_clip_from_world * vec4(a_position, 1.0);
}
