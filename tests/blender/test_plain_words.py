"""Issue 18 §5, plain words: every operator, property and preference of the extension has a
description, each one line (Blender shows a line break in a tooltip as it is), its choices too;
error messages name the vertex numbers an artist finds in the mesh."""

import re
from types import SimpleNamespace

import bpy
import pytest
import sandbox

from test_mesh_curve_ops import activate, fails
from scene_helpers import add_empties


def described(addon):
    """(what, description) of every operator, operator property, property group property and
    preference the extension registers, and of each choice of its enums."""
    found = []
    structs = []
    for cls in addon.operators.classes:
        if not issubclass(cls, bpy.types.Operator):
            continue
        rna = getattr(getattr(bpy.ops, cls.bl_idname.split(".")[0]), cls.bl_idname.split(".")[1]).get_rna_type()
        found.append((cls.bl_idname, rna.description))
        structs.append((cls.bl_idname, rna))
    for cls in (addon.ui.properties.classes + addon.ui.motion_properties.classes
                + addon.ui.tensor_properties.classes + addon.ui.drawing_properties.classes
                + addon.operators.classes):
        if issubclass(cls, bpy.types.PropertyGroup):
            structs.append((cls.__name__, cls.bl_rna))
    structs.append(("preferences", bpy.context.preferences.addons[sandbox.MODULE].preferences.bl_rna))
    for owner, rna in structs:
        for prop in rna.properties:
            if prop.identifier in {"rna_type", "name", "bl_idname"} or prop.is_hidden:
                continue
            found.append((f"{owner}.{prop.identifier}", prop.description))
            if prop.type == 'ENUM':
                found.extend((f"{owner}.{prop.identifier}.{item.identifier}", item.description)
                             for item in prop.enum_items)
    return found


def test_every_tooltip_is_a_described_single_line(addon):
    found = described(addon)
    assert len(found) > 120
    missing = [what for what, text in found if not text.strip()]
    broken = [what for what, text in found if "\n" in text]
    assert missing == [], "; ".join(missing)
    assert broken == [], "; ".join(broken)


def test_descriptions_say_it_in_words_first(addon):
    """The paper's names and formulas come in parentheses at most: no description starts with
    one, and no Greek letter or exp/log formula stands outside parentheses."""
    for what, text in described(addon):
        outside = re.sub(r"\([^()]*\)", "", text)
        assert not re.search(r"[ΦΨ]|exp\(|log\(|Φ_t", outside), (what, text)


def test_errors_name_the_vertices_of_the_mesh_itself(scene):
    """A non-manifold edge under a Subdivision modifier: the error names the mesh's own vertex and
    says the other is one the modifier added, rather than citing evaluated numbers alone."""
    vertices = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)]
    mesh = bpy.data.meshes.new("fin")
    mesh.from_pydata(vertices, [], [(0, 1, 2), (1, 0, 3), (0, 1, 4)])       # three faces on edge 0–1
    obj = bpy.data.objects.new("fin", mesh)
    bpy.context.collection.objects.link(obj)
    obj.modifiers.new("Subdivision", 'SUBSURF').levels = 1
    add_empties([(0.2, 0.5, 0), (0.2, -0.5, 0)])
    activate(obj)
    for name in ("Empty.000", "Empty.001"):
        bpy.data.objects[name].select_set(True)
    with pytest.raises(RuntimeError) as raised:
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True)
    message = str(raised.value)
    assert "non-manifold edge" in message and "which the modifiers added (it is not in the mesh itself)" in message
    cited = [int(n) for n in re.findall(r"vertices? (\d+)", message)]
    assert cited and all(n in (0, 1) for n in cited)                        # the fin's own edge
    obj.modifiers.clear()
    fails(r"non-manifold edge between vertices 0 and 1,")


