#include "render_gl_meshes.h"

#include <GL/glext.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "uvms/common/constants.h"

namespace uvms::tools::render {
namespace {
using ::uvms::math::kPi;
}  // namespace

// Unit cube [-0.5, 0.5]^3 with outward normals; `faces` selects faces (bit f as VoxelCube).
void EmitCubeFaces(const Eigen::Vector3f& c, float s, uint8_t faces) {
  const float h = 0.5f * s;
  for (int f = 0; f < 6; ++f) {
    if (!(faces & (1u << f))) continue;
    const int axis = f / 2;
    const float sign = (f % 2 == 0) ? 1.0f : -1.0f;
    const int u = (axis + 1) % 3;
    const int v = (axis + 2) % 3;
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    n(axis) = sign;
    glNormal3f(n.x(), n.y(), n.z());
    // Counter-clockwise seen from outside.
    const float us[4] = {-1, 1, 1, -1};
    const float vs[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k) {
      const int kk = sign > 0 ? k : 3 - k;
      Eigen::Vector3f p = c;
      p(axis) += sign * h;
      p(u) += us[kk] * h;
      p(v) += vs[kk] * h;
      glVertex3f(p.x(), p.y(), p.z());
    }
  }
}

void CompileUnitCube() {
  glBegin(GL_QUADS);
  EmitCubeFaces(Eigen::Vector3f::Zero(), 1.0f, 0x3f);
  glEnd();
}

void CompileUnitCubeEdges() {
  glBegin(GL_LINES);
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int i = 0; i < 4; ++i) {
      Eigen::Vector3f p = Eigen::Vector3f::Zero();
      p(u) = (i & 1) ? 0.5f : -0.5f;
      p(v) = (i & 2) ? 0.5f : -0.5f;
      p(a) = -0.5f;
      glVertex3f(p.x(), p.y(), p.z());
      p(a) = 0.5f;
      glVertex3f(p.x(), p.y(), p.z());
    }
  }
  glEnd();
}

// Unit sphere (radius 1) by latitude bands.
void CompileUnitSphere(int slices, int stacks) {
  for (int i = 0; i < stacks; ++i) {
    const double t0 = kPi * i / stacks, t1 = kPi * (i + 1) / stacks;
    glBegin(GL_QUAD_STRIP);
    for (int j = 0; j <= slices; ++j) {
      const double p = 2.0 * kPi * j / slices;
      for (const double t : {t0, t1}) {
        const double x = std::sin(t) * std::cos(p), y = std::sin(t) * std::sin(p), z = std::cos(t);
        glNormal3d(x, y, z);
        glVertex3d(x, y, z);
      }
    }
    glEnd();
  }
}

// Unit cylinder: radius 1 about +z, from z = 0 to z = 1, with caps.
void CompileUnitCylinder(int slices) {
  glBegin(GL_QUAD_STRIP);
  for (int j = 0; j <= slices; ++j) {
    const double p = 2.0 * kPi * j / slices;
    glNormal3d(std::cos(p), std::sin(p), 0.0);
    glVertex3d(std::cos(p), std::sin(p), 1.0);
    glVertex3d(std::cos(p), std::sin(p), 0.0);
  }
  glEnd();
  for (const double z : {0.0, 1.0}) {
    glBegin(GL_TRIANGLE_FAN);
    glNormal3d(0, 0, z > 0.5 ? 1.0 : -1.0);
    glVertex3d(0, 0, z);
    for (int j = 0; j <= slices; ++j) {
      const double p = 2.0 * kPi * (z > 0.5 ? j : slices - j) / slices;
      glVertex3d(std::cos(p), std::sin(p), z);
    }
    glEnd();
  }
}

// Unit cone: base radius 1 at z = 0, apex at z = 1.
void CompileUnitCone(int slices) {
  const double k = 1.0 / std::sqrt(2.0);
  glBegin(GL_TRIANGLES);
  for (int j = 0; j < slices; ++j) {
    const double p0 = 2.0 * kPi * j / slices, p1 = 2.0 * kPi * (j + 1) / slices;
    const double pm = 0.5 * (p0 + p1);
    glNormal3d(k * std::cos(pm), k * std::sin(pm), k);
    glVertex3d(0, 0, 1);
    glNormal3d(k * std::cos(p0), k * std::sin(p0), k);
    glVertex3d(std::cos(p0), std::sin(p0), 0);
    glNormal3d(k * std::cos(p1), k * std::sin(p1), k);
    glVertex3d(std::cos(p1), std::sin(p1), 0);
  }
  glEnd();
  glBegin(GL_TRIANGLE_FAN);
  glNormal3d(0, 0, -1);
  glVertex3d(0, 0, 0);
  for (int j = slices; j >= 0; --j) {
    const double p = 2.0 * kPi * j / slices;
    glVertex3d(std::cos(p), std::sin(p), 0);
  }
  glEnd();
}

