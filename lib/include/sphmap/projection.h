#pragma once
// One interface that every environment-map layout implements.
//
// World frame: right-handed, +y up (OpenGL, OpenEXR's ImfEnvmap.h). Image positions are
// continuous pixel coordinates: x to the right, y down, row 0 at the top, the centre of texel
// (i, j) at (i + 0.5, j + 0.5).
#include <glm/glm.hpp>

#include <cmath>
#include <cstdint>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sphmap/status.h"

namespace sphmap {

using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;
using Mat3 = glm::dmat3;

/// Every layout the library knows. Adding one touches projection_*.cpp and the table in
/// projection.cpp.
enum class Layout { Sphere, LatLong, Angular, CubeStrip, CrossH, CrossV, CubeFaces };

/// A rectangle of texels [x0, x1) × [y0, y1) inside which neighbouring texels are neighbours on
/// the sphere too (a cube face, or the whole image).
struct Chart {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

/// Direction ↔ image position for one layout at one size.
class Projection {
public:
    Projection(int width, int height) : width_(width), height_(height) {}
    virtual ~Projection() = default;

    int width() const { return width_; }
    int height() const { return height_; }
    virtual Layout layout() const = 0;
    /// The layout's name as the command line spells it ("sphere", "latlong", ...).
    std::string name() const;

    /// Image position of a direction (any length but zero; normalised here). Empty when the
    /// direction has no texel in this map.
    virtual std::optional<Vec2> dirToPixel(const Vec3& dir) const = 0;
    /// Unit direction at an image position; empty outside the map (outside the sphere-map disc,
    /// in the unused squares of a cross).
    virtual std::optional<Vec3> pixelToDir(const Vec2& pixel) const = 0;
    /// Like pixelToDir, but continued past the map's edges so that interpolation can read
    /// across seams: a latlong wraps in u and over the poles, a cube face extends its plane,
    /// the sphere map continues through its rim ((ρ, φ) → (2 − ρ, φ + π)). Always a unit vector.
    virtual Vec3 pixelToDirExtended(const Vec2& pixel) const = 0;
    /// Solid angle (sr) covered by texel (x, y); 0 for texels outside the map.
    virtual double texelSolidAngle(int x, int y) const = 0;
    /// Solid angle per unit pixel area at an image position (sr / px²); 0 outside the map.
    virtual double solidAngleDensity(const Vec2& pixel) const = 0;
    /// solidAngleDensity at the positions (x0 + i·step, y), i < count, in one call (the area
    /// filter's sub-sample weights on layouts that are not equal-area).
    virtual void rowDensities(double x0, double step, double y, int count, double* out) const;
    /// Does texel (x, y) hold a sample of the map (its centre lies on the map)?
    virtual bool texelValid(int x, int y) const;
    /// The chart that contains an image position (for seam-aware interpolation).
    virtual Chart chartAt(const Vec2& pixel) const;
    /// Is every texel inside a chart valid (latlong, cube faces)? Lets interpolation skip the
    /// per-texel texelValid checks; false for the disc layouts.
    bool chartsAreFull() const {
        const Layout l = layout();
        return l != Layout::Sphere && l != Layout::Angular;
    }
    /// Total solid angle the map covers (4π for all full-sphere layouts).
    virtual double coverage() const { return 4.0 * 3.14159265358979323846; }

