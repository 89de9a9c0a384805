// drawScene(): fixed-function OpenGL 1.x-2.x drawing of a Scene into the current context.
// Only GL calls; the context (OSMesa now) is made elsewhere, so an EGL context can replace it.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "scene.h"

namespace sail::detail {
namespace {

/// Near and far clip distances that enclose every vertex (24-bit depth: keep far/near small).
std::array<double, 2> calcClipRange(const Scene& scene, const SimTK::Transform& X_CI) {
  double dmin = std::numeric_limits<double>::infinity(), dmax = 0;
  for (const Batch& b : scene.batches)
    for (const Vertex& v : b.v) {
      const double d = -(X_CI * SimTK::Vec3(v.p[0], v.p[1], v.p[2]))[2];
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
    }
  if (!(dmax > 0)) return {0.1, 1000.0};
  const double farPlane = 1.05 * dmax + 1e-3;
  const double nearPlane = std::max({0.9 * dmin, farPlane * 1e-4, 1e-4});
  return {nearPlane, farPlane};
}

void loadPerspective(double fovY, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(0.5 * fovY);
  const GLdouble m[16] = {
      t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, (f + n) / (n - f), -1, 0, 0, 2 * f * n / (n - f), 0};
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(m);
}

void loadView(const SimTK::Transform& X_CI) {
  GLdouble m[16];
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[4 * c + r] = X_CI.R()[r][c];
  for (int r = 0; r < 3; ++r) m[12 + r] = X_CI.p()[r];
  m[3] = m[7] = m[11] = 0;
  m[15] = 1;
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(m);
}

void drawBackground(const RenderOptions& o) {
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_LIGHTING);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glBegin(GL_QUADS);
  glColor3d(o.backgroundBottom[0], o.backgroundBottom[1], o.backgroundBottom[2]);
  glVertex2d(-1, -1);
  glVertex2d(1, -1);
  glColor3d(o.backgroundTop[0], o.backgroundTop[1], o.backgroundTop[2]);
  glVertex2d(1, 1);
  glVertex2d(-1, 1);
  glEnd();
}

void setupLights(const RenderOptions& o) {
  // Lights are given in eye coordinates (identity modelview): they stay put relative to the
  // camera, so every view is lit alike. Key light upper left, fill light lower right.
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  const GLfloat amb = static_cast<GLfloat>(o.ambient);
  const GLfloat ambient[4] = {amb, amb, amb, 1};
  const GLfloat black[4] = {0, 0, 0, 1};
  const GLfloat keyPos[4] = {-0.45f, 0.65f, 1.0f, 0}, keyDiffuse[4] = {0.75f, 0.74f, 0.70f, 1};
  const GLfloat keySpec[4] = {0.25f, 0.25f, 0.25f, 1};
  const GLfloat fillPos[4] = {0.7f, -0.35f, 0.6f, 0}, fillDiffuse[4] = {0.28f, 0.30f, 0.36f, 1};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);  // thin membranes are seen from both sides
  glLightfv(GL_LIGHT0, GL_POSITION, keyPos);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, keyDiffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, keySpec);
  glLightfv(GL_LIGHT0, GL_AMBIENT, black);
  glLightfv(GL_LIGHT1, GL_POSITION, fillPos);
  glLightfv(GL_LIGHT1, GL_DIFFUSE, fillDiffuse);
  glLightfv(GL_LIGHT1, GL_SPECULAR, black);
  glLightfv(GL_LIGHT1, GL_AMBIENT, black);
  glEnable(GL_LIGHT0);
  glEnable(GL_LIGHT1);
  const GLfloat matSpec[4] = {0.3f, 0.3f, 0.3f, 1};
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, matSpec);
  glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 24.0f);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  glEnable(GL_COLOR_MATERIAL);
  glEnable(GL_NORMALIZE);
  glShadeModel(GL_SMOOTH);
}

void drawBatch(const Batch& b, float pixelScale) {
  if (b.v.empty()) return;
  const GLsizei stride = sizeof(Vertex);
  glVertexPointer(3, GL_FLOAT, stride, b.v.front().p);
  glNormalPointer(GL_FLOAT, stride, b.v.front().n);
  glColorPointer(4, GL_UNSIGNED_BYTE, stride, b.v.front().c);
  const auto count = static_cast<GLsizei>(b.v.size());
  switch (b.kind) {
    case Batch::Kind::Triangles:
      glEnable(GL_LIGHTING);
      glEnableClientState(GL_NORMAL_ARRAY);
      glDrawArrays(GL_TRIANGLES, 0, count);
      break;
    case Batch::Kind::Lines:
      glDisable(GL_LIGHTING);
      glDisableClientState(GL_NORMAL_ARRAY);
      glLineWidth(std::max(1.0f, b.size * pixelScale));
      glDrawArrays(GL_LINES, 0, count);
      break;
    case Batch::Kind::Points:
      glDisable(GL_LIGHTING);
      glDisableClientState(GL_NORMAL_ARRAY);
      glPointSize(std::max(1.0f, b.size * pixelScale));
      glDrawArrays(GL_POINTS, 0, count);
      break;
  }
}

}  // namespace

void drawScene(const Scene& scene, const Camera& camera, const CameraPose& pose, int viewportW,
               int viewportH, float pixelScale, const RenderOptions& options) {
  glViewport(0, 0, viewportW, viewportH);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT | GL_COLOR_BUFFER_BIT);
  drawBackground(options);
  glClear(GL_DEPTH_BUFFER_BIT);

  const SimTK::Transform X_CI = Camera::calcX_CI(pose);
  const auto clip = calcClipRange(scene, X_CI);
  setupLights(options);
  loadPerspective(camera.getFieldOfView(), double(camera.getWidth()) / camera.getHeight(), clip[0],
                  clip[1]);
  loadView(X_CI);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_TRUE);
  // Surfaces are pushed back slightly so that lines drawn on them (wireframes, edges) win.
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);

  std::vector<std::pair<double, const Batch*>> translucent;
  for (const Batch& b : scene.batches) {
    if (!b.transparent) {
      drawBatch(b, pixelScale);
      continue;
    }
    SimTK::Vec3 c(0);
    for (const Vertex& v : b.v) c += SimTK::Vec3(v.p[0], v.p[1], v.p[2]);
    c /= static_cast<double>(b.v.size());
    translucent.emplace_back((X_CI * c)[2], &b);  // more negative z = farther
  }
  if (!translucent.empty()) {
    std::stable_sort(translucent.begin(), translucent.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    for (const auto& t : translucent) drawBatch(*t.second, pixelScale);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glFinish();
}

}  // namespace sail::detail
