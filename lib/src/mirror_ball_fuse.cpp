// Several photos of one ball → one map: each view resampled into the common frame, blended by
// how well it samples each direction (docs/design.md, layouts and texel centres: a sphere map's
// anisotropy is 1/cos²(θ/2)).
#include <cmath>

#include "sphmap/mirror_ball.h"

namespace sphmap {

Result<Image> fuseViews(const std::vector<BallView>& views, const Projection& dst, const ResampleOptions& options,
                        FuseStats* stats) {
    if (views.empty()) return Status::error("fuse: no views");
    std::vector<Image> layers;
    for (size_t i = 0; i < views.size(); ++i) {
        const BallView& v = views[i];
        if (!v.photo || !v.ball) return Status::error("fuse: view " + std::to_string(i + 1) + " is empty");
        if (v.photo->channels != 3)
            return Status::error("fuse: view " + std::to_string(i + 1) + " must be RGB (it has " +
                                 std::to_string(v.photo->channels) + " channels)");
        ResampleOptions ro = options;
        // camera direction = cameraFromWorld · world direction
        ro.sourceFromDest = glm::transpose(v.worldFromCamera) * options.sourceFromDest;
        ro.addAlpha = true;
        auto r = resample(*v.photo, *v.ball, dst, ro);
        if (!r) return r.status();
        if (r->channels != 4) {  // every texel covered: add the alpha the resampler left out
            Image withAlpha(r->width, r->height, 4, 1.0f);
            for (size_t p = 0; p < r->pixelCount(); ++p)
                for (int c = 0; c < 3; ++c) withAlpha.pixels[p * 4 + size_t(c)] = r->pixels[p * size_t(r->channels) + size_t(c)];
            layers.push_back(std::move(withAlpha));
        } else {
            layers.push_back(std::move(*r));
        }
    }
    const int W = dst.width(), H = dst.height();
    Image out(W, H, 4, 0.0f);
    size_t uncovered = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const auto d = dst.pixelToDir(Vec2(x + 0.5, y + 0.5));
            if (!d) continue;
            const Vec3 world = options.sourceFromDest * *d;
            double acc[3] = {0, 0, 0}, wsum = 0;
            for (size_t i = 0; i < views.size(); ++i) {
                const float* v = layers[i].at(x, y);
                if (!(v[3] > 0)) continue;
                const Vec3 cam = glm::transpose(views[i].worldFromCamera) * world;
                // cos²(θ/2) = (1 + cos θ)/2 with θ from the view's front.
                const double c2 = 0.5 * (1.0 + glm::dot(safeNormalize(cam), views[i].ball->towardCamera()));
                const double w = c2 * c2 * v[3];
                for (int c = 0; c < 3; ++c) acc[c] += w * v[c];
                wsum += w;
            }
            float* o = out.at(x, y);
            if (wsum > 0) {
                for (int c = 0; c < 3; ++c) o[c] = float(acc[c] / wsum);
                o[3] = 1.0f;
            } else {
                ++uncovered;
            }
        }
    if (stats) stats->uncovered = uncovered;
    return out;
}

} // namespace sphmap
