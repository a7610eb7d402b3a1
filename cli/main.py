"""The ``entromap`` command line: missions, comparisons, and map files."""
from __future__ import annotations

import contextlib
import importlib
import os
import sys
from pathlib import Path

import click

from .errors import describe, user_errors
from labsim.assets import list_worlds

WORLD_HELP = f"World name ({', '.join(list_worlds())}) or path to a world TOML.  [default: {{world}}]"


class _LibraryChoice(click.Choice):
    """A click.Choice over a library's own tuple (or registry), imported when a value or the help
    first needs it: the command line never retypes the names, and starts without the libraries."""

    def __init__(self, module: str, name: str, default: str | None = None):
        self._source, self._choices, self._default = (module, name), None, default
        super().__init__((), case_sensitive=True)

    @property
    def default(self) -> str:
        """The library's default among the choices (its attribute named ``default``)."""
        return getattr(importlib.import_module(self._source[0]), self._default)

    @property
    def choices(self) -> tuple:
        if self._choices is None:
            module, name = self._source
            self._choices = tuple(getattr(importlib.import_module(module), name))
        return self._choices

    @choices.setter
    def choices(self, given) -> None:
        """click.Choice's own ``__init__`` sets the empty tuple passed to it: the names come from the library."""

    def get_invalid_choice_message(self, value, ctx) -> str:
        from entromap.validate import did_you_mean

        return f"{value!r}{did_you_mean(value, self.choices)} is not one of {', '.join(self.choices)}."


SENSOR_CHOICE = _LibraryChoice("labsim.sensors", "SENSORS", "DEFAULT_SENSOR")
DEPLOY_CHOICE = _LibraryChoice("labsim.deployment", "DEPLOY_MODES", "DEFAULT_DEPLOY")
DEPLOY_HELP = ("Where the team starts: `starts`, the world's start poses; `entrance`, a cluster at the world's "
               "entrance, leaving one robot after another.  [default: the config's, {deploy}]")
STRATEGY_CHOICE = _LibraryChoice("entromap.explore.registry", "STRATEGIES", "DEFAULT_STRATEGY")
COLOR_BY_CHOICE = _LibraryChoice("entromap.io.mesh", "COLOR_BY")


def _shown_defaults() -> dict:
    """The defaults the help shows, read where each is declared (modules that load no libraries)."""
    from labsim.experiments import grid
    from labsim.mission import defaults

    return {"world": defaults.WORLD, "robots": defaults.ROBOTS, "seed": defaults.SEED,
            "max_time_s": defaults.MAX_TIME_S, "stop_entropy_fraction": defaults.STOP_ENTROPY_FRACTION,
            "strategy": STRATEGY_CHOICE.default, "sensor": SENSOR_CHOICE.default, "deploy": DEPLOY_CHOICE.default,
            "teams": ",".join(map(str, grid.TEAMS)), "full_teams": ",".join(map(str, grid.FULL_TEAMS)),
            "seeds": grid.SEEDS, "full_seeds": grid.FULL_SEEDS}


class _Defaults(click.Option):
    """An option whose help names defaults as ``{max_time_s:g}``, filled in from
    :func:`_shown_defaults` when the help is shown: the command line never retypes them."""

    def get_help_record(self, ctx):
        template, self.help = self.help, self.help.format_map(_shown_defaults())
        try:
            return super().get_help_record(ctx)
        finally:
            self.help = template


class _Commands(click.Group):
    """The command group. Ctrl-C while ``mission``'s options are still being read (its choices import
    the libraries) is the same request as during the mission (:func:`labsim.mission.interrupt.ctrl_c`),
    not click's abort.
    File-system errors and Ctrl-C elsewhere are one-line exits (:func:`cli.errors.user_errors`)."""

    def invoke(self, ctx):
        with user_errors():
            return super().invoke(ctx)

    def resolve_command(self, ctx, args):
        name, command, rest = super().resolve_command(ctx, args)
        if name == "mission":
            from labsim.mission.interrupt import ctrl_c

            ctx.with_resource(ctrl_c())
        return name, command, rest


