// The Python module `sphmap`: the library's functions on NumPy float32 arrays (H×W×C).
//
// Arrays in are checked (dtype, shape, contiguity, NaN/Inf) with messages naming the argument,
// then copied once into the library's Image (which owns a std::vector); arrays out own the
// library's buffer (no copy). The work runs with the GIL released. Argument errors raise
// ValueError/TypeError with the command line's messages, the option named as the argument
// ("dst_layout: unknown layout 'hexagon' (allowed: ...)"); runtime failures raise sphmap.Error
// with the library's message (naming the file); the library's warnings become Python warnings.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <mutex>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "sphmap/blur.h"
#include "sphmap/detect.h"
#include "sphmap/image.h"
#include "sphmap/io.h"
#include "sphmap/kernel.h"
#include "sphmap/metrics.h"
#include "sphmap/mirror_ball.h"
#include "sphmap/parallel.h"
#include "sphmap/projection.h"
#include "sphmap/resample.h"

namespace py = pybind11;
using namespace sphmap;

/// An image argument: any Python object, checked by viewOf (so that a wrong one gets a message
/// naming the argument, not pybind11's generic one); named as the array it must be in help().
struct ImageArg {
    py::object obj;
    operator py::handle() const { return obj; }
};
/// The directions argument of positions (any array-like of shape (..., 3)).
struct DirsArg {
    py::object obj;
    operator py::handle() const { return obj; }
};

namespace pybind11::detail {
template <>
struct type_caster<ImageArg> {
    PYBIND11_TYPE_CASTER(ImageArg, const_name("numpy.ndarray[float32, H×W×C]"));
    bool load(handle src, bool) {
        value.obj = reinterpret_borrow<object>(src);
        return true;
    }
    static handle cast(const ImageArg& v, return_value_policy, handle) { return v.obj.inc_ref(); }
};
template <>
struct type_caster<DirsArg> {
    PYBIND11_TYPE_CASTER(DirsArg, const_name("numpy.ndarray[..., 3]"));
    bool load(handle src, bool) {
        value.obj = reinterpret_borrow<object>(src);
        return true;
    }
    static handle cast(const DirsArg& v, return_value_policy, handle) { return v.obj.inc_ref(); }
};
} // namespace pybind11::detail

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kFullFrameDiagonalMm = 43.2666;  // as tools/cmd_crop.cpp: "35 mm equivalent"

/// A runtime failure (unreadable file, ball not found): sphmap.Error.
struct Failure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// ---- warnings: collected while the GIL is released, raised as Python warnings afterwards

class Warnings {
public:
    Reporter reporter() {
        Reporter r;
        r.warn = [this](const std::string& text) {
            std::lock_guard<std::mutex> lock(mutex_);
            list_.push_back(text);
        };
        return r;
    }
    void add(const std::string& text) { reporter().warning(text); }
    /// Raises the collected warnings (GIL held); a warning turned into an error propagates.
    void emit() {
        std::vector<std::string> list;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            list.swap(list_);
        }
        for (const auto& w : list)
            if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 2) < 0) throw py::error_already_set();
    }

private:
    std::mutex mutex_;
    std::vector<std::string> list_;
};

// ---- argument parsing, with the command line's message shapes

[[noreturn]] void unknownChoice(const std::string& arg, const std::string& noun, const std::string& value,
                                const std::string& allowed) {
    throw py::value_error(arg + ": unknown " + noun + " '" + value + "' (allowed: " + allowed + ")");
}
[[noreturn]] void badValue(const std::string& arg, const std::string& value, const std::string& why,
                           const std::string& allowed) {
    throw py::value_error(arg + ": bad value '" + value + "'" + (why.empty() ? "" : ": " + why) + " (allowed: " + allowed + ")");
}

std::string reprOf(const py::handle& h) { return py::repr(h).cast<std::string>(); }

Layout layoutArg(const std::string& value, const std::string& arg) {
    const auto l = parseLayout(value);
    if (!l) unknownChoice(arg, "layout", value, layoutNameList());
    return *l;
}

Filter filterArg(const std::string& value, const std::string& arg) {
    const auto f = parseFilter(value);
    if (!f) unknownChoice(arg, "filter", value, filterNameList());
    return *f;
}

