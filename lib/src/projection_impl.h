#pragma once
// Factories for the concrete layouts (one file each) and the helpers they share.
#include <memory>
#include <optional>
#include <vector>

#include "sphmap/projection.h"

namespace sphmap {

std::unique_ptr<Projection> makeSphereProjection(int width, int height);
std::unique_ptr<Projection> makeLatLongProjection(int width, int height);
std::unique_ptr<Projection> makeAngularProjection(int width, int height);
std::unique_ptr<Projection> makeCubeProjection(Layout layout, int width, int height);

/// pixelToDirExtended, except that a cube layout continues the plane of the face `chart`
/// covers (the face a virtual texel next to it belongs to).
Vec3 pixelToDirExtendedInChart(const Projection& proj, const Vec2& pixel, const Chart& chart);
/// Its inverse: where dir meets the plane of the cube face `chart` covers, in image pixels,
/// beyond the face's cell too (none where dir does not reach that plane); dirToPixel for the
/// other layouts.
std::optional<Vec2> dirToPixelInChart(const Projection& proj, const Vec3& dir, const Chart& chart);

/// After a fast::*DirsToPixels kernel: the lanes it flagged kRedo (not an ordinary finite
/// direction) through the exact dirToPixel.
void redoExactly(const Projection& proj, int count, const double* dx, const double* dy, const double* dz, double* px,
                 double* py, std::uint8_t* flags);

/// The solid-angle density (sr / px²) of a layout that has the same at every position on the
/// map (the sphere map, equal-area), else 0: the area filter then skips solidAngleDensity per
/// sub-sample.
double uniformDensity(const Projection& proj);

/// The longer of the two angular extents of each row's texels of a latlong (max of
/// texelAngularExtent(proj, x, y, 1), the same for every texel of a row), in closed form.
std::vector<double> latlongLongerSides(const Projection& proj);

/// The texel one step inwards where (x, y) is on its chart's last column or row (a cube's face
/// cell), else (x, y): there a texel's far corners lie on the next chart (a cube strip's next
/// face), and its extent would be the angle between the faces rather than the texel's size.
glm::ivec2 inwardTexel(const Projection& proj, int x, int y);
/// A texel's longer angular side: the larger of texelAngularExtent(proj, t, 1)'s two at
/// t = inwardTexel(proj, x, y).
double texelLongerSide(const Projection& proj, int x, int y);
/// A cube layout's texelLongerSide over one face (n × n, row-major), the first face's in its
/// cell's texel grid: every face's cell holds the same grid of texels up to a rotation or flip,
/// which leaves the longer side unchanged (and inwardTexel steps off the cell's last column and
/// row either way), so entry (x mod n, y mod n) stands for texel (x, y) of any face
/// (faceLongerSideAt). Empty for faces of 1 texel, whose far corners lie on the next face.
std::vector<double> faceLongerSides(const Projection& proj, int threads);
/// faceLongerSides's entry for texel (x, y) of the image (x, y ≥ 0), n the face's size.
inline double faceLongerSideAt(const std::vector<double>& sides, int n, int x, int y) {
    return sides[size_t(y % n) * size_t(n) + size_t(x % n)];
}

/// Area of the part of rectangle [x0,x1]×[y0,y1] inside the disc of radius r at the origin.
double rectDiscArea(double x0, double x1, double y0, double y1, double r);

/// Gauss–Legendre 4-point nodes and weights on [0, 1].
inline constexpr double kGauss4X[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263};
inline constexpr double kGauss4W[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269};

} // namespace sphmap
