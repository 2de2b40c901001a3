"""Manifold Bézier for Python scripts: curves on meshes, surfaces, and rebuilding what a file holds.

    from bl_ext.user_default.manifold_bezier import api      # the extension as Blender installs it

    curve = api.curve_on_mesh(bpy.data.objects["Bunny"], [120, 4051, 3300, 77], geodesic='SHORTEST')
    tube = api.surface('CANAL', controls=[empty_a, empty_b, empty_c], radius=0.1)
    for result in api.rebuild():
        print(result)

Every call runs the extension's own operator, so it checks its input as the panel does, makes one
undo step and leaves a live object that updates when its mesh or empties change. Positions are in
world space. Bad input raises `manifolds.ManifoldError` (a ValueError) with the operator's message.
"""

from dataclasses import dataclass

import bpy
import numpy as np

from . import manifolds
from .operators import fcurves, live, motions, sphere_curves, surfaces, tensors
from .operators.blender_io import read_vectors, to_local
from .operators.curve_state import is_live
from .operators.implicit_reading import is_target
from .operators.mesh_reading import read_geometry
from .operators.mesh_curves import GEODESIC_ITEMS, LAYOUT_ITEMS
from .operators.sphere_curves import EVALUATION_ITEMS
from .operators.surfaces import KIND_ITEMS

GEODESICS = tuple(item[0] for item in GEODESIC_ITEMS)
EVALUATIONS = tuple(item[0] for item in EVALUATION_ITEMS)
LAYOUTS = tuple(item[0] for item in LAYOUT_ITEMS)
SURFACE_KINDS = tuple(item[0] for item in KIND_ITEMS)
#: The options curve_on_mesh takes, as the operator and the panel name them.
CURVE_OPTIONS = ("geodesic", "evaluation", "samples", "depth", "layout", "degree", "cyclic", "offset",
                 "bevel_depth")


def _run(operator, override, **options):
    """Run an operator of the extension under a context override; its error report as a ManifoldError.
    Returns the objects it added."""
    before = set(bpy.data.objects)
    try:
        with bpy.context.temp_override(**override):
            result = operator('EXEC_DEFAULT', True, **options)     # True: an undo step, as from the menu
    except RuntimeError as error:            # the operator's self.report({'ERROR'}, ...)
        raise manifolds.ManifoldError(str(error).removeprefix("Error: ").strip()) from None
    except TypeError as error:               # an option of the wrong type or an unknown choice
        raise manifolds.ManifoldError(str(error)) from None
    if 'FINISHED' not in result:
        raise manifolds.ManifoldError(f"{operator.idname_py()} did not finish ({', '.join(result)})")
    return [obj for obj in bpy.data.objects if obj not in before]


def _choice(name, value, choices):
    if value not in choices:
        raise manifolds.ManifoldError(f"{name}: expected one of {', '.join(choices)}, got {value!r}")


def _picked(mesh, controls):
    """The operator's picked vertices or picked points (local positions) from vertex indices or world
    positions."""
    if len(controls) < 2:
        raise manifolds.ManifoldError(f"controls: a curve needs at least two control points, got {len(controls)}")
    if all(isinstance(c, (int, np.integer)) and not isinstance(c, bool) for c in controls):
        if min(controls) < 0:
            raise manifolds.ManifoldError(f"controls: vertex indices count from 0, got {min(controls)}")
        return {"picked_vertices": [{"name": "", "index": int(c)} for c in controls]}
    positions = manifolds.errors.as_float_array(controls, "controls")
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise manifolds.ManifoldError("controls: expected vertex indices of the mesh or world positions (k, 3), "
                                      f"got an array of shape {positions.shape}")
    return {"picked": [{"name": "", "co": tuple(p)} for p in to_local(mesh, positions)]}


