"""Diffusion tensors as ellipsoids (Fig. 3, Examples 4 and 18): control ellipsoids from selected
objects (their rotation × scale, live) or from chosen tensors of a .npy tensor field, and the
curve between them as one mesh of ellipsoids with a fractional-anisotropy attribute that its
material reads."""

import bpy
import numpy as np
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty

from .. import manifolds
from ..manifolds import tensors
from .blender_io import add_object, follower, write_polygons

ATTRIBUTE = "fractional_anisotropy"
MATERIAL = "Fractional Anisotropy"
SOURCE_ITEMS = (
    ('OBJECTS', "Selected Objects", "The selected objects, in the order of their names: each one's rotation "
                                    "and scale is an ellipsoid (moving one updates the curve)"),
    ('FILE', "Tensor Field File", "Chosen tensors of an N × 3 × 3 array saved with numpy (.npy)"),
)
SEGMENT_ITEMS = (
    ('GEODESIC', "Affine-Invariant", "The affine-invariant geodesic of tensors (Example 18): determinants "
                                     "interpolate geometrically"),
    ('RATIONAL', "Harmonic", "The rational form of Example 4, the matrix harmonic mean"),
)
EVALUATION_ITEMS = (
    ('BEZIER', "Bézier", "A Bézier curve of the control ellipsoids: through the first and last"),
    ('INTERPOLATE', "Interpolate", "Through every control ellipsoid (Aitken's algorithm)"),
)


def parse_indices(text):
    """'0, 4, 9' (commas or spaces) as a list of ints; a ManifoldError saying what is wrong."""
    parts = text.replace(",", " ").split()
    try:
        return [int(part) for part in parts]
    except ValueError:
        raise manifolds.ManifoldError(f"tensor indices: expected whole numbers such as 0, 4, 9, got {text!r}") \
            from None


def object_tensors(objects):
    """(tensors (k, 3, 3), centres (k, 3)) of objects' world transforms (rotation × scale)."""
    matrices = np.array([np.array(obj.matrix_world) for obj in objects], dtype=np.float64).reshape(-1, 4, 4)
    names = "control ellipsoids (" + ", ".join(obj.name for obj in objects) + ")"
    return tensors.tensors_of_maps(matrices[:, :3, :3], names), matrices[:, :3, 3]


def fa_material():
    """The material colouring ellipsoids by the fractional_anisotropy attribute (blue round,
    red long), made once."""
    material = bpy.data.materials.get(MATERIAL)
    if material is not None:
        return material
    material = bpy.data.materials.new(MATERIAL)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    shader = next(node for node in nodes if node.type == 'BSDF_PRINCIPLED')
    attribute = nodes.new('ShaderNodeAttribute')
    attribute.attribute_type, attribute.attribute_name = 'GEOMETRY', ATTRIBUTE
    ramp = nodes.new('ShaderNodeValToRGB')
    ramp.color_ramp.elements[0].color = (0.1, 0.3, 0.9, 1.0)
    ramp.color_ramp.elements[1].color = (0.9, 0.2, 0.1, 1.0)
    links.new(attribute.outputs["Fac"], ramp.inputs["Fac"])
    links.new(ramp.outputs["Color"], shader.inputs["Base Color"])
    return material


def gather(settings):
    """(tensors, centres) from the settings, refreshed from followed objects."""
    followed = [c for c in settings.controls if c.source is not None]
    if followed:
        found, centres = object_tensors([c.source for c in followed])
        for control, tensor, centre in zip(followed, found, centres):
            control.tensor, control.centre = tensor.ravel(), centre
    stored = np.array([c.tensor[:] for c in settings.controls], dtype=np.float64).reshape(-1, 3, 3)
    return stored, np.array([c.centre[:] for c in settings.controls], dtype=np.float64).reshape(-1, 3)


def rebuild(obj):
    """Rebuild the ellipsoids of a tensor curve from its settings; returns an error text (kept in
    settings.status) or "". The last good mesh stays on failure."""
    settings = obj.manifold_bezier_tensors
    if settings.kind == 'NONE' or settings.building or obj.type != 'MESH':
        return ""
    settings.building = True
    try:
        controls, centres = gather(settings)
        curve, along = tensors.tensor_curve(controls, centres, settings.count, settings.segment, settings.evaluation)
        vertices, faces, anisotropy = tensors.ellipsoid_mesh(curve, along, settings.size)
    except manifolds.ManifoldError as error:
        settings.status = str(error)
        return settings.status
    finally:
        settings.building = False
    mesh = obj.data
    write_polygons(mesh, vertices, faces)
    attribute = mesh.attributes.get(ATTRIBUTE) or mesh.attributes.new(ATTRIBUTE, 'FLOAT', 'POINT')
    attribute.data.foreach_set("value", anisotropy)
    if not mesh.materials:
        mesh.materials.append(fa_material())
    settings.status = ""
    return ""


