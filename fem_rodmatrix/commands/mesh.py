"""``fem-rodmatrix mesh``: build (or reuse from ``meshes/``) the matrix mesh, print its counts and
quality, optionally write it as .msh, .vtu (meshio) and .xdmf (dolfinx, with the group tags)."""

from __future__ import annotations

from pathlib import Path

from ..errors import ParameterError, require_choice
from .common import (MAX_MESH_DOFS, add_rod_matrix_options, add_scene_options, check_3d_mesh_budget, print_json,
                     rod_matrix_from_args)

_LEVEL_CHOICES = ("coarse", "default", "fine", "all")
_OVERRIDES = (  # (MeshSpec field = option dest, type)
    ("rod_element_size_m", float), ("far_field_size_m", float), ("grading", float), ("n_max", int),
    ("elements_per_half_wavelength", int), ("elements_around_hole", int), ("geometry_order", int),
)
_COLUMNS = ("level", "variant", "cell_type", "num_cells", "num_nodes", "p2_vector_dofs", "quality_min",
            "quality_mean", "max_edge_ratio", "build_seconds", "load_seconds", "cache_hit")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "mesh",
        help="build the matrix mesh (line or surface coupling) and print counts and quality",
        description="Build the gmsh mesh of the matrix cylinder with the rod on its axis (cached with "
        "coordinates divided by the rod length L), or reuse it from the cache, and print cell count, node "
        "count and min/mean element quality. Size options override the chosen --level. Files written "
        "with --out are in metres.",
    )
    p.add_argument("--coupling", default="surface", help="line (axis embedded) or surface (hole of radius a)")
    p.add_argument("--surface-mesh", default="structured", help="surface only: structured or tet")
    p.add_argument("--structured-cell", default="hexahedron",
                   help="structured only: hexahedron or tetrahedron (split prisms)")
    p.add_argument("--level", default="default", help="refinement level: coarse, default, fine, or all "
                   "(build the three and print a table)")
    sizes = p.add_argument_group("size options (override the level)")
    sizes.add_argument("--rod-element-size-m", type=float, help="element length along the rod")
    sizes.add_argument("--far-field-size-m", type=float, help="largest element size (towards r = R)")
    sizes.add_argument("--grading", type=float, help="size ratio of neighbouring elements away from the rod")
    sizes.add_argument("--n-max", type=int, help="highest half-wave count to resolve")
    sizes.add_argument("--elements-per-half-wavelength", type=int, help="minimum per half-wavelength L/n_max")
    sizes.add_argument("--elements-around-hole", type=int, help="surface: elements around the hole (>= 12)")
    sizes.add_argument("--geometry-order", type=int, help="1 (straight cells) or 2 (curved, default)")
    p.add_argument("--out", help="write OUT.msh, OUT.vtu (meshio) and OUT.xdmf/.h5 (dolfinx, with tags), in metres")
    p.add_argument("--cache-dir", help="mesh cache directory (default: meshes/ or $FEM_RODMATRIX_MESH_DIR)")
    p.add_argument("--no-cache", action="store_true", help="build in a temporary directory, leave the cache alone")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    add_rod_matrix_options(p)
    add_scene_options(p)
    p.set_defaults(func=run)


def _specs(args):
    from ..mesh import mesh_spec_for_level

    require_choice("level", args.level, _LEVEL_CHOICES)
    overrides = {name: kind(getattr(args, name)) for name, kind in _OVERRIDES if getattr(args, name) is not None}
    levels = ("coarse", "default", "fine") if args.level == "all" else (args.level,)
    return [(level, mesh_spec_for_level(level, args.coupling, args.surface_mesh, args.structured_cell,
                                        **overrides)) for level in levels]