// The grid texture: one repeat is kGridRepeat_m square, with a minor line every metre and a
// major line on its border. RGB modulates the lit seabed colour; alpha is the line coverage for
// the blended reference grid. Trilinear mipmapping (anisotropic filtering would look sharper
// at grazing angles, but costs llvmpipe about twice the frame time).
GLuint MakeGridTexture() {
  constexpr int kPxPerM = 64;
  constexpr int kSize = static_cast<int>(kGridRepeat_m) * kPxPerM;
  std::vector<unsigned char> texels(static_cast<size_t>(kSize) * kSize * 4);
  auto on_line = [](int i, int width, int period) {
    const int r = i % period;
    return r < width / 2 || r >= period - width / 2;
  };
  for (int v = 0; v < kSize; ++v) {
    for (int u = 0; u < kSize; ++u) {
      const bool major = on_line(u, 4, kSize) || on_line(v, 4, kSize);
      const bool minor = on_line(u, 2, kPxPerM) || on_line(v, 2, kPxPerM);
      unsigned char* t = &texels[(static_cast<size_t>(v) * kSize + u) * 4];
      const unsigned char grey = major ? 255 : (minor ? 130 : 210);
      t[0] = t[1] = t[2] = grey;
      t[3] = major ? 190 : (minor ? 110 : 0);
    }
  }
  GLuint tex = 0;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kSize, kSize, 0, GL_RGBA, GL_UNSIGNED_BYTE,
               texels.data());
  glGenerateMipmap(GL_TEXTURE_2D);
  glBindTexture(GL_TEXTURE_2D, 0);
  return tex;
}

// The grid as a fragment shader (fixed-function vertex stage: lighting, fog coordinate and
// texture coordinate as for the texture): the same pattern as MakeGridTexture, but computed,
// box-filtered over the pixel's footprint (the integral of the line pattern over the footprint,
// so that far lines fade into their mean as the mipmap would). llvmpipe samples a trilinear
// texture several times slower than it evaluates these few lines: with 4x MSAA the textured
// seabed cost ~55 ms of CPU per 720p frame, the shader ~10 (docs/PERFORMANCE.md, Rendering).
// OPAQUE (the seabed, drawn without blending): alpha 1 instead of the lines' coverage. Only
// the colour buffer's alpha changes, which nothing reads (no blending function uses the
// destination's alpha, the frames are converted from RGB), and llvmpipe need not compute and
// store the alpha: -0.7 ms per 720p frame, the same RGB bit for bit.
constexpr const char* kGridFragmentShader = R"(
// The integral of a line pattern of period 1 (lines of half-width hw centred on the integers
// minus a half, i.e. s = 0.5 is a line centre) from 0 to s.
vec2 F(vec2 s, float hw) {
  vec2 f = floor(s);
  return f * (2.0 * hw) + clamp(s - f + (hw - 0.5), 0.0, 2.0 * hw);
}
void main() {
  vec2 x = gl_TexCoord[0].xy * 5.0;  // [m]: the texture coordinate is one per 5 m repeat
  vec2 w = fwidth(x);
  // Fraction of the footprint [x - w/2, x + w/2] covered by lines: minor lines every 1 m
  // (half-width 1/64 m), major every 5 m (half-width 1/32 m, i.e. 1/160 of a period).
  vec2 inv_w = 1.0 / max(w, vec2(1e-5));
  vec2 s0 = x - 0.5 * w + 0.5, s1 = x + 0.5 * w + 0.5;
  vec2 minor2 = clamp((F(s1, 1.0 / 64.0) - F(s0, 1.0 / 64.0)) * inv_w, 0.0, 1.0);
  vec2 major2 = clamp((F(s1 * 0.2 + 0.4, 1.0 / 160.0) - F(s0 * 0.2 + 0.4, 1.0 / 160.0)) * (5.0 * inv_w), 0.0, 1.0);
  float minor = 1.0 - (1.0 - minor2.x) * (1.0 - minor2.y);
  float major = 1.0 - (1.0 - major2.x) * (1.0 - major2.y);
  float grey = mix(mix(210.0, 130.0, minor), 255.0, major) / 255.0;
#ifdef OPAQUE
  vec4 c = vec4(gl_Color.rgb * grey, 1.0);
#else
  float alpha = mix(110.0 * minor, 190.0, major) / 255.0;
  vec4 c = vec4(gl_Color.rgb * grey, gl_Color.a * alpha);
#endif
  // Linear fog over the eye-plane distance, per pixel: -z_eye = w_clip = 1 / gl_FragCoord.w
  // (what the fixed-function vertex stage would interpolate as gl_FogFragCoord on a plane in
  // front of the camera, exact also where the plane is clipped at the near plane).
  float fog = clamp((gl_Fog.end - 1.0 / gl_FragCoord.w) * gl_Fog.scale, 0.0, 1.0);
  gl_FragColor = vec4(mix(gl_Fog.color.rgb, c.rgb, fog), c.a);
}
)";

