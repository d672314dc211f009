#include "jndmesh/array_view.hpp"

#include <cstring>
#include <limits>

namespace jndmesh {

namespace {
// Loads through memcpy: NumPy views may be unaligned (e.g. a field of a packed structured array).
template <class T>
T load(const void* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}
}  // namespace

std::string scalar_type_name(ScalarType type) {
  switch (type) {
    case ScalarType::Float32:
      return "float32";
    case ScalarType::Float64:
      return "float64";
    case ScalarType::Int8:
      return "int8";
    case ScalarType::Int16:
      return "int16";
    case ScalarType::Int32:
      return "int32";
    case ScalarType::Int64:
      return "int64";
    case ScalarType::UInt8:
      return "uint8";
    case ScalarType::UInt16:
      return "uint16";
    case ScalarType::UInt32:
      return "uint32";
    case ScalarType::UInt64:
      return "uint64";
  }
  return "unknown";
}

double ArrayView2D::real(std::size_t i, std::size_t j) const {
  const void* p = at(i, j);
  switch (type) {
    case ScalarType::Float32:
      return static_cast<double>(load<float>(p));
    case ScalarType::Float64:
      return load<double>(p);
    case ScalarType::Int8:
      return load<std::int8_t>(p);
    case ScalarType::Int16:
      return load<std::int16_t>(p);
    case ScalarType::Int32:
      return load<std::int32_t>(p);
    case ScalarType::Int64:
      return static_cast<double>(load<std::int64_t>(p));
    case ScalarType::UInt8:
      return load<std::uint8_t>(p);
    case ScalarType::UInt16:
      return load<std::uint16_t>(p);
    case ScalarType::UInt32:
      return load<std::uint32_t>(p);
    case ScalarType::UInt64:
      return static_cast<double>(load<std::uint64_t>(p));
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::int64_t ArrayView2D::integer(std::size_t i, std::size_t j, bool& overflow) const {
  const void* p = at(i, j);
  overflow = false;
  switch (type) {
    case ScalarType::Int8:
      return load<std::int8_t>(p);
    case ScalarType::Int16:
      return load<std::int16_t>(p);
    case ScalarType::Int32:
      return load<std::int32_t>(p);
    case ScalarType::Int64:
      return load<std::int64_t>(p);
    case ScalarType::UInt8:
      return load<std::uint8_t>(p);
    case ScalarType::UInt16:
      return load<std::uint16_t>(p);
    case ScalarType::UInt32:
      return load<std::uint32_t>(p);
    case ScalarType::UInt64: {
      const std::uint64_t u = load<std::uint64_t>(p);
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        overflow = true;
        return std::numeric_limits<std::int64_t>::max();
      }
      return static_cast<std::int64_t>(u);
    }
    case ScalarType::Float32:
    case ScalarType::Float64:
      break;  // callers check the type first
  }
  overflow = true;
  return 0;
}

}  // namespace jndmesh
