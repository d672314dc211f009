// Umbrella header: everything jndmesh offers. Each concept has its own header, named after it.
#pragma once

#include "jndmesh/adjacency.hpp"
#include "jndmesh/analyze.hpp"
#include "jndmesh/array_view.hpp"
#include "jndmesh/contrast.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/frequency.hpp"
#include "jndmesh/io.hpp"
#include "jndmesh/jnd.hpp"
#include "jndmesh/masking.hpp"
#include "jndmesh/mesh.hpp"
#include "jndmesh/normals.hpp"
#include "jndmesh/parallel.hpp"
#include "jndmesh/regularity.hpp"
#include "jndmesh/scene.hpp"
#include "jndmesh/version.hpp"
