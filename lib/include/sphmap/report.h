#pragma once
// How the library talks back to its caller: warnings and progress through callbacks.
#include <functional>
#include <string>

namespace sphmap {

/// Callbacks the caller connects to stderr / a progress bar. Any may be empty.
struct Reporter {
    /// A warning the user should see ("1234 values clamped to [0,1] for PNG").
    std::function<void(const std::string&)> warn;
    /// Progress of a long operation: a label and a fraction done in [0, 1].
    std::function<void(const std::string&, double)> progress;

    void warning(const std::string& text) const { if (warn) warn(text); }
    void step(const std::string& label, double fraction) const { if (progress) progress(label, fraction); }
};

} // namespace sphmap
