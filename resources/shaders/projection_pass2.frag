#version 330 core
// Projective texture mapping (Everitt): each surface point shows pass 1's image where the eye
// sees it; the background where it is behind the eye or outside the virtual screen.
in vec3 v_world;

uniform mat4 u_pass1_clip_from_world;
uniform sampler2D u_pass1;
uniform vec3 u_background;  // RGB 0..1

out vec4 o_color;

void main() {
  vec4 h = u_pass1_clip_from_world * vec4(v_world, 1.0);
  if (h.w <= 0.0) {
    o_color = vec4(u_background, 1.0);
    return;
  }
  vec2 s = 0.5 * h.xy / h.w + 0.5;
  if (any(lessThan(s, vec2(0.0))) || any(greaterThan(s, vec2(1.0)))) {
    o_color = vec4(u_background, 1.0);
    return;
  }
  o_color = vec4(texture(u_pass1, s).rgb, 1.0);
}