@click.group(cls=_Commands, context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(package_name="entromap")
def main():
    """Cooperative 3-D mapping with entropy-gradient exploration (Rocha, Dias & Carvalho).

    Simulated Scout robots with stereo heads map a PyBullet world into a
    probabilistic voxel map (128-bin coverage pdfs per voxel) and choose where
    to look next by the entropy gradient and the mutual information of their
    visible maps.
    """


@main.command()
@click.option("--config", "config_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Mission TOML (any MissionConfig field; command-line options override it).")
@click.option("--world", cls=_Defaults, help=WORLD_HELP)
@click.option("--robots", type=click.IntRange(min=1), cls=_Defaults, help="Team size.  [default: {robots}]")
@click.option("--strategy", type=STRATEGY_CHOICE, cls=_Defaults,
              help="Exploration strategy (`coordinated` is the paper's).  [default: {strategy}]")
@click.option("--sensor", type=SENSOR_CHOICE, cls=_Defaults, help="Range sensor.  [default: {sensor}]")
@click.option("--seed", type=click.IntRange(min=0), cls=_Defaults,
              help="Seed of start poses and noise.  [default: {seed}]")
@click.option("--deploy", type=DEPLOY_CHOICE, cls=_Defaults, help=DEPLOY_HELP)
@click.option("--max-time", "max_time", type=click.FloatRange(min=0, min_open=True), cls=_Defaults,
              help="Simulated time limit in seconds.  [default: {max_time_s:g}]")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              help="Output folder (must be new or empty).  [default: a new runs/<world>-<robots>r-<strategy>-<sensor>-s<seed>]")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--record", "record_name", metavar="NAME.rrd",
              help="Also record a rerun 3-D view of the mission as DIR/NAME.rrd (needs entromap[viz]); "
                   "`entromap view DIR` opens it.")
@click.option("--resume", "resume_dir", metavar="DIR", type=click.Path(file_okay=False, path_type=Path),
              help="Continue the mission killed in DIR from its checkpoint.npz (with the settings stored there) "
                   "and write its outputs into DIR.")
@click.option("--trace", is_flag=True,
              help="Also write DIR/selections.csv: a row per viewpoint selection with the chosen candidate, "
                   "the terms of eq. (33) it was chosen by, its utility and the runner-up's (or why nothing "
                   "was chosen), and the choice the same strategy makes without teammates with which of "
                   "lambda, eta, rho changed it (each selection is then replayed: a slower mission).")
def mission(config_path, world, robots, strategy, sensor, seed, max_time, out_dir, quiet, record_name, resume_dir,
            trace, deploy):
    """Run one exploration mission and write its maps, summary and pictures.

    DIR receives summary.json, entropy.csv, config.toml (the whole resolved
    configuration: rerun with --config DIR/config.toml), map.npz, map.ply,
    map.wrl, robot<i>_map.npz, entropy.png, mission.png and report.html (the
    summary, the pictures and the 3-D map in one page), and with --trace
    selections.csv (time_s, robot, strategy, source, candidate_x/y/z/yaw,
    gradient, lambda, rho, eta, cost, utility, runner_up_source/x/y/z/yaw,
    runner_up_utility, other_terms, reason, alone_x/y/z/yaw,
    coordination_changed, changed_by). While the mission
    runs, DIR holds checkpoint.npz (every checkpoint_interval_s of simulated
    time), which --resume DIR continues from. Ctrl-C stops the mission between
    two cycles, still writes the outputs whole, and exits with 130.
    """
    from .progress import MissionProgress, closing_lines
    from labsim.mission.interrupt import ctrl_c

    with ctrl_c() as request, MissionProgress(quiet) as progress:     # the group's, armed before the options
        result, out_dir = _mission(progress, config_path, world, robots, strategy, sensor, seed, max_time,
                                   out_dir, record_name, resume_dir, trace, deploy)
    s = result.summary
    resumed = f"; resumed from t = {', '.join(f'{t:.0f}' for t in s['resumed_from_s'])} s" \
        if s["resumed_from_s"] else ""
    click.echo(f"{s['stop_reason']} at t = {s['mission_time_s']:.0f} s (simulated), wall {s['wall_time_s']:.1f} s; "
               f"entropy {s['initial_entropy_bits']:.0f} -> {s['final_entropy_bits']:.0f} bits "
               f"({100 * s['final_entropy_fraction']:.1f}%){resumed}")
    acc = s["accuracy"]
    click.echo(f"observed {100 * acc['observed_share']:.1f}% of the volume; occupied precision "
               f"{_pct(acc['occupied_precision'])}, recall {_pct(acc['occupied_recall'])}")
    for line in closing_lines(out_dir, record_name):
        click.echo(line)
    if request.seen or s["stop_reason"] == "interrupted":
        click.echo("interrupted (Ctrl-C)", err=True)
        raise click.exceptions.Exit(130)


