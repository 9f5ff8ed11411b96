"""``fem-rodmatrix buckle --coupling solid``: the rod meshed as an elastic solid, no beam theory.

The reference the beam theories are measured against (docs/rod_theory.md section 8.3): in the
harmonic model (:mod:`fem_rodmatrix.fem.axisym_solid`) or, with ``--model 3d``, in the 3D model
(:mod:`fem_rodmatrix.fem.solid3d_solidrod`, docs/solid_rod3d.md: scenes without axisymmetry, one
rod). Everything is checked before a mesh is built.
"""

from __future__ import annotations

from ..errors import ParameterError


def solid_rod_counts(args, rod) -> tuple[int, int, int]:
    """(axial elements on the rod, radial layers in the rod, radial layers in the matrix) of the
    solid-rod meshes (``--coupling solid``, the short rod): the level's axial count (or --n-x / --n-r /
    --refine / --rod-element-size-m), the rod's layers ~ a quarter of the axial element size (>= 2)."""
    from ..mesh.meridian import MeridianMeshSpec

    n_x, n_r = MeridianMeshSpec(level=args.level, n_x=args.n_x, n_r=args.n_r, refine=args.refine,
                                rod_element_size_m=args.rod_element_size_m).counts(rod.length_m)
    return n_x, max(2, round(4 * n_x * rod.radius_m / rod.length_m)), n_r


def solve_solid_rod(args, case, solver):
    """The BucklingResult of ``--coupling solid`` for ``--model axisym`` or ``3d``: the level's axial
    count (or --n-x / --rod-element-size-m / --refine), radial layers in the rod ~ a quarter of the
    axial element size."""
    if args.vtk:
        raise ParameterError("vtk", args.vtk, "not with --coupling solid (the solid-rod reference writes no fields)")
    if args.rod_theory != "euler-bernoulli":
        raise ParameterError("rod_theory", args.rod_theory, "left out with --coupling solid (the rod is an elastic "
                             "solid: no beam theory)")
    if args.model == "3d":
        return _solve_3d(args, case, solver)
    from ..fem.axisym_solid import SolidRodHarmonic, SolidRodMesh

    n_x, n_rod, n_r = solid_rod_counts(args, case.rod)
    model = SolidRodHarmonic(case.geometry, SolidRodMesh(n_x=n_x, n_rod=n_rod, n_r=n_r))
    return model.result(case.eta, case.ends, solver.n_modes)


def solid_rod_3d_mesh(args, geometry):
    """The 3D solid-rod mesh of the options: along the rod and through it as the harmonic solid rod
    (:func:`solid_rod_counts`); around it and through the matrix as the 3D model's level (its
    elements around the hole rounded up to a multiple of 8, at least 16; its radial layers, or
    --n-r), the section by ``--symmetry`` (auto: the concentric cylinder's quarter)."""
    from ..fem.solid3d import mesh_spec_3d
    from ..fem.solid3d_solidrod import solid_rod_mesh
    from ..mesh.spec import resolve_sizes

    n_x, n_rod, _ = solid_rod_counts(args, geometry.rod)
    spec = mesh_spec_3d(args.level, "surface", geometry.matrix)
    sizes = resolve_sizes(geometry.rod, geometry.matrix, spec, warn=False)
    around = max(16, -(-spec.elements_around_hole // 8) * 8)
    n_r = args.n_r if args.n_r is not None else sizes.radial_layers
    return solid_rod_mesh(geometry, args.symmetry, n_x=n_x, n_around=around, n_rod=n_rod, n_r=n_r)


def _solve_3d(args, case, solver):
    """``--model 3d --coupling solid``, refused above the 3D dof and memory budget before meshing."""
    from ..fem.solid3d_solidrod import solve_solid_rod_3d
    from .common import check_solid_3d_size

    mesh = solid_rod_3d_mesh(args, case.geometry)
    mixed = (args.formulation or "mixed") == "mixed"
    check_solid_3d_size(mesh.estimated_dofs(mixed), mesh.estimated_memory_gb(mixed), "3D solid-rod", args.level)
    return solve_solid_rod_3d(case.geometry, case.eta, case.ends, mesh, n_modes=solver.n_modes,
                              formulation=args.formulation or "mixed")
