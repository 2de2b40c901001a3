"""Diffusion tensors in the scene (issue 22 §2, Fig. 3): control ellipsoids from objects'
rotation × scale or from a .npy tensor field, the curve's ellipsoids as one mesh with a
fractional-anisotropy attribute its material reads, live, undo, save/reload. The tensors are read
back from the mesh's own vertices (an independent least-squares fit), not from the extension."""

import bpy
import mathutils
import numpy as np
import pytest

import manifolds as mf
from manifolds import tensors as tn

#: Mesh coordinates are float32: ellipsoids of size about 1 keep about 1e-7; fits over many
#: vertices a little more.
FLOAT32 = 1e-5


def control_objects(seed=5, count=4):
    """Empties turned and scaled unevenly (rotation × scale), named E.0, E.1, …, selected."""
    rng = np.random.default_rng(seed)
    objects = []
    for i in range(count):
        empty = bpy.data.objects.new(f"E.{i}", None)
        bpy.context.collection.objects.link(empty)
        empty.location = (2.0 * i, rng.normal(), 0.0)
        empty.rotation_euler = rng.uniform(-1, 1, 3)
        empty.scale = np.exp(0.6 * rng.normal(size=3))
        empty.select_set(True)
        objects.append(empty)
    bpy.context.view_layer.update()
    return objects


def expected_tensors(objects):
    """R S Rᵀ of each object, from its Blender rotation and scale."""
    out = []
    for obj in objects:
        rotation = np.array(obj.rotation_euler.to_matrix())
        out.append(rotation @ np.diag(obj.scale) @ rotation.T)
    return np.array(out)


def fitted_tensors(obj, count):
    """The tensors of the mesh's `count` ellipsoids: each vertex block fitted as centre + M u over
    the unit sphere (least squares), the tensor (M Mᵀ)^{1/2}; and the centres."""
    mesh = obj.data
    vertices = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", vertices)
    blocks = vertices.reshape(count, -1, 3)
    sphere, _ = tn.unit_sphere()
    design = np.hstack([sphere, np.ones((len(sphere), 1))])
    found, centres = [], []
    for block in blocks:
        solution, *_ = np.linalg.lstsq(design, block, rcond=None)
        linear = solution[:3].T
        u, sigma, _ = np.linalg.svd(linear)
        found.append((u * sigma) @ u.T)
        centres.append(solution[3])
    return np.array(found), np.array(centres)


def anisotropy(obj):
    attribute = obj.data.attributes[tn_attribute()]
    values = np.empty(len(attribute.data))
    attribute.data.foreach_get("value", values)
    return values


def tn_attribute():
    from bl_ext.user_default.manifold_bezier.operators import tensors as tensor_ops
    return tensor_ops.ATTRIBUTE


@pytest.mark.parametrize("segment", ('GEODESIC', 'RATIONAL'))
def test_ellipsoids_of_the_curve_are_the_engines_and_stay_positive_definite(scene, segment):
    objects = control_objects()
    assert bpy.ops.mbezier.add_tensor_curve(segment=segment, count=11) == {'FINISHED'}
    obj = bpy.context.active_object
    controls = obj.manifold_bezier_tensors.controls
    stored = np.array([c.tensor[:] for c in controls]).reshape(-1, 3, 3)
    assert np.abs(stored - expected_tensors(objects)).max() < 1e-6   # float32 settings
    fitted, centres = fitted_tensors(obj, 11)
    assert np.all(np.linalg.eigvalsh(fitted)[:, 0] > 0)
    engine, along = tn.tensor_curve(expected_tensors(objects), np.array([o.location[:] for o in objects]), 11, segment)
    assert np.abs(fitted - engine).max() < FLOAT32 * np.abs(engine).max()
    assert np.abs(centres - along).max() < FLOAT32 * 10
    t = np.linspace(0, 1, 11)
    log_dets = np.log(np.linalg.det(expected_tensors(objects)))
    geometric = mf.bernstein_basis(3, t) @ log_dets                 # det follows the geodesic
    gap = np.abs(np.log(np.linalg.det(fitted)) - geometric).max()
    assert gap < 1e-4 if segment == 'GEODESIC' else gap > 1e-2
    values = anisotropy(obj).reshape(11, -1)
    assert np.all(values == values[:, :1])                          # one value per ellipsoid
    assert np.abs(values[:, 0] - tn.fractional_anisotropy(engine)).max() < 1e-6


def test_the_material_reads_the_anisotropy_attribute(scene):
    control_objects()
    assert bpy.ops.mbezier.add_tensor_curve() == {'FINISHED'}
    material = bpy.context.active_object.data.materials[0]
    nodes = material.node_tree.nodes
    attribute = next(node for node in nodes if node.type == 'ATTRIBUTE')
    assert attribute.attribute_name == tn_attribute()
    ramp = attribute.outputs["Fac"].links[0].to_node
    assert ramp.type == 'VALTORGB'
    assert ramp.outputs["Color"].links[0].to_node.type == 'BSDF_PRINCIPLED'


