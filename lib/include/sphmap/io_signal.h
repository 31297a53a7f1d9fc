#pragma once

namespace sphmap {

/// Removes every temporary output file still being written. Async-signal-safe: call it from a
/// SIGINT/SIGTERM handler before exiting.
void removeTemporaryFiles() noexcept;

} // namespace sphmap