def curve_on_mesh(mesh, controls, **options):
    """A live Bézier curve on `mesh`'s surface (as Blender shows it, modifiers included); `mesh` may
    also be a metaball or an analytic sphere or torus empty, with world positions as controls.

    controls: vertex indices of the mesh (each its own point on the surface) or world positions
    (k, 3), bound to the nearest surface points. options: any of CURVE_OPTIONS, with the values the
    panel offers (geodesic in GEODESICS, evaluation in EVALUATIONS, layout in LAYOUTS); options not
    given take the preferences' defaults. Returns the new Curve object."""
    if not isinstance(mesh, bpy.types.Object) or not is_target(mesh):
        raise manifolds.ManifoldError(f"mesh: expected a mesh, a metaball or an analytic surface empty, got {mesh!r}")
    unknown = sorted(set(options) - set(CURVE_OPTIONS))
    if unknown:
        raise manifolds.ManifoldError(f"unknown options {', '.join(unknown)}; a curve takes {', '.join(CURVE_OPTIONS)}")
    for name, choices in (("geodesic", GEODESICS), ("evaluation", EVALUATIONS), ("layout", LAYOUTS)):
        if name in options:
            _choice(name, options[name], choices)
    added = _run(bpy.ops.mbezier.add_mesh_curve, {"active_object": mesh, "object": mesh, "selected_objects": [mesh]},
                 **_picked(mesh, list(controls)), **options)
    return next(obj for obj in added if is_live(obj))


def surface(kind='CANAL', controls=None, along=None, **options):
    """A live canal, ruled or tangent developable surface (a Mesh object), from empties.

    controls: two or more empties (their positions, Z axes and scales, in this order; None: the
    operator's default points); along: a Curve object for a canal tube that follows it. options: the
    operator's (samples, sides, radius, caps, ruling_points, s_min, s_max, tangent_start, tangent_end,
    use_directions). Returns the new object."""
    _choice("kind", kind, SURFACE_KINDS)
    controls = list(controls or ())
    if any(not isinstance(c, bpy.types.Object) or c.type != 'EMPTY' for c in controls):
        raise manifolds.ManifoldError("controls: expected empties")
    if along is not None and (not isinstance(along, bpy.types.Object) or along.type != 'CURVE'):
        raise manifolds.ManifoldError(f"along: expected a Curve object, got {along!r}")
    # the operator takes empties in name order: pass them as given only if that is their order
    if [c.name for c in controls] != sorted(c.name for c in controls):
        raise manifolds.ManifoldError("controls: the empties are taken in the order of their names; name them so "
                                      f"(given {', '.join(c.name for c in controls)})")
    override = {"selected_objects": controls}
    if along is not None:
        override.update(active_object=along, object=along)
    added = _run(bpy.ops.mbezier.add_surface, override, kind=kind, use_empties=bool(controls),
                 along_curve=along is not None, **options)
    return added[0]


@dataclass
class Rebuilt:
    """What rebuilding one live object did: 'changed' (moved up to `moved`, in world units),
    'unchanged', or 'failed' (the reason in `message`; the last good shape stays)."""
    name: str
    kind: str
    outcome: str
    moved: float = 0.0
    message: str = ""

    def __str__(self):
        if self.outcome == 'failed':
            return f"{self.name} ({self.kind}): failed: {self.message}"
        if self.outcome == 'changed':
            return f"{self.name} ({self.kind}): changed, moved up to {self.moved:.6g}"
        return f"{self.name} ({self.kind}): unchanged"


def world_points(obj):
    """The points of a Curve object's splines, or a Mesh object's vertices, in world space (n, 3)."""
    if obj.type == 'MESH':
        local = read_vectors(obj.data.vertices)
    else:
        chunks = []
        for spline in obj.data.splines:
            points = spline.bezier_points if spline.type == 'BEZIER' else spline.points
            chunks.append(read_vectors(points, "co", 3 if spline.type == 'BEZIER' else 4)[:, :3])
        local = np.concatenate(chunks) if chunks else np.zeros((0, 3))
    matrix = np.array(obj.matrix_world)
    return local @ matrix[:3, :3].T + matrix[:3, 3]


def live_objects(objects=None):
    """The live objects among `objects` (default: the file's), in the order they rebuild: curves (on
    meshes, metaballs, analytic surfaces and the sphere), surfaces (which may run along curves),
    tensor curves, baked motions. Returns [(object, kind)]."""
    objects = list(bpy.data.objects if objects is None else objects)
    found = [(obj, 'CURVE') for obj in objects if is_live(obj, None)]
    found += [(obj, 'SURFACE') for obj in objects if obj.type == 'MESH' and obj.manifold_bezier_surface.kind != 'NONE']
    found += [(obj, 'TENSORS') for obj in objects if obj.type == 'MESH' and obj.manifold_bezier_tensors.kind != 'NONE']
    found += [(obj, 'MOTION') for obj in objects if obj.manifold_bezier_motion.kind != 'NONE']
    return found


