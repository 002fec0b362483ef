/* render/spheres.c -- the GL side of a panel: impostor pass into a
 * supersampled framebuffer object, then one pass that draws depth-jump
 * outlines and box-filters the samples down to the output size.
 *
 * Impostors (docs/RENDERING.md): each sphere is one instanced 4-vertex quad; its
 * fragment shader intersects the pixel's ray with the sphere, discards misses
 * and writes the hit's exact depth, so spheres cut each other correctly.
 * Antialiasing at aa 2 is 4x MSAA with the shader's own coverage (gl_SampleMask: MSAA
 * alone would not smooth silhouettes made by discard), shaded once a pixel; at aa 3 and 4
 * it is supersampling (aa x aa samples per pixel, each shaded).
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#include "glapi.h"
#include "internal.h"
#include "shaders.h"

/* compile head + src (head holds #version and #defines; NULL for none) */
static gw_status compile(GLenum kind, const char *head, const char *src, const char *what,
                         GLuint *out)
{
  GLuint s = gw_gl.CreateShader(kind);
  const char *parts[2] = {head ? head : "", src};
  gw_gl.ShaderSource(s, 2, parts, NULL);
  gw_gl.CompileShader(s);
  GLint ok = 0;
  gw_gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = "";
    gw_gl.GetShaderInfoLog(s, sizeof log, NULL, log);
    gw_gl.DeleteShader(s);
    return gw_error(GW_ERR_IO, "GL: %s shader does not compile: %s", what, log);
  }
  *out = s;
  return GW_OK;
}

static gw_status link(const char *head, const char *vs, const char *fs, const char *what,
                      unsigned *out)
{
  GLuint v = 0, f = 0;
  gw_status st = compile(GL_VERTEX_SHADER, head, vs, what, &v);
  if (st == GW_OK) {
    st = compile(GL_FRAGMENT_SHADER, head, fs, what, &f);
  }
  if (st != GW_OK) {
    if (v) {
      gw_gl.DeleteShader(v);
    }
    return st;
  }
  GLuint p = gw_gl.CreateProgram();
  gw_gl.AttachShader(p, v);
  gw_gl.AttachShader(p, f);
  gw_gl.LinkProgram(p);
  gw_gl.DeleteShader(v);
  gw_gl.DeleteShader(f);
  GLint ok = 0;
  gw_gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[1024] = "";
    gw_gl.GetProgramInfoLog(p, sizeof log, NULL, log);
    gw_gl.DeleteProgram(p);
    return gw_error(GW_ERR_IO, "GL: %s program does not link: %s", what, log);
  }
  *out = p;
  return GW_OK;
}

/* one float attribute of the instance buffer */
static void inst_attrib(GLuint loc, size_t offset)
{
  gw_gl.EnableVertexAttribArray(loc);
  gw_gl.VertexAttribPointer(loc, 4, GL_FLOAT, GL_FALSE, sizeof(gw_instance), (const void *)offset);
  gw_gl.VertexAttribDivisor(loc, 1);
}

gw_status gw_spheres_init(gw_renderer *r)
{
  gw_gl_objects *g = &r->gl;
  static const float corners[8] = {-1, -1, 1, -1, -1, 1, 1, 1};
  gw_gl.GenVertexArrays(1, &g->vao);
  gw_gl.BindVertexArray(g->vao);
  gw_gl.GenBuffers(1, &g->quad_vbo);
  gw_gl.BindBuffer(GL_ARRAY_BUFFER, g->quad_vbo);
  gw_gl.BufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
  gw_gl.EnableVertexAttribArray(0);
  gw_gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, NULL);
  gw_gl.GenBuffers(1, &g->inst_vbo);
  gw_gl.BindBuffer(GL_ARRAY_BUFFER, g->inst_vbo);
  inst_attrib(1, offsetof(gw_instance, c));
  inst_attrib(2, offsetof(gw_instance, rgb));
  inst_attrib(3, offsetof(gw_instance, vis));
  gw_gl.GenVertexArrays(1, &g->post_vao);
  gw_gl.BindVertexArray(0);
  return gw_gl.GetError() == GL_NO_ERROR ? GW_OK : gw_error(GW_ERR_IO, "GL: cannot set up buffers");
}

static void free_targets(gw_gl_objects *g)
{
  GLuint tex[3] = {g->color_tex, g->depth_tex, g->out_tex};
  GLuint fb[2] = {g->fbo, g->out_fbo};
  gw_gl.DeleteTextures(3, tex);
  gw_gl.DeleteFramebuffers(2, fb);
  g->color_tex = g->depth_tex = g->out_tex = g->fbo = g->out_fbo = 0;
  g->fbo_w = g->fbo_h = g->out_w = g->out_h = g->msaa = 0;
}

