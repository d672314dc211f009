#!/usr/bin/env bash
# Regenerate docs/gallery/*.png (docs/gallery.md shows them): for the bundled sample mesh and two shared
# real meshes, the contrast, regularity and JND maps, the mesh quantized at its optimal level and one bit
# below, and the adaptive subdivision result. Every picture comes from a jndmesh command printed here.
#   bash scripts/make_gallery.sh            (needs .venv with jndmesh; meshes from $JNDMESH_MESHES)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="${JNDMESH_VENV:-$ROOT/.venv}/bin"
MESHES="${JNDMESH_MESHES:-$ROOT/../shared/meshes}"
OUT="$ROOT/docs/gallery"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$OUT"
SIZE=(--width 480 --height 360)
run() { echo "+ jndmesh $*" | sed "s|$ROOT/||g; s|$MESHES|\$JNDMESH_MESHES|g; s|$TMP|tmp|g" >&2; "$BIN/jndmesh" "$@"; }

for spec in "spot:" "bunny_3301:$MESHES/bunny_3301.ply" "bunny_35947:$MESHES/bunny_35947.ply"; do
  name="${spec%%:*}"; mesh="${spec#*:}"
  args=(); [[ -n "$mesh" ]] && args=("$mesh")
  run render "${args[@]}" --values normalized_contrast "${SIZE[@]}" --out "$OUT/${name}_contrast.png" >/dev/null
  run render "${args[@]}" --values regularity "${SIZE[@]}" --out "$OUT/${name}_regularity.png" >/dev/null
  run render "${args[@]}" --values jnd "${SIZE[@]}" --out "$OUT/${name}_jnd.png" >/dev/null
  bits=$(run quantize "${args[@]}" --lights scene --json | "$BIN/python" -c 'import json,sys; print(json.load(sys.stdin)["bits"])')
  for b in "$bits" "$((bits - 1))"; do
    run quantize "${args[@]}" --lights scene --bits "$b" --out "$TMP/${name}_q$b.ply" >/dev/null
    run render "$TMP/${name}_q$b.ply" "${SIZE[@]}" --out "$OUT/${name}_quantized_${b}bits.png" >/dev/null
  done
  echo "$name: optimal level $bits bits (scene light)"
  # The subdivision is shaded with the normals Phong tessellation carried (not recomputed): Python.
  echo "+ python: adaptive_subdivide(mesh, max_faces=max(60000, 3 F)) rendered with Subdivision.normals"
  "$BIN/python" - "$name" "$mesh" "$OUT" <<'PY'
import sys
import jndmesh
name, path, out = sys.argv[1], sys.argv[2], sys.argv[3]
mesh = jndmesh.Mesh.load(path) if path else jndmesh.Mesh.load(jndmesh.data.sample_mesh_path())
s = jndmesh.adaptive_subdivide(mesh, max_faces=max(60000, 3 * mesh.n_faces))
camera = jndmesh.Scene().camera.fit(mesh)  # the input's camera: the refined mesh's box differs a little
jndmesh.render(s.mesh, jndmesh.Scene(camera=camera), normals=s.normals, width=480, height=360,
               path=f"{out}/{name}_subdivided.png")
print(f"{name}: subdivided {mesh.n_faces} -> {s.mesh.n_faces} faces")
PY
done
