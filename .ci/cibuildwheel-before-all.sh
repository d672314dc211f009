#!/usr/bin/env bash
# cibuildwheel's before-all on a manylinux_2_28 image (AlmaLinux 8): Eigen and OpenMesh from source, the
# versions the Debian build uses, installed into /usr/local for the wheel's CMake to find. Not run on the
# development machine (no containers, no network there): see README, "Wheels and licences".
set -euo pipefail
EIGEN=3.4.0
OPENMESH=9.0
work=$(mktemp -d)
cd "$work"
curl -fsSL "https://gitlab.com/libeigen/eigen/-/archive/${EIGEN}/eigen-${EIGEN}.tar.gz" | tar xz
cmake -S "eigen-${EIGEN}" -B eigen-build -DCMAKE_INSTALL_PREFIX=/usr/local -DBUILD_TESTING=OFF
cmake --install eigen-build
curl -fsSL "https://www.graphics.rwth-aachen.de/media/openmesh_static/Releases/${OPENMESH}/OpenMesh-${OPENMESH}.0.tar.gz" | tar xz
cmake -S "OpenMesh-${OPENMESH}.0" -B openmesh-build -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr/local \
  -DBUILD_APPS=OFF -DOPENMESH_DOCS=OFF -DOPENMESH_BUILD_UNIT_TESTS=OFF
cmake --build openmesh-build -j "$(nproc)"
cmake --install openmesh-build
