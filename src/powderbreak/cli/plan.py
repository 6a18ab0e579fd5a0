"""``powderbreak plan SCENE``: print the stages that would run and why; run nothing."""


def add_parser(sub):
    p = sub.add_parser("plan", help="show the stages a scene would run, and why")
    p.add_argument("scene", help="built-in scene name or path to a scene TOML file")


def execute(args) -> int:
    from ..pipeline import plan_scene
    from ..scenes import load_scene
    scene = load_scene(args.scene)
    print(f"scene {scene.name} ({scene.source}), outputs: {', '.join(scene.outputs)}")
    print(plan_scene(scene).describe())
    return 0
