#version 330 core
// Each panel pixel shows the ideal image at its ray's ideal pixel (PredistortionMap's table:
// rows top first, ideal pixel centres at integers, -1e6 where the lens has no inverse).
uniform sampler2D u_ideal;  // rendered by pass 2: row 0 at the bottom, as GL renders
uniform sampler2D u_map;    // RG32F, panel size, uploaded top row first
uniform vec2 u_ideal_size;
uniform int u_height;       // panel rows
uniform vec3 u_background;  // RGB 0..1

out vec4 o_color;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 m = texelFetch(u_map, ivec2(p.x, u_height - 1 - p.y), 0).xy;
  if (m.x < -1.0e5) {
    o_color = vec4(u_background, 1.0);
    return;
  }
  vec2 st = vec2((m.x + 0.5) / u_ideal_size.x, 1.0 - (m.y + 0.5) / u_ideal_size.y);
  o_color = vec4(texture(u_ideal, st).rgb, 1.0);
}
