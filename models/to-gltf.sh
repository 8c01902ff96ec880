#!/usr/bin/env bash
# Converts the shipped OBJ models to binary glTF (.glb) beside them, with obj2gltf (npm; MTL
# Blinn–Phong materials become pbrMetallicRoughness, textures are embedded). The .glb files
# carry the terms of the OBJ they come from (README "Models").
#
#   models/to-gltf.sh          (needs node; fetches obj2gltf 3 through npx when absent)
set -euo pipefail
cd "$(dirname "$0")"
conv=${OBJ2GLTF:-npx --yes obj2gltf@3}
# Not the Cornell box: obj2gltf 3.2.0 writes its light's `Ke 17 12 4` as
# "emissiveFactor":[0,null,null], which is not glTF (illume refuses it: "invalid type: null").
for m in spot/spot_textured:spot/spot teapot/teapot suzanne/suzanne; do
    src=${m%%:*}
    dst=${m#*:}
    $conv -i "$src.obj" -o "$dst.glb"
    echo "$dst.glb $(stat -c %s "$dst.glb") bytes"
done
