#pragma once
// Errors cross the library boundary as values, never as exceptions or prints.
#include <optional>
#include <string>
#include <utility>

namespace sphmap {

/// Success, or a failure with a message meant for the user ("cannot open file (path)").
class Status {
public:
    Status() = default;
    /// A failure with the given message.
    static Status error(std::string message) { Status s; s.message_ = std::move(message); s.ok_ = false; return s; }
    bool ok() const { return ok_; }
    explicit operator bool() const { return ok_; }
    const std::string& message() const { return message_; }

private:
    bool ok_ = true;
    std::string message_;
};

/// A value or a failure (a small std::expected).
template <class T>
class Result {
public:
    Result(T value) : value_(std::move(value)) {}
    Result(Status failure) : status_(std::move(failure)) {}
    bool ok() const { return value_.has_value(); }
    explicit operator bool() const { return ok(); }
    const T& value() const& { return *value_; }
    T& value() & { return *value_; }
    T&& value() && { return std::move(*value_); }
    const T& operator*() const { return *value_; }
    T& operator*() { return *value_; }
    const T* operator->() const { return &*value_; }
    T* operator->() { return &*value_; }
    const Status& status() const { return status_; }
    const std::string& message() const { return status_.message(); }

private:
    std::optional<T> value_;
    Status status_;
};

} // namespace sphmap
