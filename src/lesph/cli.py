"""Command line: ``lesph run``, ``lesph study``, ``lesph report``, ``lesph bench``, ``lesph cases``.

    lesph run [CASE] [--set key=value ...] [--out DIR] [--init-from RUN_DIR]
    lesph run --restart RUN_DIR [--set time.t_end=...]
    lesph study PRESET --L-dx 150 300 [--out DIR] [--jobs N] [--threads T] [--vary S.KEY=V1,V2]
    lesph report RUN_DIR ... [--out DIR] [--figures spectra,budget,pressure,histories]
    lesph bench [--sizes 150,300,600] [--json FILE]

CASE is a built-in case name (``lesph cases`` lists them) or a TOML file.  Every failure prints
one line ``lesph: error: ...``; the exit status says which:

    2    bad input (parameters, run directory, checkpoint, backend)
    3    the run blew up (its last good checkpoint is kept)
    4    an output file could not be written (full disk, quota): the previous files are intact
    130  stopped by SIGINT, 143 stopped by SIGTERM, after writing a checkpoint (128 + signal)
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path

EXIT_USAGE = 2
EXIT_BLOWUP = 3
EXIT_OUTPUT = 4


def _root() -> bool:
    """Whether this process prints: always, but for the ranks other than 0 of an MPI run
    (every rank meets the same error or message; one line is enough)."""
    from . import parallel
    return parallel.rank() == 0


def _say(msg: str) -> None:
    if _root():
        print(msg, file=sys.stderr, flush=True)


def _fail(msg: str, code: int = EXIT_USAGE):
    _say(f"lesph: error: {msg}")
    return code


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, like every other input error
        _say(f"lesph: error: {message} (see {self.prog} --help)")
        raise SystemExit(EXIT_USAGE)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="lesph", description="LES-SPH solver for turbulent flows")
    p.add_argument("--version", action="store_true",
                   help="print the version (and the git commit where known) and exit")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    # -h by hand: "lesph run CASE --help" also lists CASE's settings, which needs CASE parsed
    r = sub.add_parser("run", help="run a case", add_help=False)
    r.add_argument("-h", "--help", action="store_true",
                   help="show this help (and CASE's settings, if CASE is given) and exit")
    r.set_defaults(parser=r)
    r.add_argument("case", nargs="?", help="built-in case name or TOML case file "
                   "(default: the embedded Taylor-Green case)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter, e.g. --set taylor_green.Re=1000 (repeatable)")
    r.add_argument("--out", help="run directory (default: runs/<case>-<date>-<time>)")
    r.add_argument("--restart", metavar="RUN_DIR", help="continue RUN_DIR from its last "
                   "checkpoint")
    r.add_argument("--init-from", metavar="RUN_DIR", help="start from the fluid's u and rho "
                   "of RUN_DIR's last checkpoint (a run of the same case, any resolution), "
                   "interpolated onto this run's particles, and from its time (steady flows)")
    r.add_argument("--quiet", action="store_true", help="no progress output")
    r.add_argument("--dry-run", action="store_true", help="price the run and stop: particles, "
                   "time step, steps, wall time (from a few calibration steps of the run "
                   "itself), disk; nothing is written")
    b = sub.add_parser("bench", help="time the right-hand side and the step")
    b.add_argument("--scheme", help="scheme, comma-separated schemes, or 'all' (default "
                   "delta_sph; with --state, the run's own)")
    b.add_argument("--dim", type=int, default=2, choices=(2, 3),
                   help="2: 8x8 Taylor-Green array; 3: 3D Taylor-Green vortex (default 2)")
    b.add_argument("--sizes", default="150,300,600",
                   help="comma-separated L/dx values (N = (L/dx)^DIM); default 150,300,600")
    b.add_argument("--threads", default="1,all", help="thread counts, e.g. 1,2 or 1,all "
                   "(CPU backend)")
    b.add_argument("--backend", default="cpu", choices=("cpu", "cuda"),
                   help="where the kernels run (default cpu; cuda needs an NVIDIA GPU)")
    b.add_argument("--repeats", type=int, default=5, help="timed repetitions (median is kept)")
    b.add_argument("--state", metavar="RUN_DIR", help="time the state of RUN_DIR's last "
                   "checkpoint (its case and size; e.g. decaying turbulence in its turbulent "
                   "phase) instead of the Taylor-Green lattice; --sizes and --dim are unused")
    b.add_argument("--json", default="bench.json", help="JSON output file")
    b.add_argument("--plot", help="cost-per-particle plot (PNG; default: the JSON name with "
                   ".png)")
    c = sub.add_parser("cases", help="list built-in cases, schemes and their parameters, "
                       "or show one")
    c.add_argument("name", nargs="?", help="a case, a scheme or a section (e.g. dam_break, "
                   "sps, numerics): show that one only")
    from .study import PRESETS
    st = sub.add_parser("study", help="run the seed's decaying-turbulence matrix (resumable) "
                        "and write its figures", description="presets: " + "; ".join(
                            f"{k}: {v['doc']}" for k, v in PRESETS.items()))
    st.add_argument("preset", help="one of: " + ", ".join(PRESETS))
    st.add_argument("--L-dx", type=int, nargs="+", default=[150],
                    help="resolutions L/dx (default 150)")
    st.add_argument("--seeds", type=int, nargs="+", default=[1], help="packing seeds (default 1)")
    st.add_argument("--schemes", nargs="+", help="override the preset's schemes")
    st.add_argument("--Re", type=float, nargs="+", help="override the preset's Reynolds numbers")
    st.add_argument("--vary", action="append", default=[], metavar="SCHEME.KEY=V1,V2",
                    help="run that scheme once per value of one of its keys, e.g. --vary "
                    "ql_delta_les.sgs_model=smagorinsky,wale (repeatable: every combination)")
    st.add_argument("--t-end", type=float, default=5.0, help="tU/L to run to (default 5)")
    st.add_argument("--out", default="study", help="study directory (default ./study)")
    st.add_argument("--jobs", type=int, default=1, help="runs at a time (default 1)")
    st.add_argument("--threads", type=int, default=0, help="threads per run (0 = all cores)")
    st.add_argument("--dry-run", action="store_true", help="list the runs, their state and "
                    "price (a few calibration steps of each run not done), and the total")
    _report_options(st)
    rp = sub.add_parser("report", help="redraw the figures and tables from finished runs")
    rp.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    rp.add_argument("--out", default="report", help="output directory (default ./report)")
    rp.add_argument("--figures", default=",".join(_figures()),
                    help="comma-separated subset of " + ",".join(_figures()))
    _report_options(rp)
    return p


def _figures():
    from .report import FIGURES
    return FIGURES


def _report_options(p):
    p.add_argument("--times", type=float, nargs="+",
                   help="tU/L of the spectra (default: those of 1 2 3 5 that every run has a "
                   "snapshot at, else up to four of the runs' own snapshot times)")
    p.add_argument("--pressure-time", type=float, nargs="+", dest="pressure_times",
                   metavar="T", help="tU/L of the pressure fields, one figure each (default 3, "
                   "else the latest snapshot before it)")
    p.add_argument("--reference", nargs="+", default=[], metavar="SERIES_CSV",
                   help="spectral-reference series (validation/spectral/data/*_series.csv)")


def _raw_config(args) -> tuple[dict, str]:
    from .cases import CASES, DEFAULT_CASE, load_entry_points, load_file
    from .config import ConfigError, load_toml, parse_override, set_dotted
    if args.case is not None and args.case not in CASES:
        load_entry_points()
    if args.case is None:
        raw, label = {"case": DEFAULT_CASE}, DEFAULT_CASE
    elif args.case in CASES:
        raw, label = {"case": args.case}, args.case
    elif args.case.endswith(".py"):
        case = load_file(args.case)
        raw, label = {"case": case.NAME}, case.NAME
    elif args.case.endswith(".toml") or os.path.exists(args.case):
        raw, label = load_toml(args.case), Path(args.case).stem
    else:
        raise ConfigError(f"unknown case {args.case!r}: not a case ({', '.join(CASES)}), "
                          f"not a case file (.py) and no such file")
    for item in args.set:
        k, v = parse_override(item)
        set_dotted(raw, k, v)
    return raw, label


def _run_help(args) -> int:
    """``lesph run [CASE] --help``: the options, then CASE's settings (a built-in case, or
    the case a TOML file names)."""
    from .cases import CASES
    from .config import ConfigError
    args.parser.print_help()
    if args.case is None:
        print("\nlesph run CASE --help also lists CASE's settings; lesph cases lists the cases")
        return 0
    try:
        raw, _ = _raw_config(args)
    except ConfigError as e:
        return _fail(str(e))
    name = raw.get("case")
    if name not in CASES:
        return _fail(f"{args.case}: unknown case {name!r}; cases: {', '.join(CASES)}")
    print()
    _show_case(name, long=True)
    print("# change one with --set, e.g. --set " + next(
        (f"{name}.{k}={v.default!r}" for k, v in CASES[name].PARAMS.items()), "time.t_end=1"))
    return 0


def _header(sim) -> None:
    """The line that says what runs where, once the run is accepted: the case, the scheme,
    the ranks and the threads that run (not the count asked for: 0 is every core)."""
    from .parallel import comm
    c = comm()
    ranks = f"{c.size} MPI rank{'s' if c.size > 1 else ''} x " if c.parallel else ""
    n = sim.threads
    backend = sim.params["numerics"]["backend"]
    where = (f"on {ranks}{n} thread{'s' if n > 1 else ''}" if backend == "cpu"
             else f"on {ranks}the {backend} backend")
    _say(f"lesph: {sim.params['case']} with {sim.params['scheme']} {where} -> {sim.run_dir}")


def _run_dry(args) -> int:
    """``lesph run ... --dry-run``: the price of the run (:mod:`lesph.pricing`), one line."""
    from .backends import BackendUnavailable, require
    from .config import ConfigError
    from .pricing import describe, free_bytes, price, size
    from .runconfig import resolve
    from .simulation import BlowUp
    if args.restart:
        return _fail("--dry-run prices a new run; it does not take --restart")
    try:
        raw, label = _raw_config(args)
        params = resolve(raw)
        require(params["numerics"]["backend"])
        from .warm import ensure
        ensure(params)
        p = price(params, log=None if args.quiet else _say)
    except (ConfigError, BackendUnavailable) as e:
        return _fail(str(e))
    except BlowUp as e:
        return _fail(f"the calibration steps blew up: {e}", EXIT_BLOWUP)
    out = args.out or "runs"
    where, free = free_bytes(out)
    fits = "fits" if p.outputs.total <= free else "does NOT fit"
    print(f"lesph: {params['case']} with {params['scheme']}: {describe(p)}; {fits} in the "
          f"{size(free)} free under {where}")
    return 0


def cmd_run(args) -> int:
    from .backends import BackendUnavailable, require
    from .config import ConfigError, parse_override
    from .io import CheckpointError
    from .runconfig import resolve
    from .app import restart, start
    from .rundir import OutputError, RunDir, RunDirError
    from .simulation import BlowUp
    from .parallel import ParallelUnavailable, comm
    from .parallel.decomposition import DecompositionError
    from .stop import Interrupted, StopRequests
    if args.help:
        return _run_help(args)
    if args.dry_run:
        return _run_dry(args)
    progress = not args.quiet
    try:
        out = None
        c = comm()
        with StopRequests(announce=c.rank == 0) as stop:
            if args.restart:
                if args.case or args.out or args.init_from:
                    return _fail("--restart takes no CASE, --out or --init-from: the run "
                                 "directory has them")
                overrides = dict(parse_override(s) for s in args.set)
                sim = restart(args.restart, overrides, progress=progress, warm=True, stop=stop)
            else:
                raw, label = _raw_config(args)
                params = resolve(raw)
                require(params["numerics"]["backend"])
                source = None
                if args.init_from:
                    from .init_from import read_source
                    source = read_source(args.init_from, params, c)
                # one name for all ranks (their clocks may tick apart)
                out = c.bcast(args.out or os.path.join(
                    "runs", time.strftime(f"{label}-%Y%m%d-%H%M%S")))
                sim = start(params, out, progress=progress, warm=True, stop=stop,
                            source=source, accepted=_header)
    except (ConfigError, RunDirError, CheckpointError, BackendUnavailable, ParallelUnavailable,
            DecompositionError) as e:
        return _fail(str(e))
    except OutputError as e:
        return _fail(f"{e}; the previous snapshot and checkpoint are intact", EXIT_OUTPUT)
    except Interrupted as e:
        run_dir = args.restart or out
        tail = (f"checkpoint {e.checkpoint} written; continue with lesph run --restart {run_dir}"
                if e.checkpoint else "the last checkpoint is kept")
        return _fail(f"{e}; {tail}", e.status)
    except BlowUp as e:
        run_dir = Path(args.restart or out)
        kept = RunDir(run_dir).checkpoint_paths()
        tail = (f"the last good checkpoint {kept[-1]} is kept" if kept else
                "no checkpoint had been written yet")
        return _fail(f"{e}; {tail}", EXIT_BLOWUP)
    s = sim.summary()
    state = "done" if sim.t >= sim.tp["t_end"] else (
        f"stopped at time.max_steps = {sim.tp['max_steps']} before t_end = {sim.tp['t_end']:g} "
        f"(continue with --restart {sim.run_dir} --set time.max_steps=...)")
    _say(f"lesph: {state}: t = {sim.t:.6g}, {sim.step_count} steps, E_K = {s['E_K']:.6g}, "
         f"max|u| = {s['u_max']:.6g}; open {sim.run_dir / 'particles.pvd'} in ParaView")
    verdict = getattr(sim.case, "verdict", None)
    if verdict is not None:
        cols = sim.series_columns()
        series = {c: [r[k] for r in sim.series] for k, c in enumerate(cols)}
        try:
            _say(f"lesph: {verdict(sim.case_params, sim.setup, series)}")
        except ConfigError as e:          # a case file's verdict that raises: the run is kept
            return _fail(f"{e} (the run in {sim.run_dir} is complete)")
    return 0


def _show(title: str, spec: dict) -> None:
    from .config import format_value
    print(f"[{title}]")
    for k, p in spec.items():
        print(f"  {k + ' = ' + format_value(p.default):<30} # {p.doc}")


def _show_case(name: str, long: bool = False) -> None:
    """A case's one-line description, the settings it changes elsewhere, its parameters;
    ``long``: its full description (the module's docstring) first."""
    from .cases import CASES
    from .config import format_value
    c = CASES[name]
    if long and c.__doc__:
        print("\n".join("# " + line if line else "#" for line in c.__doc__.strip().splitlines()))
    print(f"# case {name}: {c.DOC}")
    for sec, vals in getattr(c, "DEFAULTS", {}).items():
        # a top-level default (the scheme) or a section of defaults
        for k, v in (vals.items() if isinstance(vals, dict) else [(None, vals)]):
            key = sec if k is None else f"{sec}.{k}"
            print(f"#   sets {key} = {format_value(v)} unless given")
    _show(name, c.PARAMS)


def cmd_cases(args) -> int:
    from .cases import CASES, load_entry_points, load_file
    from .config import ConfigError, SECTIONS
    from .schemes import SCHEMES
    name = args.name
    try:
        load_entry_points()
        if name is not None and name.endswith(".py"):
            name = load_file(name).NAME
    except ConfigError as e:
        return _fail(str(e))
    if name is not None:
        if name in CASES:
            _show_case(name, long=True)
            print(f"# the scheme's settings: lesph cases SCHEME ({', '.join(SCHEMES)}); "
                  f"the sections': lesph cases SECTION ({', '.join(SECTIONS)})")
        elif name in SCHEMES:
            print(f"# scheme {name}")
            _show(name, SCHEMES[name].PARAMS)
        elif name in SECTIONS:
            _show(name, SECTIONS[name])
        else:
            return _fail(f"unknown name {name!r}: not a case ({', '.join(CASES)}), a scheme "
                         f"({', '.join(SCHEMES)}) or a section ({', '.join(SECTIONS)})")
        return 0
    for name in CASES:
        _show_case(name)
    for name, s in SCHEMES.items():
        print(f"# scheme {name}")
        _show(name, s.PARAMS)
    for name, spec in SECTIONS.items():
        _show(name, spec)
    return 0


def cmd_bench(args) -> int:
    from .bench import run_bench
    try:
        sizes = [int(s) for s in args.sizes.split(",") if s]
    except ValueError:
        return _fail(f"--sizes: expected comma-separated integers, got {args.sizes!r}")
    if not sizes or min(sizes) < 16:
        return _fail("--sizes: every L/dx must be >= 16")
    threads = []
    for t in args.threads.split(","):
        if t == "all":
            threads.append(0)
        elif t.isdigit() and int(t) > 0:
            threads.append(int(t))
        else:
            return _fail(f"--threads: expected positive integers or 'all', got {t!r}")
    import numba
    top = numba.config.NUMBA_NUM_THREADS
    if max(threads) > top:
        return _fail(f"--threads: {max(threads)} asked, this machine runs at most {top} "
                     f"(its cores, or NUMBA_NUM_THREADS)")
    if args.repeats < 1:
        return _fail("--repeats: must be >= 1")
    if args.state is not None:
        from .rundir import RunDir
        d = Path(args.state)
        if not (d / "params.toml").is_file():
            return _fail(f"--state: {d} is not a lesph run directory (no params.toml)")
        if not RunDir(d).checkpoint_paths():
            return _fail(f"--state: {d} has no checkpoint in {d / 'checkpoints'}")
        if args.scheme is None:
            from .config import load_toml
            args.scheme = load_toml(d / "params.toml").get("scheme", "delta_sph")
    from .schemes import SCHEMES
    args.scheme = args.scheme or "delta_sph"
    schemes = sorted(SCHEMES) if args.scheme == "all" else args.scheme.split(",")
    for s in schemes:
        if s not in SCHEMES:
            return _fail(f"--scheme: unknown scheme {s!r}; available: "
                         f"{', '.join(sorted(SCHEMES))} or all")
    if args.backend == "cuda":
        from .backends import cuda
        ok, why = cuda.device_status()
        if not ok:
            return _fail(f"--backend cuda cannot run here: {why}")
        threads = [1]
    plot = args.plot or str(Path(args.json).with_suffix(".png"))
    try:
        run_bench(schemes, sizes, threads, args.repeats, args.json, args.dim, plot,
                  args.backend, args.state)
    except (RuntimeError, OSError) as e:
        return _fail(str(e))
    return 0


def cmd_study(args) -> int:
    from .config import ConfigError
    from .report import ReportError
    from .study import StudyError, study
    try:
        return study(args.preset, args.L_dx, out=args.out, seeds=args.seeds,
                     schemes=args.schemes, Re=args.Re, t_end=args.t_end, jobs=args.jobs,
                     threads=args.threads, dry_run=args.dry_run, times=args.times,
                     pressure_times=args.pressure_times, references=args.reference,
                     log=lambda m: print(m, file=sys.stderr), command=args.command_line,
                     vary=args.vary)
    except (StudyError, ReportError, ConfigError, OSError) as e:
        return _fail(str(e))


def cmd_report(args) -> int:
    from .config import ConfigError
    from .report import ReportError, report
    figs = tuple(f for f in args.figures.split(",") if f)
    try:
        path = report(args.run_dirs, args.out, figures=figs, times=args.times,
                      pressure_times=args.pressure_times, references=args.reference,
                      command=args.command_line, log=_say)
    except (ReportError, ConfigError, OSError) as e:
        return _fail(str(e))
    print(f"lesph: wrote {path}", file=sys.stderr)
    return 0


_WARNED: set[str] = set()


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings (a high Mach number, a packing that did not converge) as one lesph line, each
    once (the parameters of a run are resolved more than once)."""
    text = str(message)
    if text not in _WARNED:
        _WARNED.add(text)
        _say(f"lesph: warning: {text}")


def _main(argv=None) -> int:
    warnings.showwarning = _show_warning
    args = _parser().parse_args(argv)
    if args.version:
        from .version import describe
        print(describe())
        return 0
    if args.command is None:
        _parser().print_help()
        return EXIT_USAGE
    # the command as typed, for the "Made by" line of study and report summaries
    args.command_line = "lesph " + " ".join(sys.argv[1:] if argv is None else argv)
    command = {"run": cmd_run, "bench": cmd_bench, "cases": cmd_cases, "study": cmd_study,
               "report": cmd_report}[args.command]
    from . import parallel
    if not parallel.launched_by_mpiexec():
        return command(args)
    try:
        return command(args)
    except Exception:
        # an error only this rank met (a bug, memory): the others would wait for it in their
        # next collective; end them all
        import traceback
        traceback.print_exc()
        parallel.abort(1)
        raise


def main(argv=None) -> int:
    """The console script: :func:`_main`, with a closed pipe (``lesph cases | head``) ending
    the output quietly as it does for any Unix tool."""
    try:
        return _main(argv)
    except BrokenPipeError:
        # Python would report the failed flush of stdout at exit once more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141                         # 128 + SIGPIPE, what a shell reports


if __name__ == "__main__":
    raise SystemExit(main())
