"""``powderbreak mesh``: build a graded sphere section and write it (meshio) to meshes/."""

from pathlib import Path


EXAMPLES = """\
  powderbreak mesh --contact-radius 0.02
  powderbreak mesh --contact-radius 0.01 --wall 0.2 --out meshes/hollow.msh   (gmsh 2.2)"""


def add_parser(sub):
    p = sub.add_parser("mesh", help="write a graded sphere-section mesh for scenes to use")
    p.add_argument("--contact-radius", type=float, action="append", required=True,
                   metavar="AC", help="a_c/a the mesh must resolve (repeat for several)")
    p.add_argument("--wall", type=float, default=1.0, metavar="T",
                   help="t/a of the wall, in (0, 1] (default 1: a solid sphere)")
    p.add_argument("--section", choices=("half", "quarter"), default="half",
                   help="half section (one contact, inertia) or quarter (two opposite contacts)")
    p.add_argument("--elements-per-contact", type=float, default=8.0,
                   help="contact radius over the element size there (default 8)")
    p.add_argument("--out", metavar="FILE", help="default: meshes/<solid|hollow_tT>_<section>_"
                   "ac<AC>.vtu; the suffix picks the format: .vtu, .vtk or .msh (gmsh 2.2)")


def execute(args) -> int:
    from ..errors import OutputError
    from ..fem.meshes import mesh_format, sphere_section, write_mesh
    kind = "solid" if args.wall >= 1.0 else f"hollow_t{args.wall:g}"
    ac = "_".join(f"{x:g}" for x in args.contact_radius)
    path = Path(args.out) if args.out else Path("meshes") / f"{kind}_{args.section}_ac{ac}.vtu"
    if path.is_dir():
        raise OutputError(f"--out {str(path)!r} is a folder; give a mesh file name")
    mesh_format(path)                                   # before any work
    sphere = sphere_section(tuple(args.contact_radius), args.wall, args.section,
                            elements_per_contact=args.elements_per_contact)
    try:
        write_mesh(sphere, path)
    except OSError as exc:
        raise OutputError(f"cannot write the mesh {str(path)!r}: {exc.strerror or exc}") from None
    print(f"{path}: {sphere.mesh.t.shape[1]} triangles, {sphere.mesh.p.shape[1]} vertices, "
          f"boundaries {', '.join(sphere.boundary_names())}")
    return 0