class MBEZIER_OT_add_tensor_curve(bpy.types.Operator):
    bl_idname = "mbezier.add_tensor_curve"
    bl_label = "Tensor Ellipsoids"
    bl_description = ("Add the curve of diffusion tensors between control ellipsoids (the selected objects' "
                      "rotation and scale, or chosen tensors of a .npy field), as ellipsoids coloured by "
                      "fractional anisotropy")
    bl_options = {'REGISTER', 'UNDO'}

    source: EnumProperty(name="Control Ellipsoids", items=SOURCE_ITEMS, default='OBJECTS',
                         description="Where the control tensors come from")
    filepath: StringProperty(name="Tensor Field", subtype='FILE_PATH',
                             description="An N × 3 × 3 array of symmetric positive definite tensors (.npy)")
    indices: StringProperty(name="Tensors", default="0, 1, 2, 3",
                            description="Which tensors of the field are control points, by index, in order")
    spacing: FloatProperty(name="Spacing", default=2.0, min=1e-6, subtype='DISTANCE',
                           description="Distance between the chosen tensors of a field, along X")
    segment: EnumProperty(name="Segment", items=SEGMENT_ITEMS, default='GEODESIC',
                          description="How the curve goes from tensor to tensor")
    evaluation: EnumProperty(name="Evaluation", items=EVALUATION_ITEMS, default='BEZIER',
                             description="Which curve of the control tensors")
    count: IntProperty(name="Ellipsoids", default=9, min=2, soft_max=100, max=10000,
                       description="Ellipsoids along the curve")

    def invoke(self, context, event):
        if self.source == 'FILE' and not self.filepath:
            context.window_manager.fileselect_add(self)
            return {'RUNNING_MODAL'}
        return self.execute(context)

    def controls(self, context):
        """(tensors, centres, sources, size) of the control ellipsoids."""
        if self.source == 'OBJECTS':
            sources = sorted(context.selected_objects, key=lambda obj: obj.name)
            if len(sources) < 2:
                raise manifolds.ManifoldError("select two or more objects as control ellipsoids (their rotation "
                                              "and scale make each one)")
            found, centres = object_tensors(sources)
            return found, centres, sources, 1.0
        field = tensors.read_field(bpy.path.abspath(self.filepath))
        chosen = tensors.chosen(field, parse_indices(self.indices))
        centres = np.zeros((len(chosen), 3))
        centres[:, 0] = self.spacing * np.arange(len(chosen))
        # a field's tensors (e.g. diffusivities of 1e-3 mm²/s) drawn at a size the spacing holds
        size = 0.45 * self.spacing / np.linalg.eigvalsh(chosen).max()
        return chosen, centres, None, size

    def execute(self, context):
        try:
            found, centres, sources, size = self.controls(context)
            tensors.tensor_curve(found, centres, self.count, self.segment, self.evaluation)   # fails before adding
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        obj = add_object(context, "Tensor Curve", bpy.data.meshes.new("Tensor Curve"))
        settings = obj.manifold_bezier_tensors
        settings.building = True
        try:
            for option in ("segment", "evaluation", "count"):
                setattr(settings, option, getattr(self, option))
            settings.size = size
            settings.filepath = self.filepath if self.source == 'FILE' else ""
            for i in range(len(found)):
                control = settings.controls.add()
                control.tensor, control.centre = found[i].ravel(), centres[i]
                control.source = sources[i] if sources else None
            settings.kind = 'TENSORS'
        finally:
            settings.building = False
        error = rebuild(obj)
        if error:
            self.report({'ERROR'}, error)
            return {'CANCELLED'}
        return {'FINISHED'}


classes = (MBEZIER_OT_add_tensor_curve,)


#: Rebuild the tensor curves whose control objects moved, turned or scaled (a depsgraph handler).
follow_ellipsoids = follower("manifold_bezier_tensors", rebuild)
