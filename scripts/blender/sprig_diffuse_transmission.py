"""A Blender add-on: KHR_materials_diffuse_transmission for Blender's glTF importer.

Blender 5.0's glTF importer reads no diffuse transmission, so translucent leaves and
petals that sprig exports come in opaque and a leaf lit from behind is dark. This add-on
hooks the importer (its `glTF2ImportUserExtension` interface) and gives each material
with the extension what the extension says: a mix, by `diffuseTransmissionFactor`, of
the imported Principled BSDF and a Translucent BSDF of `diffuseTransmissionColorFactor`
(times its texture, where there is one). The Principled BSDF's specular is mixed down by
the same factor, a small difference from the extension, which keeps the specular whole.

Install: Edit > Preferences > Add-ons > Install from Disk (this file), or in a script:
`sys.path.insert(0, FOLDER); addon_utils.enable("sprig_diffuse_transmission")`.
"""

bl_info = {
    "name": "sprig: glTF diffuse transmission",
    "author": "sprig",
    "version": (1, 0, 0),
    "blender": (4, 2, 0),
    "location": "File > Import > glTF 2.0",
    "description": "Reads KHR_materials_diffuse_transmission (translucent leaves) from glTF files",
    "category": "Import-Export",
}

EXTENSION = "KHR_materials_diffuse_transmission"


class glTF2ImportUserExtension:
    def __init__(self):
        from io_scene_gltf2.io.com.gltf2_io_extensions import Extension

        self.extensions = [Extension(name=EXTENSION, extension={}, required=False)]

    def gather_import_material_after_hook(self, gltf_material, vertex_color, blender_mat, gltf):
        ext = (gltf_material.extensions or {}).get(EXTENSION)
        if ext is None or blender_mat.node_tree is None:
            return
        factor = float(ext.get("diffuseTransmissionFactor", 0.0))
        color = list(ext.get("diffuseTransmissionColorFactor", [1.0, 1.0, 1.0]))
        if factor <= 0.0:
            return
        tree = blender_mat.node_tree
        out = next((n for n in tree.nodes if n.type == "OUTPUT_MATERIAL"), None)
        if out is None or not out.inputs["Surface"].is_linked:
            return
        surface = out.inputs["Surface"].links[0].from_socket
        translucent = tree.nodes.new("ShaderNodeBsdfTranslucent")
        translucent.inputs["Color"].default_value = color + [1.0]
        texture = ext.get("diffuseTransmissionColorTexture")
        if texture is not None:
            _link_texture(gltf, tree, texture, color, translucent.inputs["Color"])
        mix = tree.nodes.new("ShaderNodeMixShader")
        mix.inputs["Fac"].default_value = min(max(factor, 0.0), 1.0)
        tree.links.new(surface, mix.inputs[1])
        tree.links.new(translucent.outputs["BSDF"], mix.inputs[2])
        tree.links.new(mix.outputs["Shader"], out.inputs["Surface"])
        translucent.location = (out.location[0] - 200, out.location[1] - 250)
        mix.location = (out.location[0] - 100, out.location[1])
        out.location = (out.location[0] + 150, out.location[1])


def _link_texture(gltf, tree, info, color, socket):
    """The transmission colour's texture × its factor (the first uv set only)."""
    import bpy

    index = info.get("index")
    try:
        source = gltf.data.textures[index].source
        image = bpy.data.images[gltf.data.images[source].blender_image_name]
    except (IndexError, KeyError, TypeError, AttributeError):
        return
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = image
    scale = tree.nodes.new("ShaderNodeMix")
    scale.data_type = "RGBA"
    scale.blend_type = "MULTIPLY"
    scale.inputs["Factor"].default_value = 1.0
    scale.inputs["A"].default_value = color + [1.0]
    tree.links.new(node.outputs["Color"], scale.inputs["B"])
    tree.links.new(scale.outputs["Result"], socket)


def register():
    pass


def unregister():
    pass
