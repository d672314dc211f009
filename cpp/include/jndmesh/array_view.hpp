// A type-erased, strided, read-only view of a 2-D array: how jndmesh accepts coordinates and indices
// of any common scalar type and memory layout (NumPy C or Fortran order, Eigen row- or column-major)
// without first copying them into a canonical array.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace jndmesh {

enum class ScalarType { Float32, Float64, Int8, Int16, Int32, Int64, UInt8, UInt16, UInt32, UInt64 };

/// Name of a scalar type as NumPy spells it ("float64", "int32", ...).
std::string scalar_type_name(ScalarType type);

/// True for Float32 and Float64.
constexpr bool is_floating(ScalarType type) { return type == ScalarType::Float32 || type == ScalarType::Float64; }

template <class T>
struct scalar_type_of;
template <>
struct scalar_type_of<float> {
  static constexpr ScalarType value = ScalarType::Float32;
};
template <>
struct scalar_type_of<double> {
  static constexpr ScalarType value = ScalarType::Float64;
};
template <>
struct scalar_type_of<std::int8_t> {
  static constexpr ScalarType value = ScalarType::Int8;
};
template <>
struct scalar_type_of<std::int16_t> {
  static constexpr ScalarType value = ScalarType::Int16;
};
template <>
struct scalar_type_of<std::int32_t> {
  static constexpr ScalarType value = ScalarType::Int32;
};
template <>
struct scalar_type_of<std::int64_t> {
  static constexpr ScalarType value = ScalarType::Int64;
};
template <>
struct scalar_type_of<std::uint8_t> {
  static constexpr ScalarType value = ScalarType::UInt8;
};
template <>
struct scalar_type_of<std::uint16_t> {
  static constexpr ScalarType value = ScalarType::UInt16;
};
template <>
struct scalar_type_of<std::uint32_t> {
  static constexpr ScalarType value = ScalarType::UInt32;
};
template <>
struct scalar_type_of<std::uint64_t> {
  static constexpr ScalarType value = ScalarType::UInt64;
};

/// Element (i, j) lives at `static_cast<const char*>(data) + i * row_stride + j * col_stride`
/// (strides in bytes, as NumPy reports them).
struct ArrayView2D {
  const void* data = nullptr;
  ScalarType type = ScalarType::Float64;
  std::size_t rows = 0;
  std::size_t cols = 0;
  std::ptrdiff_t row_stride = 0;
  std::ptrdiff_t col_stride = 0;

  /// Raw address of element (i, j).
  const void* at(std::size_t i, std::size_t j) const {
    return static_cast<const char*>(data) + static_cast<std::ptrdiff_t>(i) * row_stride +
           static_cast<std::ptrdiff_t>(j) * col_stride;
  }
  /// Element (i, j) as a double (for floating types; integers are converted exactly up to 2^53).
  double real(std::size_t i, std::size_t j) const;
  /// Element (i, j) as an integer. `overflow` is set when an unsigned 64-bit value exceeds INT64_MAX.
  std::int64_t integer(std::size_t i, std::size_t j, bool& overflow) const;
};

/// A view of any dense Eigen matrix or map with direct memory access, in its own storage order.
/// Expressions (products, casts, ...) have no memory to view: call .eval() on them first.
template <class Derived>
ArrayView2D view_of(const Eigen::DenseBase<Derived>& m) {
  using Scalar = typename Derived::Scalar;
  static_assert(bool(Eigen::internal::traits<Derived>::Flags & Eigen::DirectAccessBit),
                "jndmesh::view_of needs a matrix with direct memory access (Matrix, Map, Ref, Block): "
                "call .eval() on an expression");
  ArrayView2D v;
  v.data = m.derived().data();
  v.type = scalar_type_of<Scalar>::value;
  v.rows = static_cast<std::size_t>(m.rows());
  v.cols = static_cast<std::size_t>(m.cols());
  const std::ptrdiff_t inner = m.derived().innerStride() * static_cast<std::ptrdiff_t>(sizeof(Scalar));
  const std::ptrdiff_t outer = m.derived().outerStride() * static_cast<std::ptrdiff_t>(sizeof(Scalar));
  if (Derived::IsRowMajor) {
    v.row_stride = outer;
    v.col_stride = inner;
  } else {
    v.row_stride = inner;
    v.col_stride = outer;
  }
  return v;
}

}  // namespace jndmesh
