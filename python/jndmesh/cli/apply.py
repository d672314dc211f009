"""The applications: noise, quantize, subdivide, simplify (paper §5, supplementary)."""

from __future__ import annotations

from .. import InputError
from ..settings import JndSettings
from .context import CommandContext, add_bit_options, add_common, bits, summary


def run_noise(ctx: CommandContext) -> int:
    args = ctx.args
    from ..noise import calibrate_noise, inject_noise

    path, mesh = ctx.path, ctx.mesh
    scene = ctx.scene
    settings = ctx.settings(JndSettings())
    if args.calibrate:
        cal = calibrate_noise(mesh, args.mode or "all", scene, direction=args.direction,
                              seed=args.seed, settings=settings, verify=True, progress=ctx.progress("noise (JND)"))
        info = {"mesh": str(path), "calibration": {m: {"beta": c.beta, "score": c.score, "mrms": c.mrms,
                                                        "mrms_relative": c.mrms_relative, "hausdorff": c.hausdorff}
                                                    for m, c in cal.items()}}
        lines = [f"{'mode':<10}{'beta':>11}{'S':>8}{'MRMS/D':>11}"] + [
            f"{m:<10}{c.beta:>11.4g}{c.score:>8.4f}{c.mrms_relative:>11.3g}" for m, c in cal.items()]
        return ctx.emit(info, lines)
    if args.mode == "all":
        raise InputError("noise: --mode all needs --calibrate")
    args.mode = args.mode or "jnd"
    noise = inject_noise(mesh, args.mode, args.beta, direction=args.direction, seed=args.seed, scene=scene,
                         settings=settings, progress=ctx.progress("noise (JND)"))
    info = {"mesh": str(path), "mode": args.mode, "beta": args.beta, "seed": args.seed,
            "magnitude": summary(noise.magnitude)}
    if args.out:
        info["out"] = ctx.save_mesh(args.out, noise.vertices, mesh.faces)
    return ctx.emit(info, [f"{args.mode} noise, beta {args.beta:g}: magnitude median {info['magnitude']['median']:.3g}"
                              + (f" -> {info['out']}" if args.out else "")])


def run_quantize_gltf(ctx: CommandContext) -> int:
    """quantize MESH.glb --out OUT.glb [--draco]: the scene written back at the lowest invisible level."""
    args = ctx.args
    from ..gltf import quantize_gltf
    from ..quantization import DEFAULT_SETTINGS, GLTFPACK_MAX_BITS

    draco = args.draco is True
    levels = [b for b in bits(args) if draco or b <= GLTFPACK_MAX_BITS]
    q = quantize_gltf(ctx.path, args.out, ctx.scene, draco=draco, bits=args.bits, levels=levels,
                      settings=ctx.settings(DEFAULT_SETTINGS), progress=ctx.progress("quantize (JND per level)"))
    info = {"mesh": str(ctx.path), "out": str(q.out), "bits": q.bits, "score": q.score, "extension": q.extension,
            "scores": {str(b): s for b, s in q.scores.items()}, "bytes": q.size, "input_bytes": q.original_size}
    below = q.scores.get(q.bits - 1)
    return ctx.emit(info, [f"{q.out}: {q.bits} bits per coordinate ({q.extension}), S = {q.score:.3g}"
                           + (f" (S = {below:.3g} at {q.bits - 1} bits)" if below is not None else ""),
                           f"{q.size:,} bytes against {q.original_size:,} for the input"])


