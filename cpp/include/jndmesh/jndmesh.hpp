// Umbrella header: everything jndmesh offers. Each concept has its own header, named after it.
#pragma once

#include "jndmesh/adjacency.hpp"
#include "jndmesh/array_view.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/io.hpp"
#include "jndmesh/mesh.hpp"
#include "jndmesh/normals.hpp"
#include "jndmesh/parallel.hpp"
#include "jndmesh/version.hpp"