void gw_spheres_free(gw_renderer *r)
{
  gw_gl_objects *g = &r->gl;
  if (!gw_gl.DeleteProgram) {
    return;
  }
  free_targets(g);
  for (int k = 0; k < 8; k++) {
    if (g->sphere_prog[k]) {
      gw_gl.DeleteProgram(g->sphere_prog[k]);
    }
  }
  for (int k = 0; k < 8; k++) {
    if (g->post_prog[k]) {
      gw_gl.DeleteProgram(g->post_prog[k]);
    }
  }
  GLuint b[2] = {g->quad_vbo, g->inst_vbo}, a[2] = {g->vao, g->post_vao};
  gw_gl.DeleteBuffers(2, b);
  gw_gl.DeleteVertexArrays(2, a);
  memset(g, 0, sizeof *g);
}

static GLuint make_tex(GLint ifmt, GLenum fmt, GLenum type, int w, int h)
{
  GLuint t;
  gw_gl.GenTextures(1, &t);
  gw_gl.BindTexture(GL_TEXTURE_2D, t);
  gw_gl.TexImage2D(GL_TEXTURE_2D, 0, ifmt, w, h, 0, fmt, type, NULL);
  gw_gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gw_gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gw_gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gw_gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

/* a 4x multisampled texture of w x h with the standard sample positions */
static GLuint make_ms_tex(GLint ifmt, int w, int h)
{
  GLuint t;
  gw_gl.GenTextures(1, &t);
  gw_gl.BindTexture(GL_TEXTURE_2D_MULTISAMPLE, t);
  gw_gl.TexImage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, 4, ifmt, w, h, GL_TRUE);
  return t;
}

/* (re)allocate the sample and output targets when the size or kind changes: aa 2 draws
 * into a 4x multisampled target of the output size, other aa into one aa times larger */
static gw_status ensure_targets(gw_gl_objects *g, int w, int h, int aa)
{
  int msaa = aa == 2;
  aa = msaa ? 1 : aa;
  if (g->out_w == w && g->out_h == h && g->fbo_w == w * aa && g->fbo_h == h * aa &&
      g->msaa == msaa) {
    return GW_OK;
  }
  GLint maxsize = 0;
  gw_gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &maxsize);
  if (w * aa > maxsize || h * aa > maxsize) {
    return gw_error(GW_ERR_ARG, "image %d x %d at aa %d exceeds GL's largest texture (%d)", w, h,
                    aa, (int)maxsize);
  }
  free_targets(g);
  GLenum target = msaa ? GL_TEXTURE_2D_MULTISAMPLE : GL_TEXTURE_2D;
  if (msaa) {
    g->color_tex = make_ms_tex(GL_RGBA8, w, h);
    g->depth_tex = make_ms_tex(GL_DEPTH_COMPONENT32F, w, h);
  } else {
    g->color_tex = make_tex(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, w * aa, h * aa);
    g->depth_tex = make_tex(GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, w * aa, h * aa);
  }
  g->out_tex = make_tex(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, w, h);
  gw_gl.GenFramebuffers(1, &g->fbo);
  gw_gl.BindFramebuffer(GL_FRAMEBUFFER, g->fbo);
  gw_gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, target, g->color_tex, 0);
  gw_gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, target, g->depth_tex, 0);
  GLenum s1 = gw_gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  gw_gl.GenFramebuffers(1, &g->out_fbo);
  gw_gl.BindFramebuffer(GL_FRAMEBUFFER, g->out_fbo);
  gw_gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, g->out_tex, 0);
  GLenum s2 = gw_gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (s1 != GL_FRAMEBUFFER_COMPLETE || s2 != GL_FRAMEBUFFER_COMPLETE) {
    free_targets(g);
    return gw_error(GW_ERR_IO, "GL: framebuffer of %d x %d is incomplete (0x%x, 0x%x)", w * aa,
                    h * aa, (unsigned)s1, (unsigned)s2);
  }
  g->fbo_w = w * aa;
  g->fbo_h = h * aa;
  g->out_w = w;
  g->out_h = h;
  g->msaa = msaa;
  return GW_OK;
}

/* upload the kept instances, compacted, into the instance buffer */
static gw_status upload(gw_gl_objects *g, const gw_instance *inst, const size_t *keep, size_t n)
{
  size_t bytes = (n ? n : 1) * sizeof *inst;
  gw_instance *buf = malloc(bytes);
  if (!buf) {
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu instances", n);
  }
  for (size_t k = 0; k < n; k++) {
    buf[k] = inst[keep[k]];
  }
  gw_gl.BindBuffer(GL_ARRAY_BUFFER, g->inst_vbo);
  gw_gl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)bytes, buf, GL_STREAM_DRAW);
  free(buf);
  return GW_OK;
}

