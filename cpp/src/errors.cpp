// The exception classes are header-only; this unit anchors their vtables in the library so that a
// jndmesh::Error thrown in libjndmesh can be caught by type in any program that links it.
#include "jndmesh/errors.hpp"