// Compiles and links kGridFragmentShader; 0 (draw the texture instead) if the driver refuses.
GLuint MakeGridProgram(bool opaque) {
  const GLuint shader = glCreateShader(GL_FRAGMENT_SHADER);
  const char* source[] = {"#version 120\n", opaque ? "#define OPAQUE 1\n" : "", kGridFragmentShader};
  glShaderSource(shader, 3, source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    glDeleteShader(shader);
    return 0;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, shader);
  glLinkProgram(program);
  glDeleteShader(shader);  // freed with the program
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    glDeleteProgram(program);
    return 0;
  }
  return program;
}

// Unit disc in the z = 0 plane, facing -z (up), darker in the middle: a shadow (drawn blended).
void CompileUnitDisc(int slices) {
  glBegin(GL_TRIANGLE_FAN);
  glColor4f(0.0f, 0.0f, 0.0f, 0.45f);
  glVertex3d(0, 0, 0);
  glColor4f(0.0f, 0.0f, 0.0f, 0.0f);
  for (int j = slices; j >= 0; --j) {  // counter-clockwise seen from -z
    const double p = 2.0 * kPi * j / slices;
    glVertex3d(std::cos(p), std::sin(p), 0);
  }
  glEnd();
}

// A frame whose z axis runs from a to b, scaled by (r, r, |b - a|).
Eigen::Matrix4d SegmentFrame(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  Eigen::Vector3d z = b - a;
  const double len = z.norm();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (len < 1e-9) {
    m.block<3, 3>(0, 0) *= 0.0;
    m.block<3, 1>(0, 3) = a;
    return m;
  }
  z /= len;
  const Eigen::Vector3d helper =
      std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = z.cross(helper).normalized();
  const Eigen::Vector3d y = z.cross(x);
  m.block<3, 1>(0, 0) = r * x;
  m.block<3, 1>(0, 1) = r * y;
  m.block<3, 1>(0, 2) = len * z;
  m.block<3, 1>(0, 3) = a;
  return m;
}

Eigen::Matrix4d PoseScaled(const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
                           const Eigen::Vector3d& scale) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = R * scale.asDiagonal();
  m.block<3, 1>(0, 3) = p;
  return m;
}

Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up) {
  Eigen::Vector3d f = target - eye;
  if (f.norm() < 1e-9) f = Eigen::Vector3d::UnitX();
  f.normalize();
  Eigen::Vector3d s = f.cross(up);
  if (s.norm() < 1e-9) {  // up parallel to the view: pick another up
    s = f.cross(std::abs(f.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
  }
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d v = Eigen::Matrix4d::Identity();
  v.block<1, 3>(0, 0) = s.transpose();
  v.block<1, 3>(1, 0) = u.transpose();
  v.block<1, 3>(2, 0) = -f.transpose();
  v(0, 3) = -s.dot(eye);
  v(1, 3) = -u.dot(eye);
  v(2, 3) = f.dot(eye);
  return v;
}

Eigen::Matrix4d Perspective(double fov_y_deg, double aspect, double near_m, double far_m) {
  const double f = 1.0 / std::tan(0.5 * fov_y_deg * kPi / 180.0);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (far_m + near_m) / (near_m - far_m);
  p(2, 3) = 2.0 * far_m * near_m / (near_m - far_m);
  p(3, 2) = -1.0;
  return p;
}

}  // namespace uvms::tools::render
