"""The `gaitjump` command: a thin layer that dispatches to one module per subcommand.

Each subcommand module defines `add_arguments(parser)` and `run(args) -> int`; its one-line help is here, so that
`gaitjump --help` answers without importing any study (only the chosen subcommand's module is imported). Errors
that users can cause (bad values, unreadable files) surface as one line on stderr and exit code 2; a failed solve
exits 1; Ctrl-C exits 130 within a second (`interruption`). A subcommand with `--out` writes through a
`ResultFolder`: `args.out` is its staging folder, `args.results` the folder object whose `target` and
`failure_summary` the messages name; the run is swapped in when `run` returns 0, put where `failure_summary` says
when it returns 1, and dropped otherwise, so an error or an interrupt never touches a previous result. Solves
print a progress line to stderr (`--quiet` silences it) and keep their IPOPT logs in the result's `ipopt/` folder.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "model": ("gaitjump.problems.command_line.model_command",
              "print the segment table of a subject scaled from mass and height (de Leva 1996 or Winter 2009)"),
    "inverse": ("gaitjump.problems.command_line.inverse_command",
                "classical (Newton-Euler) inverse dynamics of a gait trial: joint moments, reaction forces, hip "
                "residual"),
    "track": ("gaitjump.problems.command_line.track_command",
              "track a measured stride with a multi-phase OCP; double-support split by optimisation"),
    "split": ("gaitjump.problems.command_line.split_command",
              "split one force plate's total into each foot's force (contact from the markers, double supports by "
              "optimisation)"),
    "events": ("gaitjump.problems.command_line.events_command",
               "find gait or jump events in a force-plate file (times in s on the file's clock)"),
    "jump": ("gaitjump.problems.command_line.jump_command",
             "predict the longest standing long jump of a subject (push-off, flight, heel touchdown), or the highest "
             "countermovement jump, and write its report"),
    "emg": ("gaitjump.problems.command_line.emg_command",
            "EMG per muscle (RMS, linear envelope, normalised to the mean or to MVC trials, over the gait cycle or "
            "jump phases) beside the trial's moments or forces"),
    "walk": ("gaitjump.problems.command_line.walk_command",
             "predict a walking stride at a prescribed average speed (torque-driven, smooth ground contact, free "
             "stride time and length) and write its report against Winter's normal adults"),
    "design": ("gaitjump.problems.command_line.design_command",
               "exoskeleton design: device sweeps on the standing long jump, or a device on a tracked measured "
               "stride"),
    "batch": ("gaitjump.problems.command_line.batch_command",
              "run many studies from a TOML spec (a grid, a list, a table of subjects, trials in a folder) on local "
              "processes or a Dask cluster"),
}
"""Subcommand name -> (module, one-line help)."""

DESCRIPTION = "Optimal control of human gait and the standing long jump on a sagittal 7-segment body."
EXIT_BAD_INPUT, EXIT_FAILED_SOLVE, INTERRUPT_EXIT_CODE = 2, 1, 130
"""Exit codes: an input error, a solve that failed (its summary is written), Ctrl-C (128 + SIGINT, as a shell)."""


class _Version(argparse.Action):
    """--version: the installed distribution's version, looked up only when asked (importlib.metadata costs a
    tenth of a second at start-up)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: object) -> None:
        super().__init__(option_strings, dest, nargs=0, help="print gaitjump's version and exit")

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: object,
                 option_string: str | None = None) -> None:
        from importlib import metadata

        try:
            version = metadata.version("gaitjump")
        except metadata.PackageNotFoundError:
            version = "unknown (not installed)"
        print(f"gaitjump {version}")
        parser.exit()


def _chosen(argv: Sequence[str]) -> str | None:
    """The subcommand named on the command line (the first word that is not an option), if it is one."""
    words = [word for word in argv if not word.startswith("-")]
    return words[0] if words and words[0] in SUBCOMMANDS else None


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only `command`'s module is imported and given its options (None: help texts only)."""
    parser = argparse.ArgumentParser(prog="gaitjump", description=DESCRIPTION)
    parser.add_argument("--version", action=_Version)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        subparser = sub.add_parser(name, help=help_text, description=help_text)
        if name == command:
            module = importlib.import_module(module_name)
            module.add_arguments(subparser)
            subparser.add_argument("--quiet", action="store_true", help="no progress lines while solving")
            subparser.set_defaults(run=module.run)
    return parser


def _one_line(error: BaseException) -> str:
    """The first line of an error's message (the user's mistake in one line)."""
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand; returns the exit code (0, 1 for a failed solve, 2 for bad input, 130 for Ctrl-C)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(_chosen(argv)).parse_args(argv)
    from gaitjump.ocp.ipopt import reporting
    from gaitjump.problems.command_line.interruption import InterruptGuard, caused_by_interrupt
    from gaitjump.problems.command_line.result_folder import ResultFolder

    results: ResultFolder | None = None

    def abandon() -> None:
        if results is not None:
            results.discard()

    def interrupted() -> str:
        if results is None:
            return f"gaitjump {args.command}: interrupted"
        if results.committed is not None:
            return f"gaitjump {args.command}: interrupted after the run was complete in {results.committed}"
        return f"gaitjump {args.command}: interrupted; nothing written, {results.target} left as it was"

    progress = None if args.quiet else sys.stderr
    guard = InterruptGuard(abandon, interrupted)

    def on_interrupt(within: BaseException | None = None) -> int:
        if guard.nested:  # a study inside a batch: the batch handles it (the result folder is discarded)
            raise KeyboardInterrupt("interrupted") from within
        if not guard.claim() and guard.claimant == "watchdog":  # the watchdog is already ending the process
            guard.wait_forever()
        guard.ignore_further()
        abandon()
        print(interrupted(), file=sys.stderr)
        return INTERRUPT_EXIT_CODE
    with guard:
        try:
            if getattr(args, "out", None) is None:
                with reporting(progress=progress):
                    return int(args.run(args) or 0)
            results = ResultFolder(args.out)
            with results:
                args.out, args.results = results.staging, results
                with reporting(progress=progress, log_dir=results.log_folder,
                               log_dir_shown=results.failure_target / results.log_folder.name):
                    code = int(args.run(args) or 0)
                if code in (0, EXIT_FAILED_SOLVE):
                    results.commit(failed=code == EXIT_FAILED_SOLVE)
                return code
        except KeyboardInterrupt:
            return on_interrupt()
        except Exception as error:
            if caused_by_interrupt(error):
                return on_interrupt(error)
            if not isinstance(error, (ValueError, OSError, KeyError)):
                raise
            print(f"gaitjump {args.command}: error: {_one_line(error)}", file=sys.stderr)
            return EXIT_BAD_INPUT


def console() -> None:
    """The `gaitjump` script: `main`, and after an interrupt an immediate exit (freeing a large NLP's CasADi graphs
    at interpreter shutdown takes most of a second, and every file is closed by then). Its solves run on one BLAS
    thread, as the batch workers' do (`blas_threads.use_one_blas_thread`)."""
    from gaitjump.problems.batch.blas_threads import use_one_blas_thread
    use_one_blas_thread()
    code = main()
    if code == INTERRUPT_EXIT_CODE:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    console()
