/* render/shaders.h -- GLSL 3.30 core sources of the two passes (internal). */
#ifndef GW_RENDER_SHADERS_H
#define GW_RENDER_SHADERS_H

/* The sphere pass is compiled for what the panel uses: ORTHO (1: orthographic, 0:
 * perspective) and AO (ambient occlusion on or off) are #defined in front of both
 * texts (spheres.c), so a plain side view runs neither the perspective ray set-up
 * nor the occlusion terms per fragment, and a process compiles only its variant. */

/* Impostor quad per sphere.  Orthographic: a square of side 2r just in front of
 * the sphere.  Perspective: a square facing the eye in the plane touching the
 * sphere's front, large enough to hold the silhouette cone (half-angle asin r/d). */
static const char *const gw_sphere_vs =
    "layout(location = 0) in vec2 corner;\n"
    "layout(location = 1) in vec4 sphere;\n"
    "layout(location = 2) in vec4 color;\n"
    "layout(location = 3) in vec4 vis;\n"
    "uniform mat4 u_view, u_proj;\n"
    "#if ORTHO\n"
    "uniform vec3 u_light;\n"
    "flat out vec3 v_hv;\n"
    "#endif\n"
    "out vec3 v_pos;\n"
    "flat out vec3 v_c;\n"
    "flat out float v_r;\n"
    "flat out vec3 v_color;\n"
    "#if AO\n"
    "flat out vec4 v_vis;\n"
    "#endif\n"
    "void main() {\n"
    "  vec3 c = (u_view * vec4(sphere.xyz, 1.0)).xyz;\n"
    "  float r = sphere.w;\n"
    "#if ORTHO\n"
    "  vec3 p = vec3(c.xy + corner * r, c.z + r);\n"
    "#else\n"
    "  float d = length(c);\n"
    "  vec3 w = -c / d;\n"
    "  vec3 a = abs(w.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);\n"
    "  vec3 s = normalize(cross(a, w));\n"
    "  vec3 u = cross(w, s);\n"
    "  float h = 1.001 * (d - r) * r / sqrt(max(d * d - r * r, 1e-12));\n"
    "  vec3 p = c + w * r + (s * corner.x + u * corner.y) * h;\n"
    "#endif\n"
    "  v_pos = p; v_c = c; v_r = r; v_color = color.rgb;\n"
    "#if ORTHO\n" /* the half vector of a parallel view: once per vertex, not per fragment */
    "  v_hv = normalize(u_light - vec3(0.0, 0.0, -1.0));\n"
    "#endif\n"
    "#if AO\n"
    "  v_vis = vec4(vis.x, mat3(u_view) * vis.yzw);  /* b.n_world = (R b).n_eye */\n"
    "#endif\n"
    "  gl_Position = u_proj * vec4(p, 1.0);\n"
    "}\n";

/* Ray-sphere hit per fragment, exact depth, Blinn-Phong with ambient occlusion
 * v(n) = a + b.n evaluated at the normal (ao.c; b turned into eye space per vertex). */
static const char *const gw_sphere_fs =
    "in vec3 v_pos;\n"
    "flat in vec3 v_c;\n"
    "flat in float v_r;\n"
    "flat in vec3 v_color;\n"
    "#if ORTHO\n"
    "flat in vec3 v_hv;\n"
    "#endif\n"
    "#if AO\n"
    "flat in vec4 v_vis;\n"
    "uniform float u_ao;\n"
    "#endif\n"
    "uniform mat4 u_proj;\n"
    "uniform vec3 u_light;\n"
    "uniform vec4 u_mat;\n"
    "layout(location = 0) out vec4 o_color;\n"
    "void main() {\n"
    "#if ORTHO\n"
    "  vec3 ro = v_pos;\n"
    "  vec3 rd = vec3(0.0, 0.0, -1.0);\n"
    "#else\n"
    "  vec3 ro = vec3(0.0);\n"
    "  vec3 rd = normalize(v_pos);\n"
    "#endif\n"
    "  vec3 oc = ro - v_c;\n"
    "  float b = dot(oc, rd);\n"
    "  float h = b * b - (dot(oc, oc) - v_r * v_r);\n"
    "  if (h < 0.0) discard;\n"
    "  vec3 hit = ro + (-b - sqrt(h)) * rd;\n"
    "  vec3 n = (hit - v_c) / v_r;\n"
    "#if ORTHO\n" /* the projection's z row is (0, 0, a, b) and w is 1: a third of the work */
    "  gl_FragDepth = 0.5 * (u_proj[2][2] * hit.z + u_proj[3][2]) + 0.5;\n"
    "#else\n"
    "  vec4 clip = u_proj * vec4(hit, 1.0);\n"
    "  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;\n"
    "#endif\n"
    "#if AO\n"
    "  float vis = clamp(v_vis.x + dot(v_vis.yzw, n), 0.0, 1.0);\n"
    "  float ao = mix(1.0, vis, u_ao);\n"
    "#else\n"
    "  float ao = 1.0;\n"
    "#endif\n"
    "  float ndl = max(dot(n, u_light), 0.0);\n"
    "#if ORTHO\n"
    "  vec3 hv = v_hv;\n"
    "#else\n"
    "  vec3 hv = normalize(u_light - rd);\n"
    "#endif\n"
    "  float spec = ndl > 0.0 ? pow(max(dot(n, hv), 0.0), u_mat.w) : 0.0;\n"
    "  vec3 col = v_color * (u_mat.x * ao + u_mat.y * ndl * mix(1.0, ao, 0.3)) + u_mat.z * spec * "
    "ao;\n"
    "  o_color = vec4(min(col, vec3(1.0)), 1.0);\n"
    "}\n";

