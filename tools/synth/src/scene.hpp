#pragma once
// Scene description for the synthesizer: the seated actor (spheres, capsules, an
// ellipsoid torso) and the static set (backdrop wall with a photo or procedural texture,
// floor, desk), with Lambert + ambient shading from one directional light.
#include <cstdint>
#include <string>
#include <vector>

#include "motion.hpp"
#include "vec.hpp"

namespace mocapi::synth {

inline constexpr int kMarkers = 6;  // l_shoulder l_elbow l_hand r_shoulder r_elbow r_hand
inline constexpr const char *kMarkerName[kMarkers] = {"l_shoulder", "l_elbow", "l_hand",
						      "r_shoulder", "r_elbow", "r_hand"};

struct Rgb {
	double r = 0, g = 0, b = 0;
};

// Linear-light colour from 8-bit sRGB-ish (gamma 2.2) components.
[[nodiscard]] Rgb linearFromSrgb8(int r, int g, int b);

enum class PrimKind : uint8_t { kSphere, kCapsule, kEllipsoid };

struct Prim {
	PrimKind kind = PrimKind::kSphere;
	V3 a, b;        // centre (sphere, ellipsoid) or axis ends (capsule)
	V3 semi;        // ellipsoid semi-axes (world aligned)
	double radius = 0;
	Rgb albedo;     // linear
	int id = -1;    // marker index 0..5, or -1 for body parts
};

struct Hit {
	double t = 0;
	V3 n;          // unit surface normal
	int prim = -1; // index into the primitive list
};

// Nearest hit with t > tMin among prims[list[0..count)]. False if none.
[[nodiscard]] bool intersect(const std::vector<Prim> &prims, const int *list, int count, V3 o, V3 d,
			     Hit *hit);
// World AABB of a primitive.
void primBounds(const Prim &p, V3 *lo, V3 *hi);

// The synthetic actor's dimensions (mm) in the actor frame = world frame (torso fixed).
struct Actor {
	double shoulderHalfWidth = 180;
	double shoulderY = 160;
	double upperLen = 280;      // shoulder marker centre -> elbow marker centre
	double foreLen = 290;       // elbow marker centre -> glove centre
	double markerRadius = 25;   // shoulders and elbows: balls of 50 mm diameter
	double gloveRadius = 45;    // hand marker: a glove approximated by a 45 mm radius ball
	double upperArmRadius = 15; // sleeve radius, well below the marker radius: the balls protrude and
	                            // a limb hides at most a thin rim of its joint ball
	double foreArmRadius = 13;

	// Marker centres for a pose (order of kMarkerName).
	void markers(const ArmsPose &pose, V3 out[kMarkers]) const;
	// All primitives of the actor for a pose.
	[[nodiscard]] std::vector<Prim> build(const ArmsPose &pose) const;
};

// Marker colours (8-bit sRGB albedo): light blue shoulders, pink elbows, yellow gloves.
struct MarkerColours {
	int shoulder[3] = {110, 190, 240};
	int elbow[3] = {240, 105, 185};
	int hand[3] = {240, 212, 40};
};

struct Light {
	V3 dir = normalize(V3{0.35, 0.6, 0.72});  // towards the light
	double ambient = 0.32;
	double diffuse = 0.68;
	[[nodiscard]] double shade(V3 n) const { return ambient + diffuse * std::max(0.0, dot(n, dir)); }
};

// The static set. Wall plane z = wallZ facing +z; optional floor y = floorY and a desk box
// (procedural mode only). Photo mode: the photo is texture-mapped on a rectangle of the
// wall plane sized to cover both cameras' views; outside it the wall is plain grey.
class StaticScene {
public:
	double wallZ = -900;
	double floorY = -820;
	bool procedural = true;
	// Photo (8-bit sRGB, row-major RGB) and its rectangle on the wall.
	int photoW = 0, photoH = 0;
	std::vector<uint8_t> photo;
	double photoX0 = 0, photoY0 = 0, photoX1 = 0, photoY1 = 0;  // world mm, x0<x1, y0<y1 (top = y1)

	[[nodiscard]] bool loadPhoto(const std::string &pngPath, std::string *err);
	// Radiance (linear, before exposure and white balance) seen along a ray.
	[[nodiscard]] Rgb trace(V3 o, V3 d, const Light &light) const;
	// Sets the photo rectangle to cover the wall region [x0,x1] x [y0,y1] keeping the photo's aspect.
	void fitPhoto(double x0, double y0, double x1, double y1);
};

} // namespace mocapi::synth