def run_quantize(ctx: CommandContext) -> int:
    args = ctx.args
    from ..gltf import is_gltf
    from ..quantization import DEFAULT_SETTINGS, select_quantization

    if is_gltf(ctx.path) and args.out and is_gltf(args.out):
        if isinstance(args.draco, str) or args.plot or args.orient_outward:
            raise InputError("quantize MESH.glb --out OUT.glb takes --draco without a file name, and no --plot "
                             "or --orient-outward (the scene is rewritten as it is)")
        return run_quantize_gltf(ctx)
    if args.draco is True:
        raise InputError("--draco without a file name Draco-compresses a glTF output (MESH.glb --out OUT.glb); "
                         "give --draco F.drc otherwise")

    path, mesh = ctx.path, ctx.mesh
    settings = ctx.settings(DEFAULT_SETTINGS)
    if args.bits is not None:
        # One given level: its score, and the quantized mesh (select_quantization over that level alone:
        # its checks and warnings, one evaluation).
        q = select_quantization(mesh, ctx.scene, bits=[args.bits], settings=settings)
        grid, score = q.grid, q.scores[args.bits]
        info = {"mesh": str(path), "bits": args.bits, "score": score, "visible": score > 1.0, "step": grid.step(args.bits)}
        if args.out:
            info["out"] = ctx.save_mesh(args.out, grid.quantize(mesh.vertices, args.bits), mesh.faces)
        return ctx.emit(info, [f"{args.bits} bits per coordinate: S = {score:.4g} ({'visible' if score > 1 else 'invisible'})"])
    q = select_quantization(mesh, ctx.scene, bits=bits(args), settings=settings,
                            progress=ctx.progress("quantize (JND per level)"))
    info = {"mesh": str(path), "bits": q.bits, "scores": {str(b): s for b, s in q.scores.items()},
            "step": q.step, "origin": q.grid.origin.tolist(), "side": q.grid.side, "gltfpack_vp": q.gltfpack_vp}
    if args.out and q.bits is not None:
        info["out"] = ctx.save_mesh(args.out, q.grid.quantize(mesh.vertices, q.bits), mesh.faces)
    if args.draco and q.bits is not None:
        from ..draco import encode_draco
        from ..orientation import inward_checked

        with inward_checked():  # select_quantization has warned
            d = encode_draco(mesh, args.draco, ctx.scene, bits=q.bits, settings=settings, grid=q.grid)
        info["draco"] = {"path": args.draco, "bytes": d.size, "score": d.score}
    if args.plot:
        from ..plots import plot_quantization

        plot_quantization(q, path=args.plot, title=f"{path.name}: visibility score by quantization level")
        info["plot"] = args.plot
    scores = ", ".join(f"{b}: {s:.3g}" for b, s in sorted(q.scores.items()))
    return ctx.emit(info, [f"optimal level: {q.bits} bits per coordinate (gltfpack -vp {q.gltfpack_vp})",
                              f"S by level tried: {scores}"])


def run_subdivide(ctx: CommandContext) -> int:
    args = ctx.args
    from ..subdivision import adaptive_subdivide

    path, mesh = ctx.path, ctx.mesh
    bar = ctx.progress("subdivide")
    s = adaptive_subdivide(mesh, ctx.scene, max_faces=args.max_faces, criterion=args.criterion,
                           progress=(lambda r, n: bar(r, args.max_rounds)) if bar else None, max_rounds=args.max_rounds)
    info = {"mesh": str(path), "faces_per_round": s.faces_per_round, "vertices": s.mesh.n_vertices,
            "budget_reached": s.budget_reached, "selected_faces": s.selected_faces, "seconds": s.seconds}
    # The refined mesh is the work's result: kept (MESH_subdivided.ply by default), never thrown away.
    out = args.out or f"{path.stem}_subdivided{path.suffix if path.suffix.lower() not in ('.glb', '.gltf') else '.ply'}"
    info["out"] = ctx.save_mesh(out, s.mesh.vertices, s.mesh.faces)
    rounds = ", ".join(f"{n:,}" for n in s.faces_per_round)
    return ctx.emit(info, [f"{mesh.n_faces:,} -> {s.mesh.n_faces:,} faces in {s.rounds} rounds, {s.seconds * 1e3:.1f} ms"
                              + (" (budget reached)" if s.budget_reached else ""),
                           f"faces after each round: {rounds}; wrote {info['out']}"])


