#!/usr/bin/env python3
"""Writes the gltf fuzz target's seeds into fuzz/seeds/gltf: a quad as glTF (data URI) and GLB,
as a strip and a fan, with each KHR_lights_punctual type, a node hierarchy, an orthographic and
a perspective camera, a base-colour texture (a 2x2 PNG data URI) with alphaMode MASK, and a
double-sided unlit material.

    python3 fuzz/make-gltf-seeds.py
"""
import base64, json, os, struct, zlib

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "seeds", "gltf")
os.makedirs(out, exist_ok=True)

def quad(indices):
    b = b"".join(struct.pack("<3f", *p) for p in [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)])
    b += b"".join(struct.pack("<3f", 0, 0, 1) for _ in range(4))
    b += b"".join(struct.pack("<2f", *t) for t in [(0, 0), (1, 0), (1, 1), (0, 1)])
    b += b"".join(struct.pack("<H", i) for i in indices)
    while len(b) % 4:
        b += b"\0"
    return b

def png2x2():
    raw = b"".join(b"\0" + bytes(r) for r in [[255, 0, 0, 255, 0, 255, 0, 0], [0, 0, 255, 128, 255, 255, 255, 255]])
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))

def doc(indices, mode, material, lights, camera, extra_nodes=()):
    buf = quad(indices)
    d = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1] + [2 + i for i in range(len(extra_nodes))]}],
        "nodes": [{"mesh": 0, "rotation": [0, 0.2588, 0, 0.9659]},
                  {"camera": 0, "translation": [0, 0, 4]}] + list(extra_nodes),
        "cameras": [camera],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                    "indices": 3, "mode": mode, "material": 0}]}],
        "materials": [material],
        "buffers": [{"byteLength": len(buf)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 96, "byteLength": 32},
                        {"buffer": 0, "byteOffset": 128, "byteLength": 2 * len(indices)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                       "min": [-1, -1, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
                      {"bufferView": 3, "componentType": 5123, "count": len(indices), "type": "SCALAR"}],
    }
    if lights:
        d["extensionsUsed"] = ["KHR_lights_punctual"]
        d["extensions"] = {"KHR_lights_punctual": {"lights": lights}}
    return d, buf

def write_gltf(name, d, buf):
    d = json.loads(json.dumps(d))
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    with open(os.path.join(out, name), "w") as f:
        json.dump(d, f, separators=(",", ":"))

def write_glb(name, d, buf):
    j = json.dumps(d, separators=(",", ":")).encode()
    j += b" " * (-len(j) % 4)
    body = struct.pack("<I4s", len(j), b"JSON") + j + struct.pack("<I4s", len(buf), b"BIN\0") + buf
    with open(os.path.join(out, name), "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)

ortho = {"type": "orthographic", "orthographic": {"xmag": 1.5, "ymag": 1.5, "znear": 0.1, "zfar": 10}}
persp = {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}
pbr = {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.5, 0.3, 1], "metallicFactor": 0.3,
                                "roughnessFactor": 0.4}}
lights = [{"type": "point", "intensity": 5, "range": 6},
          {"type": "directional", "color": [1, 0.9, 0.8], "intensity": 2},
          {"type": "spot", "intensity": 8, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}]
light_nodes = [{"extensions": {"KHR_lights_punctual": {"light": i}}, "translation": [0.5 * i, 1, 2]}
               for i in range(3)]
tri = [0, 1, 2, 0, 2, 3]

d, b = doc(tri, 4, pbr, lights, persp, light_nodes)
write_gltf("quad-lights.gltf", d, b)
write_glb("quad-lights.glb", d, b)
d, b = doc([0, 1, 3, 2], 5, pbr, [], ortho)
write_gltf("strip.gltf", d, b)
d, b = doc([0, 1, 2, 3], 6, pbr, [], ortho,
           [{"children": [3], "translation": [1, 0, 0]}, {"mesh": 0, "scale": [0.5, 0.5, 0.5]}])
d["scenes"][0]["nodes"] = [0, 1, 2]  # node 3 is node 2's child, not a root
write_gltf("fan-hierarchy.gltf", d, b)
tex = dict(pbr, alphaMode="MASK", alphaCutoff=0.4, doubleSided=True)
tex["pbrMetallicRoughness"] = dict(pbr["pbrMetallicRoughness"], baseColorTexture={"index": 0})
d, b = doc(tri, 4, tex, lights[:1], persp, light_nodes[:1])
d["textures"] = [{"source": 0, "sampler": 0}]
d["samplers"] = [{"wrapS": 33071, "wrapT": 33071}]
d["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(png2x2()).decode()}]
write_gltf("textured-mask.gltf", d, b)
unlit = {"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.9, 0.4, 1]}, "doubleSided": True,
         "extensions": {"KHR_materials_unlit": {}}}
d, b = doc(tri, 4, unlit, [], ortho)
d["extensionsUsed"] = ["KHR_materials_unlit"]
write_gltf("unlit.gltf", d, b)
print("wrote", sorted(os.listdir(out)))
