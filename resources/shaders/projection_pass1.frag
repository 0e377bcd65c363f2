#version 330 core
// Pass 1 shading; the CPU reference (cpu_correction_renderer.cpp) computes the same.
in vec3 v_world;
in vec2 v_uv;
in vec3 v_color;
in vec3 v_normal;

uniform int u_mode;        // 0: texture, 1: vertex colours (linear RGB), 2: white
uniform bool u_lit;        // head light at the eye when the mesh has normals
uniform vec3 u_eye;        // world
uniform float u_ambient;   // ambient share of the head light
uniform sampler2D u_texture;

out vec4 o_color;

const float kInvGamma = 1.0 / 2.2;

void main() {
  vec3 base = vec3(1.0);
  if (u_mode == 0) {
    base = texture(u_texture, v_uv).rgb;
  } else if (u_mode == 1) {
    base = pow(max(v_color, vec3(0.0)), vec3(kInvGamma));
  }
  if (u_lit) {
    float nn = length(v_normal);
    vec3 l = normalize(u_eye - v_world);
    float c = nn > 0.0 ? max(0.0, dot(v_normal, l) / nn) : 0.0;
    base *= pow(u_ambient + (1.0 - u_ambient) * c, kInvGamma);
  }
  o_color = vec4(base, 1.0);
}