def _shape(obj, kind):
    """What rebuilding can move, in world units: a motion's keyed locations, else world_points."""
    if kind == 'MOTION':
        return fcurves.read_keys(obj, "location", 3)[1] if fcurves.find(obj, "location", 0) else np.zeros((0, 3))
    return world_points(obj)


def _rebuilt(obj, text, kind, before, error):
    """The Rebuilt of one object of live `kind` (said as `text`), from its shape before."""
    if error:
        return Rebuilt(obj.name, text, 'failed', message=str(error))
    after = _shape(obj, kind)
    if before.shape != after.shape:
        return Rebuilt(obj.name, text, 'changed', float("inf"), f"{len(before)} points, now {len(after)}")
    moved = float(np.max(np.linalg.norm(after - before, axis=1), initial=0.0))
    scale = float(np.max(np.abs(after), initial=1.0))
    return Rebuilt(obj.name, text, 'changed' if moved > 1e-9 * max(scale, 1.0) else 'unchanged', moved)


def _rebuild_curves(curves, depsgraph):
    """[(object, kind text, error or "")] of the live curves, each mesh read once."""
    results, by_mesh = [], {}
    for obj in curves:
        by_mesh.setdefault(obj.manifold_bezier.mesh if obj.manifold_bezier.kind == 'MESH' else None, []).append(obj)
    for mesh_obj, on_it in by_mesh.items():
        geometry, error = None, ""
        if mesh_obj is not None:
            try:
                geometry = read_geometry(mesh_obj, depsgraph)
            except manifolds.ManifoldError as failure:
                error = failure
        for obj in on_it:
            kind = "curve on " + (mesh_obj.name if mesh_obj is not None else "mesh" if obj.manifold_bezier.kind == 'MESH'
                                  else "sphere")
            if mesh_obj is None and obj.manifold_bezier.kind == 'MESH':
                status = live.rebuild(obj)                  # says the mesh is gone
            elif mesh_obj is None:
                status = sphere_curves.rebuild(obj)
            else:
                status = error or live.rebuild(obj, depsgraph, geometry)
            results.append((obj, kind, 'CURVE', status))
    return results


def rebuild(objects=None, report=None):
    """Re-evaluate every live object (among `objects`, default the file's) against its meshes,
    metaballs and empties as they are now, as a pipeline does after a mesh changed upstream: curves
    first, each mesh read once, then surfaces (which may run along those curves), tensor curves and
    baked motions. Hand-edited curves are left as they are and count as failed. Returns a Rebuilt
    per object; `report(line)` hears each."""
    found = live_objects(objects)
    before = {obj: _shape(obj, kind) for obj, kind in found}
    depsgraph = bpy.context.evaluated_depsgraph_get()
    results = _rebuild_curves([obj for obj, kind in found if kind == 'CURVE'], depsgraph)
    for obj, kind in found:
        if kind == 'SURFACE':
            results.append((obj, obj.manifold_bezier_surface.kind.lower() + " surface", kind, surfaces.rebuild(obj)))
        elif kind == 'TENSORS':
            results.append((obj, "tensor curve", kind, tensors.rebuild(obj)))
        elif kind == 'MOTION':
            results.append((obj, "rigid motion", kind, motions.rebake(obj)))
    bpy.context.view_layer.update()
    outcomes = []
    for obj, text, kind, status in results:
        outcome = _rebuilt(obj, text, kind, before[obj], status)
        outcomes.append(outcome)
        if report is not None:
            report(str(outcome))
    return outcomes


def write_polyline(path, points):
    """Write points (n, 3) as a polyline: .obj (vertices and one line), .csv (x,y,z rows) or .npy."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    suffix = path.rsplit(".", 1)[-1].lower() if "." in path else ""
    if suffix == "npy":
        np.save(path, points)
    elif suffix == "csv":
        np.savetxt(path, points, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
    elif suffix == "obj":
        with open(path, "w", encoding="utf-8") as out:
            out.write("# Manifold Bézier curve\n")
            out.writelines(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in points)
            out.write("l " + " ".join(str(i + 1) for i in range(len(points))) + "\n")
    else:
        raise manifolds.ManifoldError(f"{path}: a polyline is written as .obj, .csv or .npy")