/* Full-screen triangle at the output size. */
static const char *const gw_post_vs = "void main() {\n"
                                      "  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);\n"
                                      "  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);\n"
                                      "}\n";

/* Per output pixel: for each of its AA x AA samples, darken it if a sample
 * u_width away is farther by more than u_jump (so edges lie inside the nearer
 * sphere's silhouette), then average the samples (box filter).  AA and OUTLINE
 * are #defined in front of this text (spheres.c): constant loop bounds let
 * llvmpipe unroll, which halves this pass's cost.  At AA 2 (the default) a
 * pixel's samples are one 2 x 2 block, and so are the four neighbours of each
 * of them at +-u_width: five textureGather calls fetch the 20 depths that 20
 * texelFetch calls did (the fetches were 70 % of the pass); the values, the
 * clamping at the edges (CLAMP_TO_EDGE per texel) and the sums are the same. */
static const char *const gw_post_fs =
    "uniform sampler2D u_color;\n"
    "uniform sampler2D u_depth;\n"
    "uniform int u_ortho, u_width;\n"
    "uniform float u_near, u_far, u_jump;\n"
    "out vec4 o_color;\n"
    "float lin(float z) {\n"
    "  return u_ortho == 1 ? u_near + (u_far - u_near) * z\n"
    "                      : u_near * u_far / (u_far - z * (u_far - u_near));\n"
    "}\n"
    "float dep(ivec2 p) {\n"
    "  p = clamp(p, ivec2(0), textureSize(u_depth, 0) - 1);\n"
    "  return lin(texelFetch(u_depth, p, 0).r);\n"
    "}\n"
    "#define GATHER (OUTLINE && AA == 2)\n"
    "#if GATHER\n"
    "vec4 lin4(vec4 z) {\n"
    "  return u_ortho == 1 ? u_near + (u_far - u_near) * z\n"
    "                      : u_near * u_far / (u_far - z * (u_far - u_near));\n"
    "}\n"
    "/* depths of the 2 x 2 block whose lower-left texel is q, in gather order:\n"
    " * x (0,1), y (1,1), z (1,0), w (0,0) */\n"
    "vec4 block(ivec2 q) {\n"
    "  return lin4(textureGather(u_depth, (vec2(q) + 1.0) / vec2(textureSize(u_depth, 0))));\n"
    "}\n"
    "#endif\n"
    "void main() {\n"
    "  ivec2 base = ivec2(gl_FragCoord.xy) * AA;\n"
    "  vec3 sum = vec3(0.0);\n"
    "#if GATHER\n"
    "  vec4 d4 = block(base);\n"
    "  vec4 f4 = max(max(block(base + ivec2(u_width, 0)), block(base - ivec2(u_width, 0))),\n"
    "                max(block(base + ivec2(0, u_width)), block(base - ivec2(0, u_width))));\n"
    "  bvec4 e4 = greaterThan(f4 - d4, vec4(u_jump));\n"
    "  bool edge[4] = bool[4](e4.w, e4.z, e4.x, e4.y);  /* sample (i, j) at 2 j + i */\n"
    "#endif\n"
    "  for (int j = 0; j < AA; j++) {\n"
    "    for (int i = 0; i < AA; i++) {\n"
    "      ivec2 p = base + ivec2(i, j);\n"
    "      vec3 c = texelFetch(u_color, p, 0).rgb;\n"
    "#if GATHER\n"
    "      if (edge[2 * j + i]) c = vec3(0.08);\n"
    "#elif OUTLINE\n"
    "      float d = dep(p);\n"
    "      float f = max(max(dep(p + ivec2(u_width, 0)), dep(p - ivec2(u_width, 0))),\n"
    "                    max(dep(p + ivec2(0, u_width)), dep(p - ivec2(0, u_width))));\n"
    "      if (f - d > u_jump) c = vec3(0.08);\n"
    "#endif\n"
    "      sum += c;\n"
    "    }\n"
    "  }\n"
    "  o_color = vec4(sum / float(AA * AA), 1.0);\n"
    "}\n";

#endif /* GW_RENDER_SHADERS_H */