class Layout:
    """A stand-in for a UILayout that takes any call and records the labels and properties drawn."""

    def __init__(self, drawn=None):
        self.drawn = [] if drawn is None else drawn
        self.use_property_split = False
        self.enabled = True

    def __getattr__(self, name):
        def call(*args, **kwargs):
            if name == "label":
                self.drawn.append(kwargs.get("text", ""))
            elif name in {"prop", "prop_enum"}:
                owner, attribute = args[0], args[1]
                assert hasattr(owner, attribute), attribute                     # a property that exists
                self.drawn.append(attribute)
            elif name == "operator":
                assert hasattr(getattr(bpy.ops, args[0].split(".")[0]), args[0].split(".")[1]), args[0]
                self.drawn.append(args[0])
            return Layout(self.drawn)
        return call


def test_panels_and_redo_panels_draw(addon, scene):
    """Every panel, the preferences and the operators' redo panels draw without error for each kind
    of object (background Blender draws no UI; their draw functions run here on a stand-in)."""
    from test_mesh_curve_ops import add_curve
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3)
    ball = bpy.context.active_object
    add_empties([(1.1, 0.2, 0.1), (0.2, 1.1, 0.1), (-0.5, 0.9, 0.3)])
    activate(ball)
    for name in ("Empty.000", "Empty.001", "Empty.002"):
        bpy.data.objects[name].select_set(True)
    curve = add_curve(samples=9)
    curve.manifold_bezier.mirror = {'Y'}
    twin = next(o for o in bpy.data.objects if o.type == 'CURVE' and o.manifold_bezier.mirror_of == curve)
    curve.manifold_bezier.status = "a status long enough to be wrapped over several lines of the sidebar, as some are"
    assert bpy.ops.mbezier.add_sphere_curve('EXEC_DEFAULT', True) == {'FINISHED'}
    sphere_curve = bpy.context.active_object
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='RULED') == {'FINISHED'}
    surface = bpy.context.active_object
    panels = addon.ui.panels
    for obj in (curve, twin, sphere_curve, surface, ball):
        activate(obj)
        for panel in panels.classes:
            if getattr(panel, "poll", None) is None or panel.poll(bpy.context):
                fake = type("Panel", (), {"layout": Layout()})()
                panel.draw(fake, bpy.context)
                if hasattr(panel, "draw_header"):
                    panel.draw_header(fake, bpy.context)
                assert fake.layout.drawn
    activate(twin)
    fake = type("Panel", (), {"layout": Layout()})()
    panels.VIEW3D_PT_manifold_bezier.draw(fake, bpy.context)
    assert any("Mirror of" in text for text in fake.layout.drawn if isinstance(text, str))
    preferences = bpy.context.preferences.addons[sandbox.MODULE].preferences
    fake = type("Preferences", (), {"layout": Layout(), **{name: getattr(preferences, name) for name in
                                                           preferences.bl_rna.properties.keys() if name != "rna_type"}})()
    addon.ui.preferences.MBezierPreferences.draw(fake, bpy.context)
    assert "show_control_polygon" in fake.layout.drawn and "default_mesh_evaluation" in fake.layout.drawn
    for operator in (addon.operators.mesh_curves.MBEZIER_OT_add_mesh_curve, addon.operators.surfaces.MBEZIER_OT_add_surface):
        for kind in ('CANAL', 'RULED', 'DEVELOPABLE'):
            rna = getattr(bpy.ops.mbezier, operator.bl_idname.split(".")[1]).get_rna_type()
            values = {name: prop.default for name, prop in rna.properties.items()
                      if name != "rna_type" and prop.type in {'INT', 'FLOAT', 'BOOLEAN', 'ENUM', 'STRING'}
                      and not getattr(prop, "is_array", False)}
            values.update(kind=kind, layout='C1', geodesic='STRAIGHTEST')
            # its `layout` the UI layout, as the struct gives it; its options, `layout` among them, apart
            fake = type("Operator", (), {"layout": Layout(), "properties": SimpleNamespace(**values)})()
            operator.draw(fake, bpy.context)
            assert fake.layout.drawn
