"""Scene texts several test modules run (importable: pytest puts tests/ on the path)."""


def light_line(name=None, *, figures=False, extra=""):
    """The lightest scene that runs the whole line chain to the bulk density (9 sizes, the
    full transport model at one size, Vogel–Peukert breakage): a few seconds cold. ``extra``
    is appended as more TOML (a stage table, a [sweep])."""
    head = f'name = "{name}"\n' if name else ""
    return (head + f'outputs = ["bulk_density"]\nfigures = {str(figures).lower()}\n'
            '[sizes]\ncount = 9\n[drift]\nfull_model_radii = [5e-6]\n'
            '[fracture_rate]\nbreakage_model = "vogel_peukert"\n' + extra)