def _mission(progress, config_path, world, robots, strategy, sensor, seed, max_time, out_dir, record_name,
             resume_dir, trace, deploy):
    """The mission command's work: a new mission or a resumed one, and its outputs; (result, folder)."""
    from labsim.mission.checkpoint import CHECKPOINT
    from labsim.mission.config import MissionConfig, load_config
    from labsim.mission.outputs import claimed_output_dir, write_outputs
    from labsim.mission.preflight import check_mission
    from labsim.mission.runner import MissionRunner

    recorder, claim = None, contextlib.ExitStack()     # the output folder's lock, held to the end
    try:
        if resume_dir is not None:
            given = [opt for opt, val in (("--config", config_path), ("--world", world), ("--robots", robots),
                                          ("--strategy", strategy), ("--sensor", sensor), ("--seed", seed),
                                          ("--deploy", deploy),
                                          ("--max-time", max_time), ("--out", out_dir), ("--record", record_name),
                                          ("--trace", trace or None))
                     if val is not None]
            if given:
                raise click.UsageError(f"--resume takes every setting from the checkpoint and writes into its "
                                       f"folder; drop {', '.join(given)}")
            out_dir = resume_dir
            _check_resumable(resume_dir)
            claim.enter_context(claimed_output_dir(out_dir, checkpoint_ok=True))
            runner = MissionRunner.resume(resume_dir)
            cfg = runner.config
        else:
            cfg = load_config(config_path) if config_path else MissionConfig()
            cfg = cfg.with_options(world=world, robots=robots, strategy=strategy, sensor=sensor, seed=seed,
                                   max_time_s=max_time).with_deploy(deploy)
            spec = check_mission(cfg)
            if out_dir is None:
                out_dir = _fresh_dir(Path("runs") / f"{spec.name}-{cfg.robots}r-{cfg.strategy}-{cfg.sensor}-s{cfg.seed}")
            claim.enter_context(claimed_output_dir(out_dir))
            recorder = _recorder(out_dir, record_name) if record_name else None
            runner = MissionRunner(cfg, observer=recorder, out_dir=out_dir, trace=trace)
        progress.aim(cfg.stop_entropy_fraction, cfg.max_time_s)
        runner.progress, runner.on_loaded = progress, progress.on_loaded
        try:
            result = runner.run()     # what only the simulator finds (a start pose it cannot place) is a ValueError
            progress.writing()
            write_outputs(result, out_dir, runner.spec.bounds)
        except BaseException:
            if recorder:
                recorder.abort()
            raise
        if recorder:                      # the runner's on_end closed it: move it in beside the outputs
            os.replace(recorder.path, out_dir / record_name)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    except OSError as exc:            # the disk filled or went read-only during the mission
        kept = out_dir is not None and (out_dir / CHECKPOINT).is_file()
        raise click.ClickException(describe(exc) + (f"; the last checkpoint is kept: `entromap mission --resume "
                                                    f"{out_dir}` continues from it" if kept else "")) from None
    finally:
        claim.close()
    return result, out_dir


def _check_resumable(folder: Path) -> None:
    """A folder --resume can continue: a killed mission's, holding its checkpoint (ValueError otherwise)."""
    from labsim.mission.checkpoint import CHECKPOINT

    if not folder.is_dir():
        raise ValueError(f"cannot resume {folder}: no such folder")
    if (folder / "summary.json").exists():
        raise ValueError(f"cannot resume {folder}: its mission has finished (summary.json is there)")
    if not (folder / CHECKPOINT).exists():
        raise ValueError(f"cannot resume {folder}: it holds no {CHECKPOINT} (a mission writes one into its "
                         f"--out folder every checkpoint_interval_s of simulated time)")


@main.command()
@click.option("--config", "config_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Base mission TOML for every run (strategy, robots and seed are set per run).")
@click.option("--world", cls=_Defaults, help=WORLD_HELP)
@click.option("--robots", "robots", cls=_Defaults,
              help="Comma-separated team sizes.  [default: {teams}; with --full {full_teams}]")
