"""``cosim``: the command line (a thin argparse layer over the library, as fmpy's CLI is).

Subcommands: ``run``, ``plan``, ``plot``, ``export``, ``export-ssp``, ``build-fmus``, ``inspect``,
``schema``, ``study``; every one takes ``-q/--quiet`` (only its result and errors: no progress, no notes) and
``-v/--verbose`` (also what the library logs: the plan's FMUs and notes, where results go; twice:
debugging detail). ``cosim --version`` names the installed version.
Exit status: 0 on success, 1 on a failed run or bad input, 130 on Ctrl-C (SIGINT), 143 on SIGTERM
(:mod:`cosim.interrupts`: a run stops at the next step and closes its file and FMUs first).
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from pathlib import Path
from typing import Sequence, TextIO

from . import __version__
from .errors import CosimError
from .interrupts import SIGNALS, Deferral, Interrupted, stop_on_signals

EPILOG = """examples:
  cosim run scenarios/seed_piston.yaml
  cosim run scenarios/seed_piston.yaml --set coupling.step=2e-5 --set fluid.n_particles=1000 -o results/fine.h5
  cosim run scenarios/shock_tube_rigid.yaml --overwrite
  cosim run scenarios/seed_piston_c_structure.yaml --fmu-log        # FMU messages into <results>.fmu.log
  cosim plan scenarios/seed_piston.yaml --set coupling.mode=one_way
  cosim plot results/seed_piston.h5
  cosim export results/seed_piston.h5 -o seed_piston.csv
  cosim export-ssp scenarios/seed_piston.yaml --set coupling.strategy=parallel -o seed_piston.ssp
  cosim run seed_piston.ssp                                   # an SSP package runs as its scene
  cosim inspect build/fmus/c_structure.fmu
  cosim build-fmus
  cosim schema
  cosim study studies/coupling_over_H.yaml
"""


def _cmd_run(args):
    from .master import run
    from .run_report import summary_json
    from .scenario import load_scenario

    overrides = list(args.set)
    if args.fmu_log is not None:
        overrides.append(f"output.fmu_log=[{args.fmu_log}]")
    scenario = load_scenario(args.scenario, overrides)
    summary = run(scenario, output=args.output, overwrite=args.overwrite, progress=args.verbosity >= 0)
    print(summary_json(summary) if args.json else summary.text())
    return 0 if summary.complete else 1


def _cmd_plan(args) -> int:
    from .plan import EstimateUnavailable, build_plan, estimate_run, plan_data, plan_text
    from .scenario import load_scenario

    plan = build_plan(load_scenario(args.scenario, args.set), build=False)
    try:
        estimate = unavailable = None
        try:
            estimate = None if args.no_estimate else estimate_run(plan)
        except EstimateUnavailable as exc:
            unavailable = str(exc)
        if args.json:
            import json

            print(json.dumps(plan_data(plan, estimate, unavailable), indent=2))
        else:
            print(plan_text(plan, estimate, unavailable))
    finally:
        plan.close()
    return 0


PLAN_EPILOG = """examples:
  cosim plan scenarios/seed_piston.yaml
  cosim plan scenarios/seed_piston.yaml --set coupling.mode=none      # the fluid alone, no structure FMU
  cosim plan scenarios/seed_piston.yaml --set fluid.effects.heat_conduction=true --json