std::optional<double> finiteText(const std::string& item) {
    try {
        size_t used = 0;
        const double v = std::stod(item, &used);
        if (used == item.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    return std::nullopt;
}

std::string trimmed(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

/// A list argument: a string "a,b,c" (parsed as the command line parses it) or a sequence of
/// numbers. `item` checks one value; `itemWhat` says what it must be.
std::vector<double> listArg(const py::handle& value, const std::string& arg, const std::string& allowed, size_t minCount,
                            size_t maxCount, const std::string& separators,
                            const std::function<bool(double)>& item, const std::string& itemWhat,
                            const std::function<std::optional<double>(const std::string&)>& parseText = finiteText) {
    std::vector<double> out;
    std::string shown;
    if (py::isinstance<py::str>(value)) {
        shown = value.cast<std::string>();
        std::vector<std::string> items;
        size_t start = 0;
        while (true) {
            const size_t end = shown.find_first_of(separators, start);
            items.push_back(trimmed(shown.substr(start, end == std::string::npos ? std::string::npos : end - start)));
            if (end == std::string::npos) break;
            start = end + 1;
        }
        for (size_t i = 0; i < items.size(); ++i) {
            if (items[i].empty())
                badValue(arg, shown, items.size() == 1 ? "empty" : "item " + std::to_string(i + 1) + " is empty", allowed);
            const auto v = parseText(items[i]);
            if (!v || !item(*v)) badValue(arg, shown, "'" + items[i] + "' is not " + itemWhat, allowed);
            out.push_back(*v);
        }
    } else {
        shown = reprOf(value);
        const bool number = py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value);
        if (number && !py::isinstance<py::bool_>(value)) {
            out.push_back(value.cast<double>());
        } else if (py::isinstance<py::sequence>(value)) {
            for (const auto& h : value.cast<py::sequence>()) {
                if (py::isinstance<py::bool_>(h) || !(py::isinstance<py::int_>(h) || py::isinstance<py::float_>(h) ||
                                                      py::hasattr(h, "__float__")))
                    badValue(arg, shown, reprOf(h) + " is not " + itemWhat, allowed);
                out.push_back(h.cast<double>());
            }
        } else {
            badValue(arg, shown, "not a number, a sequence of numbers or a string", allowed);
        }
        for (double v : out)
            if (!std::isfinite(v) || !item(v)) {
                char b[64];
                std::snprintf(b, sizeof b, "%.17g", v);
                badValue(arg, shown, "'" + std::string(b) + "' is not " + itemWhat, allowed);
            }
    }
    if (out.size() < minCount || out.size() > maxCount) {
        const std::string want = minCount == maxCount         ? std::to_string(minCount)
                                 : maxCount == minCount + 1 ? std::to_string(minCount) + " or " + std::to_string(maxCount)
                                                              : std::to_string(minCount) + " to " + std::to_string(maxCount);
        badValue(arg, shown, std::to_string(out.size()) + (out.size() == 1 ? " value" : " values") + ", not " + want, allowed);
    }
    return out;
}

bool anyNumber(double) { return true; }

/// `rotate`: yaw,pitch,roll in degrees (identity when None).
Mat3 rotationArg(const py::object& value, const std::string& arg) {
    if (value.is_none()) return Mat3(1.0);
    const auto v = listArg(value, arg, "yaw,pitch,roll in degrees", 3, 3, ",", anyNumber, "a number");
    return rotationFromYawPitchRoll(v[0], v[1], v[2]);
}

/// `size` for layout `to`: N (the layout's natural size for N; the width of a latlong), (W, H)
/// or "N" / "WxH" as on the command line; empty for None.
std::optional<glm::ivec2> sizeArg(const py::object& value, Layout to, const std::string& arg) {
    if (value.is_none()) return std::nullopt;
    const std::string allowed = "N or WxH, whole numbers from 1 to 65536";
    const auto v = listArg(value, arg, allowed, 1, 2, "xX", [](double n) { return n >= 1 && n <= 65536 && n == std::floor(n); },
                           "a whole number from 1 to 65536");
    glm::ivec2 size;
    if (v.size() == 2) {
        size = glm::ivec2(int(v[0]), int(v[1]));
    } else {
        const int n = int(v[0]);
        size = to == Layout::LatLong ? glm::ivec2(n, std::max(1, n / 2)) : layoutSizeFor(to, n);
    }
    if (Status s = checkLayoutSize(to, size.x, size.y); !s)
        badValue(arg, py::isinstance<py::str>(value) ? value.cast<std::string>() : reprOf(value), s.message(),
                 allowed + ", fitting the " + std::string(layoutName(to)) + " layout");
    return size;
}

/// A positive finite number (`what` for the message), or ValueError.
double positiveArg(double v, const std::string& arg, const std::string& what) {
    if (!(v > 0) || !std::isfinite(v)) throw py::value_error(arg + ": expected " + what + ", got " + std::to_string(v));
    return v;
}

int threadsArg(int threads) {
    if (threads < 0) throw py::value_error("threads: expected 0 (all cores) or a positive count, got " + std::to_string(threads));
    return threads;
}

// ---- arrays

/// A checked view of a float32 H×W×C array (C = 1 to 4), taken with the GIL held.
struct ArrayView {
    const float* data = nullptr;
    int height = 0, width = 0, channels = 0;
    std::string name;
};

ArrayView viewOf(const py::handle& obj, const std::string& name) {
    if (!py::isinstance<py::array>(obj))
        throw py::type_error(name + ": expected a NumPy float32 array (H×W×C), got " +
                             py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>());
    const auto arr = py::reinterpret_borrow<py::array>(obj);
    if (!arr.dtype().is(py::dtype::of<float>()))
        throw py::type_error(name + ": expected a float32 array, got " + py::str(arr.dtype()).cast<std::string>() + "; convert with " +
                             name + ".astype(numpy.float32)");
    if (arr.ndim() != 3) {
        std::string shape;
        for (py::ssize_t i = 0; i < arr.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(arr.shape(i));
        throw py::value_error(name + ": expected an H×W×C array with C = 1 to 4 channels, got shape (" + shape + ")" +
                              (arr.ndim() == 2 ? "; for one channel pass " + name + "[..., None]" : std::string()));
    }
    const auto c = arr.shape(2);
    if (c < 1 || c > 4)
        throw py::value_error(name + ": expected 1 to 4 channels (gray, gray+alpha, RGB, RGBA), got " + std::to_string(c));
    if (arr.shape(0) < 1 || arr.shape(1) < 1)
        throw py::value_error(name + ": the array is empty (" + std::to_string(arr.shape(0)) + "×" + std::to_string(arr.shape(1)) + ")");
    if (arr.shape(0) > 65536 * 6 || arr.shape(1) > 65536 * 2)
        throw py::value_error(name + ": " + std::to_string(arr.shape(1)) + "×" + std::to_string(arr.shape(0)) + " is larger than any map");
    if (!(arr.flags() & py::array::c_style))
        throw py::value_error(name + ": the array is not C-contiguous (a slice, a transpose or a view with strides); pass "
                                     "numpy.ascontiguousarray(" + name + ")");
    ArrayView v;
    v.data = static_cast<const float*>(arr.data());
    v.height = int(arr.shape(0));
    v.width = int(arr.shape(1));
    v.channels = int(c);
    v.name = name;
    return v;
}

/// The message of NaN/Inf values in an array argument.
std::string badValuesMessage(const BadPixelCounts& bad) {
    std::ostringstream msg;
    msg << bad.nan << " NaN and " << bad.inf << " Inf values, the first at pixel (" << bad.firstBadX << ", " << bad.firstBadY << ")";
    return msg.str();
}

/// The array copied into an Image (no GIL needed); refuses NaN and Inf.
Image imageOf(const ArrayView& v, bool allowBad = false) {
    Image img(v.width, v.height, v.channels);
    std::memcpy(img.pixels.data(), v.data, img.pixels.size() * sizeof(float));
    if (!allowBad) {
        const BadPixelCounts bad = countBadPixels(img);
        if (bad.total() > 0)
            throw py::value_error(v.name + ": " + badValuesMessage(bad) + "; sphmap.fix_bad_pixels(" + v.name +
                                  ", 'zero' or 'fill') would repair them");
    }
    return img;
}

/// The image as an H×W×C float32 array that owns its buffer (GIL held).
py::array arrayOf(Image&& img) {
    auto* owned = new PixelBuffer(std::move(img.pixels));
    py::capsule owner(owned, [](void* p) { delete static_cast<PixelBuffer*>(p); });
    const py::ssize_t h = img.height, w = img.width, c = img.channels, f = sizeof(float);
    return py::array_t<float>({h, w, c}, {w * c * f, c * f, f}, owned->data(), owner);
}

template <class T>
py::array_t<T> newArray(std::vector<py::ssize_t> shape) {
    return py::array_t<T>(shape);
}

std::unique_ptr<Projection> projectionFor(Layout layout, int w, int h, const std::string& what) {
    auto p = makeProjection(layout, w, h);
    if (!p) throw py::value_error(what + ": " + p.message());
    return std::move(p.value());
}

py::tuple pair(double a, double b) { return py::make_tuple(a, b); }

// ---- load, save, info

py::dict infoDict(const FileInfo& i) {
    py::dict d;
    d["path"] = i.path;
    d["format"] = i.format;
    d["pixel_type"] = i.pixelType;
    d["bits_per_sample"] = i.bitsPerSample;
    d["channels"] = i.fileChannels;
    d["width"] = i.width;
    d["height"] = i.height;
    d["subimages"] = i.subimages;
    d["tiled"] = i.tiled;
    d["layout"] = i.layoutAttribute ? py::object(py::str(std::string(layoutName(*i.layoutAttribute)))) : py::object(py::none());
    d["colorspace"] = i.colorSpaceApplied.empty() ? py::object(py::none()) : py::object(py::str(i.colorSpaceApplied));
    const auto opt = [](const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); };
    d["exposure_time"] = opt(i.exposureTime);
    d["focal_length_mm"] = opt(i.focalLengthMm);
    d["focal_length_35mm"] = opt(i.focalLength35mm);
    d["f_number"] = opt(i.fNumber);
    d["iso"] = opt(i.iso);
    return d;
}

std::optional<BadPixelPolicy> badPixelsArg(const std::string& value, const std::string& arg) {
    if (value == "error") return std::nullopt;
    if (value == "zero") return BadPixelPolicy::Zero;
    if (value == "fill") return BadPixelPolicy::Fill;
    unknownChoice(arg, "policy", value, "error, zero, fill");
}

std::string colorSpaceArg(const std::string& space) {
    return space == "auto" ? std::string() : space;
}

py::object loadPy(const std::string& path, const std::string& colorspace, const std::string& badPixels, uint64_t maxPixels,
                bool keepChannels, bool withInfo) {
    const std::optional<BadPixelPolicy> policy = badPixelsArg(badPixels, "bad_pixels");
    if (maxPixels < 1) throw py::value_error("max_pixels: expected a positive pixel count");
    Warnings warnings;
    LoadedImage loaded;
    BadPixelCounts bad;
    {
        py::gil_scoped_release release;
        ReadOptions ro;
        ro.colorSpace = colorSpaceArg(colorspace);
        ro.maxPixels = maxPixels;
        ro.keepChannels = keepChannels;
        // Six face files *_px.* ... *_nz.* are one cube, as the command line reads them.
        auto r = readImageOrFaces(path, ro);
        if (!r) throw Failure(r.message());
        loaded = std::move(r.value());
        bad = countBadPixels(loaded.image);
        if (bad.total() > 0) {
            if (!policy) throw Failure(badValuesMessage(bad) + "; bad_pixels='zero' or 'fill' would repair them (" + path + ")");
            const size_t changed = fixBadPixels(loaded.image, *policy);
            warnings.add(badValuesMessage(bad) + ": " + std::to_string(changed) + " values " +
                         (*policy == BadPixelPolicy::Zero ? "set to 0" : "filled from finite neighbours") + " (" + path + ")");
        }
    }
    warnings.emit();
    py::array img = arrayOf(std::move(loaded.image));
    if (!withInfo) return img;
    py::dict info = infoDict(loaded.info);
    py::dict badDict;
    badDict["nan"] = bad.nan;
    badDict["inf"] = bad.inf;
    badDict["negative"] = bad.negative;
    info["bad_values"] = badDict;
    return py::make_tuple(img, info);
}

py::dict infoPy(const std::string& path) {
    Result<FileInfo> r = [&] {
        py::gil_scoped_release release;
        return readImageInfo(path);
    }();
    if (!r) throw Failure(r.message());
    return infoDict(*r);
}

std::vector<std::string> savePy(const std::string& path, const ImageArg& imgObj, const std::optional<std::string>& layoutName_,
                              bool half, double exposure, const std::string& display, bool overwrite) {
    const ArrayView v = viewOf(imgObj, "img");
    std::optional<Layout> layout;
    if (layoutName_) layout = layoutArg(*layoutName_, "layout");
    if (!std::isfinite(exposure) || exposure < -64 || exposure > 64)
        throw py::value_error("exposure: expected stops in [-64, 64], got " + std::to_string(exposure));
    Warnings warnings;
    std::vector<std::string> written;
    {
        py::gil_scoped_release release;
        Image img = imageOf(v);
        if (layout)
            if (Status s = checkLayoutSize(*layout, img.width, img.height); !s) throw py::value_error("layout: " + s.message());
        WriteOptions wo;
        wo.half = half;
        wo.exposureStops = exposure;
        wo.displayColorSpace = display;
        wo.overwrite = overwrite;
        wo.layout = layout;
        wo.reporter = warnings.reporter();
        if (layout == Layout::CubeFaces) {
            wo.layout = std::nullopt;
            const auto targets = cubeFacePaths(path);
            const int n = img.width;
            for (int f = 0; f < 6; ++f) {
                Image face(n, n, img.channels);
                const size_t count = size_t(n) * size_t(n) * size_t(img.channels);
                std::copy(img.pixels.begin() + long(f * count), img.pixels.begin() + long((f + 1) * count), face.pixels.begin());
                if (Status s = writeImage(targets[size_t(f)], face, wo); !s) throw Failure(s.message());
                written.push_back(targets[size_t(f)]);
            }
        } else {
            if (Status s = writeImage(path, img, wo); !s) throw Failure(s.message());
            written.push_back(path);
        }
    }
    warnings.emit();
    return written;
}

py::array fixBad(const ImageArg& imgObj, const std::string& policyName) {
    const ArrayView v = viewOf(imgObj, "img");
    const auto policy = badPixelsArg(policyName, "policy");
    if (!policy) throw py::value_error("policy: 'error' repairs nothing (allowed: zero, fill)");
    Warnings warnings;
    Image img;
    {
        py::gil_scoped_release release;
        img = imageOf(v, true);
        const BadPixelCounts bad = countBadPixels(img);
        if (bad.total() > 0) {
            const size_t changed = fixBadPixels(img, *policy);
            warnings.add(badValuesMessage(bad) + ": " + std::to_string(changed) + " values " +
                         (*policy == BadPixelPolicy::Zero ? "set to 0" : "filled from finite neighbours"));
        }
    }
    warnings.emit();
    return arrayOf(std::move(img));
}

// ---- convert

py::object convertPy(const ImageArg& imgObj, const std::string& srcLayout, const std::string& dstLayout, const py::object& sizeObj,
                   const std::string& filterName_, const py::object& rotateObj, bool alpha, int threads, bool withStats) {
    const ArrayView v = viewOf(imgObj, "img");
    const Layout from = layoutArg(srcLayout, "src_layout");
    const Layout to = layoutArg(dstLayout, "dst_layout");
    const Filter filter = filterArg(filterName_, "filter");
    const Mat3 rotation = rotationArg(rotateObj, "rotate");
    const std::optional<glm::ivec2> size = sizeArg(sizeObj, to, "size");
    threadsArg(threads);
    if (Status s = checkLayoutSize(from, v.width, v.height); !s) throw py::value_error("img: " + s.message());
    Warnings warnings;
    Image out;
    ResampleStats stats;
    double seconds = 0;
    glm::ivec2 outSize;
    {
        py::gil_scoped_release release;
        Image src = imageOf(v);
        const auto t0 = std::chrono::steady_clock::now();
        auto srcProj = projectionFor(from, src.width, src.height, "img");
        // Default size: the input's own in its own layout, else the one keeping its angular resolution.
        outSize = size ? *size
                  : to == from ? glm::ivec2(src.width, src.height)
                               : matchingSize(from, src.width, src.height, to);
        auto dstProj = projectionFor(to, outSize.x, outSize.y, "size");
        if (to == from && outSize == glm::ivec2(src.width, src.height) && rotation == Mat3(1.0)) {
            // Same layout, same size, no rotation: the pixels as they are (as `sphmap convert`).
            if (alpha && !src.hasAlpha()) {
                Image withAlpha(src.width, src.height, src.channels + 1);
                for (int y = 0; y < src.height; ++y)
                    for (int x = 0; x < src.width; ++x) {
                        const float* s = src.at(x, y);
                        float* d = withAlpha.at(x, y);
                        for (int c = 0; c < src.channels; ++c) d[c] = s[c];
                        d[src.channels] = dstProj->texelValid(x, y) ? 1.0f : 0.0f;
                    }
                out = std::move(withAlpha);
            } else {
                out = std::move(src);
            }
        } else {
            ResampleOptions ro;
            ro.filter = filter;
            // What the input sees in direction d the output sees in R·d.
            ro.sourceFromDest = glm::transpose(rotation);
            ro.threads = threads;
            ro.addAlpha = alpha;
            ro.reporter = warnings.reporter();
            auto r = resample(src, *srcProj, *dstProj, ro, &stats);
            if (!r) throw Failure(r.message());
            out = std::move(r.value());
        }
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    warnings.emit();
    py::array arr = arrayOf(std::move(out));
    if (!withStats) return arr;
    py::dict d;
    d["src_layout"] = std::string(layoutName(from));
    d["dst_layout"] = std::string(layoutName(to));
    d["size"] = py::make_tuple(outSize.x, outSize.y);
    d["filter"] = std::string(filterName(filter));
    d["negative_clamped"] = stats.negativeClamped;
    d["empty_texels"] = stats.emptyTexels;
    d["seconds"] = seconds;
    return py::make_tuple(arr, d);
}

// ---- blur

/// "8", "8deg", "8°" or "0.14rad" → degrees (as the command line reads angles).
std::optional<double> angleText(const std::string& item) {
    std::string text = item;
    double scale = 1.0;
    for (const auto& [suffix, f] : {std::pair<std::string, double>{"deg", 1.0}, {"°", 1.0}, {"rad", 180.0 / kPi}})
        if (text.size() > suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0) {
            text.resize(text.size() - suffix.size());
            scale = f;
            break;
        }
    const auto v = finiteText(text);
    if (!v) return std::nullopt;
    return *v * scale;
}

std::vector<std::unique_ptr<Kernel>> sigmaKernels(const py::handle& value, const std::string& arg, size_t maxCount) {
    const std::string allowed = maxCount == 1 ? "an angle in (0, 180] degrees such as 8, 8deg or 0.14rad"
                                              : "σ1,σ2,... angles in (0, 180] degrees such as 8, 8deg or 0.14rad";
    std::vector<std::unique_ptr<Kernel>> kernels;
    for (double deg : listArg(value, arg, allowed, 1, maxCount, ",", [](double d) { return d > 0 && d <= 180; },
                              "an angle in (0, 180] degrees", angleText))
        kernels.push_back(makeGaussianKernel(kappaFromSigmaDeg(deg)));
    return kernels;
}

py::object blurPy(const ImageArg& imgObj, const std::string& layoutText, const py::object& sigma, const std::optional<double>& kappa,
                const std::optional<double>& phong, const std::optional<double>& blinn, const std::optional<double>& ggx,
                bool irradiance, const std::optional<double>& imageSigma, const std::optional<int>& levels, const py::object& sigmas,
                const std::string& method, double maxError, const std::optional<double>& tail,
                const std::optional<std::string>& dstLayout, const py::object& sizeObj, int threads, bool withStats) {
    const ArrayView v = viewOf(imgObj, "img");
    const Layout from = layoutArg(layoutText, "layout");
    BlurOptions options;
    const auto m = parseBlurMethod(method);
    if (!m) unknownChoice("method", "method", method, blurMethodList());
    options.method = *m;
    options.maxError = positiveArg(maxError, "max_error", "a positive relative RMSE such as 0.005");
    if (tail) {
        if (!(*tail > 0 && *tail < 0.5)) throw py::value_error("tail: expected an energy fraction in (0, 0.5), got " + std::to_string(*tail));
        options.tail = *tail;
    }
    // One kernel or one chain, as `sphmap blur` asks.
    std::vector<std::string> list;
    if (imageSigma) list.push_back("image_sigma");
    if (!sigma.is_none()) list.push_back("sigma");
    if (kappa) list.push_back("kappa");
    if (phong) list.push_back("phong");
    if (blinn) list.push_back("blinn");
    if (ggx) list.push_back("ggx");
    if (irradiance) list.push_back("irradiance");
    if (!sigmas.is_none()) list.push_back("sigmas");
    if (levels) list.push_back("levels");
    if (list.size() != 1) {
        std::string names;
        for (const auto& g : list) names += (names.empty() ? "" : ", ") + g;
        throw py::value_error(list.empty() ? std::string("give one kernel: sigma=DEG, kappa=K, phong=N, blinn=N, ggx=ALPHA, "
                                                         "irradiance=True, image_sigma=PX, or a chain: levels=N, sigmas=[a, b, c]")
                                           : "give one kernel or chain, not " + names);
    }
    std::vector<std::unique_ptr<Kernel>> kernels;
    if (imageSigma) {
        positiveArg(*imageSigma, "image_sigma", "a positive number of pixels");
        options.method = BlurMethod::Image;
        options.imageSigmaPx = *imageSigma;
        kernels.push_back(makeGaussianKernel(1.0));  // only names the level; the image method uses the pixel σ
    } else if (!sigma.is_none()) {
        kernels = sigmaKernels(sigma, "sigma", 1);
    } else if (kappa) {
        kernels.push_back(makeGaussianKernel(positiveArg(*kappa, "kappa", "a positive concentration")));
    } else if (phong) {
        kernels.push_back(makePhongKernel(positiveArg(*phong, "phong", "a positive exponent")));
    } else if (blinn) {
        kernels.push_back(makeBlinnKernel(positiveArg(*blinn, "blinn", "a positive exponent")));
    } else if (ggx) {
        if (!(*ggx > 0 && *ggx <= 1.0)) throw py::value_error("ggx: expected a roughness α in (0, 1], got " + std::to_string(*ggx));
        kernels.push_back(makeGgxKernel(*ggx));
    } else if (irradiance) {
        kernels.push_back(makeCosineKernel());
    } else if (!sigmas.is_none()) {
        kernels = sigmaKernels(sigmas, "sigmas", 64);
    } else {
        if (*levels < 1 || *levels > 32) throw py::value_error("levels: expected 1 to 32 levels, got " + std::to_string(*levels));
        kernels = roughnessSchedule(*levels);
    }
    const bool chain = levels.has_value() || !sigmas.is_none();
    const Layout to = dstLayout ? layoutArg(*dstLayout, "dst_layout") : from;
    const std::optional<glm::ivec2> size = sizeArg(sizeObj, to, "size");
    options.threads = threadsArg(threads);
    if (Status s = checkLayoutSize(from, v.width, v.height); !s) throw py::value_error("img: " + s.message());

    Warnings warnings;
    std::vector<Image> out;
    std::vector<BlurStats> stats;
    double seconds = 0;
    glm::ivec2 outSize;
    {
        py::gil_scoped_release release;
        Image src = imageOf(v);
        const auto t0 = std::chrono::steady_clock::now();
        auto srcProj = projectionFor(from, src.width, src.height, "img");
        outSize = size ? *size : to != from ? matchingSize(from, src.width, src.height, to) : glm::ivec2(src.width, src.height);
        auto dstProj = projectionFor(to, outSize.x, outSize.y, "size");
        options.reporter = warnings.reporter();
        auto r = blurChain(src, *srcProj, kernels, *dstProj, options, &stats);
        if (!r) throw Failure(r.message());
        out = std::move(r.value());
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        for (const auto& s : stats)
            if (s.negativeClamped) warnings.add(std::to_string(s.negativeClamped) + " bicubic undershoots below 0 clamped to 0");
    }
    warnings.emit();
    py::list arrays;
    for (auto& img : out) arrays.append(arrayOf(std::move(img)));
    py::object result = chain ? py::object(arrays) : py::object(arrays[0]);
    if (!withStats) return result;
    py::list levelStats;
    for (size_t l = 0; l < stats.size(); ++l) {
        py::dict d;
        d["kernel"] = kernels[l]->name();
        d["tier"] = stats[l].tier;
        d["work_size"] = py::make_tuple(2 * stats[l].workHeight, stats[l].workHeight);
        d["texels_per_sigma"] = stats[l].texelsPerSigma;
        d["support_deg"] = stats[l].truncationDeg;
        d["negative_clamped"] = stats[l].negativeClamped;
        levelStats.append(d);
    }
    py::dict d;
    d["src_layout"] = std::string(layoutName(from));
    d["dst_layout"] = std::string(layoutName(to));
    d["size"] = py::make_tuple(outSize.x, outSize.y);
    d["levels"] = levelStats;
    d["seconds"] = seconds;
    return py::make_tuple(result, d);
}

// ---- detect_ball, crop

enum class FitKind { Auto, Cone, Circle, Ellipse };
FitKind fitArg(const std::string& fit) {
    if (fit == "auto") return FitKind::Auto;
    if (fit == "cone") return FitKind::Cone;
    if (fit == "circle") return FitKind::Circle;
    if (fit == "ellipse") return FitKind::Ellipse;
    unknownChoice("fit", "fit", fit, "auto, cone, circle, ellipse");
}

/// The camera options shared by detect_ball and crop.
struct CameraArgs {
    std::optional<double> hfov, focalPx, focalMm, sensorMm, focal35mm;
    py::object principalPoint = py::none();
};

/// The camera from the options (focalPx 0 when unknown) and where its focal length came from.
PinholeCamera cameraFrom(const CameraArgs& c, int W, int H, bool orthographic, bool distanceGiven, std::string* source) {
    for (const auto& [v, name] : {std::pair{c.hfov, "hfov"}, {c.focalPx, "focal_px"}, {c.focalMm, "focal_mm"},
                                  {c.sensorMm, "sensor_mm"}, {c.focal35mm, "focal_35mm"}})
        if (v && !(*v > 0 && std::isfinite(*v))) throw py::value_error(std::string(name) + ": expected a positive number, got " + std::to_string(*v));
    const int ways = c.hfov.has_value() + c.focalPx.has_value() + c.focalMm.has_value() + c.focal35mm.has_value() + distanceGiven;
    if (ways > 1)
        throw py::value_error("give the camera one way only: hfov, focal_px, focal_mm with sensor_mm, focal_35mm, or distance with ball_diameter");
    if (c.focalMm.has_value() != c.sensorMm.has_value()) throw py::value_error("focal_mm and sensor_mm go together (sensor width in mm)");
    if (orthographic && ways) throw py::value_error("orthographic ignores the camera: drop hfov/focal_*/distance");
    PinholeCamera cam;
    cam.principalPoint = Vec2(0.5 * W, 0.5 * H);
    if (!c.principalPoint.is_none()) {
        const auto v = listArg(c.principalPoint, "principal_point", "x,y in pixels", 2, 2, ",", anyNumber, "a number");
        cam.principalPoint = Vec2(v[0], v[1]);
    }
    if (c.hfov) {
        if (*c.hfov >= 179) throw py::value_error("hfov must be below 179 degrees");
        cam.focalPx = 0.5 * W / std::tan(0.5 * *c.hfov * kDeg);
        *source = "hfov";
    } else if (c.focalPx) {
        cam.focalPx = *c.focalPx;
        *source = "focal_px";
    } else if (c.focalMm) {
        cam.focalPx = *c.focalMm / *c.sensorMm * W;
        *source = "focal_mm/sensor_mm";
    } else if (c.focal35mm) {
        cam.focalPx = *c.focal35mm / kFullFrameDiagonalMm * std::hypot(double(W), double(H));
        *source = "focal_35mm";
    }
    return cam;
}

py::dict outlineDict(const BallOutline& o) {
    py::dict d;
    d["center"] = pair(o.center.x, o.center.y);
    d["radius"] = o.meanRadius();
    d["semi_axes"] = pair(o.semiMajor, o.semiMinor);
    d["angle_deg"] = o.angleRad / kDeg;
    return d;
}

py::dict detectionDict(const BallDetection& det) {
    py::dict d = outlineDict(det.outline);
    d["confidence"] = det.confidence;
    py::list candidates;
    for (const auto& [outline, score] : det.candidates) {
        py::dict c = outlineDict(outline);
        c["score"] = score;
        candidates.append(c);
    }
    d["candidates"] = candidates;
    d["inlier_fraction"] = det.inlierFraction;
    d["frame_coverage"] = det.frameCoverage;
    d["largest_gap_deg"] = det.largestGapDeg;
    d["residual_rms_px"] = det.residualRmsPx;
    d["edge_contrast"] = det.edgeContrast;
    d["rim_compression"] = det.rimCompression;
    d["doubts"] = det.doubts;
    auto edges = newArray<double>({py::ssize_t(det.edges.size()), 3});
    auto e = edges.mutable_unchecked<2>();
    for (size_t i = 0; i < det.edges.size(); ++i) {
        e(py::ssize_t(i), 0) = det.edges[i].pos.x;
        e(py::ssize_t(i), 1) = det.edges[i].pos.y;
        e(py::ssize_t(i), 2) = det.edges[i].inlier ? 1.0 : 0.0;
    }
    d["edges"] = edges;
    return d;
}

/// A given outline: circle (cx, cy, r) or ellipse (cx, cy, a, b, angle°), checked against the photo.
std::optional<BallOutline> givenOutline(const py::object& circle, const py::object& ellipse, int W, int H) {
    if (!circle.is_none() && !ellipse.is_none()) throw py::value_error("give circle or ellipse, not both");
    const auto inFrame = [&](const char* arg, Vec2 c, double r) {
        if (c.x + r <= 0 || c.y + r <= 0 || c.x - r >= W || c.y - r >= H)
            throw py::value_error(std::string(arg) + ": the outline lies wholly outside the " + std::to_string(W) + "×" + std::to_string(H) + " photo");
    };
    if (!circle.is_none()) {
        const auto v = listArg(circle, "circle", "cx,cy,r in pixels", 3, 3, ",", anyNumber, "a number");
        if (!(v[2] > 0)) throw py::value_error("circle: the radius must be positive");
        inFrame("circle", Vec2(v[0], v[1]), v[2]);
        return BallOutline::circle(Vec2(v[0], v[1]), v[2]);
    }
    if (!ellipse.is_none()) {
        const auto v = listArg(ellipse, "ellipse", "cx,cy,a,b,angle (pixels, degrees)", 5, 5, ",", anyNumber, "a number");
        if (!(v[2] > 0) || !(v[3] > 0)) throw py::value_error("ellipse cx,cy,a,b,angle: the semi-axes must be positive");
        inFrame("ellipse", Vec2(v[0], v[1]), std::max(v[2], v[3]));
        return BallOutline{Vec2(v[0], v[1]), std::max(v[2], v[3]), std::min(v[2], v[3]), (v[2] >= v[3] ? v[4] : v[4] + 90) * kDeg};
    }
    return std::nullopt;
}

py::dict detectBallPy(const ImageArg& photoObj, const CameraArgs& camArgs, const std::string& fitText, const py::object& circle,
                      int coarseSize, int rays, bool overlay) {
    const ArrayView v = viewOf(photoObj, "photo");
    const FitKind fit = fitArg(fitText);
    if (coarseSize < 32 || coarseSize > 8192) throw py::value_error("coarse_size: expected 32 to 8192 pixels, got " + std::to_string(coarseSize));
    if (rays < 16 || rays > 100000) throw py::value_error("rays: expected 16 to 100000, got " + std::to_string(rays));
    std::string source;
    const PinholeCamera cam = cameraFrom(camArgs, v.width, v.height, false, false, &source);
    if (fit == FitKind::Cone && !(cam.focalPx > 0))
        throw py::value_error("fit='cone' needs the focal length (hfov, focal_px, focal_mm with sensor_mm, or focal_35mm)");
    const std::optional<BallOutline> initial = givenOutline(circle, py::none(), v.width, v.height);
    Warnings warnings;
    BallDetection det;
    Image over;
    {
        py::gil_scoped_release release;
        const Image photo = imageOf(v);
        DetectOptions dopt;
        dopt.coarseSize = coarseSize;
        dopt.rays = rays;
        dopt.ellipse = fit == FitKind::Ellipse;
        if (cam.focalPx > 0 && (fit == FitKind::Auto || fit == FitKind::Cone)) dopt.camera = cam;
        dopt.initial = initial;
        dopt.reporter = warnings.reporter();
        auto r = detectBall(photo, dopt);
        if (!r) throw Failure(r.message());
        det = std::move(r.value());
        if (overlay) over = detectionOverlay(photo, det);
    }
    warnings.emit();
    py::dict d = detectionDict(det);
    if (overlay) d["overlay"] = arrayOf(std::move(over));
    return d;
}

py::object cropPy(const ImageArg& photoObj, const std::string& dstLayout, const py::object& sizeObj, const std::string& filterText,
                const py::object& rotateObj, const CameraArgs& camArgs, const std::optional<double>& distance,
                const std::optional<double>& ballDiameter, const py::object& circle, const py::object& ellipse,
                const std::string& fitText, int candidate, double minConfidence, bool orthographic, int threads, bool withInfo) {
    const ArrayView v = viewOf(photoObj, "photo");
    const int W = v.width, H = v.height;
    const Layout to = layoutArg(dstLayout, "dst_layout");
    const Filter filter = filterArg(filterText, "filter");
    const Mat3 rotation = rotationArg(rotateObj, "rotate");
    const std::optional<glm::ivec2> size = sizeArg(sizeObj, to, "size");
    const FitKind fit = fitArg(fitText);
    threadsArg(threads);
    if (!(minConfidence >= 0 && minConfidence <= 1)) throw py::value_error("min_confidence: expected 0 to 1, got " + std::to_string(minConfidence));
    if (candidate < 0) throw py::value_error("candidate: expected 1 or more (0: the detection's choice), got " + std::to_string(candidate));
    if (distance.has_value() != ballDiameter.has_value()) throw py::value_error("distance and ball_diameter go together (same unit)");
    if (distance && !(*distance > 0 && *ballDiameter > 0 && std::isfinite(*distance) && std::isfinite(*ballDiameter)))
        throw py::value_error("distance and ball_diameter: expected positive numbers");
    if (distance && *ballDiameter >= 2 * *distance)
        throw py::value_error("ball_diameter must be less than twice distance (the distance is to the ball's centre)");
    std::string focalSource;
    PinholeCamera cam = cameraFrom(camArgs, W, H, orthographic, distance.has_value(), &focalSource);
    if (fit == FitKind::Cone && !(cam.focalPx > 0))
        throw py::value_error("fit='cone' needs the focal length (hfov, focal_px, focal_mm with sensor_mm, or focal_35mm)");
    const std::optional<BallOutline> given = givenOutline(circle, ellipse, W, H);
    if (candidate > 0 && given) throw py::value_error("candidate picks a detected outline: drop circle/ellipse");
    const bool fitCone = cam.focalPx > 0 && !orthographic && (fit == FitKind::Auto || fit == FitKind::Cone);

    Warnings warnings;
    BallDetection det;
    Image out;
    ResampleStats stats;
    std::optional<MirrorBallPhoto> ball;
    glm::ivec2 outSize;
    {
        py::gil_scoped_release release;
        const Image photo = imageOf(v);
        if (given) {
            det.outline = *given;
            det.confidence = 1;
        } else {
            DetectOptions dopt;
            dopt.ellipse = fit == FitKind::Ellipse;
            if (fitCone) dopt.camera = cam;
            dopt.reporter = warnings.reporter();
            auto r = detectBall(photo, dopt);
            if (!r) throw Failure(r.message());
            det = std::move(r.value());
            if (candidate > 0) {
                if (size_t(candidate) > det.candidates.size())
                    throw py::value_error("candidate " + std::to_string(candidate) + ": the detection named " +
                                          std::to_string(det.candidates.size()) + " candidate(s)");
                dopt.initial = det.candidates[size_t(candidate - 1)].first;
                auto picked = detectBall(photo, dopt);
                if (!picked) throw Failure(picked.message() + " (candidate " + std::to_string(candidate) + ")");
                auto named = det.candidates;
                det = std::move(picked.value());
                det.candidates = std::move(named);
            } else if (det.confidence < minConfidence) {
                std::string why;
                for (const auto& d : det.doubts) why += (why.empty() ? "" : "; ") + d;
                char buf[256];
                std::snprintf(buf, sizeof buf, "not sure where the ball is (confidence %.2f < %.2f)", det.confidence, minConfidence);
                std::string named;
                for (size_t k = 0; k < det.candidates.size() && k < 3; ++k) {
                    const BallOutline& c = det.candidates[k].first;
                    char line[160];
                    std::snprintf(line, sizeof line, "%s%zu: centre %.1f,%.1f radius %.1f (score %.2f)", k ? "; " : "", k + 1, c.center.x,
                                  c.center.y, c.meanRadius(), det.candidates[k].second);
                    named += line;
                }
                throw Failure(std::string(buf) + (why.empty() ? "" : ": " + why) + ". Candidates: " + named +
                              ". Take one with candidate=N (detect_ball(photo, overlay=True) draws them numbered), or give "
                              "circle=(cx, cy, r)");
            }
        }
        const BallOutline& o = det.outline;
        if (distance) {
            const double beta = std::asin(0.5 * *ballDiameter / *distance);  // sin β = (B/2)/D; on the axis tan β = R/f
            cam.focalPx = o.meanRadius() / std::tan(beta);
            focalSource = "distance/ball_diameter";
        }
        if (cam.focalPx > 0 && !orthographic) {
            auto cone = coneFromOutline(o, cam);
            if (!cone) throw py::value_error("the outline and focal length give no cone (" + focalSource + ")");
            ball = MirrorBallPhoto::perspective(W, H, cam, *cone);
        } else {
            if (!orthographic)
                warnings.add("no focal length (hfov, focal_px, focal_mm with sensor_mm, focal_35mm, or distance with "
                             "ball_diameter): using the orthographic model, whose directions are off by about ρ·β (β the "
                             "ball's angular radius from the camera, ρ the normalised image radius)");
            if (!o.isCircle()) warnings.add("an ellipse without a focal length: using its mean radius as a circle");
            ball = MirrorBallPhoto::orthographic(W, H, o.center, o.meanRadius());
        }
        const int n = std::max(8, int(std::lround(2 * o.meanRadius())));
        outSize = size ? *size : matchingSize(Layout::Sphere, n, n, to);
        auto dstProj = projectionFor(to, outSize.x, outSize.y, "size");
        ResampleOptions ro;
        ro.filter = filter;
        ro.sourceFromDest = glm::transpose(rotation);
        ro.threads = threads;
        ro.reporter = warnings.reporter();
        ro.addAlpha = true;
        auto r = resample(photo, *ball, *dstProj, ro, &stats);
        if (!r) throw Failure(r.message());
        out = std::move(r.value());
    }
    warnings.emit();
    py::array arr = arrayOf(std::move(out));
    if (!withInfo) return arr;
    py::dict d = detectionDict(det);
    d["outline_source"] = given ? (circle.is_none() ? "ellipse" : "circle")
                                : (fitCone ? "detected cone" : fit == FitKind::Ellipse ? "detected ellipse" : "detected circle");
    py::dict camera;
    camera["model"] = ball->model() == BallModel::Perspective ? "perspective" : "orthographic";
    if (ball->model() == BallModel::Perspective) {
        const Vec3 ax = ball->cone().axis;
        camera["focal_px"] = cam.focalPx;
        camera["focal_source"] = focalSource;
        camera["principal_point"] = pair(cam.principalPoint.x, cam.principalPoint.y);
        camera["hfov_deg"] = 2 * std::atan(0.5 * W / cam.focalPx) / kDeg;
        camera["ball_axis"] = py::make_tuple(ax.x, ax.y, ax.z);
        camera["off_axis_deg"] = std::acos(std::clamp(-ax.z, -1.0, 1.0)) / kDeg;
        camera["ball_distance_radii"] = ball->cone().distance();
    }
    d["camera"] = camera;
    const double beta = ball->blindConeHalfAngle();
    py::dict blind;
    blind["half_angle_deg"] = beta / kDeg;
    blind["solid_angle_sr"] = 2 * kPi * (1 - std::cos(beta));
    blind["texels"] = stats.emptyTexels;
    d["blind_cone"] = blind;
    py::dict output;
    output["layout"] = std::string(layoutName(to));
    output["size"] = py::make_tuple(outSize.x, outSize.y);
    output["filter"] = std::string(filterName(filter));
    d["output"] = output;
    return py::make_tuple(arr, d);
}

// ---- compare

py::dict regionDict(const RegionError& r) {
    py::dict d;
    d["rel_rmse"] = r.relRmse;
    d["flux_a"] = r.fluxA;
    d["flux_b"] = r.fluxB;
    d["flux_error"] = r.fluxError;
    d["max_abs"] = r.maxAbs;
    d["p99_abs"] = r.p99Abs;
    d["psnr_db"] = r.psnr;
    d["solid_angle_sr"] = r.solidAngle;
    d["samples"] = r.texels;
    return d;
}

py::dict comparePy(const ImageArg& aObj, const std::string& layoutA, const ImageArg& bObj, const std::string& layoutB, int grid,
                 bool useAlpha, int threads) {
    const ArrayView va = viewOf(aObj, "a"), vb = viewOf(bObj, "b");
    const Layout la = layoutArg(layoutA, "layout_a"), lb = layoutArg(layoutB, "layout_b");
    if (grid != 0 && (grid < 8 || grid > 8192)) throw py::value_error("grid: expected 8 to 8192 (0: texel by texel or on the finer map), got " + std::to_string(grid));
    threadsArg(threads);
    if (Status s = checkLayoutSize(la, va.width, va.height); !s) throw py::value_error("a: " + s.message());
    if (Status s = checkLayoutSize(lb, vb.width, vb.height); !s) throw py::value_error("b: " + s.message());
    CompareResult r;
    {
        py::gil_scoped_release release;
        const Image a = imageOf(va), b = imageOf(vb);
        auto pa = projectionFor(la, a.width, a.height, "a");
        auto pb = projectionFor(lb, b.width, b.height, "b");
        CompareOptions co;
        co.gridHeight = grid;
        co.threads = threads;
        co.useAlpha = useAlpha;
        r = compareMaps(a, *pa, b, *pb, co);
    }
    py::dict d;
    d["layout_a"] = std::string(layoutName(la));
    d["layout_b"] = std::string(layoutName(lb));
    d["grid"] = compareGridName(r.grid);
    d["grid_size"] = py::make_tuple(r.gridWidth, r.gridHeight);
    d["all"] = regionDict(r.all);
    d["front"] = regionDict(r.front);
    d["rim"] = regionDict(r.rim);
    return d;
}

// ---- directions, positions, solid angles

void checkMapSize(Layout layout, int width, int height) {
    if (width < 1 || height < 1 || width > 65536 * 2 || height > 65536 * 6)
        throw py::value_error("width, height: expected a map size, got " + std::to_string(width) + "×" + std::to_string(height));
    if (Status s = checkLayoutSize(layout, width, height); !s) throw py::value_error("width, height: " + s.message());
}

py::tuple directionsPy(const std::string& layoutText, int width, int height, int threads) {
    const Layout layout = layoutArg(layoutText, "layout");
    checkMapSize(layout, width, height);
    threadsArg(threads);
    auto dirs = newArray<double>({height, width, 3});
    auto valid = newArray<bool>({height, width});
    double* d = dirs.mutable_data();
    bool* ok = valid.mutable_data();
    {
        py::gil_scoped_release release;
        auto proj = projectionFor(layout, width, height, "layout");
        parallelFor(height, 8, threads, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < width; ++x) {
                    const size_t i = size_t(y) * size_t(width) + size_t(x);
                    const auto dir = proj->pixelToDir(Vec2(x + 0.5, y + 0.5));
                    ok[i] = dir.has_value();
                    const Vec3 v = dir ? *dir : Vec3(0.0);
                    d[3 * i] = v.x;
                    d[3 * i + 1] = v.y;
                    d[3 * i + 2] = v.z;
                }
        });
    }
    return py::make_tuple(dirs, valid);
}

py::tuple positionsPy(const std::string& layoutText, const DirsArg& dirsObj, int width, int height, int threads) {
    const Layout layout = layoutArg(layoutText, "layout");
    checkMapSize(layout, width, height);
    threadsArg(threads);
    if (!py::isinstance<py::array>(dirsObj) && !py::isinstance<py::sequence>(dirsObj))
        throw py::type_error("dirs: expected an array of directions (..., 3)");
    const auto raw = py::array::ensure(dirsObj);
    if (!raw || !(raw.dtype().kind() == 'f' || raw.dtype().kind() == 'i' || raw.dtype().kind() == 'u'))
        throw py::type_error("dirs: expected a float array of directions (..., 3), got " +
                             (raw ? py::str(raw.dtype()).cast<std::string>() : std::string("something else")));
    const auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
    if (arr.ndim() < 1 || arr.shape(arr.ndim() - 1) != 3) throw py::value_error("dirs: expected an array of shape (..., 3)");
    std::vector<py::ssize_t> shape(arr.shape(), arr.shape() + arr.ndim());
    const size_t n = size_t(arr.size() / 3);
    shape.back() = 2;
    auto xy = newArray<double>(shape);
    shape.pop_back();
    auto valid = newArray<bool>(shape);
    const double* d = arr.data();
    double* p = xy.mutable_data();
    bool* ok = valid.mutable_data();
    {
        py::gil_scoped_release release;
        for (size_t i = 0; i < n; ++i)
            if (!std::isfinite(d[3 * i]) || !std::isfinite(d[3 * i + 1]) || !std::isfinite(d[3 * i + 2]))
                throw py::value_error("dirs: direction " + std::to_string(i) + " is not finite");
        auto proj = projectionFor(layout, width, height, "layout");
        if (n > size_t(1) << 30) throw py::value_error("dirs: more than 2^30 directions in one call");
        parallelFor(int(n), 4096, threads, [&](int i0, int i1) {
            for (int i = i0; i < i1; ++i) {
                const Vec3 v(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
                const bool zero = v.x == 0 && v.y == 0 && v.z == 0;
                const auto px = zero ? std::optional<Vec2>() : proj->dirToPixel(v);
                ok[i] = px.has_value();
                p[2 * i] = px ? px->x : 0.0;
                p[2 * i + 1] = px ? px->y : 0.0;
            }
        });
    }
    return py::make_tuple(xy, valid);
}

py::array_t<double> solidAngles(const std::string& layoutText, int width, int height, int threads) {
    const Layout layout = layoutArg(layoutText, "layout");
    checkMapSize(layout, width, height);
    threadsArg(threads);
    auto sr = newArray<double>({height, width});
    double* s = sr.mutable_data();
    {
        py::gil_scoped_release release;
        auto proj = projectionFor(layout, width, height, "layout");
        parallelFor(height, 8, threads, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < width; ++x) s[size_t(y) * size_t(width) + size_t(x)] = proj->texelSolidAngle(x, y);
        });
    }
    return sr;
}