@click.option("--strategies", help="Comma-separated strategies.  [default: the mission's default, its uncoordinated "
                                   "twin, coordinated and uncoordinated; with --full every registered one, as "
                                   "`mission --help` lists them, the mission's default first]")
@click.option("--sensor", type=SENSOR_CHOICE, default="raycast", show_default=True)
@click.option("--deploy", type=DEPLOY_CHOICE, cls=_Defaults, help=DEPLOY_HELP)
@click.option("--seeds", type=click.IntRange(min=1), cls=_Defaults,
              help="Seeds 0..N-1; a seed gives every strategy the same start poses and noise.  "
                   "[default: {seeds}; with --full {full_seeds}]")
@click.option("--full", is_flag=True, cls=_Defaults,
              help="The full grid (every strategy, teams of {full_teams}, {full_seeds} seeds: hours) instead of the "
                   "default one (minutes); --robots, --strategies and --seeds still override it.")
@click.option("--max-time", "max_time", type=click.FloatRange(min=0, min_open=True),
              help="Simulated time limit per run, s.  [default: the config's]")
@click.option("--fraction", type=click.FloatRange(0, 1, min_open=True, max_open=True), cls=_Defaults,
              help="Entropy fraction H/H0 of the headline team-vs-single comparison (the table also gives the "
                   "others).  [default: {stop_entropy_fraction:g}, the default stop fraction, which single robots "
                   "reach within the default time limit]")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Local worker processes.  [default: number of CPUs]")
@click.option("--ray-address", help="Run on a Ray cluster at this address ('local' starts one here).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), default=Path("runs/compare"),
              show_default=True, help="Output folder; runs already in DIR/runs with the same settings are not run "
                                      "again (failed ones are).")
@click.option("--force", is_flag=True,
              help="Rerun the runs DIR/runs holds from other settings instead of refusing the folder.")
def compare(config_path, world, robots, strategies, sensor, seeds, full, max_time, fraction, workers, ray_address,
            out_dir, force, deploy):
    """Compare strategies and team sizes over seeds: compare.csv, compare_table.csv, compare.json,
    a table and plots.

    Every (strategy, team size, seed) mission runs once; each finished run is
    kept in DIR/runs, so an interrupted sweep resumes where it stopped. The
    number of runs and a rough duration are printed before the first starts.
    The table gives means with 95% confidence intervals, and team mission time
    as a percentage of one robot's, beside the paper's 62.4% (coordinated) and
    72.1% (uncoordinated) for two robots in the lab, the paper's own setting;
    compare_table.csv holds every metric per configuration.
    """
    import os

    from entromap.io.lock import folder_lock
    from labsim.experiments.report import flatten, summary_table, write_plots, write_tables
    from labsim.experiments.sweep import default_grid, plan
    from labsim.mission.config import MissionConfig, load_config

    grid = default_grid(full)
    fraction = MissionConfig().stop_entropy_fraction if fraction is None else fraction
    sizes, names = _team_sizes(robots, grid), _strategy_names(strategies, grid)
    seeds = grid.seeds if seeds is None else seeds
    try:
        base = load_config(config_path) if config_path else MissionConfig()
        base = base.with_options(world=world, sensor=sensor, max_time_s=max_time).with_deploy(deploy)
        runs = plan(base, names, sizes, seeds)
        if out_dir.exists() and not out_dir.is_dir():
            raise ValueError(f"{out_dir} exists and is not a folder")
        if not out_dir.parent.exists():
            raise ValueError(f"cannot create {out_dir}: folder {out_dir.parent} does not exist")
        click.get_current_context().with_resource(folder_lock(out_dir))    # one sweep at a time in DIR
        fractions = sorted(set(base.report_fractions) | {fraction}, reverse=True)
        workers = workers or os.cpu_count() or 1
        todo = _announce(runs, f"{len(names)} strategies x teams of {', '.join(map(str, sizes))} x {seeds} seeds "
                               f"in {base.world}, {base.sensor}", out_dir, workers, ray_address)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    if not full and robots is None and strategies is None and seeds == grid.seeds:
        click.echo(f"(the default grid; --full: {default_grid(True).runs} runs, for hours)", err=True)
    records = _sweep(runs, todo, out_dir, workers, ray_address, force)
    rows = [flatten(r, fractions) for r in records]
    write_tables(rows, records, out_dir, fraction, fractions)
    write_plots(records, rows, out_dir, fractions, fraction)
    click.echo(summary_table(rows, fraction))
    failed = sum(r["status"] != "ok" for r in records)
    click.echo(f"\n{len(records) - failed} runs ok, {failed} failed; outputs in {out_dir}/: compare_table.csv (every "
               f"metric per configuration), compare.csv (a row per run), compare.json, entropy.png, "
               f"time_to_fraction.png, speedup.png; runs/ holds each run (the same command resumes)")
    if failed:
        raise click.ClickException(f"{failed} run(s) failed (the same command retries them)")