    /// Batch forms for the resampler's fast path (one virtual call per span, structure of
    /// arrays). Unit directions at the image positions (x0 + i·step, y), i < count, all inside
    /// the image: pixelToDir's values (up to rounding, see lib/src/fast_kernels.h) where
    /// valid[i] = 1; valid[i] = 0 and the direction +z where pixelToDir is empty.
    virtual void rowToDirs(double x0, double step, double y, int count, double* dx, double* dy, double* dz,
                           std::uint8_t* valid) const;
    /// dirToPixel of count directions (any length but zero): px, py, and flags[i] = 0 (no
    /// texel, or a position outside the image [0, W]×[0, H]), 1 (on the map) or 2 (on the map, and the four texels floor(p − 0.5) + {0,1}² are
    /// valid and in one chart: a bilinear lookup needs no seam handling). The layouts of this
    /// library agree with dirToPixel to about 1e-12 of the image size; this default calls it.
    virtual void dirsToPixels(int count, const double* dx, const double* dy, const double* dz, double* px, double* py,
                              std::uint8_t* flags) const;
    /// dirsToPixels for a caller that accepts positions up to tolerancePx from dirToPixel's (the
    /// flags are exact for the positions written): a layout may use a cheaper kernel within it
    /// (the latlong: float atan2 while its bound, fast::latlongFloatErrorPx, is ≤ tolerancePx —
    /// 1e-3 px up to about 15700 px wide). The default is dirsToPixels.
    virtual void dirsToPixelsWithin(double tolerancePx, int count, const double* dx, const double* dy, const double* dz,
                                    double* px, double* py, std::uint8_t* flags) const;

    /// The texel holding the data for integer texel (x, y) as seen from `chart`: (x, y) itself
    /// when it lies in the chart and is valid, otherwise the texel across the seam.
    glm::ivec2 resolveTexel(int x, int y, const Chart& chart) const;

private:
    int width_, height_;
};

/// The command-line name of a layout.
std::string_view layoutName(Layout layout);
/// Parses "sphere", "latlong", "angular", "cube" (vertical strip), "cross-h", "cross-v",
/// "faces"; a few aliases are accepted (see kLayoutNames in projection.cpp).
std::optional<Layout> parseLayout(std::string_view name);
/// Every layout name, comma-separated, for error messages and help.
std::string layoutNameList();

/// The image size of a layout whose face / disc / height is `n` texels (latlong n×2 wide).
glm::ivec2 layoutSizeFor(Layout layout, int n);
/// Checks that a width × height fits the layout (square sphere map, 2:1 latlong, 1:6 strip...).
Status checkLayoutSize(Layout layout, int width, int height);
/// Guesses the layout of an image from its aspect ratio alone; empty when nothing fits.
std::optional<Layout> guessLayoutFromSize(int width, int height);
/// The layout "resolution" n (disc diameter, latlong height, cube face) of an image.
int layoutResolution(Layout layout, int width, int height);
/// A projection of the given layout and image size.
Result<std::unique_ptr<Projection>> makeProjection(Layout layout, int width, int height);

/// A size for `to` that keeps the angular resolution of a source of layout `from` at
/// width × height (texels per radian at the source's best-sampled place).
glm::ivec2 matchingSize(Layout from, int width, int height, Layout to);

/// The angular extent (radians) of texel (x, y) along the image's x and y axes: the largest
/// angle between neighbouring points of a (grid+1)² lattice over the texel, times grid. With
/// grid > 1 it sees texels whose stretch varies inside them (a disc's outermost ring).
Vec2 texelAngularExtent(const Projection& proj, int x, int y, int grid = 1);

/// The slow path of safeNormalize: scales first; +z for the zero vector and non-finite input.
Vec3 safeNormalizeScaled(const Vec3& v);

/// Normalises with scaling (safe for lengths from 1e-300 to 1e300); returns +z for the zero
/// vector and for non-finite input.
inline Vec3 safeNormalize(const Vec3& v) {
    const double l2 = v.x * v.x + v.y * v.y + v.z * v.z;
    if (l2 > 1e-280 && l2 < 1e280) return v * (1.0 / std::sqrt(l2));  // no overflow or underflow: the common case
    return safeNormalizeScaled(v);
}

/// The rotation world ← source frame for yaw (about +y), pitch (about +x) and roll (about +z),
/// in degrees, applied to a direction in the order roll, then pitch, then yaw:
/// R = Ry(yaw) · Rx(pitch) · Rz(roll). Positive angles turn counter-clockwise looking down
/// the axis toward the origin (right-hand rule).
Mat3 rotationFromYawPitchRoll(double yawDeg, double pitchDeg, double rollDeg);

} // namespace sphmap
