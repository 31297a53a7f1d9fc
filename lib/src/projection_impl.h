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
/// texelLongerSide tabulated over one cell of the image: the whole image for the layouts of one
/// chart; for a cube, the first face's cell, which stands for every face: each face's cell holds
/// the same grid of texels up to a rotation or flip, which leaves the longer side unchanged (and
/// inwardTexel steps off the cell's last column and row either way), so entry (x mod w, y mod h)
/// is texel (x, y)'s of any face. Empty where a cell is under 2 texels on a side (a face of 1
/// texel has its far corners on the next face).
struct LongerSides {
    int w = 0, h = 0;
    std::vector<double> sides;  // h rows of w
    /// Texel (x, y) of the image, x, y ≥ 0.
    double at(int x, int y) const { return sides[size_t(y % h) * size_t(w) + size_t(x % w)]; }
};
LongerSides longerSidesTable(const Projection& proj, int threads);

/// Area of the part of rectangle [x0,x1]×[y0,y1] inside the disc of radius r at the origin.
double rectDiscArea(double x0, double x1, double y0, double y1, double r);

/// Gauss–Legendre 4-point nodes and weights on [0, 1].
inline constexpr double kGauss4X[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263};
inline constexpr double kGauss4W[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269};

} // namespace sphmap