py::array_t<double> rotationPy(double yaw, double pitch, double roll) {
    for (double v : {yaw, pitch, roll})
        if (!std::isfinite(v)) throw py::value_error("rotation: yaw, pitch and roll must be finite degrees");
    const Mat3 m = rotationFromYawPitchRoll(yaw, pitch, roll);
    auto out = newArray<double>({3, 3});
    auto o = out.mutable_unchecked<2>();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) o(r, c) = m[c][r];  // glm is column-major: m[column][row]
    return out;
}

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(trimmed(item));
    return out;
}

} // namespace

PYBIND11_MODULE(sphmap, m) {
    m.doc() = R"(sphmap: sphere maps and environment maps on NumPy arrays.

Images are float32 NumPy arrays of shape (H, W, C), C = 1 to 4 channels (RGB or RGBA as the
files hold them), linear light, row 0 at the top. Every function checks its arrays (dtype,
shape, C-contiguity, NaN/Inf) and raises ValueError or TypeError naming the argument; runtime
failures (an unreadable file, a ball not found) raise sphmap.Error with the command line's
message; the library's warnings are Python warnings (UserWarning). The work runs with the GIL
released, so threads calling sphmap run in parallel. Arrays returned own their memory; arrays
passed in are copied once into the library.

Layouts (the command line's names): sphere, latlong, angular, cube (vertical strip +X -X +Y -Y
+Z -Z), cross-h, cross-v, faces. World frame right-handed, +y up, +z at the centre of every
layout; see sphmap.directions for the conventions as numbers.

Example:
    import sphmap
    env = sphmap.load("data/courtyard.exr")                  # (512, 1024, 3) float32
    ball = sphmap.convert(env, "latlong", "sphere", size=256, filter="bilinear")
    glossy = sphmap.blur(ball, "sphere", ggx=0.3)
    sphmap.save("glossy.exr", glossy, layout="sphere"))";

    static py::exception<Failure> error(m, "Error", PyExc_RuntimeError);
    error.doc() = "A runtime failure (unreadable or unwritable file, ball not found with confidence), with the command line's message.";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const Failure& e) {
            error(e.what());
        }
    });
    m.attr("__version__") = SPHMAP_VERSION;

    m.def("layouts", [] { return splitList(layoutNameList()); }, "The layout names convert, blur, ... accept.");
    m.def("filters", [] { return splitList(filterNameList()); }, "The filter names convert and crop accept.");

    m.def("load", &loadPy, py::arg("path"), py::kw_only(), py::arg("colorspace") = "auto", py::arg("bad_pixels") = "fill",
          py::arg("max_pixels") = uint64_t(1) << 28, py::arg("keep_channels") = false, py::arg("with_info") = false,
          R"(Read an image file as a float32 (H, W, C) array of linear values, as the sphmap tools read it.

OpenImageIO reads the file (EXR, HDR, PNG, JPEG, TIFF, ...); 8- and 16-bit files are linearised
from sRGB through OpenColorIO unless `colorspace` says otherwise. Gray files come back as RGB
(keep_channels=True keeps 1 or 2 channels), files with more than 4 channels as their first 4.
Six cube faces named *_px.ext ... *_nz.ext are read as one vertical strip when `path` names the
_px file (layout "faces").

Parameters:
    path          the file
    colorspace    auto (sRGB for 8/16-bit files, linear for half/float), srgb, linear,
                  gamma2.2, rec709, raw, or a colour space of the $OCIO config
    bad_pixels    NaN/Inf values: fill (from finite neighbours, with a warning; the default),
                  zero, or error (raise sphmap.Error naming the first bad pixel)
    max_pixels    refuse files with more pixels than this (checked from the header)
    keep_channels keep a gray file's 1 or 2 channels
    with_info     also return the metadata dict (see sphmap.info) with "bad_values"

Returns: the array, or (array, info) with with_info=True.
Raises:  sphmap.Error (cannot open or read the file, too many pixels, bad values with
         bad_pixels="error"), ValueError (a bad argument).

Example:
    env = sphmap.load("data/courtyard.exr")
    photo, meta = sphmap.load("data/gene_miller.jpg", with_info=True)
    meta["focal_length_35mm"], meta["colorspace"]           # EXIF, "srgb")");

    m.def("info", &infoPy, py::arg("path"),
          R"(The header of an image file as a dict, without reading its pixels (what `sphmap info` lists).

Keys: path, format ("openexr", "png", ...), pixel_type ("half", "uint8", ...), bits_per_sample,
channels (in the file), width, height, subimages, tiled, layout (the file's envmap or
sphmap:layout attribute, or None), colorspace (None: not read yet), exposure_time,
focal_length_mm, focal_length_35mm, f_number, iso (EXIF; None when absent).

Example:
    sphmap.info("data/courtyard.exr")["layout"]     # None: no attribute (a 2:1 latlong))");

    m.def("save", &savePy, py::arg("path"), py::arg("img"), py::kw_only(), py::arg("layout") = py::none(), py::arg("half") = false,
          py::arg("exposure") = 0.0, py::arg("display") = "srgb", py::arg("overwrite") = true,
          R"(Write a float32 (H, W, C) array to a file whole or not at all, as the sphmap tools write.

The format follows the extension. EXR is float (half=True: half, values beyond ±65504 clamped
and counted, never Inf). PNG/JPEG get `display` (the sRGB transform by default) after
`exposure` stops, values outside [0, 1] clamped with a warning saying how many. The file is
written to a temporary beside `path`, read back, then renamed over it.

Parameters:
    path      the output file
    img       float32 (H, W, C), no NaN/Inf
    layout    record this layout in the file (EXR envmap / sphmap:layout), so that the tools
              know it; "faces" writes six files path_px.ext ... path_nz.ext from a strip
    half      EXR as half float
    exposure  stops applied before the display transform (previews), in [-64, 64]
    display   srgb or linear, for 8/16-bit outputs
    overwrite replace an existing file (False: refuse)

Returns: the list of paths written.
Raises:  sphmap.Error (cannot write), ValueError/TypeError (bad array or argument).

Example:
    sphmap.save("ball.exr", ball, layout="sphere")
    sphmap.save("ball.png", ball, exposure=-1)                # a preview)");

    m.def("fix_bad_pixels", &fixBad, py::arg("img"), py::arg("policy") = "fill",
          R"(A copy of `img` with NaN and Inf values repaired: fill (the mean of finite neighbours,
growing the window until one is found) or zero. The other functions refuse arrays with NaN or
Inf; this is how to pass them. Negative values are kept. Warns with the count.

Example:
    clean = sphmap.fix_bad_pixels(img, "zero"))");

    m.def("convert", &convertPy, py::arg("img"), py::arg("src_layout"), py::arg("dst_layout"), py::kw_only(),
          py::arg("size") = py::none(), py::arg("filter") = "area", py::arg("rotate") = py::none(), py::arg("alpha") = false,
          py::arg("threads") = 0, py::arg("with_stats") = false,
          R"(Convert a map between layouts: what `sphmap convert --from SRC --to DST` writes.

Parameters:
    img         float32 (H, W, C) map in src_layout
    src_layout  sphere, latlong, angular, cube, cross-h, cross-v, faces
    dst_layout  the output layout (the same names)
    size        N (the disc / face / height; the width of a latlong), (W, H), or "N" / "WxH";
                default: the input's own size in the same layout, else the size that keeps the
                source's angular resolution
    filter      nearest, bilinear, bicubic, area (the default: integrates the source over each
                output texel's footprint with solid-angle weights)
    rotate      (yaw, pitch, roll) degrees about +y, +x, +z, applied roll, then pitch, then yaw:
                what the input sees in direction d the output sees in R·d
    alpha       add an alpha channel: 0 where the output has no source data
    threads     worker threads, 0 = all cores (the result does not depend on it)
    with_stats  also return a dict: size, filter, negative_clamped, empty_texels, seconds
                (the library call's own time)

Returns: the float32 (H', W', C') map, or (map, stats).
Raises:  ValueError/TypeError naming the argument (unknown layout or filter, a size that does
         not fit the layout, an image whose size does not fit src_layout, NaN/Inf in img).

Examples:
    ball = sphmap.convert(env, "latlong", "sphere", size=256, filter="bilinear")
    cube = sphmap.convert(env, "latlong", "cube", size=128, filter="bicubic", rotate=(180, 0, 0))
    small = sphmap.convert(env, "latlong", "latlong", size=(256, 128))
    # equal, value for value, to: sphmap convert env.exr -o ball.exr --from latlong --to sphere --size 256 --filter bilinear)");

    m.def("blur", &blurPy, py::arg("img"), py::arg("layout"), py::kw_only(), py::arg("sigma") = py::none(), py::arg("kappa") = py::none(),
          py::arg("phong") = py::none(), py::arg("blinn") = py::none(), py::arg("ggx") = py::none(), py::arg("irradiance") = false,
          py::arg("image_sigma") = py::none(), py::arg("levels") = py::none(), py::arg("sigmas") = py::none(),
          py::arg("method") = "auto", py::arg("max_error") = 0.005, py::arg("tail") = py::none(), py::arg("dst_layout") = py::none(),
          py::arg("size") = py::none(), py::arg("threads") = 0, py::arg("with_stats") = false,
          R"(Glossy maps: convolve a map with a lobe on the sphere, as `sphmap blur` does.

Give one kernel, or one chain:
    sigma=DEG        Gaussian on the sphere (von Mises-Fisher, κ = 1/σ²), σ in degrees
                     (a number, or "8deg" / "0.14rad")
    kappa=K          the same lobe by its concentration
    phong=N          Phong lobe cosⁿ around the reflection (≈ Gaussian κ = n)
    blinn=N          Blinn-Phong lobe cosⁿ of the half angle (≈ Phong n/4)
    ggx=ALPHA        GGX lobe of roughness α in (0, 1], view along the normal
    irradiance=True  clamped cosine: the diffuse irradiance map
    image_sigma=PX   the lecture's 2-D Gaussian of σ pixels on the output image (approximate:
                     ignores the projection; 2-21 % off on a sphere map)
    levels=N         a chain of N GGX levels, α = (level/(N-1))² (cmgen's schedule)
    sigmas=[a, b]    a chain of Gaussian levels with these σ in degrees
Other parameters:
    layout       the input's layout
    method       auto (the cheapest tier meeting max_error), exact (the reference), fast,
                 image (the lecture's)
    max_error    for auto: the largest relative RMSE acceptable (0.005)
    tail         energy fraction the kernel truncation may drop (default 1e-6, GGX 1e-3)
    dst_layout   output layout (default: the input's); size as for convert (default: the
                 input's, or its angular resolution in dst_layout)
    threads      worker threads, 0 = all cores
    with_stats   also return a dict: size, seconds, and per level kernel, tier, work_size,
                 texels_per_sigma, support_deg

Returns: one float32 map; for a chain (levels, sigmas) a list of them; with with_stats a
(result, stats) pair. With an alpha channel, alpha is a mask: colours are averaged over
covered texels and the output alpha is the covered fraction of the kernel.
Raises:  ValueError naming the argument (no kernel or two, σ out of (0, 180], ...).

Examples:
    glossy = sphmap.blur(ball, "sphere", sigma=8)
    rough = sphmap.blur(ball, "sphere", ggx=0.3, dst_layout="cube", size=128)
    chain = sphmap.blur(ball, "sphere", levels=6)            # 6 arrays, sharp to rough
    diffuse = sphmap.blur(env, "latlong", irradiance=True, size=64)
    # equal to: sphmap blur ball.exr -o glossy.exr --sigma 8 (and -o glossy_%d.exr --levels 6))");

    m.def(
        "detect_ball",
        [](const ImageArg& photo, const std::optional<double>& hfov, const std::optional<double>& focalPx,
           const std::optional<double>& focalMm, const std::optional<double>& sensorMm, const std::optional<double>& focal35mm,
           const py::object& principalPoint, const std::string& fit, const py::object& circle, int coarseSize, int rays,
           bool overlay) {
            CameraArgs c{hfov, focalPx, focalMm, sensorMm, focal35mm, principalPoint};
            return detectBallPy(photo, c, fit, circle, coarseSize, rays, overlay);
        },
        py::arg("photo"), py::kw_only(), py::arg("hfov") = py::none(), py::arg("focal_px") = py::none(),
        py::arg("focal_mm") = py::none(), py::arg("sensor_mm") = py::none(), py::arg("focal_35mm") = py::none(),
        py::arg("principal_point") = py::none(), py::arg("fit") = "auto", py::arg("circle") = py::none(),
        py::arg("coarse_size") = 512, py::arg("rays") = 720, py::arg("overlay") = false,
        R"(Find the mirror ball in a photo, as `sphmap crop` does before it unwarps.

Hough circles on a reduced copy propose, the contrast across each outline scores, sub-pixel edge
points on `rays` rays and a rim model refine. With the focal length the outline is fitted as
the ball's exact perspective silhouette (fit "cone"), else as a circle (or a free ellipse).

Parameters:
    photo            float32 (H, W, C) photo (linear; sphmap.load linearises JPEGs)
    hfov | focal_px | focal_mm + sensor_mm | focal_35mm
                     the camera's focal length, one way (focal_35mm: the EXIF
                     FocalLengthIn35mmFilm, which sphmap.load(..., with_info=True) returns)
    principal_point  (x, y) pixels (default: the image centre)
    fit              auto (cone where the focal length is known, else circle), cone, circle,
                     ellipse
    circle           (cx, cy, r): skip the coarse search and refine from this outline
    coarse_size      longest side of the reduced copy the search runs on
    rays             rays from the centre on which edge points are looked for
    overlay          also return the photo with the outline (green), inlier edge points
                     (yellow), outliers (red) and the numbered candidates drawn, key "overlay"

Returns a dict: center (x, y) pixels (top-left origin, pixel centres at +0.5), radius,
semi_axes, angle_deg, confidence (0-1; `sphmap crop` refuses below 0.5), candidates (a list of
dicts with center, radius, semi_axes, angle_deg, score; the chosen outline first),
inlier_fraction, frame_coverage, largest_gap_deg, residual_rms_px, edge_contrast,
rim_compression, doubts (plain-language reasons for a lowered confidence), edges (an (N, 3)
float64 array of x, y, inlier).
Raises:  sphmap.Error (no ball-like edge in the photo, a photo under 16 px), ValueError.

Example:
    photo, meta = sphmap.load("data/gene_miller.jpg", with_info=True)
    ball = sphmap.detect_ball(photo)
    ball["center"], ball["radius"], ball["confidence"])");

    m.def(
        "crop",
        [](const ImageArg& photo, const std::string& dstLayout, const py::object& size, const std::string& filter,
           const py::object& rotate, const std::optional<double>& hfov, const std::optional<double>& focalPx,
           const std::optional<double>& focalMm, const std::optional<double>& sensorMm, const std::optional<double>& focal35mm,
           const py::object& principalPoint, const std::optional<double>& distance, const std::optional<double>& ballDiameter,
           const py::object& circle, const py::object& ellipse, const std::string& fit, int candidate, double minConfidence,
           bool orthographic, int threads, bool withInfo) {
            CameraArgs c{hfov, focalPx, focalMm, sensorMm, focal35mm, principalPoint};
            return cropPy(photo, dstLayout, size, filter, rotate, c, distance, ballDiameter, circle, ellipse, fit, candidate,
                        minConfidence, orthographic, threads, withInfo);
        },
        py::arg("photo"), py::kw_only(), py::arg("dst_layout") = "latlong", py::arg("size") = py::none(),
        py::arg("filter") = "bilinear", py::arg("rotate") = py::none(), py::arg("hfov") = py::none(),
        py::arg("focal_px") = py::none(), py::arg("focal_mm") = py::none(), py::arg("sensor_mm") = py::none(),
        py::arg("focal_35mm") = py::none(), py::arg("principal_point") = py::none(), py::arg("distance") = py::none(),
        py::arg("ball_diameter") = py::none(), py::arg("circle") = py::none(), py::arg("ellipse") = py::none(),
        py::arg("fit") = "auto", py::arg("candidate") = 0, py::arg("min_confidence") = 0.5, py::arg("orthographic") = false,
        py::arg("threads") = 0, py::arg("with_info") = false,
        R"(Mirror-ball photo → environment map: what `sphmap crop PHOTO -o OUT` writes (one photo).

Finds the ball (detect_ball) unless `circle` or `ellipse` gives it, models the camera (the exact
perspective model when the focal length is known, the orthographic one otherwise, with a
warning) and resamples into `dst_layout`, with an alpha channel that is 0 in the blind cone
behind the ball. The map is in the camera's frame: +x its right, +y its up, +z out of the lens.

Parameters:
    photo          float32 (H, W, C) photo
    dst_layout     output layout (latlong)
    size           as for convert (default: what the ball's pixel radius R supports, ≈ π·R
                   wide for a latlong)
    filter         nearest, bilinear (the default), bicubic, area
    rotate         (yaw, pitch, roll) degrees, to level the environment
    hfov | focal_px | focal_mm + sensor_mm | focal_35mm | distance + ball_diameter
                   the camera, one way (distance to the ball's centre and its diameter in
                   one unit)
    principal_point (x, y) pixels (default: the image centre)
    circle         (cx, cy, r) pixels, or ellipse (cx, cy, a, b, angle°): no detection
    fit            auto, cone, circle, ellipse (as detect_ball)
    candidate      take candidate N of the detection (1 = its choice)
    min_confidence refuse a detected ball below this confidence (0.5)
    orthographic   use the orthographic model even when the focal length is known
    threads        worker threads, 0 = all cores
    with_info      also return a dict: the detection (as detect_ball), outline_source,
                   camera (model, focal_px, focal_source, hfov_deg, ball_axis, off_axis_deg,
                   ball_distance_radii), blind_cone (half_angle_deg, solid_angle_sr, texels),
                   output (layout, size, filter)

Returns: the float32 map with alpha (C = 4 for RGB photos), or (map, info).
Raises:  sphmap.Error when the ball is not found with confidence (the message names the best
         three candidates; take one with candidate=N or give circle=), ValueError.

Examples:
    probe = sphmap.crop(photo, hfov=40)
    probe, info = sphmap.crop(photo, dst_layout="cube", focal_35mm=meta["focal_length_35mm"], with_info=True)
    probe = sphmap.crop(photo, circle=(776.3, 529.1, 215.3), dst_layout="sphere")
    # equal to: sphmap crop ball.jpg -o probe.exr --hfov 40)");

    m.def("compare", &comparePy, py::arg("a"), py::arg("layout_a"), py::arg("b"), py::arg("layout_b"), py::kw_only(),
          py::arg("grid") = 0, py::arg("use_alpha") = true, py::arg("threads") = 0,
          R"(Error between map `a` and the reference `b` (any layouts), as `sphmap compare --json` prints it.

Maps of one layout and size are compared texel by texel. Otherwise the coarser map is sampled
(bilinear, seam-aware) at the texel centres of the finer one; grid=H samples both on a latlong
grid 2H×H instead. Each texel is weighted by its solid angle. Texels with alpha < 0.5 in either
map are left out (use_alpha=False keeps them).

Parameters:
    a, layout_a   the map to measure and its layout
    b, layout_b   the reference and its layout
    grid          0 (the default: as above), or the height of a common latlong grid, 8 to 8192

Returns a dict with layout_a, layout_b, grid (which grid: "texel by texel", "on a's grid",
"on b's grid", "common latlong grid"), grid_size (width, height) and three regions, "all" (the whole sphere), "front"
(the +z hemisphere) and "rim" (more than 150° from +z), each a dict: rel_rmse
(sqrt(∫|a-b|²dω / ∫|b|²dω)), flux_a, flux_b, flux_error ((∫a - ∫b)/∫b), max_abs, p99_abs,
psnr_db (after the tonemap (x/(1+x))^(1/2.2)), solid_angle_sr, samples.

Example:
    back = sphmap.convert(ball, "sphere", "latlong", size=(1024, 512))
    sphmap.compare(back, "latlong", env, "latlong")["all"]["rel_rmse"])");

    m.def("directions", &directionsPy, py::arg("layout"), py::arg("width"), py::arg("height"), py::kw_only(), py::arg("threads") = 0,
          R"(The unit direction at every texel centre of a width × height map: (dirs, valid).

dirs is float64 (height, width, 3), valid bool (height, width); texels that hold no direction
(outside a sphere map's disc, the empty squares of a cross) have valid False and dirs (0, 0, 0).
The project's conventions: right-handed, +y up, +z at the centre of every layout. Sphere map:
for a unit r, m = 2·sqrt(rx² + ry² + (rz+1)²), s = rx/m + 0.5, t = ry/m + 0.5, t up. Latlong:
u = 0.5 − atan2(x, z)/2π, v = 0.5 − lat/π, +x at u = 0.25. Pixel positions are continuous,
origin at the top-left corner, texel centres at +0.5.

Example:
    dirs, valid = sphmap.directions("latlong", 8, 4)
    dirs[2, 4]                       # ≈ (-0.35, -0.38, 0.85): just below and left of +z
    # light from above: weights = numpy.maximum(dirs[..., 1], 0) * sphmap.solid_angles("latlong", 8, 4))");

    m.def("positions", &positionsPy, py::arg("layout"), py::arg("dirs"), py::arg("width"), py::arg("height"), py::kw_only(),
          py::arg("threads") = 0,
          R"(Where directions land in a width × height map: (xy, valid).

dirs: an array (..., 3) of directions (any length but zero; float or int). xy is float64
(..., 2) continuous pixel positions (x right, y down, origin at the top-left corner, texel
centres at +0.5); valid is False (and xy (0, 0)) where a direction has no texel (a zero vector).
The inverse of sphmap.directions.

Example:
    xy, valid = sphmap.positions("sphere", [[0, 0, 1], [1, 0, 0]], 256, 256)
    xy                               # (128, 128): the centre; (218.5, 128): +x)");

    m.def("solid_angles", &solidAngles, py::arg("layout"), py::arg("width"), py::arg("height"), py::kw_only(), py::arg("threads") = 0,
          R"(The solid angle (sr) each texel of a width × height map covers: float64 (height, width); 0 for
texels wholly outside the map (a texel the rim of a disc cuts counts the part inside). They sum
to 4π over a full-sphere layout.

Example:
    sr = sphmap.solid_angles("latlong", 1024, 512)
    flux = (env * sr[..., None]).sum(axis=(0, 1))        # ∫ L dω per channel)");

    m.def("rotation", &rotationPy, py::arg("yaw"), py::arg("pitch"), py::arg("roll"),
          R"(The 3×3 rotation (float64) for yaw about +y, pitch about +x and roll about +z, in degrees,
applied roll, then pitch, then yaw: R = Ry(yaw)·Rx(pitch)·Rz(roll), right-hand rule; the matrix
the rotate=(yaw, pitch, roll) argument of convert and crop applies (output direction = R · input
direction).

Example:
    sphmap.rotation(90, 0, 0) @ [0, 0, 1]      # ≈ (1, 0, 0): +z turned to +x)");
}
