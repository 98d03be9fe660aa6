#pragma once
/// @file
/// Rendering of values inside error messages.

#include <string>

namespace saegt::core {

/// Shortest round-trip text for a double ("0.5", "1e-12", "inf", "-inf", "nan").
std::string format_number(double value);

}  // namespace saegt::core