Prints the FMUs (which, from where, built or to be built), the effects per side with their
parameters, the strategy and its options, the coupling steps, an estimate of the fluid's CFL
sub-steps and of the wall time (a short in-process probe of the scene's fluid; --no-estimate skips
it). Builds nothing and runs no FMU.
"""


def _cmd_plot(args) -> int:
    from .plots import plot_results

    try:
        written = plot_results(args.results, args.out_dir)
    except OSError as exc:  # the figures' folder or files (a missing results file is a ResultsFileError)
        raise CosimError(
            f"cannot write the figures of {args.results}: [Errno {exc.errno}] {exc.strerror} ({exc.filename})"
        ) from None
    for path in written:
        print(path)
    return 0


def _cmd_export(args) -> int:
    from .results import export_csv

    out = Path(args.output) if args.output else Path(args.results).with_suffix(".csv")
    try:
        rows = export_csv(args.results, out)
    except (OSError, ValueError) as exc:
        raise CosimError(f"cannot export {args.results}: {exc}") from None
    print(f"{out} ({rows} rows)")
    return 0


def _cmd_export_ssp(args) -> int:
    from .plan import build_plan
    from .scenario import load_scenario
    from .ssp import export_plan

    scenario = load_scenario(args.scenario, args.set)
    out = Path(args.output) if args.output else Path(f"{scenario.name}.ssp")
    if out.exists() and not args.overwrite:  # before the FMUs are built
        raise CosimError(f"{out} exists; refusing to overwrite it (give --overwrite to replace it, or another -o)")
    plan = build_plan(scenario)
    try:
        print(export_plan(plan, out, overwrite=args.overwrite))
    finally:
        plan.close()
    return 0


EXPORT_SSP_EPILOG = """examples:
  cosim export-ssp scenarios/seed_piston.yaml -o seed_piston.ssp
  cosim export-ssp scenarios/seed_piston.yaml --set coupling.strategy=parallel --set end_time=2e-3 -o short.ssp

Writes an SSP 1.0 package (docs/howto/ssp.md): SystemStructure.ssd with the fluid and structure
components, their connectors with units, the piston's connections as linear transformations, the
default experiment and the coupling step; the FMUs and the parameter sets (.ssv) under resources/.
libcosim runs it as it stands; cosim run reads it back as the same scene.
"""


def _cmd_build(args) -> int:
    if args.sanitize:
        import os

        from fmus.native import SANITIZE_ENV

        os.environ[SANITIZE_ENV] = args.sanitize
    from fmus.build import build_all

    for name, path in build_all(args.out_dir).items():
        print(f"{name}: {path}")
    return 0


def _cmd_inspect(args) -> int:
    from .fmi import FMU, describe_fmu

    path = Path(args.fmu)
    if not path.is_file():
        from fmus.build import FMU_NAMES

        from .plan import builtin_fmu

        if args.fmu not in FMU_NAMES:
            raise CosimError(
                f"no such FMU file {args.fmu!r}; give a path or one of the project's FMUs: {', '.join(FMU_NAMES)}"
            )
        path = builtin_fmu(args.fmu)
    fmu = FMU(path, runnable=False)  # describe what the master cannot run too, saying why
    print(describe_fmu(fmu))
    return 0


def _cmd_schema(args) -> int:
    from .scenario import reference_table

    print(reference_table())
    return 0


def _cmd_study(args):
    from .study.schema import reference_table as study_reference

    if args.schema:
        print(study_reference())
        return 0
    if args.study is None:
        raise CosimError("give a study file (or --schema for the study file reference)")
    from .study import load_study, run_study
    from .study.runner import describe_plan

    study = load_study(args.study)
    if args.list:
        print(describe_plan(study, args.output, args.cache))
        return 0
    log = (lambda text: None) if args.verbosity < 0 else None  # None: the runner's progress lines on stderr
    report = run_study(
        study,
        jobs=args.jobs,
        scheduler=args.scheduler,
        out_dir=args.output,
        cache_dir=args.cache,
        retry_failed=args.retry_failed,
        rerun_stale=args.rerun_stale,
        log=log,
    )
    print(report.text())
    return 0 if report.failed == 0 else 1


STUDY_EPILOG = """examples:
  cosim study studies/coupling_over_H.yaml                 # one run at a time (timings undistorted)
  cosim study studies/sph_resolution.yaml -j 2             # two at a time: faster, timings distorted
  cosim study studies/coupling_over_H.yaml --scheduler tcp://10.0.0.5:8786   # on a Dask cluster
  cosim study studies/coupling_over_H.yaml --list          # the runs and which are cached; runs nothing
  cosim study --schema                                     # the study file reference

