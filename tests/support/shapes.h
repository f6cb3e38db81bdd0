#pragma once

// Closed, outward-oriented test solids made in code, and writers for every input format.

#include "accrete/core/mesh.h"

#include <filesystem>
#include <functional>
#include <string>

namespace accrete::test {

using core::TriangleMesh;

TriangleMesh makeBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max);
// Icosahedron subdivided `levels` times and projected onto the sphere.
TriangleMesh makeSphere(const Eigen::Vector3d& centre, double radius, int levels = 3);
// Torus around the z axis.
TriangleMesh makeTorus(const Eigen::Vector3d& centre, double majorRadius, double minorRadius,
                       int majorSegments = 48, int minorSegments = 24);
// A tube of radius(s) swept along curve(s), s in [0, 1], with rotation-minimising frames; the
// start is closed by a flat disc and the end by a hemisphere.
TriangleMesh makeTube(const std::function<Eigen::Vector3d(double)>& curve,
                      const std::function<double(double)>& radius, int lengthSegments, int sides);
// Open surfaces for the tool-path tests, front (counter-clockwise) side up. A polar grid of
// `rings` x `segments` over radii [innerRadius, outerRadius] (a disk when innerRadius is 0),
// mapped through place(r, phi): the flat disk or annulus is (r cos phi, r sin phi, 0).
TriangleMesh makePolarPatch(double innerRadius, double outerRadius, int rings, int segments,
                            const std::function<Eigen::Vector3d(double, double)>& place);
TriangleMesh makeDisk(double radius, int rings = 40, int segments = 128);
TriangleMesh makeAnnulus(double innerRadius, double outerRadius, int rings = 24,
                         int segments = 160);
// The cap of a sphere of `radius` around its north pole up to the polar angle `polarAngle`
// (pi / 2: a hemisphere), the pole at the origin's height `radius`.
TriangleMesh makeSphericalCap(double radius, double polarAngle, int rings = 40, int segments = 128);

// A block drilled through along all three axes: (2 k + 1) cells a side, the even ones `solid` mm
// wide and the odd ones `hole` mm, and `holesPerAxis` square channels along each axis through
// odd rows (chosen by `seed`; k * k of them make a lattice of bars). The channels cross where they
// meet; the surface stays edge-manifold, since no two channels are neighbours.
TriangleMesh makeDrilledBlock(int k, double solid, double hole, int holesPerAxis,
                              uint32_t seed = 1);

// A crook: a column `column` mm tall, an arc of radius `bend` over its top, then `drop` mm
// hanging straight down, as a tube of radius(d) at d mm along it (makeTube's segments and sides).
TriangleMesh makeCrook(double column, double bend, double drop,
                       const std::function<double(double)>& radius, int lengthSegments, int sides);
// The bundled default model: a crook standing on a flared foot whose end hangs down freely.
TriangleMesh makeHook();

// The mesh moved as the model loader places a model: lowest point on z = 0, bounding box
// centred on x = y = 0.
TriangleMesh placedOnPlatform(TriangleMesh mesh);

// Disjoint union (concatenation) of meshes.
TriangleMesh merge(const TriangleMesh& a, const TriangleMesh& b);
// Reverses every triangle.
TriangleMesh flipped(TriangleMesh mesh);

void writeStlBinary(const TriangleMesh& mesh, const std::filesystem::path& path);
void writeStlAscii(const TriangleMesh& mesh, const std::filesystem::path& path);
void writeObj(const TriangleMesh& mesh, const std::filesystem::path& path);
void writeOff(const TriangleMesh& mesh, const std::filesystem::path& path);
void writePlyAscii(const TriangleMesh& mesh, const std::filesystem::path& path);
// A 3MF package (ZIP with stored entries) holding one object.
void write3mf(const TriangleMesh& mesh, const std::filesystem::path& path);

} // namespace accrete::test
