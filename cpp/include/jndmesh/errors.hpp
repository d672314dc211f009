// Exceptions thrown by jndmesh. Every error is a jndmesh::Error (a std::runtime_error) whose message
// says what is wrong and where; the Python module maps each kind to a builtin exception class.
#pragma once

#include <stdexcept>
#include <string>

namespace jndmesh {

/// Base class of every exception jndmesh throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Input that has the wrong shape, type or content (NaN coordinates, empty or non-manifold mesh, ...).
/// Python: jndmesh.InputError, a ValueError.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// An index that points outside the array it refers to (a face naming a vertex that does not exist).
/// Python: jndmesh.InputIndexError, an IndexError.
class IndexOutOfRange : public Error {
 public:
  using Error::Error;
};

/// A file that cannot be opened, read, parsed or written (missing, truncated, unknown format).
/// Python: jndmesh.MeshIOError, an OSError.
class IOError : public Error {
 public:
  using Error::Error;
};

/// A request that would not fit in the memory this process can use (checked before allocating; see
/// memory.hpp). Python: jndmesh.OutOfMemoryError, a MemoryError.
class OutOfMemory : public Error {
 public:
  using Error::Error;
};

/// A long computation stopped because its progress callback asked it to.
/// Python: jndmesh.Cancelled (or the KeyboardInterrupt that caused it).
class Cancelled : public Error {
 public:
  using Error::Error;
};

}  // namespace jndmesh
