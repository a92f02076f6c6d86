#pragma once
// Scene description for the synthesizer: the seated actor (spheres, capsules, an
// ellipsoid torso) and the static set (backdrop wall with a photo or procedural texture,
// floor, desk), with Lambert + ambient shading from one directional light.
#include <algorithm>
#include <cmath>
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

enum class PrimKind : uint8_t { kSphere, kCapsule, kEllipsoid, kOrientedEllipsoid };

struct Prim {
	PrimKind kind = PrimKind::kSphere;
	V3 a, b;        // centre (sphere, ellipsoid) or axis ends (capsule)
	V3 semi;        // ellipsoid semi-axes (world aligned, or along rot's rows when oriented)
	M3 rot;         // oriented ellipsoid: world -> local (rows are the local axes in world terms)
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
	// Glove shape: false = a ball of gloveRadius; true = a fist-like ellipsoid (semi-axes
	// 1.12, 0.94 and 0.86 x gloveRadius, long along the forearm, flat across the palm) with a
	// thumb bump, centred where the ball would be.
	bool irregularGlove = false;
	// Sleeve folds: bunched cloth around each ball's attachment that covers part of the ball
	// on the limb's side (off the limb axis, so the cover is lopsided).
	bool sleeveFolds = false;

	// Marker centres for a pose (order of kMarkerName).
	void markers(const ArmsPose &pose, V3 out[kMarkers]) const;
	// All primitives of the actor for a pose.
	[[nodiscard]] std::vector<Prim> build(const ArmsPose &pose) const;

private:
	void addGlove(V3 elbow, V3 centre, Rgb albedo, int id, std::vector<Prim> *out) const;
	void addSleeveFolds(const V3 m[3], int side, Rgb cloth, std::vector<Prim> *out) const;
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
	// Blinn-Phong highlight on the marker balls (glossy plastic): specular * max(0, n.h)^shininess
	// of white light added to the Lambert term; 0 = matte markers.
	double specular = 0;
	double shininess = 40;
	[[nodiscard]] double shade(V3 n) const { return ambient + diffuse * std::max(0.0, dot(n, dir)); }
	// Highlight for a surface normal n seen along ray direction d (unit, towards the surface).
	[[nodiscard]] double highlight(V3 n, V3 d) const
	{
		const double c = dot(n, normalize(dir - d));
		return c > 0 ? specular * std::pow(c, shininess) : 0.0;
	}
};

// A painted region on the backdrop wall (a poster, a sky photo, a pink cushion on the sofa):
// a rounded rectangle of linear albedo `albedo` with a soft edge and a mottled texture.
struct WallPatch {
	double x = 0, y = 0;            // centre on the wall plane, world mm
	double halfW = 0, halfH = 0;    // half sizes, mm
	Rgb albedo;                     // linear
	int salt = 0;                   // texture seed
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
	// Painted over the wall (photo or procedural), in order; empty by default.
	std::vector<WallPatch> patches;

	[[nodiscard]] bool loadPhoto(const std::string &pngPath, std::string *err);
	// Radiance (linear, before exposure and white balance) seen along a ray.
	[[nodiscard]] Rgb trace(V3 o, V3 d, const Light &light) const;
	// Sets the photo rectangle to cover the wall region [x0,x1] x [y0,y1] keeping the photo's aspect.
	void fitPhoto(double x0, double y0, double x1, double y1);

private:
	[[nodiscard]] Rgb wallRadiance(V3 x, const Light &light) const;
	[[nodiscard]] Rgb paintPatches(V3 x, Rgb wall, const Light &light) const;
};

} // namespace mocapi::synth
