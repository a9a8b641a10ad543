#pragma once
// cf::Result<T>: either a value or the diagnostics explaining why there is none (a small stand-in for
// std::expected, which GCC 12 lacks).

#include <cassert>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "cf/base/diagnostic.hpp"

namespace cf {

template <typename T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(std::vector<Diagnostic> errors) : errors_(std::move(errors)) {  // NOLINT
    assert(!errors_.empty());
  }
  static Result failure(Diagnostic d) { return Result(std::vector<Diagnostic>{std::move(d)}); }

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    if (!value_) throw std::logic_error("cf::Result::value() on a failed result");
    return *value_;
  }
  T& value() & {
    if (!value_) throw std::logic_error("cf::Result::value() on a failed result");
    return *value_;
  }
  T&& value() && {
    if (!value_) throw std::logic_error("cf::Result::value() on a failed result");
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  const T* operator->() const { return &value(); }

  /// Diagnostics: the errors on failure; on success, any warnings recorded with `add_warning`.
  const std::vector<Diagnostic>& diagnostics() const { return errors_; }
  void add_warning(Diagnostic d) { errors_.push_back(std::move(d)); }

 private:
  std::optional<T> value_;
  std::vector<Diagnostic> errors_;
};

}  // namespace cf
