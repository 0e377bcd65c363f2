#version 330 core
// Distortion correction, pass 1 (pipeline/projection): the content from the user's eye through
// the virtual screen (Kooima's off-axis frustum in u_view_projection).
layout(location = 0) in vec3 a_position;  // world, metres
layout(location = 1) in vec2 a_uv;        // u right, v down (image rows)
layout(location = 2) in vec3 a_color;     // linear RGB
layout(location = 3) in vec3 a_normal;    // world

uniform mat4 u_view_projection;

out vec3 v_world;
out vec2 v_uv;
out vec3 v_color;
out vec3 v_normal;

void main() {
  v_world = a_position;
  v_uv = a_uv;
  v_color = a_color;
  v_normal = a_normal;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
