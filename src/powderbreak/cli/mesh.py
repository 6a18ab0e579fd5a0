"""``powderbreak mesh``: build a graded sphere section and write it (meshio) to meshes/."""

from pathlib import Path


def add_parser(sub):
    p = sub.add_parser("mesh", help="write a graded sphere-section mesh for scenes to use")
    p.add_argument("--contact-radius", type=float, action="append", required=True,
                   metavar="AC", help="a_c/a the mesh must resolve (repeat for several)")
    p.add_argument("--wall", type=float, metavar="T", help="t/a of a hollow sphere")
    p.add_argument("--section", choices=("half", "quarter"), default="half")
    p.add_argument("--elements-per-contact", type=float, default=8.0)
    p.add_argument("--out", metavar="FILE", help="default: meshes/<solid|hollow_tT>_<section>_"
                   "ac<AC>.vtu")


def execute(args) -> int:
    from ..fem.meshes import sphere_section, write_mesh
    sphere = sphere_section(tuple(args.contact_radius), args.wall, args.section,
                            elements_per_contact=args.elements_per_contact)
    kind = "solid" if args.wall is None else f"hollow_t{args.wall:g}"
    ac = "_".join(f"{x:g}" for x in args.contact_radius)
    path = Path(args.out) if args.out else Path("meshes") / f"{kind}_{args.section}_ac{ac}.vtu"
    write_mesh(sphere, path)
    print(f"{path}: {sphere.mesh.t.shape[1]} triangles, {sphere.mesh.p.shape[1]} vertices, "
          f"boundaries {', '.join(sphere.boundary_names())}")
    return 0
