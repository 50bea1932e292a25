#!/usr/bin/env python3
"""Blender's view of a glTF file sprig exported (issue 14), through PyPI's `bpy`.

    blender-check.py FILE.glb [--render SIZE] [--spp N] [--json OUT]

Imports FILE with Blender's own glTF importer (and sprig's add-on for
KHR_materials_diffuse_transmission, scripts/blender/) and reports what Blender sees:
mesh objects, triangles (each object's evaluated mesh, instances included), materials
and their diffuse transmission. With --render, renders the model with Cycles twice, lit
by a sun from the camera's side and then from behind (the camera looks at the front of
the model's mean surface normal, a black world around): the mean radiance of each image
and that normal, in the file's coordinates (Y up), so that sprig can be lit the same way.
"""

import argparse
import json
import math
import os
import sys

import bpy  # noqa: E402  (bpy first: it puts addon_utils and mathutils on the path)
import addon_utils  # noqa: E402
from mathutils import Vector  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def load(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sys.path.insert(0, os.path.join(HERE, "blender"))
    addon_utils.enable("sprig_diffuse_transmission", default_set=True)
    result = bpy.ops.import_scene.gltf(filepath=path)
    if "FINISHED" not in result:
        raise SystemExit(f"Blender could not import {path}: {result}")


def counts():
    depsgraph = bpy.context.evaluated_depsgraph_get()
    meshes, triangles = 0, 0
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type != "MESH":
            continue
        mesh = obj.evaluated_get(depsgraph).to_mesh()
        mesh.calc_loop_triangles()
        meshes += 1
        triangles += len(mesh.loop_triangles)
        obj.evaluated_get(depsgraph).to_mesh_clear()
    translucent = 0
    for m in bpy.data.materials:
        if m.node_tree and any(n.type == "BSDF_TRANSLUCENT" for n in m.node_tree.nodes):
            translucent += 1
    return {
        "meshes": meshes,
        "triangles": triangles,
        "materials": len(bpy.data.materials),
        "translucent_materials": translucent,
    }


def mean_normal():
    """The area-weighted mean face normal of all meshes, in world space (Blender Z up)."""
    total = Vector((0.0, 0.0, 0.0))
    lo = Vector((math.inf,) * 3)
    hi = Vector((-math.inf,) * 3)
    for obj in bpy.data.objects:
        if obj.type != "MESH":
            continue
        m = obj.matrix_world
        for poly in obj.data.polygons:
            total += (m.to_3x3() @ poly.normal) * poly.area
        for v in obj.data.vertices:
            p = m @ v.co
            lo = Vector(map(min, lo, p))
            hi = Vector(map(max, hi, p))
    return total.normalized(), (lo + hi) / 2, (hi - lo).length


def render(size, spp, sun_towards):
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = spp
    scene.cycles.use_denoising = False
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = True
    scene.view_settings.view_transform = "Standard"
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world
    sun = bpy.data.objects.get("sprig sun")
    if sun is None:
        data = bpy.data.lights.new("sprig sun", "SUN")
        data.energy = 3.0
        data.angle = math.radians(0.53)
        sun = bpy.data.objects.new("sprig sun", data)
        scene.collection.objects.link(sun)
    # A sun light shines along its −Z: its +Z points towards the sun.
    sun.rotation_euler = sun_towards.to_track_quat("Z", "Y").to_euler()
    out = os.path.join(bpy.app.tempdir or "/tmp", f"sprig-blender-{os.getpid()}.exr")
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(out)
    px = list(img.pixels)
    bpy.data.images.remove(img)
    os.remove(out)
    n = len(px) // 4
    return sum(px[i] + px[i + 1] + px[i + 2] for i in range(0, len(px), 4)) / (3 * n)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file")
    ap.add_argument("--render", type=int, metavar="SIZE")
    ap.add_argument("--spp", type=int, default=32)
    ap.add_argument("--json")
    args = ap.parse_args()
    load(os.path.abspath(args.file))
    report = counts()
    if args.render:
        normal, center, extent = mean_normal()
        cam_data = bpy.data.cameras.new("camera")
        cam_data.lens_unit = "FOV"
        cam_data.angle = math.radians(40)
        cam = bpy.data.objects.new("camera", cam_data)
        bpy.context.scene.collection.objects.link(cam)
        cam.location = center + normal * (1.6 * extent)
        cam.rotation_euler = (-normal).to_track_quat("-Z", "Y").to_euler()
        bpy.context.scene.camera = cam
        report["front"] = render(args.render, args.spp, normal)
        report["back"] = render(args.render, args.spp, -normal)
        # Blender's Z up is glTF's Y up: (x, y, z) Blender = (x, -z, y) glTF.
        report["normal"] = [normal.x, normal.z, -normal.y]
    text = json.dumps(report)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text)
    print(text)


if __name__ == "__main__":
    main()