def _team_sizes(robots: str | None, grid) -> list[int]:
    """``--robots``: comma-separated team sizes, the grid's by default."""
    try:
        sizes = list(grid.robots) if robots is None else [int(x) for x in robots.split(",") if x.strip()]
    except ValueError:
        raise click.BadParameter(f"expected comma-separated integers, got {robots!r}", param_hint="--robots") from None
    if not sizes or min(sizes) < 1:
        raise click.BadParameter(f"team sizes must be >= 1, got {robots!r}", param_hint="--robots")
    return sizes


def _strategy_names(strategies: str | None, grid) -> list[str]:
    """``--strategies``: comma-separated registered names, the grid's by default."""
    from entromap.explore.selection import STRATEGIES
    from entromap.validate import did_you_mean

    names = list(grid.strategies) if strategies is None else [s.strip() for s in strategies.split(",") if s.strip()]
    unknown = [s + did_you_mean(s, STRATEGIES) for s in names if s not in STRATEGIES]
    if unknown or not names:
        raise click.BadParameter(f"unknown strategy {', '.join(unknown) or '(none given)'} "
                                 f"(known: {', '.join(sorted(STRATEGIES))})", param_hint="--strategies")
    return names


def _sweep(runs, todo: int, out_dir: Path, workers: int, ray_address, force: bool) -> list[dict]:
    """Run the sweep with a bar over the runs to do; its records (one-line errors, exit 130 on Ctrl-C)."""
    from labsim.experiments.sweep import run_sweep

    with click.progressbar(length=todo, label="runs", file=sys.stderr) as bar:
        def tick(key, record):
            bar.update(1)
            if record["status"] != "ok":
                click.echo(f"\nrun {key.name} failed: {record['error']}", err=True)
        try:
            return run_sweep(runs, out_dir, workers=workers, ray_address=ray_address, on_record=tick, force=force)
        except ValueError as exc:
            raise click.ClickException(str(exc)) from None
        except OSError as exc:
            raise click.ClickException(f"{describe(exc)}; the runs stored before are in {out_dir / 'runs'}, "
                                       f"and the same command resumes from them") from None
        except KeyboardInterrupt:
            click.echo(f"\ninterrupted: the finished runs are in {out_dir / 'runs'}; the same command resumes",
                       err=True)
            raise click.exceptions.Exit(130) from None


@main.command()
@click.argument("map_path", metavar="MAP", type=click.Path(dir_okay=False, path_type=Path))
@click.argument("out", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--threshold", type=click.FloatRange(0, 1), default=None,
              help="Export voxels whose expected coverage E[C] exceeds this [default: the voxels the robots "
                   "believe covered: a return and E[C] above the sensor model's obstacle coverage].")
@click.option("--color-by", type=COLOR_BY_CHOICE,
              help="Colours of PLY/VRML cubes [default: coverage]; for .ot, writes a coloured ColorOcTree.")
def export(map_path, out, threshold, color_by):
    """Export a saved map (MAP.npz) by OUT's extension: PLY or VRML 2.0 cubes (.ply, .wrl), an
    OctoMap binary tree (.bt: occupied as the export's voxels, free where observed and not, unknown
    where unobserved) or full tree (.ot: each voxel's E[C] as its occupancy probability). OctoMap
    files need the octomap extra: pip install 'entromap[octomap]'."""
    import entromap.io
    from entromap import VoxelMap
    from entromap.io.files import distinct_output

    try:
        distinct_output(out, [map_path], "OUT")
        m = VoxelMap.load(map_path)
        entromap.io.export(m, out, threshold=threshold, color_by=color_by)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    occupied = len(m.occupied_centres(threshold))
    if out.suffix.lower() in (".bt", ".ot"):       # OctoMap trees hold every observed voxel
        click.echo(f"wrote {len(m)} voxels ({occupied} occupied) to {out}")
    else:
        click.echo(f"wrote {occupied} voxels to {out}")


