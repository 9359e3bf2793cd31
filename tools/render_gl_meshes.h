// The GL building blocks of render_gl.cc: unit meshes compiled into the current display list,
// the seabed grid (texture and fragment shader), and the model, view and projection matrices.
// Fixed-function OpenGL (OSMesa); call with a current context.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>

#include <cstdint>

#include <Eigen/Core>

namespace uvms::tools::render {

constexpr double kGridRepeat_m = 5.0;  // the grid texture repeats every 5 m (major lines)

// Unit cube [-0.5, 0.5]^3 with outward normals; `faces` selects faces (bit f as VoxelCube),
// centred at c with edge s.
void EmitCubeFaces(const Eigen::Vector3f& c, float s, uint8_t faces);
void CompileUnitCube();
void CompileUnitCubeEdges();
// Unit sphere (radius 1) by latitude bands.
void CompileUnitSphere(int slices, int stacks);
// Unit cylinder: radius 1 about +z, from z = 0 to z = 1, with caps.
void CompileUnitCylinder(int slices);
// Unit cone: base radius 1 at z = 0, apex at z = 1.
void CompileUnitCone(int slices);
// Unit disc in the z = 0 plane, facing -z (up), darker in the middle: a shadow (drawn blended).
void CompileUnitDisc(int slices);

// The grid texture (one repeat kGridRepeat_m square, mipmapped); its id.
GLuint MakeGridTexture();
// The same grid as a fragment shader (opaque: for the seabed, alpha 1 instead of the lines'
// coverage); 0 (draw the texture instead) if the driver refuses it.
GLuint MakeGridProgram(bool opaque);

// A frame whose z axis runs from a to b, scaled by (r, r, |b - a|).
Eigen::Matrix4d SegmentFrame(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r);
Eigen::Matrix4d PoseScaled(const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
                           const Eigen::Vector3d& scale);
Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up);
Eigen::Matrix4d Perspective(double fov_y_deg, double aspect, double near_m, double far_m);

}  // namespace uvms::tools::render