def run_simplify(ctx: CommandContext) -> int:
    args = ctx.args
    from ..simplification import simplify

    path, mesh = ctx.path, ctx.mesh
    s = simplify(mesh, ctx.scene, target_faces=args.target_faces, settings=ctx.settings(JndSettings()),
                 progress=ctx.progress("simplify (JND)"))
    info = {"mesh": str(path), "faces": s.mesh.n_faces, "score": s.score, "margin": s.margin}
    if args.out:
        info["out"] = ctx.save_mesh(args.out, s.mesh.vertices, s.mesh.faces)
    return ctx.emit(info, [f"{mesh.n_faces:,} -> {s.mesh.n_faces:,} faces, S = {s.score:.3g}"])


def register(sub) -> None:
    """Add this module's commands and their options to the parser's subcommands."""
    p = sub.add_parser("noise", help="inject noise (Eqs. 16-17), or --calibrate it to S = 1")
    add_common(p, model=True)
    p.add_argument("--mode", choices=["uniform", "roughness", "jnd", "all"],
                   help="default: jnd (injection), all (--calibrate)")
    p.add_argument("--beta", type=float, default=1.0, help="noise magnitude: beta times the mode's unit (Eq. 16-17)")
    p.add_argument("--direction", choices=["normal", "random"], default="normal",
                   help="displacement direction: each vertex's normal, or a random unit vector")
    p.add_argument("--seed", type=int, default=0, help="seed of the random signs (and random directions)")
    p.add_argument("--calibrate", action="store_true", help="find each mode's beta at S = 1 and its MRMS")
    p.add_argument("--out", help="write the noisy mesh here")
    p.set_defaults(func=run_noise)
    p = sub.add_parser("quantize", help="lowest invisible quantization level (paper §5.2)")
    add_common(p, model=True)
    add_bit_options(p)
    p.add_argument("--bits", type=int, help="evaluate only this level (score, and --out the quantized mesh)")
    p.add_argument("--out", help="write the quantized mesh here (a glTF MESH to .glb/.gltf: the whole scene, its "
                                 "positions as KHR_mesh_quantization, everything else kept)")
    p.add_argument("--draco", nargs="?", const=True, metavar="F.drc",
                   help="also write a Draco file at that level (checked after decoding); without a file name, for a "
                        "glTF MESH and --out OUT.glb/.gltf: Draco-compress the positions (KHR_draco_mesh_compression) "
                        "instead of KHR_mesh_quantization")
    p.add_argument("--plot", help="plot S against the levels tried, the optimum marked (Fig. 10), to this PNG")
    # The optional parts its options need, checked before the work (extras.require).
    p.set_defaults(func=run_quantize, extras=lambda a: ([("draco", "quantize --draco")] if a.draco else [])
                   + ([("pictures", "quantize --plot")] if a.plot else []))
    p = sub.add_parser("subdivide", help="perceptually adaptive subdivision (paper §5.3)")
    add_common(p)
    p.add_argument("--max-faces", type=int, help="face budget")
    p.add_argument("--criterion", choices=["visibility", "contour"], default="visibility",
                   help="which faces split: those whose refinement would be visible (§5.3), or contour faces")
    p.add_argument("--max-rounds", type=int, default=10, help="at most this many rounds of 1-to-4 splits")
    p.add_argument("--out", help="write the refined mesh here (default: MESH_subdivided.ply in the current folder)")
    p.set_defaults(func=run_subdivide)
    p = sub.add_parser("simplify", help="perceptual simplification (the paper's supplementary)")
    add_common(p, model=True)
    p.add_argument("--target-faces", type=int,
                   help="face count to reach (default: the fewest faces whose visibility stays S <= 1)")
    p.add_argument("--out", help="write the simplified mesh here")
    p.set_defaults(func=run_simplify)