@main.command("import")
@click.argument("tree_path", metavar="IN", type=click.Path(path_type=Path))
@click.argument("out", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--bins", type=click.IntRange(min=2), default=128, show_default=True, help="Coverage bins per voxel.")
@click.option("--bounds", help="Keep the voxels inside x0,y0,z0,x1,y1,z1 (m) and bound the map there.  "
                               "[default: unbounded]")
def import_(tree_path, out, bins, bounds):
    """Read an OctoMap tree (IN.bt or IN.ot) into a native map (OUT.npz).

    Each leaf becomes voxels whose coverage pdf is the one of entromap's sensor
    model with the fewest observations whose E[C] is within 0.005 of the stored
    occupancy probability, on the same side of 0.5. Needs the octomap extra.
    """
    from entromap import VoxelMap
    from entromap.io.files import distinct_output

    try:
        distinct_output(out, [tree_path], "OUT")
        m = VoxelMap.from_octomap(tree_path, bins=bins, bounds=_parse_bounds(bounds))
        m.save(out)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(f"read {len(m)} voxels ({len(m.occupied_centres())} occupied) from {tree_path}; wrote {out}")


@main.command()
@click.argument("clouds", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The map file to write (.npz).")
@click.option("--voxel-size", type=click.FloatRange(min=0, min_open=True), default=0.1, show_default=True,
              help="Voxel edge, m.")
@click.option("--max-range", type=click.FloatRange(min=0, min_open=True),
              help="Rays are cut at this range, m (their end is then no hit).  [default: none]")
@click.option("--bounds", help="Map only inside x0,y0,z0,x1,y1,z1 (m).  [default: unbounded]")
@click.option("--bins", type=click.IntRange(min=2), default=128, show_default=True, help="Coverage bins per voxel.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def integrate(clouds, out, voxel_size, max_range, bounds, bins, quiet):
    """Integrate point clouds with sensor poses into a map (OUT.npz).

    Each CLOUD is a manifest (.toml or .csv: one PLY or PCD file per row with its
    pose x, y, z, roll, pitch, yaw and optional frame = sensor|world) or an
    OctoMap scan-graph text file (NODE x y z roll pitch yaw, then that scan's
    points in the sensor frame). A bad file stops with an error naming the file
    and line, and nothing is written.
    """
    import resource
    import time

    from entromap import VoxelMap
    from entromap.io.clouds import integrate_scans, scan_sources
    from entromap.io.files import distinct_output

    t0 = time.perf_counter()
    try:
        m = VoxelMap(voxel_size, bins, _parse_bounds(bounds))
        sources = [s for path in clouds for s in scan_sources(path)]
        distinct_output(out, [*clouds, *(s.label for s in sources)], "--out")
        with click.progressbar(length=len(sources), label=f"{len(sources)} scans", file=sys.stderr,
                               hidden=quiet) as bar:
            n = integrate_scans(m, sources, max_range, on_scan=lambda src, k: bar.update(1))
        m.save(out)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    wall = time.perf_counter() - t0
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    click.echo(f"{len(sources)} scans, {n} points -> {len(m)} voxels ({len(m.occupied_centres())} occupied) "
               f"in {wall:.2f} s; map {m.nbytes / 2**20:.1f} MiB ({m.nbytes / max(len(m), 1):.1f} bytes/voxel), "
               f"peak memory {peak_mib:.0f} MiB; wrote {out}")


@main.command()
@click.argument("target", metavar="DIR", type=click.Path(path_type=Path))
@click.option("--web", is_flag=True, help="Serve rerun's web viewer from here instead of opening a window "
                                          "(no display needed; Ctrl-C stops it).")
def view(target, web):
    """Open a mission's recording (DIR/*.rrd, made by `mission --record`, or an .rrd file) in rerun's viewer."""
    import subprocess

    from labsim.mission.record import find_recording, viewer_command

    try:
        rrd = find_recording(target)
        cmd = viewer_command(rrd, web)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    if web:
        subprocess.run(cmd, check=False)
    else:
        subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        click.echo(f"opened {rrd} in the rerun viewer")


@main.command()
@click.argument("run_dir", metavar="DIR", type=click.Path(path_type=Path))
@click.option("--threshold", type=click.FloatRange(0, 1), default=None,
              help="Draw voxels whose expected coverage E[C] exceeds this [default: the voxels the robots "
                   "believe covered, as the exports].")
@click.option("--color-by", type=COLOR_BY_CHOICE, default="coverage", show_default=True)
def report(run_dir, threshold, color_by):
    """Write DIR/report.html: a mission's summary, entropy and mission pictures and an interactive
    3-D view of its final map, in one self-contained page (no network needed to open it)."""
    from labsim.mission.html_report import write_report

    try:
        path = write_report(run_dir, threshold=threshold, color_by=color_by)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")


def _parse_bounds(text):
    """``x0,y0,z0,x1,y1,z1`` in metres as ((x0, y0, z0), (x1, y1, z1)), or None."""
    if text is None:
        return None
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 6:
        raise click.BadParameter(f"expected six comma-separated numbers x0,y0,z0,x1,y1,z1, got {text!r}",
                                 param_hint="--bounds")
    return (vals[:3], vals[3:])


@main.command()
@click.argument("map_path", metavar="MAP", type=click.Path(dir_okay=False, path_type=Path))
def info(map_path):
    """Print a saved map's voxel size, bins, bounds, voxel counts and entropy."""
    from entromap import VoxelMap

    try:
        m = VoxelMap.load(map_path)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    bounds = "none" if m.bounds is None else " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(*m.bounds))
    click.echo(f"file          {map_path}")
    click.echo(f"voxel size    {m.voxel_size:g} m")
    click.echo(f"bins          {m.bins}")
    click.echo(f"bounds        {bounds} m")
    if m.bounds is not None:
        click.echo(f"voxels        {m.grid.n_voxels} in bounds, {len(m)} observed")
    else:
        click.echo(f"voxels        {len(m)} observed")
    click.echo(f"occupied      {len(m.occupied_centres())} ({m.model.covered_rule})")
    click.echo(f"entropy       {m.entropy():.1f} bits")
    click.echo(f"storage       {m.nbytes} bytes")


def _recorder(out_dir: Path, name: str):
    """A rerun recorder writing beside DIR until the outputs are in place (ValueError if it cannot)."""
    from labsim.mission.record import RerunRecorder

    if Path(name).name != name or not name.endswith(".rrd"):
        raise ValueError(f"--record takes a file name ending in .rrd (written into the output folder), got {name!r}")
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    return RerunRecorder(out_dir.parent / f".{out_dir.name}.{name}", recording_id=out_dir.name)


def _fresh_dir(base: Path) -> Path:
    """``base``, or ``base-2``, ``base-3``... the first that does not exist yet (its parent is created)."""
    base.parent.mkdir(parents=True, exist_ok=True)
    out, k = base, 1
    while out.exists():
        k += 1
        out = base.with_name(f"{base.name}-{k}")
    return out


def _announce(runs, grid: str, out_dir: Path, workers: int, ray_address) -> int:
    """Say, before a sweep starts, how many runs it has and roughly how long they take; the number to run."""
    from labsim.experiments.sweep import estimate

    todo, wall_s, pace = estimate(runs, out_dir, 1 if ray_address else workers)
    held = f"{todo} to run ({len(runs) - todo} already in {out_dir / 'runs'}), " if todo < len(runs) else ""
    if not todo:
        when = "nothing to run"
    elif ray_address:
        when = "on the Ray cluster"
    else:
        when = f"about {_duration(wall_s)} on {workers} workers, at {pace}"
    click.echo(f"{len(runs)} runs: {grid}; {held}{when}", err=True)
    return todo


def _duration(seconds: float) -> str:
    """``40 s``, ``12 min``, ``3.5 h``: a rough duration as a reader says it."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def _pct(x):
    return "n/a" if x is None else f"{100 * x:.1f}%"


if __name__ == "__main__":
    main()