static void matrix_uniform(GLuint prog, const char *name, const double *m)
{
  float f[16];
  for (int i = 0; i < 16; i++) {
    f[i] = (float)m[i];
  }
  gw_gl.UniformMatrix4fv(gw_gl.GetUniformLocation(prog, name), 1, GL_FALSE, f);
}

/* the impostor program for MSAA, the projection and AO on/off, built on first use: a
 * process compiles (or loads from Mesa's shader cache) only the variant its frames need */
static gw_status sphere_program(gw_gl_objects *g, int msaa, int ortho, int ao, GLuint *out)
{
  unsigned *prog = &g->sphere_prog[4 * (msaa != 0) + 2 * (ortho != 0) + (ao != 0)];
  if (!*prog) {
    char head[160];
    /* gl_SampleMask is GLSL 4.00 (the context is 4.5 on llvmpipe); 3.30 otherwise */
    snprintf(head, sizeof head,
             "#version %s core\n#define MSAA %d\n#define ORTHO %d\n#define AO %d\n",
             msaa ? "400" : "330", msaa != 0, ortho != 0, ao != 0);
    gw_status st = link(head, gw_sphere_vs, gw_sphere_fs, "sphere", prog);
    if (st != GW_OK) {
      return st;
    }
  }
  *out = *prog;
  return GW_OK;
}

static gw_status sphere_pass(gw_gl_objects *g, const gw_render_params *p, const gw_camera *cam,
                             size_t n)
{
  GLuint prog;
  gw_status st = sphere_program(g, g->msaa, cam->ortho, p->ao, &prog);
  if (st != GW_OK) {
    return st;
  }
  gw_gl.BindFramebuffer(GL_FRAMEBUFFER, g->fbo);
  gw_gl.Viewport(0, 0, g->fbo_w, g->fbo_h);
  gw_gl.ClearColor(p->background[0], p->background[1], p->background[2], 1);
  gw_gl.ClearDepth(1.0);
  gw_gl.Enable(GL_DEPTH_TEST);
  gw_gl.DepthFunc(GL_LESS);
  gw_gl.DepthMask(GL_TRUE);
  gw_gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gw_gl.UseProgram(prog);
  matrix_uniform(prog, "u_view", cam->view);
  double flipped[16]; /* clip y negated: GL's row 0 becomes the image's top row */
  memcpy(flipped, cam->proj, sizeof flipped);
  for (int k = 1; k < 16; k += 4) {
    flipped[k] = -flipped[k];
  }
  matrix_uniform(prog, "u_proj", flipped);
  double l[3] = {p->light[0], p->light[1], p->light[2]};
  double len = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
  len = len > 0 ? len : 1;
  gw_gl.Uniform3f(gw_gl.GetUniformLocation(prog, "u_light"), (float)(l[0] / len),
                  (float)(l[1] / len), (float)(l[2] / len));
  gw_gl.Uniform4f(gw_gl.GetUniformLocation(prog, "u_mat"), (float)p->ambient, (float)p->diffuse,
                  (float)p->specular, (float)p->shininess);
  if (p->ao) {
    gw_gl.Uniform1f(gw_gl.GetUniformLocation(prog, "u_ao"), (float)p->ao_strength);
  }
  if (g->msaa) { /* GL's sample positions (0..1 in the pixel) as offsets from its centre */
    float pos[8];
    for (int k = 0; k < 4; k++) {
      gw_gl.GetMultisamplefv(GL_SAMPLE_POSITION, (GLuint)k, pos + 2 * k);
      pos[2 * k] -= 0.5f;
      pos[2 * k + 1] -= 0.5f;
    }
    for (int k = 0; k < 8; k++) { /* culling's margin relies on the standard positions */
      if (fabsf(fabsf(pos[k]) - 0.25f) > 0.125f + 1e-6f) {
        return gw_error(GW_ERR_IO,
                        "GL: the 4x sample positions are not the standard ones "
                        "(%g, %g): use --aa 1, 3 or 4",
                        pos[k & ~1], pos[k | 1]);
      }
    }
    gw_gl.Uniform2fv(gw_gl.GetUniformLocation(prog, "u_spos"), 4, pos);
    if (cam->ortho) { /* window y runs up the flipped image: down in eye y */
      gw_gl.Uniform2f(gw_gl.GetUniformLocation(prog, "u_step"),
                      (float)((cam->x1 - cam->x0) / g->fbo_w),
                      (float)(-(cam->y1 - cam->y0) / g->fbo_h));
    }
  }
  gw_gl.BindVertexArray(g->vao);
  if (n) {
    gw_gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, (GLsizei)n);
  }
  return GW_OK;
}