Finished runs are cached by the hash of their resolved scenario (and FMUs): an interrupted study
resumes where it stopped, an unchanged one reruns nothing. Exit status 1 when any run failed (the
table and plots are still written).
"""


def _common_options() -> argparse.ArgumentParser:
    """``-q`` and ``-v``, taken by every subcommand (``verbosity``: -1 quiet, 0 default, 1 and 2 verbose)."""
    common = argparse.ArgumentParser(add_help=False)
    group = common.add_mutually_exclusive_group()
    group.add_argument(
        "-q",
        "--quiet",
        dest="verbosity",
        action="store_const",
        const=-1,
        default=0,
        help="only the result and errors: no progress bar, no notes",
    )
    group.add_argument(
        "-v",
        "--verbose",
        dest="verbosity",
        action="count",
        default=0,
        help="also what the library logs (the plan's FMUs and notes, where results go); -vv: more",
    )
    return common


class _Stderr(logging.StreamHandler):
    """A handler writing to the ``sys.stderr`` of the moment it writes (a test or a notebook may
    have replaced the one of the moment the handler was made)."""

    @property
    def stream(self) -> TextIO:
        return sys.stderr

    @stream.setter
    def stream(self, value: object) -> None:
        pass


def _configure_logging(verbosity: int) -> None:
    """The ``cosim`` loggers' messages on stderr: warnings by default, errors only when quiet."""
    level = {-1: logging.ERROR, 0: logging.WARNING, 1: logging.INFO}.get(verbosity, logging.DEBUG)
    logger = logging.getLogger("cosim")
    logger.setLevel(level)
    if not any(isinstance(h, _Stderr) for h in logger.handlers):
        handler = _Stderr()
        handler.setFormatter(logging.Formatter("cosim: %(message)s"))
        logger.addHandler(handler)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cosim",
        description="Partitioned fluid-structure co-simulation on "
        "FMI 2.0 and 3.0: run scenarios, plot results, build and inspect FMUs.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"cosim (fsi-fmi) {__version__}")
    common = _common_options()
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def command(name, **kwargs):
        return sub.add_parser(name, parents=[common], **kwargs)

    p = command(
        "run",
        help="run a scenario and write one HDF5 results file",
        epilog="example: cosim run scenarios/seed_piston.yaml --set coupling.predictor=none",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", help="scenario YAML file, or an SSP package (.ssp, .ssd, or a folder holding one)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a scenario key (YAML scalar rules; repeatable), e.g. fluid.regions[1].rho=8",
    )
    p.add_argument("-o", "--output", help="results file (default: output.file or results/<scenario>.h5)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing results file")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument(
        "--fmu-log",
        nargs="?",
        const="all",
        metavar="CATEGORIES",
        help="turn FMU debug logging on, into <results>.fmu.log: all categories, or those given "
        "(comma-separated, e.g. logStatusError,logFmi2Call; cosim inspect lists an FMU's); "
        "the same as --set output.fmu_log=...",
    )
    p.set_defaults(func=_cmd_run)

    p = command(
        "plan",
        help="what a run would do and cost, without running it",
        epilog=PLAN_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", help="scenario YAML file, or an SSP package")
    p.add_argument(
        "--set", action="append", default=[], metavar="KEY.PATH=VALUE", help="override a scenario key, as for run"
    )
    p.add_argument("--no-estimate", action="store_true", help="skip the cost estimate (its probe takes ~1 s)")
    p.add_argument("--json", action="store_true", help="print the plan as JSON")
    p.set_defaults(func=_cmd_plan)

    p = command(
        "plot",
        help="PNG figures from a results file (paper Figs. 6 and 7)",
        epilog="example: cosim plot results/seed_piston.h5 --out-dir figures",
    )
    p.add_argument("results", help="results HDF5 file")
    p.add_argument("--out-dir", help="folder for the PNGs (default: next to the results file)")
    p.set_defaults(func=_cmd_plot)

    p = command(
        "export",
        help="a results file's interface history as CSV (for other tools)",
        epilog="example: cosim export results/seed_piston.h5 -o seed_piston.csv",
    )
    p.add_argument("results", help="results HDF5 file")
    p.add_argument("-o", "--output", help="CSV file (default: the results file with the suffix .csv)")
    p.set_defaults(func=_cmd_export)

    p = command(
        "export-ssp",
        help="a scenario as an SSP 1.0 package other masters run (libcosim, FMPy)",
        epilog=EXPORT_SSP_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", help="scenario YAML file (or an SSP package)")
    p.add_argument(
        "--set", action="append", default=[], metavar="KEY.PATH=VALUE", help="override a scenario key, as for run"
    )
    p.add_argument("-o", "--output", help="the package to write (default: <scenario name>.ssp)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing file")
    p.set_defaults(func=_cmd_export_ssp)

    p = command("build-fmus", help="build the project's FMUs (fmus.build.build_all)")
    p.add_argument("--out-dir", help="folder for the FMUs (default: the fmus package's build folder)")
    p.add_argument(
        "--sanitize",
        choices=["address"],
        help="compile the C code with AddressSanitizer (as "
        "FSI_FMI_SANITIZE=address does; default folder build/fmus-address); runs need the ASan "
        "runtime preloaded: LD_PRELOAD=$(gcc -print-file-name=libasan.so)",
    )
    p.set_defaults(func=_cmd_build)

    p = command(
        "inspect",
        help="an FMU's variables, units, causality and declared capabilities",
        epilog="example: cosim inspect fsi_structure   (or a path to any .fmu)",
    )
    p.add_argument("fmu", help="path of an .fmu, or the name of one of the project's FMUs")
    p.set_defaults(func=_cmd_inspect)

    p = command("schema", help="print the scenario reference (every key, default, allowed values)")
    p.set_defaults(func=_cmd_schema)

    p = command(
        "study",
        help="accuracy-cost study: axes of runs, errors against a reference, Pareto and order plots",
        epilog=STUDY_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("study", nargs="?", help="study YAML file")
    p.add_argument("-j", "--jobs", type=int, default=1, help="runs at a time in local processes (default 1)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on the Dask cluster of this scheduler")
    p.add_argument(
        "-o",
        "--output",
        metavar="OUTDIR",
        help="folder for the table and plots (default: <study folder>/results/<study name>)",
    )
    p.add_argument("--cache", metavar="DIR", help="run cache (default: <study folder>/results/cache, or OUTDIR/cache)")
    p.add_argument("--retry-failed", action="store_true", help="rerun cached runs that failed")
    p.add_argument("--rerun-stale", action="store_true", help="rerun cached runs made with other solver sources")
    p.add_argument("--list", action="store_true", help="list the runs and whether each is cached; run nothing")
    p.add_argument("--schema", action="store_true", help="print the study file reference")
    p.set_defaults(func=_cmd_study)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    command = "(starting)"
    try:
        with stop_on_signals():  # first: a signal from here on ends in the exit status below
            args = build_parser().parse_args(argv)
            command = args.command
            _configure_logging(args.verbosity)
            return args.func(args)
    except CosimError as exc:
        print(f"cosim {command}: {exc}", file=sys.stderr)
        return 1
    except Interrupted as exc:
        print(f"cosim {command}: {exc}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        print(f"cosim {command}: interrupted (SIGINT)", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `cosim schema | head`: the reader left; not an error of ours
        sys.stdout = None
        return 0


def entry() -> None:
    """The ``cosim`` program: :func:`main`, then exit with its status.

    Outside :func:`main`'s own handlers SIGINT and SIGTERM are only recorded, then ignored while
    the interpreter shuts down (it restores the default action of a signal it handled, but not of
    an ignored one): a signal that arrives after the command has ended and reported does not turn
    a finished command into a process killed by that signal.
    """
    held = Deferral()
    handled = [signum for signum in SIGNALS if signal.getsignal(signum) is not signal.SIG_IGN]
    for signum in handled:
        signal.signal(signum, held.record)
    try:
        status = main()
    finally:
        for signum in handled:
            signal.signal(signum, signal.SIG_IGN)
    sys.exit(status)


if __name__ == "__main__":
    entry()