def test_moving_or_scaling_a_control_rebuilds(scene):
    objects = control_objects()
    assert bpy.ops.mbezier.add_tensor_curve(count=5) == {'FINISHED'}
    obj = bpy.context.active_object
    objects[3].scale = (3.0, 0.4, 0.4)
    objects[3].location.z = 2.0
    bpy.context.view_layer.update()
    fitted, centres = fitted_tensors(obj, 5)
    assert np.abs(fitted[-1] - expected_tensors(objects)[-1]).max() < FLOAT32 * 3
    assert centres[-1, 2] == pytest.approx(2.0, abs=FLOAT32)
    objects[1].scale = (1.0, 0.0, 1.0)                                # flat: refused, the last mesh stays
    bpy.context.view_layer.update()
    assert "a scale of 0 along some axis" in obj.manifold_bezier_tensors.status
    assert np.abs(fitted_tensors(obj, 5)[0] - fitted).max() == 0
    obj.manifold_bezier_tensors.count = 7                            # settings rebuild (still refused)
    objects[1].scale = (1.0, 0.5, 1.0)
    bpy.context.view_layer.update()
    assert obj.manifold_bezier_tensors.status == "" and len(obj.data.vertices) == 7 * len(tn.unit_sphere()[0])


def test_a_bezier_through_chosen_tensors_of_a_field(scene, tmp_path):
    rng = np.random.default_rng(8)
    rotations = mf.Rotations().random(rng, 20)
    field = (rotations * (1e-3 * np.exp(0.5 * rng.normal(size=(20, 1, 3))))) @ np.swapaxes(rotations, 1, 2)
    path = str(tmp_path / "field.npy")
    np.save(path, field)
    assert bpy.ops.mbezier.add_tensor_curve(source='FILE', filepath=path, indices="3, 7 12,19", count=9,
                                            evaluation='INTERPOLATE', spacing=2.0) == {'FINISHED'}
    obj = bpy.context.active_object
    settings = obj.manifold_bezier_tensors
    size = settings.size
    fitted, centres = fitted_tensors(obj, 9)
    chosen = field[[3, 7, 12, 19]]
    engine, _ = tn.tensor_curve(chosen, np.zeros((4, 3)), 9, 'GEODESIC', 'INTERPOLATE')
    assert np.abs(fitted / size - engine).max() < FLOAT32 * np.abs(engine).max()
    assert np.abs(fitted[[0, -1]] / size - chosen[[0, -1]]).max() < FLOAT32 * np.abs(chosen).max()
    assert np.abs(centres[:, 0] - np.linspace(0, 6, 9)).max() < 1e-4      # Aitken of evenly spaced centres
    assert np.linalg.eigvalsh(fitted).max() == pytest.approx(0.9, rel=0.3)   # drawn to fit the spacing
    for indices, message in (("3, 20", r"must lie in 0 … 19"), ("3", "choose two or more"),
                             ("a, b", "expected whole numbers")):
        with pytest.raises(RuntimeError, match=message):
            bpy.ops.mbezier.add_tensor_curve(source='FILE', filepath=path, indices=indices)
    np.save(str(tmp_path / "flat.npy"), field.reshape(20, 9))
    before = set(bpy.data.objects)
    with pytest.raises(RuntimeError, match="expected an N × 3 × 3 array"):
        bpy.ops.mbezier.add_tensor_curve(source='FILE', filepath=str(tmp_path / "flat.npy"))
    assert set(bpy.data.objects) == before


def test_errors_undo_and_save_reload(scene, undo, tmp_path):
    bpy.ops.mesh.primitive_cube_add('EXEC_DEFAULT', True)
    with pytest.raises(RuntimeError, match="select two or more objects as control ellipsoids"):
        bpy.ops.mbezier.add_tensor_curve()
    objects = control_objects()
    bpy.context.view_layer.objects.active = objects[0]
    bpy.data.objects["Cube"].select_set(False)
    bpy.ops.ed.undo_push(message="ellipsoids")
    assert bpy.ops.mbezier.add_tensor_curve('EXEC_DEFAULT', True, count=4) == {'FINISHED'}
    name = bpy.context.active_object.name
    with undo():
        bpy.ops.ed.undo()
        assert name not in bpy.data.objects
        bpy.ops.ed.redo()
    obj = bpy.data.objects[name]
    assert obj.manifold_bezier_tensors.kind == 'TENSORS'
    path = str(tmp_path / "tensors.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    assert len(obj.manifold_bezier_tensors.controls) == 4 and tn_attribute() in obj.data.attributes
    bpy.data.objects["E.0"].rotation_euler = mathutils.Euler((0.0, 0.0, 0.0))
    bpy.data.objects["E.0"].scale = (2.0, 1.0, 1.0)
    bpy.context.view_layer.update()                                     # still live after reload
    assert np.abs(fitted_tensors(obj, 4)[0][0] - np.diag([2.0, 1.0, 1.0])).max() < FLOAT32 * 2


def test_the_tensor_panel_draws_its_settings(addon, scene):
    from test_plain_words import Layout
    control_objects()
    panel = addon.ui.panels.VIEW3D_PT_manifold_bezier_tensors
    assert bpy.ops.mbezier.add_tensor_curve() == {'FINISHED'}
    bpy.context.active_object.manifold_bezier_tensors.status = "a status to show"
    assert panel.poll(bpy.context)
    fake = type("Panel", (), {"layout": Layout()})()
    panel.draw(fake, bpy.context)
    drawn = fake.layout.drawn
    assert {"segment", "evaluation", "count", "size"} <= set(drawn)
    assert "4 control ellipsoids, 4 following objects" in drawn
    assert "a status to show" in " ".join(text for text in drawn if isinstance(text, str))
    main = type("Panel", (), {"layout": Layout()})()
    addon.ui.panels.VIEW3D_PT_manifold_bezier.draw(main, bpy.context)
    assert "mbezier.add_tensor_curve" in main.layout.drawn and "mbezier.bake_motion" in main.layout.drawn