/* the outline + downsample program for aa (1, 3, 4 or MSAA) and outline on/off, built on
 * first use */
static gw_status post_program(gw_gl_objects *g, int aa, int outline, GLuint *out)
{
  int msaa = g->msaa;
  unsigned *prog = &g->post_prog[2 * (msaa ? 1 : aa - 1) + (outline != 0)];
  if (!*prog) {
    char head[160];
    snprintf(head, sizeof head,
             "#version 330 core\n#define AA %d\n#define MSAA %d\n#define OUTLINE %d\n", aa, msaa,
             outline != 0);
    gw_status st = link(head, gw_post_vs, gw_post_fs, "outline", prog);
    if (st != GW_OK) {
      return st;
    }
  }
  *out = *prog;
  return GW_OK;
}

static gw_status post_pass(gw_gl_objects *g, const gw_render_params *p, const gw_camera *cam)
{
  int aa = g->fbo_w / g->out_w; /* 1 with MSAA: outline_px in pixels of the target */
  int width = (int)(p->outline_px * aa + 0.5);
  GLuint prog;
  gw_status st = post_program(g, aa, p->outline && width > 0, &prog);
  if (st != GW_OK) {
    return st;
  }
  gw_gl.BindFramebuffer(GL_FRAMEBUFFER, g->out_fbo);
  gw_gl.Viewport(0, 0, g->out_w, g->out_h);
  gw_gl.Disable(GL_DEPTH_TEST);
  gw_gl.UseProgram(prog);
  GLenum target = g->msaa ? GL_TEXTURE_2D_MULTISAMPLE : GL_TEXTURE_2D;
  gw_gl.ActiveTexture(GL_TEXTURE0);
  gw_gl.BindTexture(target, g->color_tex);
  gw_gl.ActiveTexture(GL_TEXTURE1);
  gw_gl.BindTexture(target, g->depth_tex);
  gw_gl.Uniform1i(gw_gl.GetUniformLocation(prog, "u_color"), 0);
  gw_gl.Uniform1i(gw_gl.GetUniformLocation(prog, "u_depth"), 1);
  gw_gl.Uniform1i(gw_gl.GetUniformLocation(prog, "u_ortho"), cam->ortho);
  gw_gl.Uniform1i(gw_gl.GetUniformLocation(prog, "u_width"), width > 0 ? width : 1);
  gw_gl.Uniform1f(gw_gl.GetUniformLocation(prog, "u_near"), (float)cam->znear);
  gw_gl.Uniform1f(gw_gl.GetUniformLocation(prog, "u_far"), (float)cam->zfar);
  gw_gl.Uniform1f(gw_gl.GetUniformLocation(prog, "u_jump"), (float)p->outline_jump);
  gw_gl.BindVertexArray(g->post_vao);
  gw_gl.DrawArrays(GL_TRIANGLES, 0, 3);
  gw_gl.ActiveTexture(GL_TEXTURE0);
  return GW_OK;
}

/* read the bound target into img; the sphere pass drew upside down, so GL's
 * bottom row is already the image's top row and no flip is needed */
static gw_status read_back(int w, int h, gw_image *img)
{
  img->px = malloc((size_t)w * h * 4);
  if (!img->px) {
    return gw_error(GW_ERR_NOMEM, "out of memory reading back %d x %d", w, h);
  }
  img->w = w;
  img->h = h;
  gw_gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gw_gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, img->px);
  return GW_OK;
}

gw_status gw_spheres_draw(gw_renderer *r, const gw_render_params *p, const gw_camera *cam,
                          const gw_instance *inst, const size_t *keep, size_t nkeep, gw_image *out)
{
  gw_gl_objects *g = &r->gl;
  gw_status st = ensure_targets(g, p->width, p->height, p->aa);
  if (st == GW_OK) {
    st = upload(g, inst, keep, nkeep);
  }
  if (st != GW_OK) {
    return st;
  }
  st = sphere_pass(g, p, cam, nkeep);
  if (st != GW_OK) {
    return st;
  } else if (p->aa == 1 && !p->outline) {
    st = read_back(g->fbo_w, g->fbo_h, out); /* nothing to filter: read the samples */
  } else {
    st = post_pass(g, p, cam);
    if (st == GW_OK) {
      st = read_back(g->out_w, g->out_h, out);
    }
  }
  GLenum err = gw_gl.GetError();
  if (st == GW_OK && err != GL_NO_ERROR) {
    gw_image_free(out);
    return gw_error(GW_ERR_IO, "GL error 0x%x while drawing %zu spheres", (unsigned)err, nkeep);
  }
  return st;
}