def run(args) -> int:
    from mpi4py import MPI

    from ..mesh import build_mesh

    from ..errors import require_writable_directory

    specs = _specs(args)  # validates everything before gmsh starts
    rod, matrix = rod_matrix_from_args(args)
    if args.out and len(specs) > 1:
        raise ParameterError("out", args.out, "a single --level (not all)")
    if args.out:
        out = Path(args.out)
        if out.name in ("", "..") or out.is_dir():
            raise ParameterError("out", args.out, "a file name stem such as out/mesh or out/mesh.msh (not a directory)")
        if args.no_cache:
            raise ParameterError("out", args.out, "used with the cache (drop --no-cache)")
        require_writable_directory("out", out.parent)
    if args.cache_dir:
        require_writable_directory("cache_dir", args.cache_dir)
    for _, spec in specs:
        check_3d_mesh_budget(rod, matrix, spec, max_dofs=MAX_MESH_DOFS)
    comm = MPI.COMM_WORLD
    rows = []
    for level, spec in specs:
        data = build_mesh(rod, matrix, spec, comm, cache_dir=args.cache_dir, use_cache=not args.no_cache)
        row = {"level": level, **data.stats.as_dict(), "cache_hit": data.cache_hit,
               "path": str(data.path) if data.path else None, "key": data.key,
               "axial_layers": data.sizes.axial_layers, "radial_layers": data.sizes.radial_layers,
               "rod_nodes": int(len(data.rod_node_x)), "spec": spec.as_dict()}
        if args.out:
            row["written"] = _write_outputs(data, Path(args.out))
        rows.append(row)
    if comm.rank != 0:
        return 0
    if args.json:
        print_json(rows if len(rows) > 1 else rows[0])
        return 0
    if len(rows) == 1:
        _print_one(rows[0])
    else:
        _print_table(rows)
    return 0


def _write_outputs(data, out: Path) -> list[str]:
    """OUT.msh, OUT.vtu (meshio) and OUT.xdmf/.h5 (dolfinx, with the tags), in metres; each written
    atomically, the space for the .h5 checked first (a full disk: one-line error, no partial file)."""
    from ..dolfinx_compat import mesh_io
    from ..post import mesh_files
    from ..atomic import OutputError, make_directory

    if out.suffix in (".msh", ".vtu", ".xdmf"):
        out = out.with_suffix("")
    comm = data.mesh.comm
    if comm.rank == 0:
        make_directory(out.parent, "out")
    comm.barrier()
    mesh_io.require_xdmf_space(out.with_suffix(".xdmf"), data.mesh)
    written, failed = [], None
    if comm.rank == 0:
        try:
            msh = mesh_files.write_msh_in_metres(data.path, out.with_suffix(".msh"), data.length_scale_m)
            written += [str(msh), str(mesh_files.write_vtu(msh, out.with_suffix(".vtu")))]
        except OutputError as exc:
            failed = (exc.path, exc.reason, exc.what)
    failed = comm.bcast(failed, root=0)  # every rank stops, none waits in the collective write below
    if failed:
        raise OutputError(*failed)
    xdmf = mesh_io.write_xdmf(out.with_suffix(".xdmf"), data.mesh, data.cell_tags, data.facet_tags,
                              scale=data.length_scale_m)
    return written + [str(p) for p in xdmf]


def _print_one(row) -> None:
    print(f"mesh {row['variant']} ({row['level']}): {row['num_cells']} {row['cell_type']} cells, "
          f"{row['num_nodes']} nodes (geometry order {row['geometry_order']}), "
          f"{row['p2_vector_dofs']} P2 displacement dofs")
    print(f"quality ({row['quality_measure']}): min {row['quality_min']:.3f}, mean {row['quality_mean']:.3f}; "
          f"max edge ratio {row['max_edge_ratio']:.1f}")
    print(f"layers: {row['axial_layers']} along the rod, {row['radial_layers']} radial; "
          f"rod nodes {row['rod_nodes']}")
    hit = "reused from cache" if row["cache_hit"] else "built"
    print(f"{hit}: {row['path'] or '(not cached)'} (gmsh {row['build_seconds']:.2f} s, "
          f"load {row['load_seconds']:.2f} s); the cache holds lengths / L, files written with --out are in metres")
    for path in row.get("written", []):
        print(f"wrote {path}")


def _print_table(rows) -> None:
    cells = [[_fmt(row[c]) for c in _COLUMNS] for row in rows]
    widths = [max(len(c), *(len(r[i]) for r in cells)) for i, c in enumerate(_COLUMNS)]
    print("| " + " | ".join(c.ljust(w) for c, w in zip(_COLUMNS, widths)) + " |")
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in cells:
        print("| " + " | ".join(v.ljust(w) for v, w in zip(r, widths)) + " |")
    print(f"quality: {rows[0]['quality_measure']} (see fem_rodmatrix.mesh.quality)")


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 100 else f"{value:.0f}"
    return str(value)
